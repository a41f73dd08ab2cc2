//! The `wip` command's and the shipped models' tests, one module per subject in one test binary
//! (each would otherwise link its own copy of `wip-models`), and the library's unit tests, one
//! module per source module (`cli_*`, `verify::*`, and `identify` with the experiment's tests):
//! the library has `test = false`, so it is compiled once, not again as a test harness.

mod cli;
mod cli_catalogue;
mod cli_identify;
mod cli_inspect;
mod cli_latex;
mod cli_output;
mod cli_params;
mod cli_plot;
mod demo;
mod identify;
mod tracking;
mod verify;
