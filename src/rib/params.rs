//! Parameter declarations (`Declare` and inline forms) and token/value parameter lists.

use std::borrow::Cow;
use std::collections::HashMap;
use std::fmt;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::{Arc, LazyLock};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Class {
    Constant,
    Uniform,
    Varying,
    Vertex,
    FaceVarying,
    FaceVertex,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    Float,
    Int,
    String,
    Point,
    Vector,
    Normal,
    Color,
    HPoint,
    Matrix,
    Bool,
}

impl Type {
    /// Number of scalar components in one value of this type.
    pub fn components(self) -> usize {
        match self {
            Type::Float | Type::Int | Type::String | Type::Bool => 1,
            Type::Point | Type::Vector | Type::Normal | Type::Color => 3,
            Type::HPoint => 4,
            Type::Matrix => 16,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Type::Float => "float",
            Type::Int => "int",
            Type::String => "string",
            Type::Point => "point",
            Type::Vector => "vector",
            Type::Normal => "normal",
            Type::Color => "color",
            Type::HPoint => "hpoint",
            Type::Matrix => "matrix",
            Type::Bool => "bool",
        }
    }
}

impl Class {
    pub fn name(self) -> &'static str {
        match self {
            Class::Constant => "constant",
            Class::Uniform => "uniform",
            Class::Varying => "varying",
            Class::Vertex => "vertex",
            Class::FaceVarying => "facevarying",
            Class::FaceVertex => "facevertex",
        }
    }
}

/// A parameter's declared storage class, type and array length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Decl {
    pub class: Class,
    pub ty: Type,
    pub array: Option<u32>,
}

impl Decl {
    pub const fn new(class: Class, ty: Type) -> Self {
        Decl {
            class,
            ty,
            array: None,
        }
    }
    /// Scalars per element (type components times array length).
    pub fn size(&self) -> usize {
        self.ty.components() * self.array.unwrap_or(1) as usize
    }
}

impl fmt::Display for Decl {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}", self.class.name(), self.ty.name())?;
        if let Some(n) = self.array {
            write!(f, "[{n}]")?;
        }
        Ok(())
    }
}

/// Parses a declaration such as `"uniform float[2]"`, optionally followed by a name
/// (`"varying color Cd"`). Keywords are case-insensitive and spacing is free.
pub fn parse_decl(text: &str) -> Result<(Decl, Option<String>), String> {
    let spaced = text.replace('[', " [ ").replace(']', " ] ");
    let mut words = spaced.split_whitespace().peekable();
    let mut class = None;
    if let Some(w) = words.peek() {
        class = match w.to_ascii_lowercase().as_str() {
            "constant" => Some(Class::Constant),
            "uniform" => Some(Class::Uniform),
            "varying" => Some(Class::Varying),
            "vertex" => Some(Class::Vertex),
            "facevarying" => Some(Class::FaceVarying),
            "facevertex" => Some(Class::FaceVertex),
            _ => None,
        };
        if class.is_some() {
            words.next();
        }
    }
    // RIS connects a shader parameter to another node's output with `reference TYPE
    // name` ["node:output"]: the value is the connection's name, a string.
    let reference = words
        .peek()
        .is_some_and(|w| w.eq_ignore_ascii_case("reference"));
    if reference {
        words.next();
    }
    let Some(tw) = words.next() else {
        return Err(format!("declaration `{text}` has no type"));
    };
    let ty = match tw.to_ascii_lowercase().as_str() {
        _ if reference => Type::String,
        "float" => Type::Float,
        "int" | "integer" => Type::Int,
        "string" => Type::String,
        "point" => Type::Point,
        "vector" => Type::Vector,
        "normal" => Type::Normal,
        "color" => Type::Color,
        "hpoint" => Type::HPoint,
        "matrix" => Type::Matrix,
        "bool" => Type::Bool,
        other => return Err(format!("unknown type `{other}` in declaration `{text}`")),
    };
    let mut array = None;
    if words.peek() == Some(&"[") {
        words.next();
        let n = words.next().and_then(|w| w.parse::<u32>().ok());
        match (n, words.next()) {
            (Some(n), Some("]")) if n > 0 && n <= 1 << 20 => array = Some(n),
            _ => return Err(format!("malformed array size in declaration `{text}`")),
        }
    }
    let name = words.next().map(str::to_string);
    if words.next().is_some() {
        return Err(format!("unexpected words in declaration `{text}`"));
    }
    Ok((
        Decl {
            class: class.unwrap_or(Class::Uniform),
            ty,
            array,
        },
        name,
    ))
}

