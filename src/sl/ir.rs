//! The compiled form: a tree of instructions over registers. Each register holds one value
//! per grid point when varying (component-major: component `c` of point `i` at `c * n + i`)
//! or a single value when uniform. Instructions run across every point of the grid at
//! once; control flow keeps a mask of the points still running.

use super::ast::ShaderKind;
use super::types::Ty;

/// A register number.
pub type R = u32;

#[derive(Clone, Debug, PartialEq)]
pub struct RegInfo {
    /// Floats per point: 1, 3 or 16; 0 for a string register.
    pub comps: u8,
    pub varying: bool,
    /// A named variable's register: writes honour the mask. Temporaries are written at
    /// every point (they are read only under the mask they were written under).
    pub var: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arith {
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

/// A built-in function's implementation: writes `dst` from `args`.
pub type BuiltinFn = fn(&mut super::vm::Exec, R, &[R]);

#[derive(Clone)]
pub enum Op {
    /// dst = src, a uniform source spread over a varying destination.
    Copy {
        dst: R,
        src: R,
    },
    /// Componentwise; a float operand is spread over a triple's components.
    Arith {
        op: Arith,
        dst: R,
        a: R,
        b: R,
    },
    /// Point or colour times or divided by nothing: -a.
    Neg {
        dst: R,
        a: R,
    },
    Dot {
        dst: R,
        a: R,
        b: R,
    },
    Cross {
        dst: R,
        a: R,
        b: R,
    },
    /// 1 or 0; triples and strings compare for (in)equality only.
    Cmp {
        op: Cmp,
        dst: R,
        a: R,
        b: R,
    },
    And {
        dst: R,
        a: R,
        b: R,
    },
    Or {
        dst: R,
        a: R,
        b: R,
    },
    Not {
        dst: R,
        a: R,
    },
    /// dst = c ? a : b, per point.
    Select {
        dst: R,
        c: R,
        a: R,
        b: R,
    },
    /// A triple from three floats.
    Make3 {
        dst: R,
        a: [R; 3],
    },
    /// A matrix from sixteen floats, or from one float (that times the identity).
    Make16 {
        dst: R,
        a: Vec<R>,
    },
    /// dst = array[idx] for an array held in registers base..base+len.
    IndexGet {
        dst: R,
        base: R,
        len: u32,
        idx: R,
    },
    IndexSet {
        base: R,
        len: u32,
        idx: R,
        src: R,
    },
    /// Matrix product (row vectors, as RenderMan writes them).
    MatMul {
        dst: R,
        a: R,
        b: R,
    },
    /// A built-in function call.
    Call {
        name: &'static str,
        f: BuiltinFn,
        dst: R,
        args: Vec<R>,
    },
    If {
        c: R,
        then: Vec<Op>,
        other: Vec<Op>,
    },
    /// `cond` computes `c`; then body, then step, while it holds.
    Loop {
        cond: Vec<Op>,
        c: R,
        body: Vec<Op>,
        step: Vec<Op>,
    },
    Break(u32),
    Continue(u32),
    /// The body of an inlined function: a `Return` inside ends it for those points.
    Scope(Vec<Op>),
    Return,
    /// The light loop of a surface: body once per light, with L and Cl set.
    Illuminance {
        category: Option<R>,
        pos: R,
        axis: Option<(R, R)>,
        body: Vec<Op>,
    },
    /// A light's emission from a point (`from`), within a cone when axis and angle are given.
    Illuminate {
        from: R,
        axis: Option<(R, R)>,
        body: Vec<Op>,
    },
    /// A light's emission along directions (`axis`, `angle`), or from everywhere.
    Solar {
        axis: Option<(R, R)>,
        body: Vec<Op>,
    },
}

/// The globals a shader can read or write, by RISpec name.
pub const GLOBALS: &[(&str, super::types::Base, bool)] = {
    use super::types::Base::*;
    &[
        ("P", Point, true),
        ("N", Normal, true),
        ("Ng", Normal, true),
        ("I", Vector, true),
        ("E", Point, false),
        ("s", Float, true),
        ("t", Float, true),
        ("u", Float, true),
        ("v", Float, true),
        ("du", Float, false),
        ("dv", Float, false),
        ("dPdu", Vector, true),
        ("dPdv", Vector, true),
        ("Cs", Color, true),
        ("Os", Color, true),
        ("Ci", Color, true),
        ("Oi", Color, true),
        ("L", Vector, true),
        ("Cl", Color, true),
        ("Ol", Color, true),
        ("Ps", Point, true),
        ("time", Float, false),
        ("dtime", Float, false),
        ("ncomps", Float, false),
        ("alpha", Float, true),
    ]
};

/// Index of a global in GLOBALS.
pub fn global_index(name: &str) -> Option<usize> {
    GLOBALS.iter().position(|g| g.0 == name)
}

/// A shader parameter.
#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub ty: Ty,
    /// The first register (arrays take `len` consecutive ones).
    pub reg: R,
    pub output: bool,
    /// Declared `uniform`: no primitive variable that varies over a surface binds to it.
    pub declared_uniform: bool,
}

/// A compiled shader.
#[derive(Clone)]
pub struct Program {
    pub kind: ShaderKind,
    pub name: String,
    pub regs: Vec<RegInfo>,
    /// Constant registers and their values.
    pub consts: Vec<(R, Vec<f32>)>,
    pub const_strings: Vec<(R, String)>,
    pub params: Vec<Param>,
    /// Computes the parameters' defaults.
    pub init: Vec<Op>,
    pub body: Vec<Op>,
    /// The register of each global the shader uses (index into GLOBALS).
    pub globals: Vec<(usize, R)>,
    /// A light with `illuminate` or `solar`; a light without is ambient.
    pub directional: bool,
    /// Registers of strings a parameter or variable holds (assignable string registers).
    pub instructions: usize,
}

impl Program {
    pub fn global(&self, name: &str) -> Option<R> {
        let k = global_index(name)?;
        self.globals.iter().find(|g| g.0 == k).map(|g| g.1)
    }
    pub fn param(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }
}

impl std::fmt::Debug for Program {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(
            f,
            "Program({} {}, {} registers, {} instructions)",
            self.kind.name(),
            self.name,
            self.regs.len(),
            self.instructions
        )
    }
}

/// Counts instructions, nested ones included.
pub fn count(ops: &[Op]) -> usize {
    ops.iter()
        .map(|o| {
            1 + match o {
                Op::If { then, other, .. } => count(then) + count(other),
                Op::Loop {
                    cond, body, step, ..
                } => count(cond) + count(body) + count(step),
                Op::Scope(b) => count(b),
                Op::Illuminance { body, .. }
                | Op::Illuminate { body, .. }
                | Op::Solar { body, .. } => count(body),
                _ => 0,
            }
        })
        .sum()
}
