//! The one request table: every RIB request's name, its arguments by name and type,
//! whether it takes a parameter list, and whether Streak implements it. The parser reads
//! the positional signature it gives; the scene builder and the C API read and make
//! requests through the typed view it gives ([`Typed`]).

use smallvec::SmallVec;

use super::diag::Loc;
use super::params::ParamList;

/// A request's positional arguments, inline up to three (all but a few requests'): every
/// request the parser makes would otherwise allocate for them, and a crowd's RIB is
/// mostly requests of one to three short arguments.
pub type Args = SmallVec<[Arg; 3]>;

/// How one positional argument is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArgSpec {
    Int,
    Float,
    Str,
    /// Exactly n floats, bracketed or bare.
    Floats(usize),
    /// A bracketed array of floats of any length (a bare run of numbers is accepted too).
    FloatArray,
    /// A bracketed array of integers (a single bare integer is accepted).
    IntArray,
    /// A bracketed array of strings (a single bare string is accepted).
    StrArray,
    /// A light or object handle: an integer or a string.
    Handle,
    /// A basis: a name or 16 floats.
    Basis,
    /// An optional integer (FrameBegin).
    OptInt,
    /// Everything up to the next request, kept as generic values.
    Rest,
}

/// A parsed positional argument.
#[derive(Clone, Debug)]
pub enum Arg {
    Int(i32),
    Float(f64),
    Str(String),
    Floats(Vec<f64>),
    /// An array of at most [`Arg::INLINE_FLOATS`] numbers held without an allocation, as
    /// the parser makes them (`Arg::floats`): a crowd's figure has five such arrays (a
    /// Color, three Translates, a MotionBegin), and allocating and freeing each was 5% of
    /// its front end. The same value as `Floats` of the same numbers; read either through
    /// `as_floats`.
    InlineFloats {
        len: u8,
        v: [f64; Arg::INLINE_FLOATS],
    },
    Ints(Vec<i32>),
    Strs(Vec<String>),
    /// The generic values of a `Rest` argument, in order.
    List(Vec<Arg>),
    /// An absent optional argument.
    None,
}

impl Arg {
    /// The most numbers `InlineFloats` holds: three keeps `Arg` at 32 bytes.
    pub const INLINE_FLOATS: usize = 3;

    /// A float array argument of these numbers, inline when they fit.
    pub fn floats(nums: &[f64]) -> Arg {
        if nums.len() <= Self::INLINE_FLOATS {
            let mut v = [0.0; Self::INLINE_FLOATS];
            v[..nums.len()].copy_from_slice(nums);
            Arg::InlineFloats {
                len: nums.len() as u8,
                v,
            }
        } else {
            Arg::Floats(nums.to_vec())
        }
    }

    /// The numbers of a float array argument, however it is held; None for any other.
    pub fn as_floats(&self) -> Option<&[f64]> {
        match self {
            Arg::Floats(v) => Some(v),
            // `min`: a `len` past the array (made by hand, not by `floats`) reads as full.
            Arg::InlineFloats { len, v } => Some(&v[..(*len as usize).min(v.len())]),
            _ => None,
        }
    }
}

/// `Arg::None`, so that an argument can be taken out of a list (`std::mem::take`).
impl Default for Arg {
    fn default() -> Arg {
        Arg::None
    }
}

/// Arguments compare by value: a float array is the same argument inline or not.
impl PartialEq for Arg {
    fn eq(&self, other: &Arg) -> bool {
        if let (Some(a), Some(b)) = (self.as_floats(), other.as_floats()) {
            return a == b;
        }
        match (self, other) {
            (Arg::Int(a), Arg::Int(b)) => a == b,
            (Arg::Float(a), Arg::Float(b)) => a == b,
            (Arg::Str(a), Arg::Str(b)) => a == b,
            (Arg::Ints(a), Arg::Ints(b)) => a == b,
            (Arg::Strs(a), Arg::Strs(b)) => a == b,
            (Arg::List(a), Arg::List(b)) => a == b,
            (Arg::None, Arg::None) => true,
            _ => false,
        }
    }
}

/// What a typed field reads where a request has no argument at its place (never, for a
/// request that conforms).
static NO_ARG: Arg = Arg::None;

/// A light or object handle as written: a number or a name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handle<'a> {
    Int(i32),
    Name(&'a str),
}