/// The table of declared tokens, predeclared with the standard ones.
#[derive(Clone, Debug)]
pub struct Declarations {
    /// Shared, so that every procedural's saved state can keep the table it was made
    /// under for the cost of a reference count; a Declare copies it only while shared.
    table: Arc<Table>,
}

impl Default for Declarations {
    fn default() -> Self {
        Declarations {
            table: STANDARD.clone(),
        }
    }
}

/// The standard declarations, made once and shared by every table until it is changed.
static STANDARD: LazyLock<Arc<Table>> = LazyLock::new(standard_table);

/// Declarations by name, hashed with FNV-1a: every parameter of every request is looked
/// up here, and names are a few bytes long, for which std's SipHash costs several times
/// the FNV loop.
type Table = HashMap<String, Decl, BuildHasherDefault<Fnv>>;

/// The 64-bit FNV-1a hash.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

fn standard_table() -> Arc<Table> {
    {
        use Class::*;
        use Type::*;
        let mut table = Table::default();
        let std: &[(&str, Class, Type, Option<u32>)] = &[
            ("P", Vertex, Point, None),
            ("Pw", Vertex, HPoint, None),
            ("Pz", Vertex, Float, None),
            ("N", Varying, Normal, None),
            ("Np", Uniform, Normal, None),
            ("Cs", Varying, Color, None),
            ("Os", Varying, Color, None),
            ("s", Varying, Float, None),
            ("t", Varying, Float, None),
            ("st", Varying, Float, Some(2)),
            ("width", Varying, Float, None),
            ("constantwidth", Constant, Float, None),
            ("fov", Uniform, Float, None),
            ("from", Uniform, Point, None),
            ("to", Uniform, Point, None),
            ("intensity", Uniform, Float, None),
            ("lightcolor", Uniform, Color, None),
            ("coneangle", Uniform, Float, None),
            ("conedeltaangle", Uniform, Float, None),
            ("beamdistribution", Uniform, Float, None),
            ("Ka", Uniform, Float, None),
            ("Kd", Uniform, Float, None),
            ("Ks", Uniform, Float, None),
            ("Kr", Uniform, Float, None),
            ("roughness", Uniform, Float, None),
            ("specularcolor", Uniform, Color, None),
            ("texturename", Uniform, String, None),
            ("filename", Uniform, String, None),
            ("__bound", Uniform, Float, Some(6)),
            ("bound", Uniform, Float, Some(6)),
            ("__dsoname", Uniform, String, None),
            ("__program", Uniform, String, None),
            ("name", Uniform, String, None),
            ("gridsize", Uniform, Int, None),
            ("bucketsize", Uniform, Int, Some(2)),
            ("eyesplits", Uniform, Int, None),
            ("nodebudget", Uniform, Int, None),
            ("expansions", Uniform, Int, None),
            ("gridmemory", Uniform, Int, None),
            ("helpertimeout", Uniform, Float, None),
            ("reentrant", Uniform, Int, None),
            ("texturememory", Uniform, Int, None),
            ("endofframe", Uniform, Int, None),
            ("filelog", Uniform, String, None),
            ("sphere", Uniform, Float, None),
            ("displacementbound", Uniform, Float, None),
            ("coordinatesystem", Uniform, String, None),
            ("archive", Uniform, String, None),
            ("procedural", Uniform, String, None),
            ("shader", Uniform, String, None),
            ("texture", Uniform, String, None),
            ("display", Uniform, String, None),
            ("resource", Uniform, String, None),
            ("jitter", Uniform, Int, None),
            ("motionpaths", Uniform, String, None),
            ("depthfilter", Uniform, String, None),
            ("motionfactor", Uniform, Float, None),
            ("origin", Uniform, Int, Some(2)),
            ("quantize", Uniform, Float, Some(4)),
            ("dither", Uniform, Float, None),
            ("amplitude", Uniform, Float, None),
            ("distance", Uniform, Float, None),
            ("background", Uniform, Color, None),
            ("maxdist", Uniform, Float, None),
            ("mindistance", Uniform, Float, None),
            ("maxdistance", Uniform, Float, None),
            ("reentrant", Uniform, Int, None),
            ("timeout", Uniform, Float, None),
            ("level", Uniform, Int, None),
            // Attribute "trimcurve" "sense".
            ("sense", Uniform, String, None),
        ];
        for &(name, class, ty, array) in std {
            table.insert(name.to_string(), Decl { class, ty, array });
        }
        Arc::new(table)
    }
}

