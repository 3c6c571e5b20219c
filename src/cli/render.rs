//! `streak render`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::output::{self, Channels, Encoding, Format, Provenance};
use crate::reyes::aov::{AovSet, Mode};
use crate::reyes::{Counts, RenderConfig, render};
use crate::ri::{Context, Options, Scene};
use crate::rib::{Diagnostics, Loc};

use super::frames::{self, Frames};
use super::stats_json::{Times, to_json};
use super::tiles::{self, Tile};

#[derive(Args)]
pub struct RenderArgs {
    /// RIB files, one stream (`-` for standard input).
    #[arg(required = true)]
    files: Vec<String>,
    /// Replaces the first Display's file name; `#` becomes the frame number.
    #[arg(short = 'o', value_name = "FILE")]
    output: Option<String>,
    /// Worker threads (default: all cores). The image is the same for every count.
    #[arg(long)]
    threads: Option<usize>,
    /// Draw a progress bar on the terminal.
    #[arg(long)]
    progress: bool,
    /// Warn about each procedural child outside its parent's bound (as `check-bounds`
    /// does, but only for the procedurals the render expands).
    #[arg(long)]
    check_bounds: bool,
    /// Refuse RunProgram and DynamicLoad procedurals (for RIB from untrusted sources).
    #[arg(long)]
    pub no_exec: bool,
    /// Write frame statistics as JSON.
    #[arg(long, value_name = "FILE")]
    stats_json: Option<PathBuf>,
    /// Render only this window of each frame, in NDC as CropWindow takes it (the stream's
    /// CropWindow is replaced). An EXR keeps the whole frame as its display window.
    #[arg(long, num_args = 4, value_names = ["X0", "X1", "Y0", "Y1"], allow_hyphen_values = true)]
    crop: Option<Vec<String>>,
    /// Render tile I of N into an EXR (tiles numbered from 0, row by row from the top
    /// left, in a grid docs/farm.md describes; or I/CxR for C columns and R rows).
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
    tile: Option<String>,
    /// Render only these frames, by frame number: A-B[,C…]. The others are read past.
    #[arg(long, value_name = "A-B[,C…]", allow_hyphen_values = true)]
    frames: Option<String>,
}

/// The window `--crop` or `--tile` chose.
#[derive(Clone, Copy)]
enum Window {
    Crop([f64; 4]),
    Tile(Tile),
}

impl Window {
    fn ndc(self) -> [f64; 4] {
        match self {
            Window::Crop(c) => c,
            Window::Tile(t) => t.ndc(),
        }
    }

    /// How the user asked for it, for messages.
    fn describe(self) -> String {
        match self {
            Window::Crop(c) => format!("--crop {} {} {} {}", c[0], c[1], c[2], c[3]),
            Window::Tile(t) => {
                let (c, r) = t.place();
                format!(
                    "--tile {}/{}x{} (column {c}, row {r})",
                    t.index, t.grid.cols, t.grid.rows
                )
            }
        }
    }
}

/// The window and frames asked for, checked before any input is read.
fn parse_choices(args: &RenderArgs) -> Result<(Option<Window>, Option<Frames>), String> {
    let window = match (&args.crop, &args.tile) {
        (Some(_), Some(_)) => {
            return Err("--crop and --tile both choose the window to render; give one".into());
        }
        (Some(c), None) => Some(Window::Crop(tiles::parse_crop(c)?)),
        (None, Some(t)) => Some(Window::Tile(Tile::parse(t)?)),
        (None, None) => None,
    };
    let frames = args.frames.as_deref().map(Frames::parse).transpose()?;
    Ok((window, frames))
}

/// Where one Display of a frame goes.
struct Target {
    /// Its place among the frame's displays (0 is the first).
    display: usize,
    path: PathBuf,
    format: Format,
    channels: Channels,
    /// The arbitrary output variable it writes instead of channels: its first scalar in
    /// a pixel's run (`Image::aov`) and its scalar count.
    aov: Option<(usize, usize)>,
    /// Where messages point: the Display request, or `-o` when it replaced the name.
    here: String,
}

