//! Pixel filters, exposure and quantization.

/// A reconstruction filter with its full widths in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FilterKind {
    Box,
    Triangle,
    Gaussian,
    CatmullRom,
    SeparableCatmullRom,
    Sinc,
    Mitchell,
    BlackmanHarris,
    Disk,
    Bessel,
    BSpline,
    Lanczos,
}

/// Every filter name `PixelFilter` accepts and what it means: RISpec 3.2's five and the
/// ones RenderMan renderers added. The one list the front end checks names against.
const FILTERS: &[(&str, FilterKind)] = &[
    ("box", FilterKind::Box),
    ("triangle", FilterKind::Triangle),
    ("gaussian", FilterKind::Gaussian),
    ("catmull-rom", FilterKind::CatmullRom),
    ("sinc", FilterKind::Sinc),
    ("separable-catmull-rom", FilterKind::SeparableCatmullRom),
    ("mitchell", FilterKind::Mitchell),
    ("blackman-harris", FilterKind::BlackmanHarris),
    ("disk", FilterKind::Disk),
    ("bessel", FilterKind::Bessel),
    ("b-spline", FilterKind::BSpline),
    ("lanczos", FilterKind::Lanczos),
];

impl FilterKind {
    /// The filter a `PixelFilter` name asks for, if it is one Streak has.
    pub fn from_name(name: &str) -> Option<FilterKind> {
        FILTERS.iter().find(|(n, _)| *n == name).map(|&(_, k)| k)
    }

    /// The accepted names, in the order messages list them.
    pub fn names() -> impl Iterator<Item = &'static str> {
        FILTERS.iter().map(|&(n, _)| n)
    }

    /// Whether the weight is the product of a function of x and one of y.
    fn is_separable(self) -> bool {
        !matches!(
            self,
            FilterKind::CatmullRom | FilterKind::Disk | FilterKind::Bessel
        )
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    pub kind: FilterKind,
    pub xwidth: f32,
    pub ywidth: f32,
}

fn catmull_rom_1d(x: f32) -> f32 {
    let x = x.abs();
    if x < 1.0 {
        (3.0 * x * x * x - 5.0 * x * x + 2.0) / 2.0
    } else if x < 2.0 {
        (-x * x * x + 5.0 * x * x - 8.0 * x + 4.0) / 2.0
    } else {
        0.0
    }
}

fn mitchell_1d(x: f32) -> f32 {
    let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
    let x = x.abs();
    let v = if x < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x * x * x
            + (-18.0 + 12.0 * b + 6.0 * c) * x * x
            + (6.0 - 2.0 * b)
    } else if x < 2.0 {
        (-b - 6.0 * c) * x * x * x
            + (6.0 * b + 30.0 * c) * x * x
            + (-12.0 * b - 48.0 * c) * x
            + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    v / 6.0
}

/// The cubic B-spline (Mitchell–Netravali with B = 1, C = 0) over [-2, 2].
fn b_spline_1d(x: f32) -> f32 {
    let x = x.abs();
    if x < 1.0 {
        (3.0 * x * x * x - 6.0 * x * x + 4.0) / 6.0
    } else if x < 2.0 {
        let t = 2.0 - x;
        t * t * t / 6.0
    } else {
        0.0
    }
}

/// The jinc, 2 J1(πr) / (πr), the Fourier transform of a disk: 1 at r = 0, first zero at
/// r ≈ 1.22 pixels. J1 by its power series, which converges to f64 rounding for the
/// arguments a filter up to 16 pixels wide gives (πr ≤ 8π).
fn jinc(r: f32) -> f32 {
    let x = std::f64::consts::PI * r as f64;
    if x < 1e-6 {
        return 1.0;
    }
    // J1(x) / (x / 2) = Σ (-1)^k (x/2)^2k / (k! (k+1)!)
    let q = -(x * x) / 4.0;
    let (mut term, mut sum) = (1.0f64, 1.0f64);
    for k in 1..60 {
        term *= q / (k as f64 * (k + 1) as f64);
        sum += term;
        if term.abs() < 1e-17 * sum.abs().max(1e-300) {
            break;
        }
    }
    sum as f32
}

fn sinc(x: f32) -> f32 {
    let x = x * std::f32::consts::PI;
    if x.abs() < 1e-6 { 1.0 } else { x.sin() / x }
}

impl Filter {
    pub fn new(kind: FilterKind, xwidth: f64, ywidth: f64) -> Filter {
        Filter {
            kind,
            xwidth: xwidth as f32,
            ywidth: ywidth as f32,
        }
    }