impl Declarations {
    pub fn declare(&mut self, name: &str, decl: Decl) {
        Arc::make_mut(&mut self.table).insert(name.to_string(), decl);
    }

    pub fn get(&self, name: &str) -> Option<Decl> {
        self.table.get(name).copied()
    }

    /// Resolves a parameter token, which may carry an inline declaration.
    /// Returns the bare name, its declaration and whether it was inline.
    pub fn resolve(&self, token: &str) -> Result<(String, Decl, bool), String> {
        self.resolve_borrowed(token)
            .map(|(name, decl, inline)| (name.into_owned(), decl, inline))
    }

    /// `resolve`, with the name borrowed from the token unless an inline declaration
    /// made it: the parser copies it into a buffer it reuses.
    pub fn resolve_borrowed<'t>(
        &self,
        token: &'t str,
    ) -> Result<(Cow<'t, str>, Decl, bool), String> {
        // The usual token, a bare name, needs neither trimming nor a look for spaces.
        if token
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_')
        {
            return match self.get(token) {
                Some(decl) => Ok((Cow::Borrowed(token), decl, false)),
                None => Err(format!("undeclared parameter `{token}`")),
            };
        }
        let trimmed = token.trim();
        if trimmed.contains(|c: char| c.is_whitespace() || c == '[') {
            match parse_decl(trimmed)? {
                (decl, Some(name)) => Ok((Cow::Owned(name), decl, true)),
                (_, None) => Err(format!("inline declaration `{token}` has no name")),
            }
        } else {
            match self.get(trimmed) {
                Some(decl) => Ok((Cow::Borrowed(trimmed), decl, false)),
                None => Err(format!("undeclared parameter `{token}`")),
            }
        }
    }
}

