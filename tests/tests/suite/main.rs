//! The integration tests of the generated dynamics, one module per subject, built as one test
//! binary: every module links the same `wip-models` and instantiates the same generic runtime
//! code, so one binary compiles and links that once instead of once per module. The snapshot
//! (`snapshots.rs`) suite stays a binary of its own (insta names snapshot files by module path), and
//! the compile-fail cases are the package `tests/ui` (trybuild builds its own crate). The models
//! derived in the tests themselves, which need nothing from `wip-models`, are the package
//! `tests/derived`, whose binary compiles while `wip-models` does. The runtime's control and
//! simulation tests, which drive the shipped models, are modules here too: as binaries of their
//! own they were ready with this one when `wip-models` finished, and Cargo built them first.
//! `runtime_simulate`'s counting allocator is the binary's: it forwards to the system allocator
//! and counts per thread, so the other tests only pay a thread-local increment.

mod ascento;
mod closed_forms;
mod constraints;
#[path = "../../hand.rs"]
mod hand;
mod hand_baselines;
mod inputs;
mod puma560;
mod reference;
mod regressor;
mod runtime_control;
mod runtime_simulate;
mod scale;
mod structure;
mod three_link_arm;
mod urdf;
mod variants;
mod wheel_legged;
