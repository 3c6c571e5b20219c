//! Frame counters, updated from every worker with relaxed atomics and summed at the end.

use std::sync::atomic::{AtomicU64, Ordering};

macro_rules! counters {
    ($($name:ident),* $(,)?) => {
        #[derive(Debug, Default)]
        pub struct Stats { $(pub $name: AtomicU64,)* }

        /// A snapshot of `Stats`.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Counts { $(pub $name: u64,)* }

        impl Stats {
            pub fn snapshot(&self) -> Counts {
                Counts { $($name: self.$name.load(Ordering::Relaxed),)* }
            }
        }

        impl Counts {
            pub fn fields(&self) -> Vec<(&'static str, u64)> {
                vec![$((stringify!($name), self.$name),)*]
            }
            pub fn add(&mut self, o: &Counts) {
                $(self.$name += o.$name;)*
            }
        }
    };
}

counters!(
    primitives,
    splits,
    eye_splits,
    eye_split_discards,
    budget_skipped,
    split_limit_discards,
    detail_clamps,
    occlusion_culled,
    occluded_micropolygons,
    frustum_culled,
    grids,
    micropolygons,
    shaded_points,
    sample_tests,
    sample_hits,
    grids_released,
    grids_rediced,
    procs_created,
    procs_expanded,
    procs_freed,
    procs_never_expanded,
    procs_regenerated,
    geometry_ns,
    shading_ns,
    bucket_ns,
    filter_ns,
    reset_ns,
    moving_grids,
    motion_keys,
    motion_subkeys,
    moving_frame_indices,
    moving_frame_micropolygons,
    grid_bytes,
);

#[inline]
pub fn bump(c: &AtomicU64, n: u64) {
    c.fetch_add(n, Ordering::Relaxed);
}
