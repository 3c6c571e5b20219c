//! Characters and parts as RIB text: the [`Sink`] over [`RibOut`] that the generator and
//! the RunProgram helper share, the archive files `streak crowd` writes, and the helper's
//! reply to a datablock.

use std::io::{self, Write};
use std::path::Path;

use super::character::{Part, Sink, character_body, part_body};
use super::layout::{CrowdSpec, Variant, top_level, walk_archive};
use super::walk;
use crate::rib::client::RibOut;
use crate::rib::writer::fmt_num;

/// How a character refers to its parts.
#[derive(Clone, Debug, PartialEq)]
pub enum Nested {
    /// A DelayedReadArchive of the part's file beside the character's.
    Archive,
    /// A RunProgram procedural back to the helper with this program string.
    Helper(String),
}

/// The archive a part of a character of `class` reads: rigid parts are shared by every
/// character, each phase class has its own cape.
pub fn part_archive(part: Part, class: u32) -> String {
    if part.deforms() {
        format!("{}-{class}.rib", part.name())
    } else {
        format!("part-{}.rib", part.name())
    }
}

/// The datablock a part asks the helper for.
pub fn part_request(part: Part, class: u32, frame: f64) -> String {
    let mut s = format!("crowd part {} {class} ", part.name());
    fmt_num(frame, &mut s);
    s
}

/// Writes requests as RIB; the first write error is kept and returned by [`finish`].
///
/// [`finish`]: RibSink::finish
pub struct RibSink<W: Write> {
    out: W,
    nested: Nested,
    class: u32,
    frame: f64,
    err: Option<io::Error>,
}

impl<W: Write> RibSink<W> {
    pub fn new(out: W, nested: Nested, class: u32, frame: f64) -> Self {
        RibSink {
            out,
            nested,
            class,
            frame,
            err: None,
        }
    }

    /// Runs one request through a `RibOut` on the same sink (it holds only a line buffer).
    fn with(&mut self, f: impl FnOnce(&mut RibOut<&mut W>) -> io::Result<()>) {
        if self.err.is_none() {
            let mut r = RibOut::new(&mut self.out);
            if let Err(e) = f(&mut r) {
                self.err = Some(e);
            }
        }
    }

    pub fn finish(self) -> io::Result<W> {
        match self.err {
            Some(e) => Err(e),
            None => Ok(self.out),
        }
    }
}

fn d(v: f32) -> f64 {
    v as f64
}

impl<W: Write> Sink for RibSink<W> {
    fn attribute_begin(&mut self) {
        self.with(|r| r.attribute_begin())
    }
    fn attribute_end(&mut self) {
        self.with(|r| r.attribute_end())
    }
    fn transform_begin(&mut self) {
        self.with(|r| r.transform_begin())
    }
    fn transform_end(&mut self) {
        self.with(|r| r.transform_end())
    }
    fn translate(&mut self, x: f32, y: f32, z: f32) {
        self.with(|r| r.translate(d(x), d(y), d(z)))
    }
    fn rotate(&mut self, a: f32, x: f32, y: f32, z: f32) {
        self.with(|r| r.rotate(d(a), d(x), d(y), d(z)))
    }
    fn scale(&mut self, x: f32, y: f32, z: f32) {
        self.with(|r| r.scale(d(x), d(y), d(z)))
    }
    fn color(&mut self, c: [f32; 3]) {
        self.with(|r| r.color(d(c[0]), d(c[1]), d(c[2])))
    }
    fn motion_begin(&mut self, times: &[f32]) {
        let t: Vec<f64> = times.iter().map(|&v| d(v)).collect();
        self.with(|r| r.motion_begin(&t))
    }
    fn motion_end(&mut self) {
        self.with(|r| r.motion_end())
    }
    fn sphere(&mut self, radius: f32) {
        let r0 = d(radius);
        self.with(|r| r.sphere(r0, -r0, r0, 360.0, &[]))
    }
    fn cylinder(&mut self, radius: f32, length: f32) {
        self.with(|r| r.cylinder(d(radius), 0.0, d(length), 360.0, &[]))
    }
    fn patch_mesh(&mut self, nu: i32, nv: i32, p: &[f32]) {
        // RibOut has no PatchMesh; the line is written with the same number format.
        let mut line =
            format!("PatchMesh \"bilinear\" {nu} \"nonperiodic\" {nv} \"nonperiodic\" \"P\" [");
        for v in p {
            line.push(' ');
            fmt_num(d(*v), &mut line);
        }
        line.push_str(" ]\n");
        if self.err.is_none()
            && let Err(e) = self.out.write_all(line.as_bytes())
        {
            self.err = Some(e);
        }
    }
    fn part(&mut self, part: Part, bound: [f32; 6]) {
        let b = bound.map(d);
        let (class, frame) = (self.class, self.frame);
        match self.nested.clone() {
            Nested::Archive => {
                self.with(|r| r.delayed_read_archive(&part_archive(part, class), &b))
            }
            Nested::Helper(program) => {
                self.with(|r| r.run_program(&program, &part_request(part, class, frame), &b))
            }
        }
    }
}

