//! Sample patterns in x, y and t. Everything is a pure function of the pixel and the frame,
//! so images do not depend on thread count or bucket order.
//!
//! A frame draws a table of stratified, jittered pixel patterns once, and each pixel picks
//! one entry by a hash of the pixel and the frame. Time strata come from a second table,
//! picked by an independent hash, so a sample's time is decorrelated from its position
//! and from its neighbours'. Copying an entry costs a few instructions per sample, where
//! drawing every sample afresh cost about 75 (callgrind, spheres400-static).

use std::sync::OnceLock;

use crate::film::SUBPIXEL;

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
    /// Uniform in `0..=k`, by multiply-shift (no division).
    fn below_or_at(&mut self, k: usize) -> usize {
        (((self.next_u64() >> 32) * (k as u64 + 1)) >> 32) as usize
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

/// Stream tags of the hashes that pick table entries and seed the tables.
const POSITION_STREAM: u64 = 1;
const TIME_STREAM: u64 = 2;

/// Table entries: as many as keep a table near 2^14 samples, between 64 and 1024, so a
/// table stays in cache while pixels sharing an entry stay rare and scattered at random.
fn entries_for(samples_per_pixel: usize) -> usize {
    (16_384 / samples_per_pixel.max(1))
        .clamp(64, 1024)
        .next_power_of_two()
}

/// One pixel's samples: offsets in [0,1)^2, one per cell of an `sx` by `sy` grid in
/// row-major cell order, jittered inside the cell (centred without jitter), with the same
/// offsets in 1/SUBPIXEL units for filtering.
pub struct PixelOffsets<'a> {
    /// Which table entry these are (see `Patterns::entry_offsets`).
    pub entry: u32,
    pub offsets: &'a [[f32; 2]],
    pub sub: &'a [[u16; 2]],
    /// How near (in pixels) the nearest offset comes to an edge of its cell.
    pub margin: f32,
}

/// The time of each of a pixel's samples (in [0,1), in the same order as its offsets) and
/// its time stratum: the `sx * sy` strata are a random permutation over the samples.
/// `in_stratum` is the inverse permutation: the sample in each stratum.
pub struct PixelTimes<'a> {
    pub times: &'a [f32],
    pub strata: &'a [u16],
    pub in_stratum: &'a [u16],
}

struct TimeTable {
    times: Vec<f32>,
    strata: Vec<u16>,
    in_stratum: Vec<u16>,
}

/// A random permutation of `0..n`.
fn permutation(n: usize, rng: &mut Rng) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for k in (1..n).rev() {
        p.swap(k, rng.below_or_at(k));
    }
    p
}

/// The time stratum of each of a pixel's `sx` by `sy` samples (row-major cell order): a
/// permutation of the `sx * sy` strata, drawn so that time is stratified jointly with each
/// position axis wherever the grid is square.
///
/// A moving edge's coverage of a pixel is a step across a line in (x, t) (or (y, t)); drawn
/// independently of the columns, the strata leave that plane no better than randomly
/// sampled, and the error falls as N^-1/2. On an `n` by `n` grid the strata are instead
/// cut into `n` blocks of `n`, and the block of cell (i, j) is a Latin square L(i, j): each
/// column and each row then meets every block once, so the samples are stratified on an
/// n by n grid in (x, t) and in (y, t) as well as in (x, y) (an orthogonal array of
/// strength two). Within a block its `n` cells take the `n` strata in random order.
/// The square is cyclic, with its rows, columns and symbols shuffled.
///
/// Grids that are not square get strata in random order, with no such coupling.
fn time_strata(sx: usize, sy: usize, rng: &mut Rng) -> Vec<u16> {
    let total = sx * sy;
    if sx != sy || sx < 2 {
        return permutation(total, rng)
            .into_iter()
            .map(|s| s as u16)
            .collect();
    }
    let n = sx;
    let (rows, cols, symbols) = (
        permutation(n, rng),
        permutation(n, rng),
        permutation(n, rng),
    );
    let block = |i: usize, j: usize| symbols[(cols[i] + rows[j]) % n];
    // The cells of each block, in cell order; then each block's strata in random order.
    let mut cells: Vec<Vec<usize>> = vec![Vec::with_capacity(n); n];
    for k in 0..total {
        cells[block(k % n, k / n)].push(k);
    }
    let mut strata = vec![0u16; total];
    for (b, members) in cells.iter().enumerate() {
        for (&k, f) in members.iter().zip(permutation(n, rng)) {
            strata[k] = (b * n + f) as u16;
        }
    }
    strata
}

/// A frame's sample pattern tables.
pub struct Patterns {
    pub sx: u32,
    pub sy: u32,
    n: usize,
    frame: i64,
    jitter: bool,
    /// Bits of an entry index (the table has 2^bits entries).
    bits: u32,
    offsets: Vec<[f32; 2]>,
    sub: Vec<[u16; 2]>,
    /// Per entry: `PixelOffsets::margin`.
    margins: Vec<f32>,
    /// Drawn on first use: a still frame pays nothing for time sampling.
    times: OnceLock<TimeTable>,
}