struct State<'a> {
    args: &'a RenderArgs,
    window: Option<Window>,
    /// Inputs that can be read only once, held for the digest (`cli::Held`).
    held: &'a super::Held,
    /// The RIB stream's digest, recorded in every EXR (`output::provenance`): taken when
    /// the first EXR is written, so that a render writing none never reads its input twice.
    digest: std::cell::OnceCell<String>,
    /// The numbers of the frames the stream delivered (with `--frames`, those chosen).
    delivered: Vec<i32>,
    threads: usize,
    counts: Counts,
    times: Times,
    frames: usize,
    failed: bool,
    warned_framebuffer: bool,
    /// Every file written so far, with the frame that wrote it: a later frame that would
    /// write the same file (exports often number every frame 1) writes beside it instead.
    written: HashMap<PathBuf, i32>,
    /// `-o` has no `#` and the first frame is written: later frames are skipped.
    only_first: bool,
}

fn frame_name(template: &str, frame: i32) -> String {
    template.replace('#', &frame.to_string())
}

/// `dir/name.ext` as `dir/name_N.ext`, for the Nth frame of the stream whose file name an
/// earlier frame already took.
fn beside_name(path: &Path, ordinal: usize) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let name = match path.extension() {
        Some(ext) => format!("{stem}_{ordinal}.{}", ext.to_string_lossy()),
        None => format!("{stem}_{ordinal}"),
    };
    path.with_file_name(name)
}

