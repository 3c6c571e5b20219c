//! What a split-tree node stands for: a surface to split and dice, or a procedural to
//! expand. Bounds (`bound`), the view test (`view`), bound checks (`check`) and the split
//! tree (`node`) all take one, so it sits below them.

use std::sync::Arc;

use crate::geom::Surface;
use crate::ri::{Prim, PrimKind, Procedural};

#[derive(Clone, Debug)]
pub enum Item {
    Surface(Arc<dyn Surface>),
    Procedural(Arc<Procedural>),
}

impl Item {
    /// The item a scene primitive (or a procedural's child) stands for.
    pub fn of(prim: &Prim) -> Item {
        match &prim.kind {
            PrimKind::Surface(s) => Item::Surface(s.clone()),
            PrimKind::Procedural(p) => Item::Procedural(p.clone()),
        }
    }
}
