//! The `wip` command's and the shipped models' tests, one module per subject in one test binary
//! (each would otherwise link its own copy of `wip-models`).

mod cli;
mod demo;
mod identify;
mod tracking;
