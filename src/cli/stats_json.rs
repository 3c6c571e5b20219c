//! The `--stats-json` file: the keys DESIGN.md promises other tools.

use std::fmt::Write;

use crate::reyes::Counts;

/// Wall-clock seconds per stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct Times {
    pub parse: f64,
    pub geometry: f64,
    pub shading: f64,
    pub sampling: f64,
    pub filter: f64,
    pub output: f64,
    pub total: f64,
}

/// Peak resident set size of this process, from /proc (0 where unavailable).
pub fn peak_rss_bytes() -> u64 {
    let Ok(s) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    s.lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
        .map_or(0, |kb| kb * 1024)
}

pub fn to_json(c: &Counts, t: &Times, frames: usize, threads: usize) -> String {
    let mut s = String::from("{\n");
    let _ = writeln!(
        s,
        "  \"time_s\": {{\"parse\": {:.6}, \"geometry\": {:.6}, \"shading\": {:.6}, \"sampling\": {:.6}, \"filter\": {:.6}, \"output\": {:.6}, \"total\": {:.6}}},",
        t.parse, t.geometry, t.shading, t.sampling, t.filter, t.output, t.total
    );
    let counters = [
        ("primitives", c.primitives),
        ("splits", c.splits),
        ("eye_splits", c.eye_splits),
        ("eye_split_discards", c.eye_split_discards),
        ("budget_skipped", c.budget_skipped),
        ("split_limit_discards", c.split_limit_discards),
        ("detail_clamps", c.detail_clamps),
        ("occlusion_culled", c.occlusion_culled),
        ("occluded_micropolygons", c.occluded_micropolygons),
        ("frustum_culled", c.frustum_culled),
        ("grids", c.grids),
        ("grids_released", c.grids_released),
        ("grids_rediced", c.grids_rediced),
        ("micropolygons", c.micropolygons),
        ("shaded_points", c.shaded_points),
        ("sample_tests", c.sample_tests),
        ("sample_hits", c.sample_hits),
        ("moving_grids", c.moving_grids),
        ("motion_keys", c.motion_keys),
        ("motion_subkeys", c.motion_subkeys),
        ("moving_frame_indices", c.moving_frame_indices),
        ("moving_frame_micropolygons", c.moving_frame_micropolygons),
        ("grid_bytes", c.grid_bytes),
    ];
    for (k, v) in counters {
        let _ = writeln!(s, "  \"{k}\": {v},");
    }
    let eff = if c.sample_tests > 0 {
        c.sample_hits as f64 / c.sample_tests as f64
    } else {
        0.0
    };
    let _ = writeln!(s, "  \"sample_efficiency\": {eff:.6},");
    let _ = writeln!(
        s,
        "  \"procedurals\": {{\"created\": {}, \"expanded\": {}, \"freed\": {}, \"never_expanded\": {}, \"regenerated\": {}}},",
        c.procs_created,
        c.procs_expanded,
        c.procs_freed,
        c.procs_never_expanded,
        c.procs_regenerated
    );
    let _ = writeln!(s, "  \"frames\": {frames},");
    let _ = writeln!(s, "  \"threads\": {threads},");
    let _ = writeln!(s, "  \"peak_rss_bytes\": {}", peak_rss_bytes());
    s.push_str("}\n");
    s
}
