//! CropWindow renders exactly the pixels the full frame has there, whatever is in the
//! scene: filters reaching across the crop edge, motion blur, transparency, procedurals.

mod common;

use common::render_ok;

const SCENE: &str = "Format 72 54 1\nProjection \"perspective\" \"fov\" [45]\nPixelSamples 3 3\n\
PixelFilter \"gaussian\" 3 3\nShutter 0 1\n{crop}\nWorldBegin\n\
LightSource \"distantlight\" 1 \"from\" [0 0 0] \"to\" [1 -1 2]\nSurface \"plastic\"\n\
AttributeBegin\nTranslate -0.6 0.2 4\nMotionBegin [0 1]\nTranslate 0 0 0\nTranslate 0.5 0.1 0\nMotionEnd\n\
Sphere 0.6 -0.6 0.6 360\nAttributeEnd\n\
AttributeBegin\nOpacity 0.5 0.5 0.5\nColor 1 0.2 0.1\nTranslate 0.4 -0.2 3.5\nRotate 40 1 1 0\n\
Patch \"bicubic\" \"P\" [-1 -1 0 -0.3 -1 0.4 0.3 -1 -0.4 1 -1 0  -1 -0.3 0 -0.3 -0.3 0.4 0.3 -0.3 -0.4 1 -0.3 0  \
-1 0.3 0 -0.3 0.3 0.4 0.3 0.3 -0.4 1 0.3 0  -1 1 0 -0.3 1 0.4 0.3 1 -0.4 1 1 0]\nAttributeEnd\n\
AttributeBegin\nTranslate 0 0 6\nPolygon \"P\" [-3 -3 0 3 -3 0 3 3 0 -3 3 0]\nAttributeEnd\n\
WorldEnd\n";

#[test]
fn cropped_pixels_equal_the_full_render() {
    let full = render_ok(&SCENE.replace("{crop}", ""), 2);
    let (w, h) = (72usize, 54usize);
    for crop in [
        [0.13, 0.61, 0.27, 0.88],
        [0.0, 0.5, 0.0, 0.5],
        [0.71, 1.0, 0.4, 1.0],
    ] {
        let line = format!("CropWindow {} {} {} {}", crop[0], crop[1], crop[2], crop[3]);
        let part = render_ok(&SCENE.replace("{crop}", &line), 2);
        // RenderMan's rounding: the pixels whose index lies in [ceil(x0 w), ceil(x1 w)).
        let px = |f: f64, n: usize| (f * n as f64).ceil() as usize;
        let (x0, x1, y0, y1) = (
            px(crop[0], w),
            px(crop[1], w),
            px(crop[2], h),
            px(crop[3], h),
        );
        let mut inside = 0;
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let p = part.result.image.rgba[i];
                if (x0..x1).contains(&x) && (y0..y1).contains(&y) {
                    assert_eq!(p, full.result.image.rgba[i], "{line}: pixel ({x}, {y})");
                    assert_eq!(part.result.image.z[i], full.result.image.z[i]);
                    inside += 1;
                } else {
                    assert_eq!(p, [0.0; 4], "{line}: pixel ({x}, {y}) is outside the crop");
                }
            }
        }
        assert_eq!(inside, (x1 - x0) * (y1 - y0));
        assert!(
            part.result.counts.micropolygons < full.result.counts.micropolygons,
            "{line}: a crop should dice less"
        );
    }
}
