//! The external scenes that use only supported features render: no error, finite pixels,
//! and something on screen. Scenes that need a plugin or a helper program are covered by
//! the front-end tests instead, and the binary RIB ones by `tests/rib_binary.rs`.

use std::path::Path;

/// Paths under `../shared/scenes-external`.
const RENDERABLE: &[&str] = &[
    "aqsis/examples/features/archives/bike.rib",
    "aqsis/testing/regression/RIBs/ObjectInstance/NuPatch.rib",
    "aqsis/testing/regression/RIBs/Polygons/genpoly_test.rib",
    "aqsis/testing/regression/RIBs/Primitives/quads_test.rib",
    "aqsis/testing/regression/RIBs/DepthOfField/dofmb.rib",
    "aqsis/testing/regression/RIBs/MotionBlur/mblur.rib",
    "aqsis/testing/regression/RIBs/MotionBlur/mblur2a.rib",
    "aqsis/testing/regression/RIBs/Procedurals/delayedproc.rib",
    "aqsis/testing/regression/RIBs/RIBProcessing/readarchive.rib",
    "aqsis/testing/regression/RIBs/RIBProcessing/ascii_gzip.rib",
    "aqsis/examples/features/motionblur/camera.rib",
    "aqsis/examples/features/objectinstance/singlepolygon.rib",
    "aqsis/prototypes/newcore/scenes/simpledeformation.rib",
    "aqsis/prototypes/newcore/scenes/mb_noise_test.rib",
    "ricpp/ribsamples/quadsmp.rib",
    "ricpp/ribsamples/hermite.rib",
    "ricpp/ricpp2/RibSamples/testascii.rib",
];

pub fn supported_external_scenes_render(shared: &Path) {
    for rel in RENDERABLE {
        let path = shared.join("scenes-external").join(rel);
        let bytes = streak::internals::rib::source::read_rib(&path).unwrap();
        let (frames, d) = streak::session::render_rib(&bytes, &path.to_string_lossy(), 2);
        let errors = crate::common::errors(&d);
        assert!(errors.is_empty(), "{rel}: {errors:?}");
        assert!(!frames.is_empty(), "{rel}: no frame");
        for f in &frames {
            crate::common::assert_finite(f);
            let covered = crate::common::alpha(f).iter().filter(|&&a| a > 0.0).count();
            assert!(covered > 0, "{rel}: nothing on screen");
        }
    }
}

/// The bike: 5216 bicubic Bezier patches from a gzipped archive, every one of which reaches
/// the renderer, with a coverage that does not depend on the dicing rate.
pub fn bike_patches_render_in_full(shared: &Path) {
    let path = shared.join("scenes-external/aqsis/examples/features/archives/bike.rib");
    let bytes = streak::internals::rib::source::read_rib(&path).unwrap();
    let (frames, d) = streak::session::render_rib(&bytes, &path.to_string_lossy(), 2);
    assert_eq!(d.errors, 0);
    let f = &frames[0];
    assert_eq!(
        f.result.counts.primitives, 5216,
        "every patch reaches the renderer"
    );
    // Coverage is a property of the model, not of how it was diced: two shading rates
    // agree to within the chord error.
    let coverage = |f: &streak::session::RenderedFrame| -> f64 {
        crate::common::alpha(f).iter().map(|&a| a as f64).sum()
    };
    let src = String::from_utf8_lossy(&bytes).replace("WorldBegin", "ShadingRate 4\nWorldBegin");
    let (coarse, _) = streak::session::render_rib(src.as_bytes(), &path.to_string_lossy(), 2);
    let (a, b) = (coverage(f), coverage(&coarse[0]));
    // Without the crack guard the two differ by 0.8%; with it, 0.12%.
    assert!(
        (a - b).abs() / a < 0.004,
        "coverage {a} at rate 1 vs {b} at rate 4"
    );
}