/// A character's body as RIB text.
pub fn character_rib(nested: &Nested, class: u32, frame: f64) -> io::Result<Vec<u8>> {
    let mut s = RibSink::new(Vec::new(), nested.clone(), class, frame);
    character_body(&mut s, class, frame);
    s.finish()
}

/// A part's geometry as RIB text.
pub fn part_rib(part: Part, class: u32, frame: f64) -> io::Result<Vec<u8>> {
    let mut s = RibSink::new(Vec::new(), Nested::Archive, class, frame);
    part_body(&mut s, part, class, frame);
    s.finish()
}

/// The files `streak crowd` writes into `dir`: the three top-level scenes
/// (`crowd-dra.rib`, `crowd-runprogram.rib`, `crowd-dynamicload.rib`) and the archives the
/// first reads. Returns the names written.
pub fn write_crowd(
    dir: &Path,
    spec: &CrowdSpec,
    helper: &str,
    plugin_dir: &str,
) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    let mut put = |name: String, bytes: &[u8]| -> Result<(), String> {
        let p = dir.join(&name);
        std::fs::write(&p, bytes).map_err(|e| format!("cannot write `{}`: {e}", p.display()))?;
        names.push(name);
        Ok(())
    };
    let io = |e: io::Error| e.to_string();
    let frame = spec.frame as f64;
    put(
        "crowd-dra.rib".into(),
        top_level(spec, &Variant::Archive).as_bytes(),
    )?;
    put(
        "crowd-runprogram.rib".into(),
        top_level(spec, &Variant::Helper(helper.into())).as_bytes(),
    )?;
    let plugin = Variant::Plugin {
        dso: "libstreak_crowd".into(),
        searchpath: format!("@:{plugin_dir}:&"),
    };
    put(
        "crowd-dynamicload.rib".into(),
        top_level(spec, &plugin).as_bytes(),
    )?;
    for class in 0..walk::PHASE_CLASSES {
        put(
            walk_archive(class),
            &character_rib(&Nested::Archive, class, frame).map_err(io)?,
        )?;
    }
    for part in Part::ALL {
        if part.deforms() {
            for class in 0..walk::PHASE_CLASSES {
                put(
                    part_archive(part, class),
                    &part_rib(part, class, frame).map_err(io)?,
                )?;
            }
        } else {
            put(
                part_archive(part, 0),
                &part_rib(part, 0, frame).map_err(io)?,
            )?;
        }
    }
    Ok(names)
}

/// The helper's answer to a `crowd ...` datablock (`crowd walk CLASS FRAME` or
/// `crowd part NAME CLASS FRAME`), or why it cannot answer. `program` is the helper's own
/// program string, for the parts it asks for.
pub fn helper_reply(datablock: &str, program: &str) -> Result<Vec<u8>, String> {
    let w: Vec<&str> = datablock.split_whitespace().collect();
    let class_frame = |c: &str, f: &str| -> Result<(u32, f64), String> {
        let class: u32 = c.parse().map_err(|_| format!("bad phase class `{c}`"))?;
        if class >= walk::PHASE_CLASSES {
            return Err(format!(
                "phase class {class} is not below {}",
                walk::PHASE_CLASSES
            ));
        }
        let frame: f64 = f.parse().map_err(|_| format!("bad frame `{f}`"))?;
        if !frame.is_finite() {
            return Err(format!("bad frame `{f}`"));
        }
        Ok((class, frame))
    };
    let io = |e: io::Error| e.to_string();
    match w[..] {
        ["crowd", "walk", c, f] => {
            let (class, frame) = class_frame(c, f)?;
            character_rib(&Nested::Helper(program.into()), class, frame).map_err(io)
        }
        ["crowd", "part", name, c, f] => {
            let part = Part::from_name(name).ok_or_else(|| format!("no body part `{name}`"))?;
            let (class, frame) = class_frame(c, f)?;
            part_rib(part, class, frame).map_err(io)
        }
        _ => Err(format!("bad crowd datablock `{datablock}`")),
    }
}
