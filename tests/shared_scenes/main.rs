//! The tests that read `../shared/` beside the checkout: the external RIB files by others,
//! and the path-traced reference images. Run by libtest-mimic rather than the built-in
//! harness, because whether the folder is there is known only when the tests run: where
//! it is absent each test is reported as ignored, and counted so, instead of passing.

#[path = "../common/mod.rs"]
mod common;

mod bench;
mod binary;
mod exporters;
mod external;
mod front_end;
mod reference;
mod runprogram;

use std::path::{Path, PathBuf};

use libtest_mimic::{Arguments, Trial};

type SharedTest = fn(&Path);

const TESTS: &[(&str, SharedTest)] = &[
    (
        "bench::the_moving_bench_is_the_same_for_any_threads_and_paths",
        bench::the_moving_bench_is_the_same_for_any_threads_and_paths,
    ),
    (
        "binary::the_aqsis_binary_scenes_parse_to_their_ascii_twin",
        binary::the_aqsis_binary_scenes_parse_to_their_ascii_twin,
    ),
    (
        "binary::the_ricpp_binary_scene_parses_to_its_ascii_twin",
        binary::the_ricpp_binary_scene_parses_to_its_ascii_twin,
    ),
    (
        "binary::the_binary_scenes_render",
        binary::the_binary_scenes_render,
    ),
    (
        "exporters::every_external_scene_renders_or_says_why",
        exporters::every_external_scene_renders_or_says_why,
    ),
    (
        "external::supported_external_scenes_render",
        external::supported_external_scenes_render,
    ),
    (
        "external::bike_patches_render_in_full",
        external::bike_patches_render_in_full,
    ),
    (
        "front_end::every_external_scene_parses",
        front_end::every_external_scene_parses,
    ),
    (
        "front_end::external_scenes_build_with_warnings_only",
        front_end::external_scenes_build_with_warnings_only,
    ),
    (
        "reference::moving_spheres_match_the_path_traced_references",
        reference::moving_spheres_match_the_path_traced_references,
    ),
    (
        "runprogram::the_aqsis_runprogram_scene_quotes_pythons_complaint",
        runprogram::the_aqsis_runprogram_scene_quotes_pythons_complaint,
    ),
];

fn main() {
    let args = Arguments::from_args();
    let shared: Option<PathBuf> = Some(common::shared_path()).filter(|p| p.is_dir());
    if shared.is_none() {
        eprintln!(
            "{} tests ignored: {} is not present beside the checkout",
            TESTS.len(),
            common::shared_path().display()
        );
    }
    let trials = TESTS
        .iter()
        .map(|&(name, test)| {
            let dir = shared.clone();
            Trial::test(name, move || {
                // Only run when not ignored, so the folder is there.
                test(dir.as_deref().expect("ignored when ../shared is absent"));
                Ok(())
            })
            .with_ignored_flag(shared.is_none())
        })
        .collect();
    libtest_mimic::run(&args, trials).exit();
}