impl<'a> Handle<'a> {
    fn of(a: &'a Arg) -> Self {
        match a {
            Arg::Int(v) => Handle::Int(*v),
            Arg::Str(s) => Handle::Name(s),
            _ => Handle::Name(""),
        }
    }

    /// The handle as text ("1" for integer handles), so both kinds share one table.
    pub fn key(&self) -> String {
        match self {
            Handle::Int(v) => v.to_string(),
            Handle::Name(s) => s.to_string(),
        }
    }

    fn to_arg(self) -> Arg {
        match self {
            Handle::Int(v) => Arg::Int(v),
            Handle::Name(s) => Arg::Str(s.to_string()),
        }
    }
}

/// A `Basis` argument: a standard basis by name, or a matrix of 16 numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BasisArg<'a> {
    Name(&'a str),
    Matrix(&'a [f64; 16]),
}

impl<'a> BasisArg<'a> {
    fn of(a: &'a Arg) -> Self {
        match a {
            Arg::Str(s) => BasisArg::Name(s),
            _ => match a.as_floats() {
                Some(v) => BasisArg::Matrix(v.try_into().unwrap_or(&[0.0; 16])),
                None => BasisArg::Name(""),
            },
        }
    }

    fn to_arg(self) -> Arg {
        match self {
            BasisArg::Name(s) => Arg::Str(s.to_string()),
            BasisArg::Matrix(m) => Arg::Floats(m.to_vec()),
        }
    }
}

/// The Rust type a typed request's field has for each [`ArgSpec`]: borrowed from the
/// request, so that reading a request typed copies nothing but numbers.
macro_rules! arg_type {
    ($l:lifetime, Int) => { i32 };
    ($l:lifetime, Float) => { f64 };
    ($l:lifetime, Str) => { &$l str };
    ($l:lifetime, Floats($n:literal)) => { &$l [f64; $n] };
    ($l:lifetime, FloatArray) => { &$l [f64] };
    ($l:lifetime, IntArray) => { &$l [i32] };
    ($l:lifetime, StrArray) => { &$l [String] };
    ($l:lifetime, Handle) => { Handle<$l> };
    ($l:lifetime, Basis) => { BasisArg<$l> };
    ($l:lifetime, OptInt) => { ::core::option::Option<i32> };
    ($l:lifetime, Rest) => { &$l [Arg] };
}

/// A field's value read from its `&Arg`. The arms that do not match the spec give a
/// default (0, an empty string or array); they are reached only by a request that does
/// not conform, which `Context::request` refuses before anything reads it.
macro_rules! arg_value {
    ($a:expr, Int) => {
        match $a {
            Arg::Int(v) => *v,
            Arg::Float(v) => *v as i32,
            _ => 0,
        }
    };
    ($a:expr, Float) => {
        match $a {
            Arg::Float(v) => *v,
            Arg::Int(v) => *v as f64,
            _ => 0.0,
        }
    };
    ($a:expr, Str) => {
        match $a {
            Arg::Str(s) => s.as_str(),
            _ => "",
        }
    };
    ($a:expr, Floats($n:literal)) => {
        match $a.as_floats() {
            Some(v) => <&[f64; $n]>::try_from(v).unwrap_or(&[0.0; $n]),
            None => &[0.0; $n],
        }
    };
    ($a:expr, FloatArray) => {
        $a.as_floats().unwrap_or(&[])
    };
    ($a:expr, IntArray) => {
        match $a {
            Arg::Ints(v) => v.as_slice(),
            _ => &[],
        }
    };
    ($a:expr, StrArray) => {
        match $a {
            Arg::Strs(v) => v.as_slice(),
            _ => &[],
        }
    };
    ($a:expr, Handle) => {
        Handle::of($a)
    };
    ($a:expr, Basis) => {
        BasisArg::of($a)
    };
    ($a:expr, OptInt) => {
        match $a {
            Arg::Int(v) => Some(*v),
            _ => None,
        }
    };
    ($a:expr, Rest) => {
        match $a {
            Arg::List(v) => v.as_slice(),
            _ => &[],
        }
    };
}

/// A field's value as the owned [`Arg`] a [`Request`] holds (`Typed::to_args`).
macro_rules! arg_owned {
    ($v:expr, Int) => {
        Arg::Int(*$v)
    };
    ($v:expr, Float) => {
        Arg::Float(*$v)
    };
    ($v:expr, Str) => {
        Arg::Str($v.to_string())
    };
    ($v:expr, Floats($n:literal)) => {
        Arg::floats(&$v[..])
    };
    ($v:expr, FloatArray) => {
        Arg::floats($v)
    };
    ($v:expr, IntArray) => {
        Arg::Ints($v.to_vec())
    };
    ($v:expr, StrArray) => {
        Arg::Strs($v.to_vec())
    };
    ($v:expr, Handle) => {
        $v.to_arg()
    };
    ($v:expr, Basis) => {
        $v.to_arg()
    };
    ($v:expr, OptInt) => {
        $v.map_or(Arg::None, Arg::Int)
    };
    ($v:expr, Rest) => {
        Arg::List($v.to_vec())
    };
}

/// The table below is the one place a request's arguments are described. Each line is
/// `Kind "RIB name" [field: Spec, ...] takes_params supported`, and from it this macro
/// makes both halves of the request's shape:
///
/// - for the parser and `conforms`, the positional [`ArgSpec`] list (`Kind::signature`);
/// - for the code that applies or builds a request, one variant of [`Typed`] with a
///   named, typed field per argument (`Typed::PixelFilter { name, xwidth, ywidth }`).
///
/// A handler matches on `req.typed()` and reads fields by name, so a wrong field name, a
/// wrong type or a field of another request is a compile error rather than a default at
/// run time; the C API makes its requests as `Typed` values and `Request::from_typed`,
/// so it cannot build an argument list the table does not describe. Both halves come
/// from the same line, so they cannot drift apart. A variant rather than a struct per
/// request keeps one lifetime-carrying type and lets a match be exhaustive.
macro_rules! request_table {
    ($( $kind:ident $name:literal
        [$($field:ident : $spec:ident $(($n:literal))?),*] $params:literal $supported:literal ;)*) => {
        /// Every request Streak knows by name.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Kind { $($kind),* }

        impl Kind {
            pub const ALL: &'static [Kind] = &[$(Kind::$kind),*];
            pub fn name(self) -> &'static str {
                match self { $(Kind::$kind => $name),* }
            }
            pub fn signature(self) -> &'static [ArgSpec] {
                use ArgSpec::*;
                match self { $(Kind::$kind => &[$($spec $(($n))?),*]),* }
            }
            /// Whether a parameter list follows the positional arguments.
            pub fn takes_params(self) -> bool {
                match self { $(Kind::$kind => $params),* }
            }
            /// Whether the scene builder implements it (otherwise it warns once and skips).
            pub fn supported(self) -> bool {
                match self { $(Kind::$kind => $supported),* }
            }
            pub fn lookup(name: &str) -> Option<Kind> {
                match name { $($name => Some(Kind::$kind),)* _ => None }
            }
        }

        /// A request's positional arguments by name and type: one variant per request,
        /// one field per argument, as the request table gives them (see
        /// `request_table!`). Borrowed from the [`Request`] it was read from.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub enum Typed<'a> {
            $($kind { $($field: arg_type!('a, $spec $(($n))?)),* }),*
        }

        impl Typed<'_> {
            /// The request this is.
            pub fn kind(&self) -> Kind {
                match self { $(Typed::$kind { .. } => Kind::$kind),* }
            }

            /// The positional arguments a [`Request`] holds for these values.
            pub fn to_args(&self) -> Args {
                match self {
                    $(Typed::$kind { $($field),* } => {
                        smallvec::smallvec![$(arg_owned!($field, $spec $(($n))?)),*]
                    })*
                }
            }
        }

        impl Request {
            /// The arguments by name and type (see [`Typed`]). Always inlined: at each
            /// caller the match that makes the variant and the caller's match on it fold
            /// into one, so reading a request typed costs what reading it by position did.
            #[inline(always)]
            pub fn typed(&self) -> Typed<'_> {
                match self.kind {
                    $(Kind::$kind => match self.args.as_slice() {
                        [$($field),*] => Typed::$kind { $($field: arg_value!($field, $spec $(($n))?)),* },
                        _ => {
                            $(let $field = &NO_ARG;)*
                            Typed::$kind { $($field: arg_value!($field, $spec $(($n))?)),* }
                        }
                    },)*
                }
            }
        }
    };
}

