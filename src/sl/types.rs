//! The Shading Language's types: a base type, an optional fixed array length, and whether
//! the value may differ between the points of a grid (varying) or is one value for all
//! (uniform).

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Base {
    Float,
    Color,
    Point,
    Vector,
    Normal,
    Matrix,
    String,
    Void,
}

impl Base {
    pub fn from_name(s: &str) -> Option<Base> {
        Some(match s {
            "float" => Base::Float,
            "color" => Base::Color,
            "point" => Base::Point,
            "vector" => Base::Vector,
            "normal" => Base::Normal,
            "matrix" => Base::Matrix,
            "string" => Base::String,
            "void" => Base::Void,
            _ => return None,
        })
    }
    pub fn name(self) -> &'static str {
        match self {
            Base::Float => "float",
            Base::Color => "color",
            Base::Point => "point",
            Base::Vector => "vector",
            Base::Normal => "normal",
            Base::Matrix => "matrix",
            Base::String => "string",
            Base::Void => "void",
        }
    }
    /// Floats held per value (strings are held apart; void holds nothing).
    pub fn comps(self) -> usize {
        match self {
            Base::Float => 1,
            Base::Color | Base::Point | Base::Vector | Base::Normal => 3,
            Base::Matrix => 16,
            Base::String | Base::Void => 0,
        }
    }
    /// point, vector, normal.
    pub fn is_spatial(self) -> bool {
        matches!(self, Base::Point | Base::Vector | Base::Normal)
    }
    pub fn is_triple(self) -> bool {
        self.comps() == 3
    }
}

/// A value's type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Ty {
    pub base: Base,
    /// Fixed array length, if an array.
    pub array: Option<u32>,
    pub varying: bool,
}

impl Ty {
    pub const fn new(base: Base, varying: bool) -> Ty {
        Ty {
            base,
            array: None,
            varying,
        }
    }
    pub const fn uniform(base: Base) -> Ty {
        Ty::new(base, false)
    }
    pub const fn varying(base: Base) -> Ty {
        Ty::new(base, true)
    }
    pub fn with_varying(self, v: bool) -> Ty {
        Ty { varying: v, ..self }
    }
    pub fn element(self) -> Ty {
        Ty {
            array: None,
            ..self
        }
    }
}

impl fmt::Display for Ty {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(
            f,
            "{} {}",
            if self.varying { "varying" } else { "uniform" },
            self.base.name()
        )?;
        if let Some(n) = self.array {
            write!(f, "[{n}]")?;
        }
        Ok(())
    }
}
