//! Nothing here: the package exists for its test, `compile_fail.rs`, which runs the cases in
//! `cases/` (one mistake each, the expected diagnostics in the `.stderr` beside each case).