impl State<'_> {
    fn frame(&mut self, scene: Scene, diags: &mut Diagnostics) {
        super::print_diagnostics(&diags.drain());
        self.delivered.push(scene.frame);
        if self.frames > 0
            && let Some(out) = &self.args.output
            && !out.contains('#')
        {
            // One file cannot hold several frames. Rendering frames that cannot be written
            // would only cost time, so the first frame is the render, as documented.
            if !self.only_first {
                eprintln!(
                    "streak: warning: -o `{out}` has no `#` for the frame number, so only the first frame is written; frame {} and those after it are skipped",
                    scene.frame
                );
                self.only_first = true;
            }
            return;
        }
        let o = scene.options.clone();
        if !self.window_has_pixels(&o, scene.frame) {
            return;
        }
        let (aovs, modes) = crate::reyes::aov::resolve(&o, &scene.prims);
        let targets = self.targets(&o, scene.frame, (&aovs, &modes));
        if let Some(Window::Tile(_)) = self.window
            && let Some(t) = targets.iter().find(|t| t.format != Format::Exr)
        {
            eprintln!(
                "{}: error: --tile writes OpenEXR, whose data window places the tile in the \
                 frame, but `{}` would be {}; name the output .exr (frame {} not rendered)",
                t.here,
                t.path.display(),
                match t.format {
                    Format::Png => "a PNG",
                    _ => "a TIFF",
                },
                scene.frame
            );
            self.failed = true;
            return;
        }
        let bar = self.args.progress.then(|| {
            let pb = ProgressBar::new(0);
            pb.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} buckets {elapsed}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            pb
        });
        let progress = |done: usize, total: usize| {
            if let Some(pb) = &bar {
                pb.set_length(total as u64);
                pb.set_position(done as u64);
            }
        };
        let cfg = RenderConfig {
            threads: self.threads,
            progress: Some(&progress),
            check_bounds: self.args.check_bounds,
            // Nothing the command line writes reads them.
            record_expansions: false,
        };
        let frame_no = scene.frame;
        let r = render(scene, &cfg);
        if let Some(pb) = bar {
            pb.finish_and_clear();
        }
        super::print_diagnostics(&r.diagnostics);
        if r.errors > 0 {
            self.failed = true;
        }
        let c = &r.counts;
        let total_ns = c.bucket_ns.max(1) as f64;
        let share = |ns: u64| r.sampling_s * (ns as f64 / total_ns).min(1.0);
        let (geo, shade) = (share(c.geometry_ns), share(c.shading_ns));
        self.times.geometry += geo;
        self.times.shading += shade;
        self.times.sampling += (r.sampling_s - geo - shade).max(0.0);
        self.times.filter += r.filter_s;
        let t = Instant::now();
        self.write_displays(&o, frame_no, &r.image, targets);
        self.times.output += t.elapsed().as_secs_f64();
        if o.statistics > 0 {
            eprintln!(
                "streak: frame {}: {} grids, {} micropolygons, {} sample tests, {} hits ({:.1}%), {:.3}s",
                frame_no,
                c.grids,
                c.micropolygons,
                c.sample_tests,
                c.sample_hits,
                100.0 * c.sample_hits as f64 / c.sample_tests.max(1) as f64,
                r.sampling_s + r.filter_s
            );
        }
        self.counts.add(&r.counts);
        self.frames += 1;
    }

    /// Whether the window `--crop` or `--tile` chose holds a pixel of this frame; says why
    /// not when it does not.
    fn window_has_pixels(&mut self, o: &Options, frame_no: i32) -> bool {
        let Some(w) = self.window else {
            return true;
        };
        let (x0, x1, y0, y1) = o.crop_pixels();
        if x0 < x1 && y0 < y1 {
            return true;
        }
        let hint = match w {
            Window::Tile(_) => "; use fewer tiles",
            Window::Crop(_) => "; widen the window",
        };
        eprintln!(
            "streak: error: {} holds no pixel of frame {frame_no}'s {}x{} image (pixels are \
             rounded as CropWindow rounds them){hint}",
            w.describe(),
            o.xres,
            o.yres
        );
        self.failed = true;
        false
    }

    /// Where each Display of the frame goes; a Display of an unknown mode is reported and
    /// left out.
    fn targets(
        &mut self,
        o: &Options,
        frame_no: i32,
        (aovs, modes): (&AovSet, &[Mode]),
    ) -> Vec<Target> {
        let mut displays = o.displays.clone();
        if displays.is_empty() {
            displays.push(crate::ri::Display {
                name: "ri.tif".into(),
                driver: "file".into(),
                mode: "rgba".into(),
                params: Default::default(),
                loc: None,
                declared: None,
            });
        }
        let mut targets = Vec::new();
        for (i, d) in displays.iter().enumerate() {
            let mut name = d.name.clone();
            let mut driver = d.driver.clone();
            // Messages name the Display request, or -o when it replaced the name.
            let mut here = d
                .loc
                .as_ref()
                .map_or_else(|| "streak".to_string(), |l| l.to_string());
            if i == 0
                && let Some(out) = &self.args.output
            {
                here = format!("-o `{out}`");
                name = frame_name(out, frame_no);
                // A known extension on -o says what the user wants, whatever the
                // RIB's driver was.
                let ext = Path::new(&name)
                    .extension()
                    .and_then(|e| e.to_str())
                    .unwrap_or("")
                    .to_ascii_lowercase();
                if driver == "framebuffer" || matches!(ext.as_str(), "exr" | "png" | "tif" | "tiff")
                {
                    driver = "file".into();
                }
            }
            if driver == "framebuffer" {
                name = Path::new(&name)
                    .with_extension("png")
                    .to_string_lossy()
                    .into_owned();
                if !self.warned_framebuffer {
                    eprintln!("streak: note: no framebuffer window here; writing `{name}` instead");
                    self.warned_framebuffer = true;
                }
                driver = "png".into();
            }
            let mut path = PathBuf::from(&name);
            if let Some(&earlier) = self.written.get(&path) {
                let beside = beside_name(&path, self.frames + 1);
                eprintln!(
                    "{here}: warning: frame {frame_no} would overwrite `{}`, written by frame {earlier} (a repeated frame number or file name); writing `{}` instead",
                    path.display(),
                    beside.display()
                );
                path = beside;
            }
            let format = output::format_for(&driver, &path);
            let (channels, aov) = match modes.get(i) {
                Some(Mode::Aov(k)) => {
                    let a = &aovs.list[*k];
                    if format != Format::Exr {
                        eprintln!(
                            "{here}: error: Display \"{name}\": the arbitrary output \"{}\" is \
                             written as floats, to OpenEXR only; name the file .exr or the \
                             driver \"exr\"",
                            a.name
                        );
                        self.failed = true;
                        continue;
                    }
                    let none = Channels {
                        rgb: false,
                        a: false,
                        z: false,
                    };
                    (none, Some((a.at, a.comps)))
                }
                Some(Mode::Refused(why)) => {
                    eprintln!(
                        "{here}: error: Display \"{name}\": unknown mode \"{}\"{why}",
                        d.mode
                    );
                    self.failed = true;
                    continue;
                }
                _ => match Channels::parse(&d.mode) {
                    Some(c) => (c, None),
                    None => {
                        eprintln!(
                            "{here}: error: Display \"{name}\": unknown mode \"{}\" (Streak has {})",
                            d.mode,
                            Channels::names().collect::<Vec<_>>().join(", ")
                        );
                        self.failed = true;
                        continue;
                    }
                },
            };
            targets.push(Target {
                display: i,
                path,
                format,
                channels,
                aov,
                here,
            });
        }
        targets
    }

    fn write_displays(
        &mut self,
        o: &Options,
        frame_no: i32,
        img: &crate::film::Image,
        targets: Vec<Target>,
    ) {
        for t in targets {
            let q = o.quantize.map_or([0.0; 4], |q| {
                [q.one as f32, q.min as f32, q.max as f32, q.dither as f32]
            });
            let q = if q[0] == 0.0 && t.format != Format::Exr {
                [255.0, 0.0, 255.0, 0.5]
            } else {
                q
            };
            let enc = Encoding {
                gain: o.exposure.0 as f32,
                gamma: o.exposure.1 as f32,
                quantize: q,
                frame: frame_no as i64,
            };
            // PNG and TIFF record no provenance.
            let digest = match t.format {
                Format::Exr => self
                    .digest
                    .get_or_init(|| super::digest_inputs(&self.args.files, self.held))
                    .clone(),
                _ => String::new(),
            };
            let provenance = Provenance {
                digest,
                settings: Provenance::settings_for(frame_no, t.display, self.args.no_exec),
            };
            let window = o.crop_pixels();
            let written = match t.aov {
                Some(aov) => output::write_aov(img, &t.path, aov, window, &provenance),
                None => output::write(
                    img,
                    &t.path,
                    t.format,
                    t.channels,
                    &enc,
                    window,
                    &provenance,
                ),
            };
            match written {
                Ok(()) => {
                    self.written.insert(t.path, frame_no);
                }
                Err(e) => {
                    eprintln!("{}: error: Display: {e}", t.here);
                    self.failed = true;
                }
            }
        }
    }
}

