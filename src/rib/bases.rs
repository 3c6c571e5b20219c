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

/// A standard basis by name (`bezier`, `b-spline` or `bspline`, `catmull-rom` or
/// `catmullrom`, `hermite`, `power`), with its step; None for any other name.
pub fn standard_basis(name: &str) -> Option<([f64; 16], i32)> {
    let s = 1.0 / 6.0;
    Some(match name {
        "bezier" => (BEZIER, 3),
        "b-spline" | "bspline" => (
            [
                -s,
                3.0 * s,
                -3.0 * s,
                s,
                3.0 * s,
                -6.0 * s,
                3.0 * s,
                0.0,
                -3.0 * s,
                0.0,
                3.0 * s,
                0.0,
                s,
                4.0 * s,
                s,
                0.0,
            ],
            1,
        ),
        "catmull-rom" | "catmullrom" => (CATMULL_ROM, 1),
        "hermite" => (
            [
                2.0, 1.0, -2.0, 1.0, -3.0, -2.0, 3.0, -1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
            ],
            2,
        ),
        "power" => (
            [
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
            ],
            4,
        ),
        _ => return None,
    })
}
