//! Writes requests as normalised ASCII RIB (what `streak cat` prints). Numbers are written
//! in their shortest round-tripping form, so parsing the output gives the same requests.

use std::fmt::Write;

use super::params::{Param, Values};
use super::requests::{Arg, Kind, Request, Typed};

/// A RIB writer that indents nested blocks.
#[derive(Default)]
pub struct RibWriter {
    depth: usize,
}

impl RibWriter {
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends one request, with its newline, to `out`.
    pub fn write(&mut self, req: &Request, out: &mut String) {
        if is_end(req.kind) {
            self.depth = self.depth.saturating_sub(1);
        }
        for _ in 0..self.depth.min(40) {
            out.push_str("  ");
        }
        if let Typed::ArchiveRecord {
            ty: "structure",
            text,
        } = req.typed()
        {
            out.push_str("##");
            for item in text {
                if let Arg::Str(s) = item {
                    out.push_str(&s.replace('\n', " "));
                }
            }
            out.push('\n');
            return;
        }
        out.push_str(req.kind.name());
        for arg in &req.args {
            write_arg(arg, out);
        }
        for p in &req.params.0 {
            write_param(p, out);
        }
        out.push('\n');
        if is_begin(req.kind) {
            self.depth += 1;
        }
    }
}

fn is_begin(k: Kind) -> bool {
    matches!(
        k,
        Kind::FrameBegin
            | Kind::WorldBegin
            | Kind::AttributeBegin
            | Kind::TransformBegin
            | Kind::MotionBegin
            | Kind::ObjectBegin
            | Kind::ArchiveBegin
            | Kind::SolidBegin
            | Kind::ResourceBegin
            | Kind::IfBegin
    )
}

fn is_end(k: Kind) -> bool {
    matches!(
        k,
        Kind::FrameEnd
            | Kind::WorldEnd
            | Kind::AttributeEnd
            | Kind::TransformEnd
            | Kind::MotionEnd
            | Kind::ObjectEnd
            | Kind::ArchiveEnd
            | Kind::SolidEnd
            | Kind::ResourceEnd
            | Kind::IfEnd
    )
}

/// Formats a float in its shortest form that parses back to the same value.
pub fn fmt_num(v: f64, out: &mut String) {
    if v == v.trunc() && v.abs() < 1e15 {
        let _ = write!(out, "{}", v as i64);
    } else {
        let _ = write!(out, "{v:?}");
    }
}

pub fn quote(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if (c as u32) < 0x20 || c as u32 == 0x7f => {
                let _ = write!(out, "\\{:03o}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn write_arg(arg: &Arg, out: &mut String) {
    match arg {
        Arg::None => {}
        Arg::Int(i) => {
            let _ = write!(out, " {i}");
        }
        Arg::Float(v) => {
            out.push(' ');
            fmt_num(*v, out);
        }
        Arg::Str(s) => {
            out.push(' ');
            quote(s, out);
        }
        Arg::Floats(_) | Arg::InlineFloats { .. } => {
            let v = arg.as_floats().unwrap_or(&[]);
            out.push_str(" [");
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                fmt_num(*x, out);
            }
            out.push(']');
        }
        Arg::Ints(v) => {
            out.push_str(" [");
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{x}");
            }
            out.push(']');
        }
        Arg::Strs(v) => {
            out.push_str(" [");
            for (i, s) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                quote(s, out);
            }
            out.push(']');
        }
        Arg::List(items) => {
            for item in items {
                write_arg(item, out);
            }
        }
    }
}

fn write_param(p: &Param, out: &mut String) {
    out.push(' ');
    if p.inline {
        quote(&format!("{} {}", p.decl, p.name), out);
    } else {
        quote(&p.name, out);
    }
    out.push_str(" [");
    match &p.values {
        Values::Float(v) => {
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                fmt_num(*x, out);
            }
        }
        Values::Int(v) => {
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{x}");
            }
        }
        Values::Str(v) => {
            for (i, s) in v.iter().enumerate() {
                if i > 0 {
                    out.push(' ');
                }
                quote(s, out);
            }
        }
    }
    out.push(']');
}