pub fn run(args: RenderArgs) -> bool {
    let t0 = Instant::now();
    let (window, frames) = match parse_choices(&args) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("streak: error: {e}");
            return false;
        }
    };
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let mut diags = Diagnostics::new();
    // Every EXR records the digest of the whole stream, taken when the first is written
    // (`State::digest`): files are then read through again for it; standard input and
    // pipes, which can be read only once, are held from the start.
    let held = match super::Held::once_only(&args.files) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("{e}");
            return false;
        }
    };
    let mut state = State {
        args: &args,
        window,
        held: &held,
        digest: std::cell::OnceCell::new(),
        delivered: Vec::new(),
        threads,
        counts: Counts::default(),
        times: Times::default(),
        frames: 0,
        failed: false,
        warned_framebuffer: false,
        written: HashMap::new(),
        only_first: false,
    };
    {
        let mut ctx = Context::new(Box::new(|scene, d| state.frame(scene, d)));
        ctx.set_no_exec(args.no_exec);
        ctx.set_arrival_cull(crate::reyes::view::arrival_cull);
        ctx.set_crop(window.map(Window::ndc));
        if let Some(f) = &frames {
            ctx.select_frames(Box::new(|n| f.contains(n)));
        }
        let mut end = Loc::new("<stdin>".into(), 0, 0);
        super::for_each_input(&args.files, &held, &mut diags, |input, label, d| {
            ctx.set_base_dir(Path::new(label).parent().map(Path::to_path_buf));
            end = crate::rib::parse_stream(input, label, &mut ctx, d).last;
        });
        ctx.finish(&end, &mut diags);
    }
    super::print_diagnostics(&diags.drain());
    if let Some(f) = &frames {
        let missing = f.missing(&state.delivered);
        if !missing.is_empty() && !diags.aborted {
            eprintln!(
                "streak: error: --frames `{}`: the stream has no frame {}",
                f.text(),
                frames::describe(&missing)
            );
            state.failed = true;
        }
    }
    let mut times = state.times;
    times.total = t0.elapsed().as_secs_f64();
    times.parse = (times.total
        - times.geometry
        - times.shading
        - times.sampling
        - times.filter
        - times.output)
        .max(0.0);
    if let Some(path) = &args.stats_json {
        let json = to_json(&state.counts, &times, state.frames, threads);
        if let Err(e) = std::fs::write(path, json) {
            eprintln!("streak: error: cannot write `{}`: {e}", path.display());
            return false;
        }
    }
    !(diags.has_errors() || state.failed)
}
