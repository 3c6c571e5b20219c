//! A rectangle in raster space (pixels): a micropolygon's or a grid's box at a time or over
//! an interval, a bucket's pixel region. The moving hider and the grid's motion tables pass
//! these around by the million, so it is four `f32`s in a fixed order that loads as one
//! four-lane vector (`lanes`), with the few operations they share. A leaf: it uses only
//! glam.

use glam::Vec4;

/// The rectangle `[x0, x1] x [y0, y1]` in raster coordinates. Its fields are in lane order
/// (`lanes`): laid out as C lays them out, so a rectangle in memory is one whole-vector
/// load. A pixel region's upper edges are exclusive (`meets`); every other rectangle here
/// is closed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct RasterRect {
    pub x0: f32,
    pub x1: f32,
    pub y0: f32,
    pub y1: f32,
}

impl RasterRect {
    /// The rectangle holding every raster point: the box of a micropolygon that reaches
    /// the eye plane, whose projection is unbounded.
    pub const EVERYWHERE: RasterRect = RasterRect::new(
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
    );

    /// The rectangle that holds nothing, which any union replaces.
    pub const EMPTY: RasterRect = RasterRect::new(
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
    );

    #[inline]
    pub const fn new(x0: f32, x1: f32, y0: f32, y1: f32) -> RasterRect {
        RasterRect { x0, x1, y0, y1 }
    }

    /// The rectangle of the one point `(x, y)`.
    #[inline]
    pub const fn at_point(x: f32, y: f32) -> RasterRect {
        RasterRect::new(x, x, y, y)
    }

    /// The rectangle whose edges are lanes `[x0, x1, y0, y1]` of `v`.
    #[inline]
    pub fn from_lanes(v: Vec4) -> RasterRect {
        // Through the array, which is one store of the vector. Built from the lanes one
        // by one, a render of grid100 at 320x240 on one thread took 5.679 G instructions
        // against 5.626 G (callgrind).
        let [x0, x1, y0, y1] = v.to_array();
        RasterRect { x0, x1, y0, y1 }
    }

    /// The edges as four lanes `[x0, x1, y0, y1]`, the order the four-lane box tests use.
    #[inline]
    pub fn lanes(self) -> Vec4 {
        Vec4::new(self.x0, self.x1, self.y0, self.y1)
    }

    /// The edges as an array `[x0, x1, y0, y1]`, for loops that take an edge at a time.
    #[inline]
    pub fn to_array(self) -> [f32; 4] {
        [self.x0, self.x1, self.y0, self.y1]
    }

    /// The low corner then the high one, as lanes `[x0, y0, x1, y1]`: for code that moves
    /// both corners by one (x, y) offset in the lanes x, y, x, y.
    #[inline]
    pub fn corner_lanes(self) -> Vec4 {
        Vec4::new(self.x0, self.y0, self.x1, self.y1)
    }

    /// The rectangle holding this one and `other`. Plain comparisons, single instructions
    /// where `f32::min` is several; like `min` and `max` they keep this rectangle's edge
    /// where `other`'s is NaN (but, unlike them, not `other`'s where this one's is).
    #[inline]
    pub fn union(self, other: RasterRect) -> RasterRect {
        let lower = |p: f32, q: f32| if q < p { q } else { p };
        let higher = |p: f32, q: f32| if q > p { q } else { p };
        RasterRect::new(
            lower(self.x0, other.x0),
            higher(self.x1, other.x1),
            lower(self.y0, other.y0),
            higher(self.y1, other.y1),
        )
    }

    /// The rectangle holding this one and `other`, edge by edge with `f32::min` and
    /// `f32::max`: where either's edge is NaN, the other's is kept.
    #[inline]
    pub fn union_past_nan(self, other: RasterRect) -> RasterRect {
        RasterRect::new(
            self.x0.min(other.x0),
            self.x1.max(other.x1),
            self.y0.min(other.y0),
            self.y1.max(other.y1),
        )
    }

