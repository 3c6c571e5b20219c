//! A file is compiled once per cache, however often it is asked for.

use streak::sl::{Options, ShaderCache};

#[test]
fn each_file_and_options_compile_once() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.sl");
    std::fs::write(&p, "surface m(float Kd = 1;) { Ci = Kd * Cs; }").unwrap();
    let cache = ShaderCache::new();
    let a = cache.get(&p, &[], &Options::default()).unwrap();
    let b = cache.get(&p, &[], &Options::default()).unwrap();
    assert!(std::sync::Arc::ptr_eq(&a.program, &b.program));
    assert_eq!(cache.compiles(), 1);
    let opts = Options {
        force_varying: vec!["Kd".into()],
    };
    let c = cache.get(&p, &[], &opts).unwrap();
    assert!(c.program.param("Kd").unwrap().ty.varying);
    assert_eq!(cache.compiles(), 2);
    // An error is kept too: asked again, it is not compiled again.
    let bad = dir.path().join("bad.sl");
    std::fs::write(&bad, "surface bad() { Ci = ; }").unwrap();
    let e = cache.get(&bad, &[], &Options::default()).unwrap_err();
    assert!(e.contains("bad.sl:1:22: error:"), "{e}");
    let _ = cache.get(&bad, &[], &Options::default()).unwrap_err();
    assert_eq!(cache.compiles(), 3);
}