request_table! {
    Version "version" [version: Float] false true;
    Declare "Declare" [name: Str, declaration: Str] false true;
    FrameBegin "FrameBegin" [frame: OptInt] false true;
    FrameEnd "FrameEnd" [] false true;
    WorldBegin "WorldBegin" [] false true;
    WorldEnd "WorldEnd" [] false true;
    AttributeBegin "AttributeBegin" [] false true;
    AttributeEnd "AttributeEnd" [] false true;
    TransformBegin "TransformBegin" [] false true;
    TransformEnd "TransformEnd" [] false true;
    Format "Format" [xres: Int, yres: Int, pixel_aspect: Float] false true;
    FrameAspectRatio "FrameAspectRatio" [aspect: Float] false true;
    ScreenWindow "ScreenWindow" [window: Floats(4)] false true;
    CropWindow "CropWindow" [window: Floats(4)] false true;
    Projection "Projection" [name: Str] true true;
    Clipping "Clipping" [near: Float, far: Float] false true;
    ClippingPlane "ClippingPlane" [plane: Floats(6)] false false;
    Shutter "Shutter" [open: Float, close: Float] false true;
    PixelSamples "PixelSamples" [xsamples: Float, ysamples: Float] false true;
    PixelVariance "PixelVariance" [variation: Float] false true;
    PixelFilter "PixelFilter" [name: Str, xwidth: Float, ywidth: Float] false true;
    Exposure "Exposure" [gain: Float, gamma: Float] false true;
    Quantize "Quantize" [ty: Str, one: Float, min: Float, max: Float, dither: Float] false true;
    Display "Display" [name: Str, driver: Str, mode: Str] true true;
    DisplayChannel "DisplayChannel" [channel: Str] true false;
    Hider "Hider" [name: Str] true true;
    ColorSamples "ColorSamples" [nrgb: FloatArray, rgbn: FloatArray] false false;
    RelativeDetail "RelativeDetail" [detail: Float] false true;
    DepthOfField "DepthOfField" [values: Rest] false true;
    Option "Option" [name: Str] true true;
    Attribute "Attribute" [name: Str] true true;
    Color "Color" [rgb: Floats(3)] false true;
    Opacity "Opacity" [rgb: Floats(3)] false true;
    TextureCoordinates "TextureCoordinates" [st: Floats(8)] false true;
    LightSource "LightSource" [name: Str, handle: Handle] true true;
    AreaLightSource "AreaLightSource" [name: Str, handle: Handle] true true;
    Illuminate "Illuminate" [light: Handle, on: Int] false true;
    Surface "Surface" [name: Str] true true;
    Displacement "Displacement" [name: Str] true true;
    Atmosphere "Atmosphere" [name: Str] true true;
    Interior "Interior" [name: Str] true true;
    Exterior "Exterior" [name: Str] true true;
    Imager "Imager" [name: Str] true true;
    Shader "Shader" [name: Str, handle: Str] true false;
    ShadingRate "ShadingRate" [rate: Float] false true;
    ShadingInterpolation "ShadingInterpolation" [ty: Str] false true;
    Matte "Matte" [on: Int] false true;
    Bound "Bound" [bound: Floats(6)] false true;
    Detail "Detail" [bound: Floats(6)] false false;
    DetailRange "DetailRange" [range: Floats(4)] false false;
    GeometricApproximation "GeometricApproximation" [ty: Str, value: Float] false true;
    GeometricRepresentation "GeometricRepresentation" [ty: Str] false false;
    MakeOcclusion "MakeOcclusion" [values: Rest] false false;
    EditBegin "EditBegin" [name: Str] true false;
    EditEnd "EditEnd" [] false false;
    Orientation "Orientation" [orientation: Str] false true;
    ReverseOrientation "ReverseOrientation" [] false true;
    Sides "Sides" [sides: Int] false true;
    Identity "Identity" [] false true;
    Transform "Transform" [matrix: Floats(16)] false true;
    ConcatTransform "ConcatTransform" [matrix: Floats(16)] false true;
    Perspective "Perspective" [fov: Float] false true;
    Translate "Translate" [xyz: Floats(3)] false true;
    Rotate "Rotate" [angle_axis: Floats(4)] false true;
    Scale "Scale" [xyz: Floats(3)] false true;
    Skew "Skew" [angle_axes: Floats(7)] false true;
    Deformation "Deformation" [name: Str] true false;
    CoordinateSystem "CoordinateSystem" [name: Str] false true;
    ScopedCoordinateSystem "ScopedCoordinateSystem" [name: Str] false true;
    CoordSysTransform "CoordSysTransform" [name: Str] false true;
    MotionBegin "MotionBegin" [times: FloatArray] false true;
    MotionEnd "MotionEnd" [] false true;
    Sphere "Sphere" [dims: Floats(4)] true true;
    Cone "Cone" [dims: Floats(3)] true true;
    Cylinder "Cylinder" [dims: Floats(4)] true true;
    Hyperboloid "Hyperboloid" [dims: Floats(7)] true true;
    Paraboloid "Paraboloid" [dims: Floats(4)] true true;
    Disk "Disk" [dims: Floats(3)] true true;
    Torus "Torus" [dims: Floats(5)] true true;
    Polygon "Polygon" [] true true;
    GeneralPolygon "GeneralPolygon" [nverts: IntArray] true true;
    PointsPolygons "PointsPolygons" [nverts: IntArray, verts: IntArray] true true;
    PointsGeneralPolygons "PointsGeneralPolygons" [nloops: IntArray, nverts: IntArray, verts: IntArray] true true;
    Basis "Basis" [ubasis: Basis, ustep: Int, vbasis: Basis, vstep: Int] false true;
    Patch "Patch" [ty: Str] true true;
    PatchMesh "PatchMesh" [ty: Str, nu: Int, uwrap: Str, nv: Int, vwrap: Str] true true;
    NuPatch "NuPatch" [nu: Int, uorder: Int, uknot: FloatArray, umin: Float, umax: Float, nv: Int, vorder: Int, vknot: FloatArray, vmin: Float, vmax: Float] true true;
    TrimCurve "TrimCurve" [ncurves: IntArray, order: IntArray, knot: FloatArray, min: FloatArray, max: FloatArray, n: IntArray, u: FloatArray, v: FloatArray, w: FloatArray] false true;
    SubdivisionMesh "SubdivisionMesh" [values: Rest] false false;
    HierarchicalSubdivisionMesh "HierarchicalSubdivisionMesh" [values: Rest] false false;
    Points "Points" [] true false;
    Curves "Curves" [ty: Str, nvertices: IntArray, wrap: Str] true false;
    Blobby "Blobby" [values: Rest] false false;
    Geometry "Geometry" [ty: Str] true true;
    SolidBegin "SolidBegin" [operation: Str] false false;
    SolidEnd "SolidEnd" [] false false;
    ObjectBegin "ObjectBegin" [handle: Handle] false true;
    ObjectEnd "ObjectEnd" [] false true;
    ObjectInstance "ObjectInstance" [handle: Handle] false true;
    MakeTexture "MakeTexture" [values: Rest] false false;
    MakeBump "MakeBump" [values: Rest] false false;
    MakeLatLongEnvironment "MakeLatLongEnvironment" [values: Rest] false false;
    MakeCubeFaceEnvironment "MakeCubeFaceEnvironment" [values: Rest] false false;
    MakeShadow "MakeShadow" [values: Rest] false false;
    MakeBrickMap "MakeBrickMap" [values: Rest] false false;
    ErrorHandler "ErrorHandler" [name: Str] false true;
    ArchiveRecord "ArchiveRecord" [ty: Str, text: Rest] false true;
    ReadArchive "ReadArchive" [name: Str] true true;
    ArchiveBegin "ArchiveBegin" [name: Str] true true;
    ArchiveEnd "ArchiveEnd" [] false true;
    Procedural "Procedural" [generator: Str, data: StrArray, bound: Floats(6)] false true;
    Procedural2 "Procedural2" [generator: Str, bound_routine: Str] true true;
    IfBegin "IfBegin" [condition: Str] true true;
    ElseIf "ElseIf" [condition: Str] true true;
    Else "Else" [] false true;
    IfEnd "IfEnd" [] false true;
    System "System" [command: Str] false false;
    Resource "Resource" [handle: Str, ty: Str] true true;
    ResourceBegin "ResourceBegin" [] false true;
    ResourceEnd "ResourceEnd" [] false true;
    Camera "Camera" [name: Str] true true;
    // RenderMan's RIS-era requests: accepted with a warning, stood in for where a built-in
    // does the job (see ri::ris).
    Light "Light" [name: Str, handle: Handle] true true;
    Bxdf "Bxdf" [name: Str, handle: Str] true true;
    Pattern "Pattern" [name: Str, handle: Str] true true;
    Integrator "Integrator" [name: Str, handle: Str] true true;
    LightFilter "LightFilter" [name: Str, handle: Str] true true;
    DisplayFilter "DisplayFilter" [name: Str, handle: Str] true true;
    SampleFilter "SampleFilter" [name: Str, handle: Str] true true;
    // Later PRMan requests Streak knows by name only: one warning each, then skipped, so
    // files that use them still render.
    Volume "Volume" [values: Rest] false false;
    VolumePixelSamples "VolumePixelSamples" [values: Rest] false false;
    VPAtmosphere "VPAtmosphere" [values: Rest] false false;
    VPInterior "VPInterior" [values: Rest] false false;
    VPSurface "VPSurface" [values: Rest] false false;
    ShaderLayer "ShaderLayer" [values: Rest] false false;
    ConnectShaderLayers "ConnectShaderLayers" [values: Rest] false false;
    EditAttributeBegin "EditAttributeBegin" [values: Rest] false false;
    EditAttributeEnd "EditAttributeEnd" [] false false;
    EditWorldBegin "EditWorldBegin" [values: Rest] false false;
    EditWorldEnd "EditWorldEnd" [] false false;
    PixelSampleImager "PixelSampleImager" [values: Rest] false false;
}

