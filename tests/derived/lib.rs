//! Nothing: the package is its test suite (`suite/`), see `Cargo.toml`.