/// The values of one parameter, in the storage its type asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Float(Vec<f64>),
    Int(Vec<i32>),
    Str(Vec<String>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::Float(v) => v.len(),
            Values::Int(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    pub decl: Decl,
    /// Written with an inline declaration (kept so `streak cat` reproduces the request).
    pub inline: bool,
    pub values: Values,
}

impl Param {
    pub fn floats(&self) -> Option<&[f64]> {
        match &self.values {
            Values::Float(v) => Some(v),
            _ => None,
        }
    }
    pub fn ints(&self) -> Option<&[i32]> {
        match &self.values {
            Values::Int(v) => Some(v),
            _ => None,
        }
    }
    pub fn strings(&self) -> Option<&[String]> {
        match &self.values {
            Values::Str(v) => Some(v),
            _ => None,
        }
    }
}

/// A request's token/value list, in the order written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamList(pub Vec<Param>);

impl ParamList {
    pub fn get(&self, name: &str) -> Option<&Param> {
        self.0.iter().find(|p| p.name == name)
    }
    pub fn take(&mut self, name: &str) -> Option<Param> {
        let i = self.0.iter().position(|p| p.name == name)?;
        Some(self.0.remove(i))
    }
    pub fn float(&self, name: &str) -> Option<f64> {
        self.get(name)?.floats()?.first().copied()
    }
    pub fn floats(&self, name: &str) -> Option<&[f64]> {
        self.get(name)?.floats()
    }
    pub fn int(&self, name: &str) -> Option<i32> {
        let p = self.get(name)?;
        match &p.values {
            Values::Int(v) => v.first().copied(),
            Values::Float(v) => v.first().map(|&f| f as i32),
            Values::Str(_) => None,
        }
    }
    pub fn string(&self, name: &str) -> Option<&str> {
        self.get(name)?.strings()?.first().map(String::as_str)
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub fn iter(&self) -> impl Iterator<Item = &Param> {
        self.0.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A saved copy (what a procedural keeps) shares the table, and a later Declare in
    /// either copy is seen only by that copy, as RISpec scopes declarations by time.
    #[test]
    fn copies_share_until_one_declares() {
        let mut live = Declarations::default();
        let saved = live.clone();
        assert!(Arc::ptr_eq(&live.table, &saved.table));
        assert!(Arc::ptr_eq(&live.table, &Declarations::default().table));
        live.declare("late", Decl::new(Class::Uniform, Type::Float));
        assert_eq!(
            live.get("late"),
            Some(Decl::new(Class::Uniform, Type::Float))
        );
        assert_eq!(saved.get("late"), None);
        assert_eq!(Declarations::default().get("late"), None);
        assert_eq!(saved.get("P"), live.get("P"));
    }

    #[test]
    fn declaration_forms() {
        let (d, n) = parse_decl("uniform float[2]").unwrap();
        assert_eq!(
            d,
            Decl {
                class: Class::Uniform,
                ty: Type::Float,
                array: Some(2)
            }
        );
        assert!(n.is_none());
        let (d, n) = parse_decl("  Varying   COLOR  Cd ").unwrap();
        assert_eq!(
            (d.class, d.ty, n.as_deref()),
            (Class::Varying, Type::Color, Some("Cd"))
        );
        let (d, n) = parse_decl("float [ 6 ] __bound").unwrap();
        assert_eq!((d.array, n.as_deref()), (Some(6), Some("__bound")));
        let (d, _) = parse_decl("integer").unwrap();
        assert_eq!(d.ty, Type::Int);
        assert!(parse_decl("uniform").is_err());
        assert!(parse_decl("float[x] a").is_err());
        assert!(parse_decl("float[0] a").is_err());
        assert!(parse_decl("flaot a").is_err());
        assert!(parse_decl("float a b").is_err());
        let (d, n) = parse_decl("reference color diffuseColor").unwrap();
        assert_eq!((d.ty, n.as_deref()), (Type::String, Some("diffuseColor")));
        let (d, _) = parse_decl("reference bxdf b").unwrap();
        assert_eq!(d.ty, Type::String);
        assert!(parse_decl("reference").is_err());
    }

    #[test]
    fn resolve_inline_and_declared() {
        let mut d = Declarations::default();
        assert_eq!(d.resolve("P").unwrap().1.ty, Type::Point);
        assert!(d.resolve("foo").is_err());
        d.declare("foo", parse_decl("vertex vector").unwrap().0);
        assert_eq!(d.resolve("foo").unwrap().1.ty, Type::Vector);
        let (name, decl, inline) = d.resolve("constant float intensity").unwrap();
        assert_eq!(
            (name.as_str(), decl.class, inline),
            ("intensity", Class::Constant, true)
        );
        assert!(d.resolve("uniform float").is_err());
    }
}