    /// Whether this rectangle meets pixel region `region`, whose upper edges are exclusive.
    /// False where an edge comparison fails, so a rectangle with NaN edges meets every
    /// region.
    #[inline]
    pub fn meets(&self, region: &RasterRect) -> bool {
        let (b, r) = (self, region);
        // Without short cuts: a branch per comparison mispredicts where boxes straddle the
        // region's edges.
        !((b.x1 < r.x0) | (b.x0 >= r.x1) | (b.y1 < r.y0) | (b.y0 >= r.y1))
    }

    /// Whether the point `(x, y)` lies in the rectangle, edges included.
    #[inline]
    pub fn holds_point(&self, x: f32, y: f32) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// The rectangle grown by `e` on every side (shrunk where `e` is negative).
    #[inline]
    pub fn grown(self, e: f32) -> RasterRect {
        RasterRect::new(self.x0 - e, self.x1 + e, self.y0 - e, self.y1 + e)
    }

    /// The rectangle a fraction `u` of the way from this one to `to`, edge by edge:
    /// `a + u (b - a)`, as the box of straight motion at segment parameter `u`.
    #[inline]
    pub fn lerp(self, to: RasterRect, u: f32) -> RasterRect {
        let at = |a: f32, b: f32| a + u * (b - a);
        RasterRect::new(
            at(self.x0, to.x0),
            at(self.x1, to.x1),
            at(self.y0, to.y0),
            at(self.y1, to.y1),
        )
    }

    /// Each edge's change from this rectangle to `to`, in lane order `[x0, x1, y0, y1]`:
    /// with this rectangle, the lanes a lerp at many parameters is made from.
    #[inline]
    pub fn edge_steps(self, to: RasterRect) -> [f32; 4] {
        [
            to.x0 - self.x0,
            to.x1 - self.x1,
            to.y0 - self.y0,
            to.y1 - self.y1,
        ]
    }

    /// The longer side: what a rectangle's relative rounding hair scales with.
    #[inline]
    pub fn longer_side(&self) -> f32 {
        (self.x1 - self.x0).max(self.y1 - self.y0)
    }

    /// How far the rectangle reaches from the raster origin on either axis (its largest
    /// edge magnitude, NaN edges passed over): what the rounding of f32 arithmetic on its
    /// coordinates scales with.
    #[inline]
    pub fn reach(&self) -> f32 {
        self.to_array().iter().fold(0.0f32, |m, v| m.max(v.abs()))
    }

    /// Whether every edge is finite: false for a box left unbounded by a corner at or
    /// behind the eye.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: RasterRect = RasterRect::new(1.0, 3.0, -2.0, 5.0);

    #[test]
    fn lanes_and_arrays_keep_the_edge_order() {
        assert_eq!(A.lanes().to_array(), [1.0, 3.0, -2.0, 5.0]);
        assert_eq!(A.to_array(), [1.0, 3.0, -2.0, 5.0]);
        assert_eq!(A.corner_lanes().to_array(), [1.0, -2.0, 3.0, 5.0]);
        assert_eq!(RasterRect::from_lanes(A.lanes()), A);
        // The fields lie in lane order, 16 bytes, so a rectangle is one vector load.
        assert_eq!(std::mem::size_of::<RasterRect>(), 16);
        let r = RasterRect::new(10.0, 20.0, 30.0, 40.0);
        let base = &r as *const RasterRect as usize;
        let at = |f: &f32| f as *const f32 as usize - base;
        assert_eq!([at(&r.x0), at(&r.x1), at(&r.y0), at(&r.y1)], [0, 4, 8, 12]);
    }

    #[test]
    fn union_holds_both_and_the_empty_rectangle_is_replaced() {
        let b = RasterRect::new(2.0, 7.0, -4.0, 0.5);
        let u = RasterRect::new(1.0, 7.0, -4.0, 5.0);
        assert_eq!(A.union(b), u);
        assert_eq!(A.union_past_nan(b), u);
        assert_eq!(RasterRect::EMPTY.union(A), A);
        assert_eq!(A.union(RasterRect::EMPTY), A);
        assert_eq!(A.union(RasterRect::EVERYWHERE), RasterRect::EVERYWHERE);
        let p = RasterRect::EMPTY
            .union(RasterRect::at_point(4.0, -1.0))
            .union(RasterRect::at_point(-2.0, 6.0));
        assert_eq!(p, RasterRect::new(-2.0, 4.0, -1.0, 6.0));
    }

