//! What the farm tests share: a scene that exercises the filter's reach, motion and
//! transparency, running `streak`, and comparing EXR files.

use std::path::Path;
use std::process::Output;

use streak::internals::output::exr::{Planes, read_planes};

/// A moving sphere, a transparent curved patch and a backdrop at 72x54, with `{filter}`
/// and `{extra}` (options before the world) to fill in.
pub const SCENE: &str = "Format 72 54 1\nProjection \"perspective\" \"fov\" [45]\nPixelSamples 3 3\n\
{filter}\nShutter 0 1\n{extra}\nWorldBegin\n\
LightSource \"distantlight\" 1 \"from\" [0 0 0] \"to\" [1 -1 2]\nSurface \"plastic\"\n\
AttributeBegin\nTranslate -0.6 0.2 4\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.5 0.1 0\nMotionEnd\n\
Sphere 0.6 -0.6 0.6 360\nAttributeEnd\n\
AttributeBegin\nOpacity 0.5 0.5 0.5\nColor 1 0.2 0.1\nTranslate 0.4 -0.2 3.5\nRotate 40 1 1 0\n\
Patch \"bicubic\" \"P\" [-1 -1 0 -0.3 -1 0.4 0.3 -1 -0.4 1 -1 0  -1 -0.3 0 -0.3 -0.3 0.4 0.3 -0.3 -0.4 1 -0.3 0  \
-1 0.3 0 -0.3 0.3 0.4 0.3 0.3 -0.4 1 0.3 0  -1 1 0 -0.3 1 0.4 0.3 1 -0.4 1 1 0]\nAttributeEnd\n\
AttributeBegin\nTranslate 0 0 6\nPolygon \"P\" [-3 -3 0 3 -3 0 3 3 0 -3 3 0]\nAttributeEnd\n\
WorldEnd\n";

/// The scene with a filter and extra options.
pub fn scene(filter: &str, extra: &str) -> String {
    SCENE.replace("{filter}", filter).replace("{extra}", extra)
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Runs `streak` in `dir` and asserts it succeeded.
pub fn run_ok(args: &[&str], dir: &Path) -> Output {
    let o = crate::common::streak(args, dir);
    assert!(o.status.success(), "streak {args:?}: {}", text(&o));
    o
}

/// Runs `streak` in `dir`, asserts it failed with status 1 and wrote every one of `says`
/// on standard error, and returns that text.
pub fn run_fails(args: &[&str], dir: &Path, says: &[&str]) -> String {
    let o = crate::common::streak(args, dir);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "streak {args:?}: {}", text(&o));
    for s in says {
        assert!(
            err.contains(s),
            "streak {args:?} should say `{s}`, said:\n{err}"
        );
    }
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Asserts two files are the same byte for byte; if they are not, names the first pixel
/// whose values differ (or the header, if every pixel is the same).
pub fn assert_same_file(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    if x == y {
        return;
    }
    let (pa, pb) = (read_planes(a).unwrap(), read_planes(b).unwrap());
    let at = first_difference(&pa, &pb);
    panic!(
        "`{}` and `{}` differ ({} against {} bytes): {at}",
        a.display(),
        b.display(),
        x.len(),
        y.len()
    );
}

fn first_difference(a: &Planes, b: &Planes) -> String {
    if (a.display, a.window) != (b.display, b.window) {
        return format!(
            "windows {:?} {:?} against {:?} {:?}",
            a.display, a.window, b.display, b.window
        );
    }
    let w = a.width();
    for ((na, va), (_, vb)) in a.channels.iter().zip(&b.channels) {
        if let Some(i) = va
            .iter()
            .zip(vb)
            .position(|(p, q)| p.to_bits() != q.to_bits())
        {
            return format!(
                "channel {na} at pixel ({}, {}): {} against {}",
                a.window.0 as usize + i % w,
                a.window.2 as usize + i / w,
                va[i],
                vb[i]
            );
        }
    }
    format!(
        "same pixels; the headers differ ({:?} against {:?})",
        a.provenance, b.provenance
    )
}

/// RenderMan's rounding of an NDC crop edge to a pixel index: ceil(f n).
pub fn crop_edge(f: f64, n: u32) -> u32 {
    (f * n as f64).ceil() as u32
}
