//! Laziness and memory: deferred archives are read only when a bucket reaches them, grids
//! are diced and shaded once, and bucketed rendering keeps peak memory down.

use crate::common::*;

fn scene_with_archive(archive: &str, wall: bool, bound_offset: f64) -> String {
    let wall = if wall {
        "AttributeBegin\nPolygon \"P\" [-10 -10 4  10 -10 4  10 10 4  -10 10 4]\nAttributeEnd\n"
    } else {
        ""
    };
    format!(
        "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 2 2\nPixelFilter \"box\" 1 1\nWorldBegin\nSurface \"constant\"\n{wall}\
         AttributeBegin\nTranslate {bound_offset} 0 8\nProcedural \"DelayedReadArchive\" [\"{archive}\"] [-1 1 -1 1 -1 1]\nAttributeEnd\nWorldEnd\n"
    )
}

fn archive_path(dir: &std::path::Path) -> String {
    let p = dir.join("child.rib");
    std::fs::write(&p, "Sphere 1 -1 1 360\n").unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_visible_archive_is_read_and_rendered() {
    let dir = tempfile::tempdir().unwrap();
    let f = render_ok(
        &scene_with_archive(&archive_path(dir.path()), false, 0.0),
        2,
    );
    let c = &f.result.counts;
    assert_eq!(
        (
            c.procs_created,
            c.procs_expanded,
            c.procs_never_expanded,
            c.procs_freed
        ),
        (1, 1, 0, 1)
    );
    let reference = raycast_sphere(64, 48, 40.0, [0.0, 0.0, 8.0], 1.0, 4);
    let got: f64 = alpha(&f).iter().map(|&a| a as f64).sum();
    let want: f64 = reference.iter().sum();
    assert!((got - want).abs() / want < 0.03, "{got} vs {want}");
}

#[test]
fn an_archive_behind_a_wall_is_never_read() {
    // The archive does not exist: reading it would be an error.
    let f = render_ok(
        &scene_with_archive("/nonexistent/never-read.rib", true, 0.0),
        2,
    );
    let c = &f.result.counts;
    assert_eq!(
        (
            c.procs_created,
            c.procs_expanded,
            c.procs_never_expanded,
            c.procs_freed
        ),
        (1, 0, 1, 1)
    );
    assert!(c.occlusion_culled >= 1);
    assert!(alpha(&f).iter().all(|&a| a == 1.0));
}

#[test]
fn an_off_screen_archive_is_never_read() {
    let f = render_ok(
        &scene_with_archive("/nonexistent/never-read.rib", false, 50.0),
        2,
    );
    let c = &f.result.counts;
    assert_eq!(
        (c.procs_created, c.procs_expanded, c.procs_never_expanded),
        (1, 0, 1)
    );
}

#[test]
fn grids_are_diced_and_shaded_once_whatever_the_thread_count() {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/tests/core/mixed.rib"
    ))
    .unwrap();
    // Tiny buckets: most grids are shared by several buckets.
    let src = src.replace("[16 16]", "[4 4]");
    let one = render_ok(&src, 1).result.counts;
    for threads in [2, 4] {
        let many = render_ok(&src, threads).result.counts;
        assert_eq!(
            (many.grids, many.shaded_points, many.micropolygons),
            (one.grids, one.shaded_points, one.micropolygons)
        );
        assert_eq!(many.grids, many.grids_released);
    }
}

/// Under a grid-memory limit too small for any grid, every grid that buckets share is let
/// go once the bucket that made it has sampled it, and diced again by the next one: the
/// image is the one rendered holding every grid, on any thread count, and the frame's
/// counts of grids are unchanged.
#[test]
fn grids_shed_for_memory_are_diced_again_to_the_same_image() {
    for scene in ["scenes/tests/core/mixed.rib", "scenes/motion-arcs.rib"] {
        let src = std::fs::read_to_string(format!("{}/{scene}", env!("CARGO_MANIFEST_DIR")))
            .unwrap()
            .replace("PixelSamples 6 6", "PixelSamples 3 3");
        // Tiny buckets, so that most grids span several.
        let with = |limit: &str| {
            src.replace(
                "WorldBegin",
                &format!(
                    "Option \"limits\" \"bucketsize\" [4 4] \"gridmemory\" [{limit}]\nWorldBegin"
                ),
            )
        };
        let held = render_ok(&with("0"), 1);
        let h = &held.result.counts;
        assert_eq!(
            h.grids_rediced, 0,
            "{scene}: nothing is shed without a limit"
        );
        for threads in [1, 3] {
            let shed = render_ok(&with("1"), threads);
            let c = &shed.result.counts;
            assert!(c.grids_rediced > 0, "{scene}: a 1 KB limit sheds grids");
            assert!(
                held.result.image == shed.result.image,
                "{scene}: shedding grids on {threads} threads changes the image"
            );
            assert_eq!(
                (c.grids, c.micropolygons, c.shaded_points),
                (h.grids, h.micropolygons, h.shaded_points),
                "{scene}"
            );
            assert_eq!(c.grids + c.grids_rediced, c.grids_released, "{scene}");
        }
    }
}