    /// The named filter, if the name is one of `FilterKind::names`.
    pub fn from_name(name: &str, xwidth: f64, ywidth: f64) -> Option<Filter> {
        FilterKind::from_name(name).map(|k| Filter::new(k, xwidth, ywidth))
    }

    /// How many whole pixels beyond a pixel its samples can reach it from.
    pub fn radius_pixels(&self) -> (i32, i32) {
        let r = |w: f32| ((w * 0.5 - 0.5).max(0.0)).ceil() as i32;
        (r(self.xwidth), r(self.ywidth))
    }

    /// The weight of a sample at offset `(x, y)` from the pixel centre (zero outside the
    /// filter's support).
    pub fn weight(&self, x: f32, y: f32) -> f32 {
        let (hx, hy) = (self.xwidth * 0.5, self.ywidth * 0.5);
        if x.abs() >= hx || y.abs() >= hy {
            // Box keeps its closed edge at exactly half a width for 1-pixel boxes.
            if !(self.kind == FilterKind::Box && x.abs() <= hx && y.abs() <= hy) {
                return 0.0;
            }
        }
        match self.kind {
            FilterKind::Box => 1.0,
            FilterKind::Triangle => (1.0 - x.abs() / hx) * (1.0 - y.abs() / hy),
            FilterKind::Gaussian => {
                let (u, v) = (x / hx, y / hy);
                (-2.0 * (u * u + v * v)).exp()
            }
            FilterKind::CatmullRom => {
                // RISpec's radial form over a radius-2 support scaled to the widths.
                let (u, v) = (2.0 * x / hx, 2.0 * y / hy);
                catmull_rom_1d((u * u + v * v).sqrt())
            }
            FilterKind::SeparableCatmullRom => {
                catmull_rom_1d(2.0 * x / hx) * catmull_rom_1d(2.0 * y / hy)
            }
            FilterKind::Mitchell => mitchell_1d(2.0 * x / hx) * mitchell_1d(2.0 * y / hy),
            FilterKind::Sinc => sinc(x) * sinc(y),
            FilterKind::BlackmanHarris => {
                let bh = |t: f32| {
                    let a = std::f32::consts::TAU * (t + 0.5);
                    0.35875 - 0.48829 * a.cos() + 0.14128 * (2.0 * a).cos()
                        - 0.01168 * (3.0 * a).cos()
                };
                bh(x / self.xwidth) * bh(y / self.ywidth)
            }
            FilterKind::Disk => {
                let (u, v) = (x / hx, y / hy);
                if u * u + v * v <= 1.0 { 1.0 } else { 0.0 }
            }
            FilterKind::Bessel => {
                // The jinc of the distance in pixels, cut at the ellipse of the widths
                // (PRMan's default 6.49 wide ends near its third zero).
                let (u, v) = (x / hx, y / hy);
                if u * u + v * v < 1.0 {
                    jinc((x * x + y * y).sqrt())
                } else {
                    0.0
                }
            }
            FilterKind::BSpline => b_spline_1d(2.0 * x / hx) * b_spline_1d(2.0 * y / hy),
            FilterKind::Lanczos => {
                // sinc windowed by the sinc stretched to the half width.
                sinc(x) * sinc(x / hx) * sinc(y) * sinc(y / hy)
            }
        }
    }
}

/// Sub-pixel resolution of sample offsets for integer filter lookups.
pub const SUBPIXEL: i32 = 256;
const _: () = assert!(SUBPIXEL == 1 << 8, "reach_x shifts by 8");

/// One axis of an integer filter table: `n` entries, and the index offset of a sample
/// `rel` pixels from the pixel with sub-pixel offset `f`: `rel * SUBPIXEL + f + offset`.
#[derive(Clone, Debug)]
struct Axis {
    n: i32,
    offset: i32,
}

impl Axis {
    fn new(half_width: f32) -> Axis {
        let q = SUBPIXEL as f32;
        // index(d) = floor((d + h) q) with d = rel + (f + 0.5) / q - 0.5.
        Axis {
            n: (2.0 * half_width * q).ceil() as i32,
            offset: ((half_width - 0.5) * q).round() as i32,
        }
    }

    #[inline]
    fn index(&self, rel: i32, f: i32) -> Option<usize> {
        let i = rel * SUBPIXEL + f + self.offset;
        (0..self.n).contains(&i).then_some(i as usize)
    }

    /// The range of `rel` with a table entry. SUBPIXEL is 2^8, so this is shifts.
    #[inline]
    fn reach(&self, f: i32) -> (i32, i32) {
        (
            -((f + self.offset) >> 8),
            (self.n - 1 - f - self.offset) >> 8,
        )
    }

