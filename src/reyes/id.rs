//! Hierarchical stable IDs: a child's ID is its parent's plus its index. No global counter
//! or push order is involved, so IDs are the same for any thread count.

use smallvec::SmallVec;

#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Id(SmallVec<[u32; 8]>);

impl Id {
    pub fn root(i: u32) -> Id {
        let mut v = SmallVec::new();
        v.push(i);
        Id(v)
    }

    pub fn child(&self, i: u32) -> Id {
        let mut v = self.0.clone();
        v.push(i);
        Id(v)
    }

    /// A 64-bit digest used to break depth ties between visible points. Any fixed
    /// function of the path works; this one is FNV-1a.
    pub fn key(&self) -> u64 {
        Self::digest(&self.0)
    }

    /// The key of the ID `levels` steps up the tree: for a split piece `levels` splits
    /// deep, the key of the primitive it was split from.
    pub fn ancestor_key(&self, levels: usize) -> u64 {
        Self::digest(&self.0[..self.0.len().saturating_sub(levels)])
    }

    fn digest(path: &[u32]) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &x in path {
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100_0000_01b3);
            }
            h ^= 0xff;
            h = h.wrapping_mul(0x100_0000_01b3);
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_order_and_differ() {
        let a = Id::root(3);
        let b = a.child(0);
        let c = a.child(1);
        assert!(a < b && b < c);
        assert_ne!(b.key(), c.key());
        assert_ne!(Id::root(0).child(1).key(), Id::root(1).child(0).key());
    }
}
