//! Gradient noise, periodic noise and cell noise in one to four dimensions, from an
//! integer hash of the lattice point (so every run and every machine gives the same
//! values). RenderMan's convention: noise lies in [0, 1] and averages 0.5; cellnoise is
//! constant on each unit cell.

/// A 32-bit integer hash (a PCG-style permute), well mixed in every bit.
#[inline]
fn hash(mut x: u32) -> u32 {
    x = x.wrapping_mul(747796405).wrapping_add(2891336453);
    let w = ((x >> ((x >> 28) + 4)) ^ x).wrapping_mul(277803737);
    (w >> 22) ^ w
}

#[inline]
fn hash_point(p: &[i32], seed: u32) -> u32 {
    let mut h = hash(seed ^ 0x9e37_79b9);
    for &k in p {
        h = hash(h ^ (k as u32));
    }
    h
}

/// A value in [-1, 1] from a hash.
#[inline]
fn unit(h: u32) -> f32 {
    (h as f32 / u32::MAX as f32) * 2.0 - 1.0
}

#[inline]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Gradient noise in `p.len()` (1 to 4) dimensions, in about [-1, 1]; `period`, when
/// given, makes it repeat (lattice coordinates wrap modulo the rounded period).
fn gradient(p: &[f32], period: Option<&[f32]>, seed: u32) -> f32 {
    let d = p.len();
    let mut cell = [0i32; 4];
    let mut frac = [0f32; 4];
    for k in 0..d {
        let f = p[k].floor();
        cell[k] = f as i32;
        frac[k] = p[k] - f;
    }
    let mut total = 0.0;
    for corner in 0..(1usize << d) {
        let mut lattice = [0i32; 4];
        let mut weight = 1.0;
        let mut g_dot = 0.0;
        let mut h = 0;
        for k in 0..d {
            let bit = (corner >> k) & 1;
            let mut c = cell[k] + bit as i32;
            if let Some(per) = period {
                let q = per[k].round() as i32;
                if q > 0 {
                    c = c.rem_euclid(q);
                }
            }
            lattice[k] = c;
            let t = fade(frac[k]);
            weight *= if bit == 1 { t } else { 1.0 - t };
        }
        let hp = hash_point(&lattice[..d], seed);
        for k in 0..d {
            h = hash(hp.wrapping_add(k as u32 * 0x68e3_1da4));
            let off = frac[k] - ((corner >> k) & 1) as f32;
            g_dot += unit(h) * off;
        }
        let _ = h;
        total += weight * g_dot;
    }
    // Scaled so that noise(p) in [0, 1] has a standard deviation of about 0.1 and
    // rarely reaches the ends, as RenderMan shaders written for other renderers expect
    // (thresholds like noise > 0.6 pick out a small share of points).
    total * [1.3, 1.15, 1.0, 0.9][d - 1]
}

/// noise(p): in [0, 1], mean 0.5. `seed` picks independent noises (for colour and point
/// results, one per component).
pub fn noise(p: &[f32], seed: u32) -> f32 {
    (0.5 + 0.5 * gradient(p, None, seed)).clamp(0.0, 1.0)
}

/// pnoise(p, period): noise that repeats with the (rounded) period in each dimension.
pub fn pnoise(p: &[f32], period: &[f32], seed: u32) -> f32 {
    (0.5 + 0.5 * gradient(p, Some(period), seed)).clamp(0.0, 1.0)
}

/// cellnoise(p): a value in [0, 1) constant on each unit cell.
pub fn cellnoise(p: &[f32], seed: u32) -> f32 {
    let mut cell = [0i32; 4];
    for (k, x) in p.iter().enumerate() {
        cell[k] = x.floor() as i32;
    }
    (hash_point(&cell[..p.len()], seed.wrapping_add(0x51ed_270b)) >> 8) as f32 / (1u32 << 24) as f32
}

/// random(): a deterministic stream of values in [0, 1), one per `(counter, lane)`.
pub fn random(counter: u32, lane: u32) -> f32 {
    (hash(hash(counter).wrapping_add(lane)) >> 8) as f32 / (1u32 << 24) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_half_at_lattice_points_and_stays_in_range() {
        for i in -5..5 {
            assert!((noise(&[i as f32, 2.0, 3.0], 0) - 0.5).abs() < 1e-6);
        }
        let mut lo: f32 = 1.0;
        let mut hi: f32 = 0.0;
        for i in 0..5000 {
            let x = i as f32 * 0.0173;
            let v = noise(&[x, x * 0.7, x * 1.3], 0);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        assert!(lo >= 0.0 && hi <= 1.0 && hi - lo > 0.4, "{lo} {hi}");
    }

    #[test]
    fn pnoise_repeats() {
        for i in 0..50 {
            let x = i as f32 * 0.37;
            let a = pnoise(&[x, 1.3], &[4.0, 3.0], 0);
            let b = pnoise(&[x + 4.0, 1.3 + 3.0], &[4.0, 3.0], 0);
            assert!((a - b).abs() < 1e-5);
        }
    }
}
