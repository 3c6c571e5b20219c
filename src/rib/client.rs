//! A small RIB-writing client, so that RunProgram helpers written in Rust emit RIB without
//! formatting strings by hand. Each method writes one request; [`RibOut::end_reply`] ends a
//! helper's reply with the `\377` frame end and flushes it.
//!
//! ```
//! use streak::rib::client::{RibOut, P};
//! let mut buf = Vec::new();
//! let mut rib = RibOut::new(&mut buf);
//! rib.attribute_begin().unwrap();
//! rib.translate(1.0, 0.0, 0.0).unwrap();
//! rib.sphere(0.5, -0.5, 0.5, 360.0, &[]).unwrap();
//! rib.polygon(&[P::points("P", &[0., 0., 0., 1., 0., 0., 1., 1., 0.])]).unwrap();
//! rib.attribute_end().unwrap();
//! rib.end_reply().unwrap();
//! assert!(buf.ends_with(b"AttributeEnd\n\xff"));
//! ```

use std::io::{self, Write};

use super::writer::{fmt_num, quote};

/// One token/value pair of a parameter list. The token may carry an inline declaration
/// (`"float radius"`).
pub enum P<'a> {
    Floats(&'a str, &'a [f64]),
    Ints(&'a str, &'a [i32]),
    Strings(&'a str, &'a [&'a str]),
}

impl<'a> P<'a> {
    /// Points, normals, colours and other float data: the values, flattened.
    pub fn points(token: &'a str, v: &'a [f64]) -> Self {
        P::Floats(token, v)
    }
}

/// Writes RIB requests to any byte sink (a helper's stdout, a file, a buffer).
pub struct RibOut<W: Write> {
    out: W,
    line: String,
}

impl<W: Write> RibOut<W> {
    pub fn new(out: W) -> Self {
        RibOut {
            out,
            line: String::new(),
        }
    }

    fn num(&mut self, v: f64) {
        self.line.push(' ');
        fmt_num(v, &mut self.line);
    }

    fn nums(&mut self, v: &[f64]) {
        for &x in v {
            self.num(x);
        }
    }

    fn array(&mut self, v: &[f64]) {
        self.line.push_str(" [");
        self.nums(v);
        self.line.push_str(" ]");
    }

    fn string(&mut self, s: &str) {
        self.line.push(' ');
        quote(s, &mut self.line);
    }

    fn params(&mut self, ps: &[P]) {
        for p in ps {
            match p {
                P::Floats(t, v) => {
                    self.string(t);
                    self.array(v);
                }
                P::Ints(t, v) => {
                    self.string(t);
                    self.line.push_str(" [");
                    for &i in *v {
                        self.line.push(' ');
                        self.line.push_str(&i.to_string());
                    }
                    self.line.push_str(" ]");
                }
                P::Strings(t, v) => {
                    self.string(t);
                    self.line.push_str(" [");
                    for s in *v {
                        self.string(s);
                    }
                    self.line.push_str(" ]");
                }
            }
        }
    }

    /// Writes the request being built.
    fn emit(&mut self) -> io::Result<()> {
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())?;
        self.line.clear();
        Ok(())
    }

    fn request(&mut self, name: &str) -> &mut Self {
        self.line.clear();
        self.line.push_str(name);
        self
    }

    pub fn attribute_begin(&mut self) -> io::Result<()> {
        self.request("AttributeBegin").emit()
    }
    pub fn attribute_end(&mut self) -> io::Result<()> {
        self.request("AttributeEnd").emit()
    }
    pub fn transform_begin(&mut self) -> io::Result<()> {
        self.request("TransformBegin").emit()
    }
    pub fn transform_end(&mut self) -> io::Result<()> {
        self.request("TransformEnd").emit()
    }
    pub fn attribute(&mut self, name: &str, params: &[P]) -> io::Result<()> {
        self.request("Attribute").string(name);
        self.params(params);
        self.emit()
    }
    pub fn surface(&mut self, name: &str, params: &[P]) -> io::Result<()> {
        self.request("Surface").string(name);
        self.params(params);
        self.emit()
    }
    pub fn color(&mut self, r: f64, g: f64, b: f64) -> io::Result<()> {
        self.request("Color").array(&[r, g, b]);
        self.emit()
    }
    pub fn translate(&mut self, x: f64, y: f64, z: f64) -> io::Result<()> {
        self.request("Translate").nums(&[x, y, z]);
        self.emit()
    }
    pub fn rotate(&mut self, angle: f64, x: f64, y: f64, z: f64) -> io::Result<()> {
        self.request("Rotate").nums(&[angle, x, y, z]);
        self.emit()
    }
    pub fn scale(&mut self, x: f64, y: f64, z: f64) -> io::Result<()> {
        self.request("Scale").nums(&[x, y, z]);
        self.emit()
    }
    pub fn concat_transform(&mut self, m: &[f64; 16]) -> io::Result<()> {
        self.request("ConcatTransform").array(m);
        self.emit()
    }
    pub fn motion_begin(&mut self, times: &[f64]) -> io::Result<()> {
        self.request("MotionBegin").array(times);
        self.emit()
    }
    pub fn motion_end(&mut self) -> io::Result<()> {
        self.request("MotionEnd").emit()
    }
    pub fn sphere(&mut self, r: f64, zmin: f64, zmax: f64, tmax: f64, p: &[P]) -> io::Result<()> {
        self.request("Sphere").nums(&[r, zmin, zmax, tmax]);
        self.params(p);
        self.emit()
    }
    pub fn cylinder(&mut self, r: f64, zmin: f64, zmax: f64, tmax: f64, p: &[P]) -> io::Result<()> {
        self.request("Cylinder").nums(&[r, zmin, zmax, tmax]);
        self.params(p);
        self.emit()
    }
    pub fn cone(&mut self, height: f64, r: f64, tmax: f64, p: &[P]) -> io::Result<()> {
        self.request("Cone").nums(&[height, r, tmax]);
        self.params(p);
        self.emit()
    }
    pub fn disk(&mut self, height: f64, r: f64, tmax: f64, p: &[P]) -> io::Result<()> {
        self.request("Disk").nums(&[height, r, tmax]);
        self.params(p);
        self.emit()
    }
    pub fn polygon(&mut self, p: &[P]) -> io::Result<()> {
        self.request("Polygon");
        self.params(p);
        self.emit()
    }
    /// `Procedural "DelayedReadArchive" [file] [bound]`.
    pub fn delayed_read_archive(&mut self, file: &str, bound: &[f64; 6]) -> io::Result<()> {
        self.request("Procedural").string("DelayedReadArchive");
        self.line.push_str(" [");
        self.string(file);
        self.line.push_str(" ]");
        self.array(bound);
        self.emit()
    }
    /// `Procedural "RunProgram" [program datablock] [bound]`: a helper may ask for more of
    /// its own children this way.
    pub fn run_program(
        &mut self,
        program: &str,
        datablock: &str,
        bound: &[f64; 6],
    ) -> io::Result<()> {
        self.request("Procedural").string("RunProgram");
        self.line.push_str(" [");
        self.string(program);
        self.string(datablock);
        self.line.push_str(" ]");
        self.array(bound);
        self.emit()
    }
    /// A `#` comment (a newline in `text` starts a new comment line).
    pub fn comment(&mut self, text: &str) -> io::Result<()> {
        for l in text.lines() {
            writeln!(self.out, "#{l}")?;
        }
        Ok(())
    }
    /// Ends a RunProgram reply: the `\377` byte, then a flush, so the renderer sees it now.
    pub fn end_reply(&mut self) -> io::Result<()> {
        self.out.write_all(&[0xff])?;
        self.out.flush()
    }
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}
