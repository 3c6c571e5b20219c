//! Sample patterns in x, y and t. Everything is a pure function of the pixel and the frame,
//! so images do not depend on thread count or bucket order.

/// SplitMix64: a small, well-mixed generator seeded from a hash.
#[derive(Clone, Copy, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }
}

/// A hash of a pixel, a frame and a stream tag.
pub fn pixel_seed(x: i64, y: i64, frame: i64, stream: u64) -> u64 {
    let mut r = Rng::new(
        (x as u64).wrapping_mul(0x8CB9_2BA7_2F3D_8DD7)
            ^ (y as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93)
            ^ (frame as u64).wrapping_mul(0xA076_1D64_78BD_642F)
            ^ stream.wrapping_mul(0xE703_7ED1_A0B4_28DB),
    );
    r.next_u64()
}

/// Walks one pixel's sample positions in stratum order (row-major over the `sx` by `sy`
/// strata), calling `f(i, j, ox, oy)` with offsets in [0,1)^2, jittered inside each stratum
/// (centred without `jitter`). Returns the pixel's generator, positioned for the time draws.
#[inline]
pub fn pixel_offsets(
    x: i64,
    y: i64,
    frame: i64,
    sx: u32,
    sy: u32,
    jitter: bool,
    mut f: impl FnMut(u32, u32, f32, f32),
) -> Rng {
    let mut rng = Rng::new(pixel_seed(x, y, frame, 1));
    let (isx, isy) = (1.0 / sx as f32, 1.0 / sy as f32);
    for j in 0..sy {
        for i in 0..sx {
            let (jx, jy) = if jitter {
                // One draw gives both coordinates (24 bits each).
                let r = rng.next_u64();
                let unit = |b: u64| (b & 0xff_ffff) as f32 * (1.0 / (1u64 << 24) as f32);
                (unit(r), unit(r >> 32))
            } else {
                (0.5, 0.5)
            };
            // Keep offsets strictly inside the pixel so a sample never lands on its edge.
            let ox = ((i as f32 + jx) * isx).min(1.0 - f32::EPSILON);
            let oy = ((j as f32 + jy) * isy).min(1.0 - f32::EPSILON);
            f(i, j, ox, oy);
        }
    }
    rng
}

/// One pixel's samples: positions as offsets in [0,1)^2, stratified on an `sx` by `sy`
/// grid and jittered (or centred when `jitter` is false), and times in [0,1), stratified
/// into `sx*sy` strata assigned to the positions by a per-pixel random permutation.
#[derive(Clone, Debug)]
pub struct PixelPattern {
    pub offsets: Vec<[f32; 2]>,
    pub times: Vec<f32>,
    /// The time stratum of each sample.
    pub strata: Vec<u16>,
}

pub fn pixel_pattern(x: i64, y: i64, frame: i64, sx: u32, sy: u32, jitter: bool) -> PixelPattern {
    let mut p = PixelPattern {
        offsets: Vec::new(),
        times: Vec::new(),
        strata: Vec::new(),
    };
    p.fill(x, y, frame, sx, sy, jitter);
    p
}

impl PixelPattern {
    /// Recomputes this pattern for another pixel, reusing the storage.
    pub fn fill(&mut self, x: i64, y: i64, frame: i64, sx: u32, sy: u32, jitter: bool) {
        self.fill_with(x, y, frame, sx, sy, jitter, true);
    }

    pub fn new() -> Self {
        PixelPattern {
            offsets: Vec::new(),
            times: Vec::new(),
            strata: Vec::new(),
        }
    }

    /// Without `with_times` no time strata are drawn (`times` and `strata` are left empty):
    /// a still frame pays nothing for time sampling.
    #[allow(clippy::too_many_arguments)]
    pub fn fill_with(
        &mut self,
        x: i64,
        y: i64,
        frame: i64,
        sx: u32,
        sy: u32,
        jitter: bool,
        with_times: bool,
    ) {
        let n = (sx * sy) as usize;
        self.offsets.clear();
        let offsets = &mut self.offsets;
        let mut rng = pixel_offsets(x, y, frame, sx, sy, jitter, |_, _, ox, oy| {
            offsets.push([ox, oy])
        });
        self.strata.clear();
        self.times.clear();
        if !with_times {
            return;
        }
        self.strata.extend(0..n as u16);
        for k in (1..n).rev() {
            // Multiply-shift maps 32 random bits onto 0..=k without a division.
            let r = (((rng.next_u64() >> 32) * (k as u64 + 1)) >> 32) as usize;
            self.strata.swap(k, r);
        }
        for &s in &self.strata {
            let j = if jitter { rng.next_f32() } else { 0.5 };
            self.times
                .push(((s as f32 + j) / n as f32).min(1.0 - f32::EPSILON));
        }
    }
}

impl Default for PixelPattern {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_stratified_and_deterministic() {
        let a = pixel_pattern(3, 7, 1, 4, 4, true);
        let b = pixel_pattern(3, 7, 1, 4, 4, true);
        assert_eq!(a.offsets, b.offsets);
        for (k, o) in a.offsets.iter().enumerate() {
            let (i, j) = (k % 4, k / 4);
            assert!((o[0] * 4.0) as usize == i && (o[1] * 4.0) as usize == j);
        }
        let mut s: Vec<u16> = a.strata.clone();
        s.sort();
        assert_eq!(s, (0..16).collect::<Vec<u16>>());
        for (t, st) in a.times.iter().zip(&a.strata) {
            assert_eq!((t * 16.0) as u16, *st);
        }
        let c = pixel_pattern(4, 7, 1, 4, 4, true);
        assert_ne!(a.offsets, c.offsets);
    }
}
