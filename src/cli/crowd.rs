//! `streak crowd`: writes the walking crowd (`crate::crowd`) as DelayedReadArchive files,
//! with the same crowd's RunProgram and DynamicLoad top-level scenes beside them.

use std::path::PathBuf;

use crate::crowd::layout::CrowdSpec;
use clap::Args;

#[derive(Args)]
pub struct CrowdArgs {
    /// How many characters.
    #[arg(long, default_value_t = 200)]
    characters: usize,
    /// Seed of the layout (positions, headings, colours, walk phases).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Characters stand in a square from -X to X (metres) along x and z.
    #[arg(long, default_value_t = 12.0)]
    spread: f64,
    /// Frame number: where the walk and the camera are.
    #[arg(long, default_value_t = 1.0)]
    frame: f32,
    /// Folder to write into (created if missing).
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 640)]
    width: u32,
    #[arg(long, default_value_t = 360)]
    height: u32,
    /// PixelSamples in each direction.
    #[arg(long, default_value_t = 4)]
    pixel_samples: u32,
    /// ShadingRate (pixels per micropolygon).
    #[arg(long, default_value_t = 1.0)]
    shading_rate: f32,
    /// How far the camera stands back from the crowd's middle, in metres (default: far
    /// enough to see the whole crowd, 1.7 times the spread plus 6).
    #[arg(long)]
    camera_distance: Option<f64>,
    /// Program string of the RunProgram helper in crowd-runprogram.rib.
    #[arg(long, default_value = "streak-figures")]
    helper: String,
    /// Folder crowd-dynamicload.rib looks in for libstreak_crowd.so (default: the folder
    /// of this streak binary, where cargo builds the plugin).
    #[arg(long)]
    plugin_dir: Option<String>,
    /// Write character bounds that leave out the shutter's last key segment (a deliberate
    /// mistake, for testing `streak check-bounds`).
    #[arg(long)]
    wrong_bound: bool,
}

/// Checks the arguments, then writes the files; errors go to standard error.
pub fn run(a: CrowdArgs) -> bool {
    match write(a) {
        Ok(n) => {
            println!("crowd: wrote {n} files");
            true
        }
        Err(e) => {
            eprintln!("streak crowd: error: {e}");
            false
        }
    }
}

fn write(a: CrowdArgs) -> Result<usize, String> {
    if !(a.spread.is_finite() && a.spread >= 0.0) {
        return Err(format!(
            "--spread must be a finite distance, not {}",
            a.spread
        ));
    }
    if !a.frame.is_finite() {
        return Err(format!("--frame must be finite, not {}", a.frame));
    }
    if let Some(d) = a.camera_distance
        && !d.is_finite()
    {
        return Err(format!("--camera-distance must be finite, not {d}"));
    }
    if a.width == 0 || a.height == 0 {
        return Err("--width and --height must be at least 1".into());
    }
    if a.pixel_samples == 0 {
        return Err("--pixel-samples must be at least 1".into());
    }
    if !(a.shading_rate.is_finite() && a.shading_rate > 0.0) {
        return Err(format!(
            "--shading-rate must be above 0, not {}",
            a.shading_rate
        ));
    }
    let plugin_dir = match a.plugin_dir {
        Some(d) => d,
        None => std::env::current_exe()
            .ok()
            .and_then(|p| p.parent().map(|d| d.display().to_string()))
            .ok_or("cannot tell where this binary is; give --plugin-dir")?,
    };
    std::fs::create_dir_all(&a.out)
        .map_err(|e| format!("cannot create `{}`: {e}", a.out.display()))?;
    let spec = CrowdSpec {
        characters: a.characters,
        seed: a.seed,
        spread: a.spread,
        frame: a.frame,
        width: a.width,
        height: a.height,
        pixel_samples: a.pixel_samples,
        shading_rate: a.shading_rate,
        camera_distance: a.camera_distance,
        wrong_bound: a.wrong_bound,
    };
    crate::crowd::rib::write_crowd(&a.out, &spec, &a.helper, &plugin_dir).map(|n| n.len())
}
