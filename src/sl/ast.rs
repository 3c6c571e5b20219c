//! The syntax tree the parser builds and the lowering pass reads.

use super::diag::Span;
use super::types::Base;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderKind {
    Surface,
    Displacement,
    Light,
    Volume,
    Imager,
}

impl ShaderKind {
    pub fn from_name(s: &str) -> Option<ShaderKind> {
        Some(match s {
            "surface" => ShaderKind::Surface,
            "displacement" => ShaderKind::Displacement,
            "light" => ShaderKind::Light,
            "volume" => ShaderKind::Volume,
            "imager" => ShaderKind::Imager,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            ShaderKind::Surface => "surface",
            ShaderKind::Displacement => "displacement",
            ShaderKind::Light => "light",
            ShaderKind::Volume => "volume",
            ShaderKind::Imager => "imager",
        }
    }
}

/// `uniform`, `varying`, or neither written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    Uniform,
    Varying,
    Unspecified,
}

#[derive(Clone, Debug)]
pub struct TypeSpec {
    pub detail: Detail,
    pub base: Base,
    pub span: Span,
}

/// One name of a declaration: `x`, `x[4]`, `x = 1`.
#[derive(Clone, Debug)]
pub struct VarDef {
    pub name: String,
    pub span: Span,
    pub array: Option<u32>,
    pub init: Option<Expr>,
}

#[derive(Clone, Debug)]
pub struct Decl {
    pub ty: TypeSpec,
    pub output: bool,
    pub is_extern: bool,
    pub vars: Vec<VarDef>,
}

#[derive(Clone, Debug)]
pub struct Function {
    pub name: String,
    pub ret: TypeSpec,
    pub params: Vec<Decl>,
    pub body: Vec<Stmt>,
}

#[derive(Clone, Debug)]
pub struct ShaderDef {
    pub kind: ShaderKind,
    pub name: String,
    pub span: Span,
    pub params: Vec<Decl>,
    pub body: Vec<Stmt>,
}

#[derive(Clone, Debug, Default)]
pub struct File {
    pub functions: Vec<Function>,
    pub shaders: Vec<ShaderDef>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopKind {
    Illuminance,
    Illuminate,
    Solar,
}

#[derive(Clone, Debug)]
pub enum Stmt {
    Decl(Decl),
    Func(Function),
    Expr(Expr),
    If(Expr, Box<Stmt>, Option<Box<Stmt>>),
    While(Expr, Box<Stmt>),
    For(Option<Expr>, Expr, Option<Expr>, Box<Stmt>),
    Break(u32, Span),
    Continue(u32, Span),
    Return(Option<Expr>, Span),
    Block(Vec<Stmt>),
    Light(LoopKind, Vec<Expr>, Box<Stmt>, Span),
    Empty,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Dot,
    Cross,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Dot => ".",
            BinOp::Cross => "^",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "&&",
            BinOp::Or => "||",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum ExprKind {
    Num(f64),
    Str(String),
    Var(String),
    Index(Box<Expr>, Box<Expr>),
    Call(String, Vec<Expr>),
    /// `(a, b, c)`, or sixteen for a matrix.
    Tuple(Vec<Expr>),
    /// `{a, b, c}`: an array's initial values.
    ArrayLit(Vec<Expr>),
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Cond(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `color "hsv" (...)`: type, optional space name, value.
    Cast(Base, Option<String>, Box<Expr>),
    /// `x = e`, `x += e`, ..., with the operator of a compound assignment.
    Assign(Option<BinOp>, Box<Expr>, Box<Expr>),
}