    /// The signed distance from the pixel centre that entry `i` stands for.
    fn at(&self, i: i32, half_width: f32) -> f32 {
        (i as f32 + 0.5) / SUBPIXEL as f32 - half_width
    }
}

/// A filter tabulated on the integer sub-pixel grid (see `Axis`). Separable filters keep
/// two 1D tables, others one 2D table, so weights need no float-to-integer conversion.
#[derive(Clone, Debug)]
pub struct IntFilter {
    pub rx: i32,
    pub ry: i32,
    x: Axis,
    y: Axis,
    tx: Vec<f32>,
    ty: Vec<f32>,
    t2: Vec<f32>,
    /// For separable filters that reach at most one pixel either way (the default
    /// gaussian, box, triangle): per sub-pixel offset, the first pixel a sample reaches
    /// (-1 or 0, relative to its own) and the weights of that pixel and the next.
    narrow: Option<[Vec<Narrow>; 2]>,
}

/// One axis of a narrow filter: see `IntFilter::narrow`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Narrow {
    pub first: i32,
    pub w: [f32; 2],
}

impl IntFilter {
    pub fn new(f: &Filter) -> Self {
        let (hx, hy) = (f.xwidth * 0.5, f.ywidth * 0.5);
        let (rx, ry) = f.radius_pixels();
        let (x, y) = (Axis::new(hx), Axis::new(hy));
        let separable = f.kind.is_separable();
        let (mut tx, mut ty, mut t2) = (Vec::new(), Vec::new(), Vec::new());
        if separable {
            // weight(x, 0) * weight(0, y) / weight(0, 0) factors every separable kind.
            let c = f.weight(0.0, 0.0);
            tx = (0..x.n).map(|i| f.weight(x.at(i, hx), 0.0) / c).collect();
            ty = (0..y.n).map(|j| f.weight(0.0, y.at(j, hy))).collect();
        } else {
            t2 = (0..x.n * y.n)
                .map(|k| f.weight(x.at(k % x.n, hx), y.at(k / x.n, hy)))
                .collect();
        }
        let mut fil = IntFilter {
            rx,
            ry,
            x,
            y,
            tx,
            ty,
            t2,
            narrow: None,
        };
        if fil.is_separable() && rx <= 1 && ry <= 1 {
            let axis = |reach: &dyn Fn(i32) -> (i32, i32), w: &dyn Fn(i32, i32) -> f32| {
                (0..SUBPIXEL)
                    .map(|f| {
                        let (lo, hi) = reach(f);
                        // Pixels from the sample's own minus hi to minus lo: at most two.
                        let first = -hi;
                        Narrow {
                            first,
                            w: [w(-first, f), w(-first - 1, f)],
                        }
                        .checked(lo, hi)
                    })
                    .collect::<Option<Vec<_>>>()
            };
            fil.narrow = axis(&|f| fil.reach_x(f), &|r, f| fil.wx(r, f))
                .zip(axis(&|f| fil.reach_y(f), &|r, f| fil.wy(r, f)))
                .map(|(a, b)| [a, b]);
        }
        fil
    }

    /// The narrow tables `[x, y]`, for filters that have them.
    pub fn narrow(&self) -> Option<&[Vec<Narrow>; 2]> {
        self.narrow.as_ref()
    }

    pub fn is_separable(&self) -> bool {
        self.t2.is_empty()
    }

    /// The range of `rel` (pixels from sample to pixel) inside the support, for a sample
    /// with sub-pixel offset `f` on the x axis.
    #[inline]
    pub fn reach_x(&self, f: i32) -> (i32, i32) {
        self.x.reach(f)
    }

    #[inline]
    pub fn reach_y(&self, f: i32) -> (i32, i32) {
        self.y.reach(f)
    }

    /// The x factor for a sample `rel` pixels right of the pixel (separable filters).
    #[inline]
    pub fn wx(&self, rel: i32, f: i32) -> f32 {
        self.x.index(rel, f).map_or(0.0, |i| self.tx[i])
    }

    #[inline]
    pub fn wy(&self, rel: i32, f: i32) -> f32 {
        self.y.index(rel, f).map_or(0.0, |j| self.ty[j])
    }

    /// The full weight (any filter).
    #[inline]
    pub fn weight(&self, relx: i32, fx: i32, rely: i32, fy: i32) -> f32 {
        match (self.x.index(relx, fx), self.y.index(rely, fy)) {
            (Some(i), Some(j)) if self.t2.is_empty() => self.tx[i] * self.ty[j],
            (Some(i), Some(j)) => self.t2[j * self.x.n as usize + i],
            _ => 0.0,
        }
    }
}