    #[test]
    fn a_nan_edge_is_kept_out_as_each_union_says() {
        let nan = RasterRect::new(f32::NAN, 9.0, f32::NAN, 9.0);
        // `union` keeps its own edge where the other's is NaN, and a NaN of its own.
        assert_eq!(A.union(nan), RasterRect::new(1.0, 9.0, -2.0, 9.0));
        assert!(nan.union(A).x0.is_nan() && nan.union(A).y0.is_nan());
        // `union_past_nan` takes the other's edge either way round.
        assert_eq!(nan.union_past_nan(A), RasterRect::new(1.0, 9.0, -2.0, 9.0));
        assert_eq!(A.union_past_nan(nan), RasterRect::new(1.0, 9.0, -2.0, 9.0));
    }

    #[test]
    fn meets_takes_the_regions_upper_edges_as_exclusive() {
        let region = RasterRect::new(16.0, 32.0, 8.0, 24.0);
        let at = |x0: f32, x1: f32, y0: f32, y1: f32| RasterRect::new(x0, x1, y0, y1);
        assert!(at(10.0, 16.0, 10.0, 12.0).meets(&region), "touches x0");
        assert!(!at(10.0, 15.9, 10.0, 12.0).meets(&region));
        assert!(!at(32.0, 40.0, 10.0, 12.0).meets(&region), "starts at x1");
        assert!(at(31.9, 40.0, 10.0, 12.0).meets(&region));
        assert!(at(20.0, 21.0, 0.0, 8.0).meets(&region), "touches y0");
        assert!(!at(20.0, 21.0, 24.0, 30.0).meets(&region), "starts at y1");
        assert!(RasterRect::EVERYWHERE.meets(&region));
        assert!(!RasterRect::EMPTY.meets(&region));
        assert!(at(f32::NAN, f32::NAN, f32::NAN, f32::NAN).meets(&region));
    }

    #[test]
    fn grown_lerp_and_steps_are_edge_by_edge() {
        assert_eq!(A.grown(0.5), RasterRect::new(0.5, 3.5, -2.5, 5.5));
        assert_eq!(A.grown(-0.5), RasterRect::new(1.5, 2.5, -1.5, 4.5));
        let b = RasterRect::new(5.0, 11.0, 2.0, 1.0);
        assert_eq!(A.lerp(b, 0.0), A);
        assert_eq!(A.lerp(b, 1.0), b);
        assert_eq!(A.lerp(b, 0.25), RasterRect::new(2.0, 5.0, -1.0, 4.0));
        assert_eq!(A.edge_steps(b), [4.0, 8.0, 4.0, -4.0]);
        // The lanes and steps give the lerp at any parameter.
        let (s, d) = (A.to_array(), A.edge_steps(b));
        let at: [f32; 4] = std::array::from_fn(|k| s[k] + 0.25 * d[k]);
        assert_eq!(
            RasterRect::from_lanes(Vec4::from_array(at)),
            A.lerp(b, 0.25)
        );
    }

    #[test]
    fn sizes_reach_and_points() {
        assert_eq!(A.longer_side(), 7.0);
        assert_eq!(RasterRect::new(-9.0, 3.0, 0.0, 1.0).longer_side(), 12.0);
        assert_eq!(A.reach(), 5.0);
        assert_eq!(RasterRect::new(-9.0, 3.0, 0.0, 1.0).reach(), 9.0);
        assert_eq!(RasterRect::new(f32::NAN, 3.0, 0.0, 1.0).reach(), 3.0);
        assert!(A.holds_point(1.0, 5.0) && A.holds_point(2.0, 0.0));
        assert!(!A.holds_point(0.9, 0.0) && !A.holds_point(2.0, 5.1));
        assert!(A.is_finite());
        assert!(!RasterRect::EVERYWHERE.is_finite());
        assert!(!RasterRect::new(0.0, f32::NAN, 0.0, 1.0).is_finite());
    }
}
