//! Compile-fail cases: one mistake each, with the expected diagnostics in the `.stderr` next to
//! the case. Run on the pinned compiler (rust-toolchain.toml) so the output is stable; refresh
//! with `TRYBUILD=overwrite cargo test -p wip-ui` and read every changed file.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("cases/*/*.rs");
}
