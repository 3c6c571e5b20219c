//! The points of partly transparent (and partly opaque matte) surfaces that lie in front
//! of each sample's opaque point, and their front-to-back compositing.
//!
//! A bucket allocates the per-sample lists only when it first meets such a surface, so an
//! opaque scene never touches them. Points are kept in arrival order and sorted by
//! (depth, key) when composited, so the result does not depend on which grid came first.

use glam::{Vec3, Vec4};
use smallvec::SmallVec;

/// One point of a surface that is not opaque.
#[derive(Clone, Copy, Debug)]
pub struct Layer {
    pub z: f32,
    pub key: u64,
    /// Premultiplied by its opacity.
    pub color: [f32; 3],
    pub opacity: [f32; 3],
    pub matte: bool,
    /// The primitive the point's grid was split from (`Grid::surface`).
    pub surface: u64,
}

const NO_LAYER: u32 = u32::MAX;

/// Relative depth within which two hits on one primitive are one sheet of it: split
/// siblings overlap a little against cracks, and the overlap must not count twice.
const SAME_SHEET: f32 = 1e-3;

/// Per-sample linked lists of layers in one pool.
#[derive(Debug, Default)]
pub struct Layers {
    /// Per sample, the newest of its layers; empty until the first layer arrives.
    head: Vec<u32>,
    pool: Vec<(Layer, u32)>,
}

impl Layers {
    pub fn clear(&mut self) {
        self.head.clear();
        self.pool.clear();
    }

    /// Whether no sample of the bucket has a layer.
    pub fn is_empty(&self) -> bool {
        self.head.is_empty()
    }

    /// Adds a layer to sample `cell` of `cells`.
    #[cold]
    pub fn push(&mut self, cells: usize, cell: usize, l: Layer) {
        if self.head.is_empty() {
            self.head.resize(cells, NO_LAYER);
        }
        let next = self.head[cell];
        self.head[cell] = self.pool.len() as u32;
        self.pool.push((l, next));
    }

    /// Sample `cell`'s layers in front of its opaque point (at depth `z` with tie-break
    /// `key`), in (depth, key) order, one per sheet of a primitive: what is composited
    /// over the opaque point, into `kept` (which must be empty). False when there are
    /// none. The caller's buffer, not a returned one: moving the small vector out cost a
    /// half-transparent frame 9% more instructions.
    #[inline(always)]
    fn in_front(&self, cell: usize, z: f32, key: u64, kept: &mut SmallVec<[Layer; 8]>) -> bool {
        let Some(&head) = self.head.get(cell) else {
            return false;
        };
        let mut front: SmallVec<[Layer; 8]> = SmallVec::new();
        let mut at = head;
        while at != NO_LAYER {
            let (l, next) = self.pool[at as usize];
            // A layer recorded before a nearer opaque point arrived is hidden by it.
            if l.z < z || (l.z == z && l.key < key) {
                front.push(l);
            }
            at = next;
        }
        if front.is_empty() {
            return false;
        }
        front.sort_by(|a, b| a.z.total_cmp(&b.z).then(a.key.cmp(&b.key)));
        for l in front {
            let same_sheet = kept
                .iter()
                .any(|k| k.surface == l.surface && (l.z - k.z).abs() <= SAME_SHEET * l.z.abs());
            if !same_sheet {
                kept.push(l);
            }
        }
        true
    }

    /// Sample `cell`'s colour and alpha: its layers in front of the opaque point (`opaque`
    /// at depth `z` with tie-break `key`), in (depth, key) order, composited front to back
    /// over it; and the nearest depth.
    pub fn composite(&self, cell: usize, opaque: Vec4, z: f32, key: u64) -> (Vec4, f32) {
        let mut kept = SmallVec::new();
        if !self.in_front(cell, z, key, &mut kept) {
            return (opaque, z);
        }
        let mut through = Vec3::ONE;
        let (mut c, mut a) = (Vec3::ZERO, 0.0f32);
        for l in &kept {
            let o = Vec3::from_array(l.opacity);
            if !l.matte {
                c += through * Vec3::from_array(l.color);
                a += (through * o).dot(Vec3::splat(1.0 / 3.0));
            }
            through *= Vec3::ONE - o;
        }
        c += through * opaque.truncate();
        a += through.dot(Vec3::splat(1.0 / 3.0)) * opaque.w;
        (c.extend(a), kept[0].z.min(z))
    }

    /// Sample `cell`'s arbitrary output variables, composited as `composite` composites
    /// the colour: `out` starts as the opaque point's values (premultiplied, as colours
    /// are), and each layer in front adds its own (`values(key)`, None for none) through
    /// what the layers in front of it let pass. `comps` gives each variable's scalar count
    /// in order: a three-scalar one passes each channel's share, as the colour does, and
    /// a float the channels' mean, as alpha does.
    pub fn composite_values<'a>(
        &self,
        cell: usize,
        (z, key): (f32, u64),
        comps: &[u8],
        values: impl Fn(u64) -> Option<&'a [f32]>,
        out: &mut [f32],
    ) {
        let mut kept = SmallVec::new();
        if !self.in_front(cell, z, key, &mut kept) {
            return;
        }
        let mut acc: SmallVec<[f32; 16]> = SmallVec::from_elem(0.0, out.len());
        let mut through = Vec3::ONE;
        let spread = |acc: &mut [f32], through: Vec3, v: &[f32]| {
            let mut at = 0;
            for &n in comps {
                if n == 3 {
                    let add = through * Vec3::from_slice(&v[at..at + 3]);
                    for (a, x) in acc[at..at + 3].iter_mut().zip(add.to_array()) {
                        *a += x;
                    }
                } else {
                    acc[at] += through.dot(Vec3::splat(1.0 / 3.0)) * v[at];
                }
                at += n as usize;
            }
        };
        for l in &kept {
            if !l.matte
                && let Some(v) = values(l.key)
            {
                spread(&mut acc, through, v);
            }
            through *= Vec3::ONE - Vec3::from_array(l.opacity);
        }
        spread(&mut acc, through, out);
        out.copy_from_slice(&acc);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layer(z: f32, o: f32, surface: u64) -> Layer {
        Layer {
            z,
            key: z.to_bits() as u64,
            color: [o; 3],
            opacity: [o; 3],
            matte: false,
            surface,
        }
    }

    #[test]
    fn order_of_arrival_does_not_matter_and_one_sheet_counts_once() {
        let mut a = Layers::default();
        let mut b = Layers::default();
        let ls = [
            layer(2.0, 0.5, 1),
            layer(1.0, 0.5, 2),
            layer(1.0005, 0.5, 2),
        ];
        for l in ls {
            a.push(1, 0, l);
        }
        for l in ls.iter().rev() {
            b.push(1, 0, *l);
        }
        let bg = Vec4::new(0.0, 0.0, 0.0, 0.0);
        let (ca, za) = a.composite(0, bg, f32::INFINITY, u64::MAX);
        let (cb, zb) = b.composite(0, bg, f32::INFINITY, u64::MAX);
        assert_eq!((ca, za), (cb, zb));
        // Two sheets of 0.5 (the near pair is one): alpha 0.75.
        assert!((ca.w - 0.75).abs() < 1e-6, "{ca}");
        assert_eq!(za, 1.0);
    }

    #[test]
    fn layers_behind_the_opaque_point_are_hidden() {
        let mut l = Layers::default();
        l.push(1, 0, layer(5.0, 0.5, 1));
        let red = Vec4::new(1.0, 0.0, 0.0, 1.0);
        assert_eq!(l.composite(0, red, 3.0, 7), (red, 3.0));
    }
}
