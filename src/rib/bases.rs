//! The standard cubic bases RIB names in `Basis` (RISpec 3.2, 5.2, and `RiBezierBasis`
//! and its kin in `ri.h`): their matrices and conventional steps. The patch requests and
//! the Shading Language's `spline` both read them from here.

/// The Bezier basis matrix, row-major as RIB gives a basis.
pub const BEZIER: [f64; 16] = [
    -1.0, 3.0, -3.0, 1.0, 3.0, -6.0, 3.0, 0.0, -3.0, 3.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
];

/// The Catmull-Rom basis matrix.
pub const CATMULL_ROM: [f64; 16] = [
    -0.5, 1.5, -1.5, 0.5, 1.0, -2.5, 2.0, -0.5, -0.5, 0.0, 0.5, 0.0, 0.0, 1.0, 0.0, 0.0,
];

/// One sixth, the B-spline basis's scale.
const S: f64 = 1.0 / 6.0;

/// The uniform B-spline basis matrix.
const B_SPLINE: [f64; 16] = [
    -S,
    3.0 * S,
    -3.0 * S,
    S,
    3.0 * S,
    -6.0 * S,
    3.0 * S,
    0.0,
    -3.0 * S,
    0.0,
    3.0 * S,
    0.0,
    S,
    4.0 * S,
    S,
    0.0,
];

/// The Hermite basis matrix.
const HERMITE: [f64; 16] = [
    2.0, 1.0, -2.0, 1.0, -3.0, -2.0, 3.0, -1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
];

/// The power basis matrix (the identity).
const POWER: [f64; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// Every standard basis name with its matrix and conventional step: the one list names
/// are looked up in and messages list.
const STANDARD: &[(&str, [f64; 16], i32)] = &[
    ("bezier", BEZIER, 3),
    ("b-spline", B_SPLINE, 1),
    ("bspline", B_SPLINE, 1),
    ("catmull-rom", CATMULL_ROM, 1),
    ("catmullrom", CATMULL_ROM, 1),
    ("hermite", HERMITE, 2),
    ("power", POWER, 4),
];

/// A standard basis by name (`bezier`, `b-spline` or `bspline`, `catmull-rom` or
/// `catmullrom`, `hermite`, `power`), with its step; None for any other name.
pub fn standard_basis(name: &str) -> Option<([f64; 16], i32)> {
    STANDARD
        .iter()
        .find(|(n, ..)| *n == name)
        .map(|&(_, m, step)| (m, step))
}

/// The standard basis names, in the order messages list them.
pub fn names() -> impl Iterator<Item = &'static str> {
    STANDARD.iter().map(|&(n, ..)| n)
}
