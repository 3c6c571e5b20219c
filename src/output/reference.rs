//! Comparing a rendered image with a reference EXR (the accuracy tables and tests).

use std::path::Path;

use crate::film::Image;

/// The RGB root-mean-square difference between `img` and the first layer of the EXR at
/// `path`, over every pixel and the three colour channels.
pub fn rgb_rmse(img: &Image, path: &Path) -> Result<f64, String> {
    let r = exr::prelude::read_first_flat_layer_from_file(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let channel = |name: &str| -> std::result::Result<Vec<f32>, String> {
        let c = r
            .layer_data
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .ok_or_else(|| format!("`{}` has no {name} channel", path.display()))?;
        Ok(c.sample_data.values_as_f32().collect())
    };
    let refs = [channel("R")?, channel("G")?, channel("B")?];
    if refs.iter().any(|c| c.len() != img.rgba.len()) {
        return Err(format!(
            "`{}` is not {}x{}",
            path.display(),
            img.width,
            img.height
        ));
    }
    let se: f64 = img
        .rgba
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (0..3)
                .map(|c| (p[c] as f64 - refs[c][i] as f64).powi(2))
                .sum::<f64>()
        })
        .sum();
    Ok((se / (3 * img.rgba.len()).max(1) as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compares_against_a_written_exr_and_names_the_file_when_it_cannot() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ref.exr");
        // A 2 by 1 reference: red, then white.
        exr::prelude::write_rgba_file(&path, 2, 1, |x, _| {
            if x == 0 {
                (1.0f32, 0.0f32, 0.0f32, 1.0f32)
            } else {
                (1.0, 1.0, 1.0, 1.0)
            }
        })
        .unwrap();
        let mut img = Image::new(2, 1, f32::INFINITY);
        img.rgba = vec![[1.0, 0.0, 0.0, 1.0], [1.0, 1.0, 0.0, 1.0]];
        // One channel of six off by one.
        let e = rgb_rmse(&img, &path).unwrap();
        assert!((e - (1.0f64 / 6.0).sqrt()).abs() < 1e-6, "{e}");
        let small = Image::new(1, 1, f32::INFINITY);
        let err = rgb_rmse(&small, &path).unwrap_err();
        assert!(err.contains("ref.exr") && err.contains("1x1"), "{err}");
        let err = rgb_rmse(&img, &dir.path().join("none.exr")).unwrap_err();
        assert!(
            err.contains("cannot read") && err.contains("none.exr"),
            "{err}"
        );
    }
}