/// One parsed request: its kind, positional arguments (matching the signature) and
/// parameter list.
#[derive(Clone, Debug)]
pub struct Request {
    pub kind: Kind,
    pub loc: Loc,
    pub args: Args,
    pub params: ParamList,
}

/// Requests compare by content; where they came from does not matter.
impl PartialEq for Request {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind && self.args == other.args && self.params == other.params
    }
}

impl Request {
    pub fn new(kind: Kind, loc: Loc, args: impl Into<Args>, params: ParamList) -> Self {
        Request {
            kind,
            loc,
            args: args.into(),
            params,
        }
    }

    /// A request made from typed values, as the C API makes them.
    pub fn from_typed(t: Typed<'_>, loc: Loc, params: ParamList) -> Self {
        Request {
            kind: t.kind(),
            loc,
            args: t.to_args(),
            params,
        }
    }

    /// Whether the arguments have the shapes the request table gives. The parser only builds
    /// conforming requests; requests made elsewhere (the C API) are checked with this before
    /// anything indexes into them.
    pub fn conforms(&self) -> bool {
        let sig = self.kind.signature();
        sig.len() == self.args.len()
            && sig
                .iter()
                .zip(&self.args)
                .all(|(spec, arg)| match (spec, arg) {
                    (ArgSpec::Int, Arg::Int(_)) | (ArgSpec::Float, Arg::Float(_) | Arg::Int(_)) => {
                        true
                    }
                    (ArgSpec::Str, Arg::Str(_)) => true,
                    (ArgSpec::Floats(n), a) => a.as_floats().is_some_and(|v| v.len() == *n),
                    (ArgSpec::FloatArray, a) => a.as_floats().is_some(),
                    (ArgSpec::IntArray, Arg::Ints(_)) => true,
                    (ArgSpec::StrArray, Arg::Strs(_)) => true,
                    (ArgSpec::Handle, Arg::Int(_) | Arg::Str(_)) => true,
                    (ArgSpec::Basis, Arg::Str(_)) => true,
                    (ArgSpec::Basis, a) => a.as_floats().is_some_and(|v| v.len() == 16),
                    (ArgSpec::OptInt, Arg::Int(_) | Arg::None) => true,
                    (ArgSpec::Rest, Arg::List(_)) => true,
                    _ => false,
                })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conformance_checks_argument_shapes() {
        let loc = Loc::internal("t");
        let ok = Request::new(
            Kind::Sphere,
            loc.clone(),
            vec![Arg::Floats(vec![1.0, -1.0, 1.0, 360.0])],
            ParamList::default(),
        );
        assert!(ok.conforms());
        let short = Request::new(
            Kind::Sphere,
            loc.clone(),
            vec![Arg::Floats(vec![1.0])],
            ParamList::default(),
        );
        assert!(!short.conforms());
        let missing = Request::new(Kind::Translate, loc, vec![], ParamList::default());
        assert!(!missing.conforms());
    }

    #[test]
    fn short_float_arrays_are_inline_and_the_same_value() {
        for n in 0..=8 {
            let nums: Vec<f64> = (0..n).map(|i| i as f64 * 0.5 - 1.0).collect();
            let a = Arg::floats(&nums);
            assert_eq!(
                matches!(a, Arg::InlineFloats { .. }),
                n <= Arg::INLINE_FLOATS,
                "{n} numbers"
            );
            assert_eq!(a.as_floats(), Some(&nums[..]));
            // The same argument however it is held, and a different one when a number differs.
            assert_eq!(a, Arg::Floats(nums.clone()));
            assert_eq!(Arg::Floats(nums.clone()), a);
            if n > 0 {
                let mut other = nums.clone();
                other[n - 1] += 1.0;
                assert_ne!(a, Arg::floats(&other));
            }
        }
        assert_ne!(Arg::floats(&[1.0]), Arg::Float(1.0));
        assert_eq!(Arg::Str("a".into()).as_floats(), None);
        // Inline arrays read, conform and check as heap ones do.
        let loc = Loc::internal("t");
        let inline = Request::new(
            Kind::Translate,
            loc.clone(),
            vec![Arg::floats(&[1.0, 2.0, 3.0])],
            ParamList::default(),
        );
        assert!(inline.conforms());
        assert_eq!(
            inline.typed(),
            Typed::Translate {
                xyz: &[1.0, 2.0, 3.0]
            }
        );
        let two = Request::new(
            Kind::Translate,
            loc,
            vec![Arg::floats(&[1.0, 2.0])],
            ParamList::default(),
        );
        assert!(!two.conforms());
    }

    #[test]
    fn typed_fields_are_the_positional_arguments_by_name() {
        let loc = Loc::internal("t");
        let args = vec![Arg::Str("box".into()), Arg::Float(2.0), Arg::Int(3)];
        let req = Request::new(Kind::PixelFilter, loc.clone(), args, ParamList::default());
        assert_eq!(
            req.typed(),
            Typed::PixelFilter {
                name: "box",
                xwidth: 2.0,
                ywidth: 3.0
            }
        );
        let req = Request::new(
            Kind::Rotate,
            loc.clone(),
            vec![Arg::Floats(vec![90.0, 0.0, 1.0, 0.0])],
            ParamList::default(),
        );
        assert_eq!(
            req.typed(),
            Typed::Rotate {
                angle_axis: &[90.0, 0.0, 1.0, 0.0]
            }
        );
        // A request that does not conform (never carried out) reads as defaults, not a panic.
        let short = Request::new(Kind::Rotate, loc, vec![], ParamList::default());
        assert_eq!(
            short.typed(),
            Typed::Rotate {
                angle_axis: &[0.0; 4]
            }
        );
    }

    #[test]
    fn typed_values_make_requests_that_conform_and_read_back() {
        let loc = Loc::internal("t");
        let matrix = [2.0; 16];
        let samples: Vec<Typed> = vec![
            Typed::FrameBegin { frame: Some(3) },
            Typed::FrameBegin { frame: None },
            Typed::Format {
                xres: 64,
                yres: 48,
                pixel_aspect: 1.0,
            },
            Typed::Quantize {
                ty: "rgba",
                one: 255.0,
                min: 0.0,
                max: 255.0,
                dither: 0.5,
            },
            Typed::Illuminate {
                light: Handle::Name("key"),
                on: 1,
            },
            Typed::ObjectInstance {
                handle: Handle::Int(4),
            },
            Typed::Basis {
                ubasis: BasisArg::Name("bezier"),
                ustep: 3,
                vbasis: BasisArg::Matrix(&matrix),
                vstep: 1,
            },
            Typed::MotionBegin { times: &[0.0, 1.0] },
            Typed::WorldBegin {},
        ];
        for t in samples {
            let req = Request::from_typed(t, loc.clone(), ParamList::default());
            assert_eq!(req.kind, t.kind());
            assert!(req.conforms(), "{t:?}");
            assert_eq!(req.typed(), t);
        }
    }

    #[test]
    fn table_names_round_trip() {
        for &k in Kind::ALL {
            assert_eq!(Kind::lookup(k.name()), Some(k));
        }
        assert_eq!(Kind::lookup("Sphere"), Some(Kind::Sphere));
        assert_eq!(Kind::lookup("sphere"), None);
    }
}
