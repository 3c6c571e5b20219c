//! The one request table: every RIB request's name, argument signature, whether it takes a
//! parameter list, and whether Streak implements it. The parser, `streak cat` and the scene
//! builder all read this table.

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
#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    Int(i32),
    Float(f64),
    Str(String),
    Floats(Vec<f64>),
    Ints(Vec<i32>),
    Strs(Vec<String>),
    /// The generic values of a `Rest` argument, in order.
    List(Vec<Arg>),
    /// An absent optional argument.
    None,
}

macro_rules! request_table {
    ($( $kind:ident $name:literal [$($spec:expr),*] $params:literal $supported:literal ;)*) => {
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
                match self { $(Kind::$kind => &[$($spec),*]),* }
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
    };
}

request_table! {
    Version "version" [Float] false true;
    Declare "Declare" [Str, Str] false true;
    FrameBegin "FrameBegin" [OptInt] false true;
    FrameEnd "FrameEnd" [] false true;
    WorldBegin "WorldBegin" [] false true;
    WorldEnd "WorldEnd" [] false true;
    AttributeBegin "AttributeBegin" [] false true;
    AttributeEnd "AttributeEnd" [] false true;
    TransformBegin "TransformBegin" [] false true;
    TransformEnd "TransformEnd" [] false true;
    Format "Format" [Int, Int, Float] false true;
    FrameAspectRatio "FrameAspectRatio" [Float] false true;
    ScreenWindow "ScreenWindow" [Floats(4)] false true;
    CropWindow "CropWindow" [Floats(4)] false true;
    Projection "Projection" [Str] true true;
    Clipping "Clipping" [Float, Float] false true;
    ClippingPlane "ClippingPlane" [Floats(6)] false false;
    Shutter "Shutter" [Float, Float] false true;
    PixelSamples "PixelSamples" [Float, Float] false true;
    PixelVariance "PixelVariance" [Float] false true;
    PixelFilter "PixelFilter" [Str, Float, Float] false true;
    Exposure "Exposure" [Float, Float] false true;
    Quantize "Quantize" [Str, Float, Float, Float, Float] false true;
    Display "Display" [Str, Str, Str] true true;
    DisplayChannel "DisplayChannel" [Str] true false;
    Hider "Hider" [Str] true true;
    ColorSamples "ColorSamples" [FloatArray, FloatArray] false false;
    RelativeDetail "RelativeDetail" [Float] false true;
    DepthOfField "DepthOfField" [Rest] false true;
    Option "Option" [Str] true true;
    Attribute "Attribute" [Str] true true;
    Color "Color" [Floats(3)] false true;
    Opacity "Opacity" [Floats(3)] false true;
    TextureCoordinates "TextureCoordinates" [Floats(8)] false true;
    LightSource "LightSource" [Str, Handle] true true;
    AreaLightSource "AreaLightSource" [Str, Handle] true true;
    Illuminate "Illuminate" [Handle, Int] false true;
    Surface "Surface" [Str] true true;
    Displacement "Displacement" [Str] true true;
    Atmosphere "Atmosphere" [Str] true true;
    Interior "Interior" [Str] true true;
    Exterior "Exterior" [Str] true true;
    Imager "Imager" [Str] true true;
    Shader "Shader" [Str, Str] true false;
    ShadingRate "ShadingRate" [Float] false true;
    ShadingInterpolation "ShadingInterpolation" [Str] false true;
    Matte "Matte" [Int] false true;
    Bound "Bound" [Floats(6)] false true;
    Detail "Detail" [Floats(6)] false false;
    DetailRange "DetailRange" [Floats(4)] false false;
    GeometricApproximation "GeometricApproximation" [Str, Float] false true;
    GeometricRepresentation "GeometricRepresentation" [Str] false false;
    MakeOcclusion "MakeOcclusion" [Rest] false false;
    EditBegin "EditBegin" [Str] true false;
    EditEnd "EditEnd" [] false false;
    Orientation "Orientation" [Str] false true;
    ReverseOrientation "ReverseOrientation" [] false true;
    Sides "Sides" [Int] false true;
    Identity "Identity" [] false true;
    Transform "Transform" [Floats(16)] false true;
    ConcatTransform "ConcatTransform" [Floats(16)] false true;
    Perspective "Perspective" [Float] false true;
    Translate "Translate" [Floats(3)] false true;
    Rotate "Rotate" [Floats(4)] false true;
    Scale "Scale" [Floats(3)] false true;
    Skew "Skew" [Floats(7)] false true;
    Deformation "Deformation" [Str] true false;
    CoordinateSystem "CoordinateSystem" [Str] false true;
    ScopedCoordinateSystem "ScopedCoordinateSystem" [Str] false true;
    CoordSysTransform "CoordSysTransform" [Str] false true;
    MotionBegin "MotionBegin" [FloatArray] false true;
    MotionEnd "MotionEnd" [] false true;
    Sphere "Sphere" [Floats(4)] true true;
    Cone "Cone" [Floats(3)] true true;
    Cylinder "Cylinder" [Floats(4)] true true;
    Hyperboloid "Hyperboloid" [Floats(7)] true true;
    Paraboloid "Paraboloid" [Floats(4)] true true;
    Disk "Disk" [Floats(3)] true true;
    Torus "Torus" [Floats(5)] true true;
    Polygon "Polygon" [] true true;
    GeneralPolygon "GeneralPolygon" [IntArray] true true;
    PointsPolygons "PointsPolygons" [IntArray, IntArray] true true;
    PointsGeneralPolygons "PointsGeneralPolygons" [IntArray, IntArray, IntArray] true true;
    Basis "Basis" [Basis, Int, Basis, Int] false true;
    Patch "Patch" [Str] true true;
    PatchMesh "PatchMesh" [Str, Int, Str, Int, Str] true true;
    NuPatch "NuPatch" [Int, Int, FloatArray, Float, Float, Int, Int, FloatArray, Float, Float] true true;
    TrimCurve "TrimCurve" [IntArray, IntArray, FloatArray, FloatArray, FloatArray, IntArray, FloatArray, FloatArray, FloatArray] false true;
    SubdivisionMesh "SubdivisionMesh" [Rest] false false;
    HierarchicalSubdivisionMesh "HierarchicalSubdivisionMesh" [Rest] false false;
    Points "Points" [] true false;
    Curves "Curves" [Str, IntArray, Str] true false;
    Blobby "Blobby" [Rest] false false;
    Geometry "Geometry" [Str] true true;
    SolidBegin "SolidBegin" [Str] false false;
    SolidEnd "SolidEnd" [] false false;
    ObjectBegin "ObjectBegin" [Handle] false true;
    ObjectEnd "ObjectEnd" [] false true;
    ObjectInstance "ObjectInstance" [Handle] false true;
    MakeTexture "MakeTexture" [Rest] false false;
    MakeBump "MakeBump" [Rest] false false;
    MakeLatLongEnvironment "MakeLatLongEnvironment" [Rest] false false;
    MakeCubeFaceEnvironment "MakeCubeFaceEnvironment" [Rest] false false;
    MakeShadow "MakeShadow" [Rest] false false;
    MakeBrickMap "MakeBrickMap" [Rest] false false;
    ErrorHandler "ErrorHandler" [Str] false true;
    ArchiveRecord "ArchiveRecord" [Str, Rest] false true;
    ReadArchive "ReadArchive" [Str] true true;
    ArchiveBegin "ArchiveBegin" [Str] true true;
    ArchiveEnd "ArchiveEnd" [] false true;
    Procedural "Procedural" [Str, StrArray, Floats(6)] false true;
    Procedural2 "Procedural2" [Str, Str] true true;
    IfBegin "IfBegin" [Str] true true;
    ElseIf "ElseIf" [Str] true true;
    Else "Else" [] false true;
    IfEnd "IfEnd" [] false true;
    System "System" [Str] false false;
    Resource "Resource" [Str, Str] true true;
    ResourceBegin "ResourceBegin" [] false true;
    ResourceEnd "ResourceEnd" [] false true;
    Camera "Camera" [Str] true true;
    // RenderMan's RIS-era requests: accepted with a warning, stood in for where a built-in
    // does the job (see ri::ris).
    Light "Light" [Str, Handle] true true;
    Bxdf "Bxdf" [Str, Str] true true;
    Pattern "Pattern" [Str, Str] true true;
    Integrator "Integrator" [Str, Str] true true;
    LightFilter "LightFilter" [Str, Str] true true;
    DisplayFilter "DisplayFilter" [Str, Str] true true;
    SampleFilter "SampleFilter" [Str, Str] true true;
    // Later PRMan requests Streak knows by name only: one warning each, then skipped, so
    // files that use them still render.
    Volume "Volume" [Rest] false false;
    VolumePixelSamples "VolumePixelSamples" [Rest] false false;
    VPAtmosphere "VPAtmosphere" [Rest] false false;
    VPInterior "VPInterior" [Rest] false false;
    VPSurface "VPSurface" [Rest] false false;
    ShaderLayer "ShaderLayer" [Rest] false false;
    ConnectShaderLayers "ConnectShaderLayers" [Rest] false false;
    EditAttributeBegin "EditAttributeBegin" [Rest] false false;
    EditAttributeEnd "EditAttributeEnd" [] false false;
    EditWorldBegin "EditWorldBegin" [Rest] false false;
    EditWorldEnd "EditWorldEnd" [] false false;
    PixelSampleImager "PixelSampleImager" [Rest] false false;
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
                    (ArgSpec::Floats(n), Arg::Floats(v)) => v.len() == *n,
                    (ArgSpec::FloatArray, Arg::Floats(_)) => true,
                    (ArgSpec::IntArray, Arg::Ints(_)) => true,
                    (ArgSpec::StrArray, Arg::Strs(_)) => true,
                    (ArgSpec::Handle, Arg::Int(_) | Arg::Str(_)) => true,
                    (ArgSpec::Basis, Arg::Str(_)) => true,
                    (ArgSpec::Basis, Arg::Floats(v)) => v.len() == 16,
                    (ArgSpec::OptInt, Arg::Int(_) | Arg::None) => true,
                    (ArgSpec::Rest, Arg::List(_)) => true,
                    _ => false,
                })
    }

    /// The i-th argument as a float (ints widen). The signature guarantees the shape, so a
    /// mismatch here is a bug in the caller; it yields 0 rather than a panic.
    pub fn float(&self, i: usize) -> f64 {
        match self.args.get(i) {
            Some(Arg::Float(v)) => *v,
            Some(Arg::Int(v)) => *v as f64,
            _ => 0.0,
        }
    }
    pub fn int(&self, i: usize) -> i32 {
        match self.args.get(i) {
            Some(Arg::Int(v)) => *v,
            Some(Arg::Float(v)) => *v as i32,
            _ => 0,
        }
    }
    pub fn str(&self, i: usize) -> &str {
        match self.args.get(i) {
            Some(Arg::Str(s)) => s,
            _ => "",
        }
    }
    pub fn floats(&self, i: usize) -> &[f64] {
        match self.args.get(i) {
            Some(Arg::Floats(v)) => v,
            _ => &[],
        }
    }
    pub fn ints(&self, i: usize) -> &[i32] {
        match self.args.get(i) {
            Some(Arg::Ints(v)) => v,
            _ => &[],
        }
    }
    pub fn strs(&self, i: usize) -> &[String] {
        match self.args.get(i) {
            Some(Arg::Strs(v)) => v,
            _ => &[],
        }
    }
    /// A handle argument as text ("1" for integer handles), so both kinds share one table.
    pub fn handle(&self, i: usize) -> String {
        match self.args.get(i) {
            Some(Arg::Int(v)) => v.to_string(),
            Some(Arg::Str(s)) => s.clone(),
            Some(Arg::Float(v)) => v.to_string(),
            _ => String::new(),
        }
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
    fn table_names_round_trip() {
        for &k in Kind::ALL {
            assert_eq!(Kind::lookup(k.name()), Some(k));
        }
        assert_eq!(Kind::lookup("Sphere"), Some(Kind::Sphere));
        assert_eq!(Kind::lookup("sphere"), None);
    }
}