#[test]
fn a_negative_grid_memory_limit_is_an_error() {
    let src = "Option \"limits\" \"gridmemory\" [-1]\nWorldBegin\nWorldEnd\n";
    let (_, d) = streak::session::render_rib(src.as_bytes(), "test.rib", 1);
    let e = errors(&d);
    assert!(
        e.len() == 1 && e[0].contains("test.rib:1") && e[0].contains("gridmemory"),
        "{e:?}"
    );
}

/// Peak RSS of a CLI render (from the stats JSON).
fn peak_rss(rib: &str, dir: &std::path::Path) -> u64 {
    let scene = dir.join("big.rib");
    std::fs::write(&scene, rib).unwrap();
    let json = dir.join("s.json");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_streak"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "--threads",
            "2",
            "-o",
            dir.join("o.exr").to_str().unwrap(),
            "--stats-json",
            json.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = std::fs::read_to_string(json).unwrap();
    let v = s.split("\"peak_rss_bytes\": ").nth(1).unwrap();
    v.trim().trim_end_matches('}').trim().parse().unwrap()
}

#[test]
fn buckets_keep_peak_memory_below_one_bucket_covering_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let mut rib = String::from(
        "Format 800 800 1\nProjection \"perspective\" \"fov\" [40]\nPixelSamples 4 4\nOption \"limits\" \"bucketsize\" [BUCKET]\nTranslate 0 0 12\nWorldBegin\nSurface \"matte\"\nLightSource \"distantlight\" 1\n",
    );
    for i in 0..30 {
        for j in 0..30 {
            rib.push_str(&format!(
                "AttributeBegin\nTranslate {} {} 0\nSphere 0.13 -0.13 0.13 360\nAttributeEnd\n",
                -4.35 + i as f64 * 0.3,
                -4.35 + j as f64 * 0.3
            ));
        }
    }
    rib.push_str("WorldEnd\n");
    let small = peak_rss(&rib.replace("BUCKET", "16 16"), dir.path());
    let whole = peak_rss(&rib.replace("BUCKET", "800 800"), dir.path());
    eprintln!("peak RSS: 16x16 buckets {small} bytes, one 800x800 bucket {whole} bytes");
    assert!(small * 2 < whole, "bucketed {small} vs whole-image {whole}");
}

/// A band of small spheres along a bucket row boundary, a picture of a crowd's horizon:
/// each sphere's pieces that straddle the boundary are needed by the buckets on both
/// sides, and are held until the lower one is done. Walked row by row, that holds every
/// piece along the boundary, the image wide (about 150 MB here); walked column by column,
/// which the renderer picks from how its roots straddle, only a column's worth (35 MB).
#[test]
fn a_band_along_a_bucket_row_boundary_is_not_held_whole() {
    let dir = tempfile::tempdir().unwrap();
    let w = 4096;
    let mut rib = format!(
        "Format {w} 64 1\nProjection \"orthographic\"\nScreenWindow {} {} -32 32\nPixelSamples 2 2\nShadingRate 0.02\nOption \"limits\" \"bucketsize\" [16 16]\nTranslate 0 0 10\nWorldBegin\nSurface \"matte\"\nLightSource \"distantlight\" 1\n",
        -w / 2,
        w / 2
    );
    // Raster row 32, a bucket row boundary, is y = 0 here: each sphere straddles it.
    let mut x = -(w as f64) / 2.0 + 2.0;
    while x < w as f64 / 2.0 - 2.0 {
        rib.push_str(&format!(
            "AttributeBegin\nTranslate {x:.2} 0 0\nSphere 1.4 -1.4 1.4 360\nAttributeEnd\n"
        ));
        x += 3.0;
    }
    rib.push_str("WorldEnd\n");
    let peak = peak_rss(&rib, dir.path());
    assert!(
        peak < 80_000_000,
        "peak RSS {} MB: the pieces along the row boundary were held all at once",
        peak / 1_000_000
    );
}
