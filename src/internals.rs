//! What the benches, examples and integration tests reach into beyond the public API:
//! the scene builder, the grid and hider stages, the shading compiler and VM, the film,
//! the crowd's description, and the RIB lexer and writer.
//!
//! Not a stable API. It is hidden from the docs and changes whenever the internals do; it
//! re-exports exactly what those targets use, under the paths the items have inside the
//! crate (`internals::reyes::grid::make_grid` is `crate::reyes::grid::make_grid`). A
//! library user wants [`crate::session`], [`crate::rib`] and [`crate::capi`].

/// `crate::crowd`: the walking crowd's description.
pub mod crowd {
    /// `crate::crowd::character`.
    pub mod character {
        pub use crate::crowd::character::{
            Coverage, Part, character_bound, part_box, part_surface_point, posed_parts,
        };
    }
    /// `crate::crowd::layout`.
    pub mod layout {
        pub use crate::crowd::layout::{CrowdSpec, placements};
    }
    /// `crate::crowd::walk`.
    pub mod walk {
        pub use crate::crowd::walk::{PHASE_CLASSES, TIMES, lerp_keys, pose};
    }
}

/// `crate::exec`: running helpers and loading plugins.
pub mod exec {
    /// `crate::exec::helpers`.
    pub mod helpers {
        pub use crate::exec::helpers::find_in_path;
    }
    /// `crate::exec::plugin`.
    pub mod plugin {
        pub use crate::exec::plugin::arch;
    }
}

/// `crate::film`: pixel filters and the image.
pub mod film {
    pub use crate::film::{Filter, FilterKind, Image, IntFilter};
}

/// `crate::geom`: surfaces and their dicing.
pub mod geom {
    pub use crate::geom::{Aabb, CornerVars, Dir, Surface};
    /// `crate::geom::patch`.
    pub mod patch {
        pub use crate::geom::patch::{Bilinear, Mesh};
    }
}

/// `crate::motion`.
pub mod motion {
    pub use crate::motion::Motion;
}

/// `crate::output`: image files.
pub mod output {
    pub use crate::output::rgb_rmse;
    /// `crate::output::exr`.
    pub mod exr {
        pub use crate::output::exr::{Planes, read_planes, write_planes};
    }
}

/// `crate::procedural`.
pub mod procedural {
    pub use crate::procedural::expand;
}

/// `crate::reyes`: the renderer's stages.
pub mod reyes {
    pub use crate::reyes::{Counts, RenderConfig, render};
    /// `crate::reyes::aov`.
    pub mod aov {
        pub use crate::reyes::aov::NO_AOVS;
    }
    /// `crate::reyes::bound`.
    pub mod bound {
        pub use crate::reyes::bound::camera_bound;
    }
    /// `crate::reyes::camera`.
    pub mod camera {
        pub use crate::reyes::camera::Camera;
    }
    /// `crate::reyes::grid`.
    pub mod grid {
        pub use crate::reyes::grid::{Grid, GridInput, corners, make_grid};
    }
    /// `crate::reyes::hider`.
    pub mod hider {
        pub use crate::reyes::hider::{SampleTile, Samples, SpreadTable, filter_tiles};
    }
    /// `crate::reyes::item`.
    pub mod item {
        pub use crate::reyes::item::Item;
    }
    /// `crate::reyes::raster_rect`.
    pub mod raster_rect {
        pub use crate::reyes::raster_rect::RasterRect;
    }
    /// `crate::reyes::view`.
    pub mod view {
        pub use crate::reyes::view::arrival_cull;
    }
}

/// `crate::ri`: the scene builder.
pub mod ri {
    pub use crate::ri::{Attributes, Chain, Context, Options, Prim, PrimKind, Projection, Scene};
    /// `crate::ri::options`.
    pub mod options {
        pub use crate::ri::options::MotionPaths;
    }
    /// `crate::ri::teapot`.
    pub mod teapot {
        pub use crate::ri::teapot::patch_points;
    }
    /// `crate::ri::transform`.
    pub mod transform {
        pub use crate::ri::transform::Op;
    }
}

/// `crate::rib`'s internal modules (the public part is [`crate::rib`] itself).
pub mod rib {
    /// `crate::rib::lexer`.
    pub mod lexer {
        pub use crate::rib::lexer::{Lexer, Tok, reply_end};
    }
    /// `crate::rib::params`.
    pub mod params {
        pub use crate::rib::params::parse_decl;
    }
    /// `crate::rib::source`.
    pub mod source {
        pub use crate::rib::source::{maybe_gunzip, read_rib};
    }
    /// `crate::rib::writer`.
    pub mod writer {
        pub use crate::rib::writer::RibWriter;
    }
}

/// `crate::sample`: sample patterns and the random stream.
pub mod sample {
    pub use crate::sample::{Patterns, Rng};
}

/// `crate::sl`: the Shading Language compiler and VM.
pub mod sl {
    pub use crate::sl::run::run;
    pub use crate::sl::{
        Instance, NoLights, Options, Program, ProgramLights, RunResult, ShaderCache, ShadingGrid,
        compile_file, compile_source,
    };
    /// `crate::sl::lex`.
    pub mod lex {
        pub use crate::sl::lex::Loader;
    }
    /// `crate::sl::run`.
    pub mod run {
        pub use crate::sl::run::Value;
    }
}