impl Patterns {
    pub fn new(frame: i64, sx: u32, sy: u32, jitter: bool) -> Patterns {
        let (sx, sy) = (sx.max(1), sy.max(1));
        let n = (sx * sy) as usize;
        let entries = entries_for(n);
        let mut rng = Rng::new(pixel_seed(0, 0, frame, POSITION_STREAM));
        let (isx, isy) = (1.0 / sx as f32, 1.0 / sy as f32);
        let q = SUBPIXEL as f32;
        let mut offsets = Vec::with_capacity(entries * n);
        let mut sub = Vec::with_capacity(entries * n);
        for _ in 0..entries {
            for j in 0..sy {
                for i in 0..sx {
                    let (jx, jy) = if jitter {
                        (rng.next_f32(), rng.next_f32())
                    } else {
                        (0.5, 0.5)
                    };
                    // Strictly inside the pixel, so a sample never lands on its edge.
                    let ox = ((i as f32 + jx) * isx).min(1.0 - f32::EPSILON);
                    let oy = ((j as f32 + jy) * isy).min(1.0 - f32::EPSILON);
                    offsets.push([ox, oy]);
                    sub.push([(ox * q) as u16, (oy * q) as u16]);
                }
            }
        }
        let margins = offsets
            .chunks_exact(n)
            .map(|e| {
                let edge = |o: f32, cells: u32| {
                    let q = o as f64 * cells as f64;
                    let f = q - q.floor();
                    f.min(1.0 - f) / cells as f64
                };
                e.iter()
                    .map(|o| edge(o[0], sx).min(edge(o[1], sy)))
                    .fold(f64::INFINITY, f64::min) as f32
            })
            .collect();
        Patterns {
            sx,
            sy,
            n,
            frame,
            jitter,
            bits: entries.trailing_zeros(),
            offsets,
            sub,
            margins,
            times: OnceLock::new(),
        }
    }

    pub fn samples_per_pixel(&self) -> usize {
        self.n
    }

    fn entry(&self, x: i64, y: i64, stream: u64) -> usize {
        if self.bits == 0 {
            return 0;
        }
        (pixel_seed(x, y, self.frame, stream) >> (64 - self.bits)) as usize * self.n
    }