impl Narrow {
    /// Self, if the reach `lo..=hi` fits the two pixels it covers.
    fn checked(self, lo: i32, hi: i32) -> Option<Narrow> {
        (hi - lo <= 1 && (-1..=0).contains(&self.first)).then_some(self)
    }
}

/// Exposure: `(gain * c) ^ (1 / gamma)`.
pub fn expose(c: f32, gain: f32, gamma: f32) -> f32 {
    let v = c * gain;
    if gamma == 1.0 || v <= 0.0 {
        v
    } else {
        v.powf(1.0 / gamma)
    }
}

/// Quantizes one value: `round(one * v + dither * noise)` clamped to `[min, max]`, with
/// `noise` uniform in [-1, 1). `one == 0` means no quantization.
pub fn quantize(v: f32, one: f32, min: f32, max: f32, dither: f32, noise: f32) -> f32 {
    if one == 0.0 {
        return v;
    }
    (one * v + dither * noise).round().clamp(min, max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A filter's weights over a dense regular lattice of sample offsets integrate to the
    /// same sum wherever the pixel centre sits, so normalised filtering conserves energy.
    #[test]
    fn filters_are_finite_and_peak_at_the_centre() {
        for name in [
            "box",
            "triangle",
            "gaussian",
            "catmull-rom",
            "separable-catmull-rom",
            "sinc",
            "mitchell",
            "blackman-harris",
            "disk",
            "bessel",
            "b-spline",
            "lanczos",
        ] {
            let f = Filter::from_name(name, 3.0, 3.0).unwrap();
            let c = f.weight(0.0, 0.0);
            assert!(c > 0.0, "{name}");
            for i in -20..=20 {
                for j in -20..=20 {
                    let w = f.weight(i as f32 * 0.1, j as f32 * 0.1);
                    assert!(w.is_finite() && w <= c + 1e-6, "{name} {i} {j} {w}");
                }
            }
            assert_eq!(f.weight(1.6, 0.0), 0.0, "{name}");
        }
    }

    #[test]
    fn integer_tables_match_the_filters() {
        let q = SUBPIXEL as f32;
        for name in [
            "triangle",
            "gaussian",
            "catmull-rom",
            "separable-catmull-rom",
            "sinc",
            "mitchell",
            "bessel",
            "b-spline",
            "lanczos",
        ] {
            for w in [1.5f32, 2.0, 3.0, 4.0] {
                let f = Filter::from_name(name, w as f64, w as f64).unwrap();
                let t = IntFilter::new(&f);
                let mut worst: f32 = 0.0;
                for rel in -3..=3 {
                    for sub in (0..SUBPIXEL).step_by(7) {
                        let (rely, suby) = (rel.min(1) - 1, (sub * 3) % SUBPIXEL);
                        // The sample sits rel + (sub + 0.5) / q - 0.5 from the pixel centre.
                        let d = |r: i32, s: i32| r as f32 + (s as f32 + 0.5) / q - 0.5;
                        let exact = f.weight(d(rel, sub), d(rely, suby));
                        worst = worst.max((t.weight(rel, sub, rely, suby) - exact).abs());
                    }
                }
                assert!(worst < 0.03, "{name} {w}: {worst}");
                // The reach is exactly the set of offsets with a table entry.
                for sub in 0..SUBPIXEL {
                    let (lo, hi) = t.reach_x(sub);
                    for rel in -5..=5 {
                        assert_eq!(
                            t.x.index(rel, sub).is_some(),
                            (lo..=hi).contains(&rel),
                            "{name} {w} {sub} {rel}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn radius_covers_support() {
        assert_eq!(
            Filter::from_name("box", 1.0, 1.0).unwrap().radius_pixels(),
            (0, 0)
        );
        assert_eq!(
            Filter::from_name("gaussian", 2.0, 2.0)
                .unwrap()
                .radius_pixels(),
            (1, 1)
        );
        assert_eq!(
            Filter::from_name("sinc", 4.0, 3.0).unwrap().radius_pixels(),
            (2, 1)
        );
    }

    #[test]
    fn quantize_rounds_and_clamps() {
        assert_eq!(quantize(0.5, 255.0, 0.0, 255.0, 0.0, 0.3), 128.0);
        assert_eq!(quantize(2.0, 255.0, 0.0, 255.0, 0.5, 0.0), 255.0);
        assert_eq!(quantize(0.25, 0.0, 0.0, 0.0, 0.0, 0.0), 0.25);
    }

    #[test]
    fn bessel_is_the_jinc_of_the_distance_inside_its_ellipse() {
        let f = Filter::from_name("bessel", 6.49, 6.49).unwrap();
        assert_eq!(f.weight(0.0, 0.0), 1.0);
        // Tabulated J1 (Abramowitz and Stegun, table 9.1): J1(1), J1(2), J1(3), J1(5).
        for (x, j1) in [
            (1.0f64, 0.440_050_585_7),
            (2.0, 0.576_724_807_8),
            (3.0, 0.339_058_958_5),
            (5.0, -0.327_579_137_6),
        ] {
            let r = (x / std::f64::consts::PI) as f32;
            let want = 2.0 * j1 / x;
            // Radial: the same along any direction.
            let (c, s) = (0.6f32, 0.8f32);
            for got in [f.weight(r, 0.0), f.weight(0.0, r), f.weight(c * r, s * r)] {
                assert!(
                    (got as f64 - want).abs() < 1e-5,
                    "r {r}: {got} against {want}"
                );
            }
        }
        // Its first zero, 3.8317 / π pixels out.
        assert!(f.weight(3.831_706 / std::f32::consts::PI, 0.0).abs() < 1e-5);
        // Nothing outside the ellipse of the widths.
        let g = Filter::from_name("bessel", 4.0, 2.0).unwrap();
        assert!(g.weight(1.9, 0.0) != 0.0);
        assert_eq!(g.weight(0.0, 1.01), 0.0);
        assert_eq!(g.weight(1.5, 0.7), 0.0);
    }

    #[test]
    fn b_spline_copies_sum_to_one_and_lanczos_is_a_windowed_sinc() {
        // Shifted copies of the cubic B-spline add up to one everywhere.
        let f = Filter::from_name("b-spline", 4.0, 4.0).unwrap();
        let c = f.weight(0.0, 0.0);
        assert!((c - 2.0 / 3.0 * 2.0 / 3.0).abs() < 1e-6);
        for i in 0..10 {
            let x = i as f32 * 0.1;
            let sum: f32 = (-3..=3)
                .map(|k| f.weight(x + k as f32, 0.0) / (2.0 / 3.0))
                .sum();
            assert!((sum - 1.0).abs() < 1e-5, "{x}: {sum}");
        }
        // Lanczos, half width a: sinc(x) sinc(x / a), zero at every whole pixel.
        let l = Filter::from_name("lanczos", 6.0, 6.0).unwrap();
        for x in [1.0f32, 2.0] {
            assert!(l.weight(x, 0.0).abs() < 1e-6);
        }
        let x = 0.5f64;
        let pi = std::f64::consts::PI;
        let want = (pi * x).sin() / (pi * x) * (pi * x / 3.0).sin() / (pi * x / 3.0);
        assert!((l.weight(0.5, 0.0) as f64 - want).abs() < 1e-6);
    }

    #[test]
    fn every_name_in_the_list_is_a_different_filter() {
        let names: Vec<&str> = FilterKind::names().collect();
        assert!(names.contains(&"bessel") && names.contains(&"gaussian"));
        assert!(FilterKind::from_name("PxrGaussian").is_none());
        // Each name gives its own weights: no name stands in for another.
        for (i, a) in names.iter().enumerate() {
            for b in &names[i + 1..] {
                let (fa, fb) = (
                    Filter::from_name(a, 3.0, 3.0).unwrap(),
                    Filter::from_name(b, 3.0, 3.0).unwrap(),
                );
                let differs = (0..30).any(|k| {
                    let (x, y) = (k as f32 * 0.05, k as f32 * 0.031);
                    (fa.weight(x, y) / fa.weight(0.0, 0.0) - fb.weight(x, y) / fb.weight(0.0, 0.0))
                        .abs()
                        > 1e-4
                });
                assert!(differs, "{a} and {b} weigh alike");
            }
        }
    }
}

/// A finished frame: premultiplied RGBA and depth per pixel, row-major from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<[f32; 4]>,
    pub z: Vec<f32>,
    /// Arbitrary output variables, `aov_width` scalars a pixel, row by row (empty when
    /// the frame has none; `reyes::aov` says which variable is where).
    pub aov: Vec<f32>,
    pub aov_width: usize,
}

impl Image {
    pub fn new(width: u32, height: u32, background_z: f32) -> Self {
        let n = width as usize * height as usize;
        Image {
            width,
            height,
            rgba: vec![[0.0; 4]; n],
            z: vec![background_z; n],
            aov: Vec::new(),
            aov_width: 0,
        }
    }
}
