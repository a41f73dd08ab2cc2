//! Snapshots of the code the macro generates for every model in `models/`, pretty-printed.
//!
//! A snapshot shows *change*, not correctness: each model's numbers are checked in
//! `closed_forms.rs`, `structure.rs` and `reference.rs`. Review changes with `cargo insta review`.

use syn::{Item, ItemStruct};

/// The one `#[derive(Model)]` struct of a model's source file.
fn derive_input(source: &str) -> syn::DeriveInput {
    let file = syn::parse_file(source).expect("model source parses");
    let item = file
        .items
        .into_iter()
        .find_map(|item| match item {
            Item::Struct(s) if s.attrs.iter().any(|a| a.path().is_ident("model")) => Some(s),
            _ => None,
        })
        .expect("a struct with #[model(...)]");
    syn::parse2(quote::ToTokens::to_token_stream(&ItemStruct { ..item })).expect("derive input")
}

/// Expands a model's source file with the engine directly.
fn expand_source(source: &str) -> String {
    let tokens = wip_derive_core::expand(&derive_input(source));
    let file: syn::File = syn::parse2(tokens).expect("generated code parses as items");
    prettyplease::unparse(&file)
}

macro_rules! snapshot {
    ($name:ident, $file:literal) => {
        #[test]
        fn $name() {
            let code = expand_source(include_str!(concat!("../../models/src/", $file)));
            insta::assert_snapshot!(stringify!($name), code);
        }
    };
}

/// Models whose generated code is too long to review (tens of kilobytes and more) are
/// snapshotted as their plan (each function's form, program length and operation counts) and
/// their equations text where it is short enough to read (a digest otherwise): any
/// change to the chosen forms or to the derived equations still shows.
fn plan_snapshot(source: &str, equations: &str) -> String {
    let input = derive_input(source);
    let model = wip_derive_core::check::from_derive_input(&input).expect("model checks");
    let derived = wip_derive_core::dynamics::derive(&model).expect("model derives");
    let plan = wip_derive_core::plan::plan(&derived);
    // Equations longer than this (the spatial chain's and the PUMA's entries run to thousands
    // of characters each) are shown as their size and a digest.
    const SHOWN: usize = 16_000;
    let text = if equations.len() <= SHOWN {
        equations.to_string()
    } else {
        // FNV-1a, 64 bit: stable across platforms and Rust versions, unlike `DefaultHasher`.
        let digest = equations.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        format!(
            "{} lines, {} bytes; fnv1a64 {digest:016x}",
            equations.lines().count(),
            equations.len()
        )
    };
    format!("--- plan ---\n{}\n--- equations ---\n{text}\n", plan.summary())
}

macro_rules! plan_snapshot {
    ($name:ident, $file:literal, $ty:ty, $n:literal) => {
        #[test]
        fn $name() {
            let source = include_str!(concat!("../../models/src/", $file));
            let equations = <$ty as wip_runtime::Model<$n>>::EQUATIONS_TEXT;
            insta::assert_snapshot!(stringify!($name), plan_snapshot(source, equations));
        }
    };
}

snapshot!(planar_wip, "planar_wip.rs");
snapshot!(pendulum, "pendulum.rs");
snapshot!(two_link_arm, "two_link_arm.rs");
snapshot!(cart_pole, "cart_pole.rs");
snapshot!(incline_wip, "incline_wip.rs");
plan_snapshot!(mobile_platform, "mobile_platform.rs", wip_models::MobilePlatform, 5);
plan_snapshot!(full_wip, "full_wip.rs", wip_models::FullWip, 6);
plan_snapshot!(spatial_chain, "spatial_chain.rs", wip_models::SpatialChain6, 6);
plan_snapshot!(puma560, "puma560.rs", wip_models::Puma560, 6);
plan_snapshot!(mobile_manipulator, "mobile_manipulator.rs", wip_models::MobileManipulator, 8);
plan_snapshot!(three_link_arm, "three_link_arm.rs", wip_models::ThreeLinkArm, 3);
plan_snapshot!(double_pendulum_wip, "double_pendulum_wip.rs", wip_models::DoublePendulumWip, 3);
plan_snapshot!(asymmetric_wip, "asymmetric_wip.rs", wip_models::AsymmetricWip, 6);
plan_snapshot!(telescoping_wip, "telescoping_wip.rs", wip_models::TelescopingWip, 3);