    /// Pixel `(x, y)`'s sample offsets.
    #[inline]
    pub fn offsets(&self, x: i64, y: i64) -> PixelOffsets<'_> {
        let e = self.entry(x, y, POSITION_STREAM);
        PixelOffsets {
            entry: (e / self.n) as u32,
            offsets: &self.offsets[e..e + self.n],
            sub: &self.sub[e..e + self.n],
            margin: self.margins[e / self.n],
        }
    }

    /// How many position entries the table has.
    pub fn entries(&self) -> usize {
        1 << self.bits
    }

    /// The sub-pixel offsets (1/SUBPIXEL units) of position entry `e`.
    pub fn entry_sub(&self, e: usize) -> &[[u16; 2]] {
        &self.sub[e * self.n..(e + 1) * self.n]
    }

    /// Pixel `(x, y)`'s sample times, from an entry picked independently of its offsets.
    #[inline]
    pub fn times(&self, x: i64, y: i64) -> PixelTimes<'_> {
        let table = self.times.get_or_init(|| self.time_table());
        let e = self.entry(x, y, TIME_STREAM);
        PixelTimes {
            times: &table.times[e..e + self.n],
            strata: &table.strata[e..e + self.n],
            in_stratum: &table.in_stratum[e..e + self.n],
        }
    }

    fn time_table(&self) -> TimeTable {
        let n = self.n;
        let entries = 1usize << self.bits;
        let mut rng = Rng::new(pixel_seed(0, 0, self.frame, TIME_STREAM));
        let mut strata = Vec::with_capacity(entries * n);
        let mut times = Vec::with_capacity(entries * n);
        for _ in 0..entries {
            let first = strata.len();
            strata.extend(time_strata(self.sx as usize, self.sy as usize, &mut rng));
            for &st in &strata[first..] {
                let j = if self.jitter { rng.next_f32() } else { 0.5 };
                times.push(((st as f32 + j) / n as f32).min(1.0 - f32::EPSILON));
            }
        }
        let mut in_stratum = vec![0; strata.len()];
        for (e, perm) in strata.chunks_exact(n).enumerate() {
            for (k, &st) in perm.iter().enumerate() {
                in_stratum[e * n + st as usize] = k as u16;
            }
        }
        TimeTable {
            times,
            strata,
            in_stratum,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_stratified_and_deterministic() {
        let (a, b) = (Patterns::new(1, 4, 4, true), Patterns::new(1, 4, 4, true));
        let (pa, pb) = (a.offsets(3, 7), b.offsets(3, 7));
        assert_eq!(pa.offsets, pb.offsets);
        for (k, (o, s)) in pa.offsets.iter().zip(pa.sub).enumerate() {
            let (i, j) = (k % 4, k / 4);
            assert!((o[0] * 4.0) as usize == i && (o[1] * 4.0) as usize == j);
            assert_eq!(s[0] as i32, (o[0] * SUBPIXEL as f32) as i32);
        }
        let t = a.times(3, 7);
        let mut s: Vec<u16> = t.strata.to_vec();
        s.sort();
        assert_eq!(s, (0..16).collect::<Vec<u16>>());
        for (k, (time, st)) in t.times.iter().zip(t.strata).enumerate() {
            assert_eq!((time * 16.0) as u16, *st);
            assert_eq!(t.in_stratum[*st as usize] as usize, k);
        }
        assert_eq!(a.times(3, 7).times, b.times(3, 7).times);
        // Another frame draws other tables.
        assert_ne!(
            Patterns::new(2, 4, 4, true).offsets(3, 7).offsets,
            pa.offsets
        );
    }

    /// On square grids every column and every row of a pixel's samples meets each block
    /// of n consecutive time strata once (time is stratified with x and with y), and
    /// within a block the strata are not always dealt out in cell order; other grids
    /// still get a permutation.
    #[test]
    fn time_strata_are_stratified_with_each_position_axis() {
        for n in [2usize, 3, 4, 8, 16] {
            let p = Patterns::new(3, n as u32, n as u32, true);
            let mut in_order = 0;
            for (x, y) in [(0, 0), (5, 9), (-3, 40)] {
                let t = p.times(x, y);
                let mut all: Vec<u16> = t.strata.to_vec();
                all.sort();
                assert_eq!(all, (0..(n * n) as u16).collect::<Vec<_>>());
                for line in 0..n {
                    let column: Vec<usize> = (0..n)
                        .map(|j| t.strata[j * n + line] as usize / n)
                        .collect();
                    let row: Vec<usize> = (0..n)
                        .map(|i| t.strata[line * n + i] as usize / n)
                        .collect();
                    for blocks in [column, row] {
                        let mut b = blocks.clone();
                        b.sort();
                        assert_eq!(b, (0..n).collect::<Vec<_>>(), "{n}x{n}: {blocks:?}");
                    }
                }
                // Times stay inside their strata.
                for (time, st) in t.times.iter().zip(t.strata) {
                    assert_eq!((time * (n * n) as f32) as u16, *st);
                }
                // Each block's cells in cell order, and whether their fine strata are
                // too.
                for b in 0..n {
                    let fine: Vec<u16> = t
                        .strata
                        .iter()
                        .filter(|&&st| st as usize / n == b)
                        .map(|&st| st % n as u16)
                        .collect();
                    in_order += usize::from(fine.windows(2).all(|w| w[0] < w[1]));
                }
            }
            assert!(
                n < 4 || in_order < 3,
                "{n}: fine strata always in cell order"
            );
        }
        let t = Patterns::new(3, 4, 2, true);
        let mut all: Vec<u16> = t.times(1, 1).strata.to_vec();
        all.sort();
        assert_eq!(all, (0..8).collect::<Vec<_>>());
    }

    /// Neighbouring pixels share an entry only by chance (one in the table size), and
    /// a pixel's position entry says nothing about its time entry.
    #[test]
    fn pixels_pick_entries_independently() {
        let p = Patterns::new(0, 4, 4, true);
        let entries = 1usize << p.bits;
        assert_eq!(entries, 1024);
        let (mut same_right, mut same_below, mut same_time) = (0, 0, 0);
        let mut used = vec![false; entries];
        let n = 256;
        for y in 0..n {
            for x in 0..n {
                let e = p.entry(x, y, POSITION_STREAM);
                used[e / p.n] = true;
                same_right += usize::from(e == p.entry(x + 1, y, POSITION_STREAM));
                same_below += usize::from(e == p.entry(x, y + 1, POSITION_STREAM));
                same_time += usize::from(
                    p.entry(x, y, TIME_STREAM) == p.entry(x + 1, y, TIME_STREAM)
                        && e == p.entry(x + 1, y, POSITION_STREAM),
                );
            }
        }
        // 65536 pairs at 1/1024: about 64 expected each way.
        for c in [same_right, same_below] {
            assert!((20..160).contains(&c), "{c}");
        }
        assert!(same_time <= 2, "{same_time}");
        assert!(used.iter().all(|&u| u), "every entry is used");
    }

    #[test]
    fn unjittered_patterns_are_centred_and_tables_stay_bounded() {
        let p = Patterns::new(0, 2, 2, false);
        assert_eq!(
            p.offsets(5, 5).offsets,
            &[[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]]
        );
        assert_eq!(
            p.times(5, 5)
                .times
                .iter()
                .map(|t| t * 4.0 % 1.0)
                .sum::<f32>(),
            2.0
        );
        for n in [1, 16, 64, 4096, 1 << 20] {
            let e = entries_for(n);
            assert!(e.is_power_of_two() && (64..=1024).contains(&e), "{n}: {e}");
        }
    }
}
