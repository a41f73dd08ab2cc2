//! Expansion time of `#[derive(Model)]`: the engine (`wip_derive_core::expand`, parse → check →
//! derive → schedule → emit) called directly on a `syn::DeriveInput`, as the proc macro calls it.
//! `cargo bench -p wip-derive-core --features bench --bench expand`.
//!
//! Inputs: the struct carrying `#[model(...)]` in each of `models/src/*.rs`, and spatial chains of
//! 2 to 7 links with every parameter symbolic, built with `quote!` as in
//! `models/src/spatial_chain.rs` (link i: `frame = [trans_x(a_i), trans_z(d_i), rot_<axis>(q_i)]`,
//! axes z, y, y, x, y, z, x, symbolic mass, centre of mass and full inertia tensor).
//!
//! One expansion of the 7-link chain takes about half a second, so every benchmark uses flat
//! sampling with 10 samples and a measurement time of about 12 expansions. The medians (ms per
//! expansion, machine-dependent) and the growth from n − 1 to n links (a machine-independent
//! ratio) are printed at the end, read from this run's criterion estimates.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use criterion::{Criterion, SamplingMode};
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

const GROUP: &str = "expand";

/// Links of the generated chains; the joint axis of link i is `AXES[i]`.
const LINKS: std::ops::RangeInclusive<usize> = 2..=7;
const AXES: [&str; 7] = ["z", "y", "y", "x", "y", "z", "x"];

/// The struct carrying `#[model(...)]` in each model source file, as `(file stem, input)`.
fn model_files() -> Vec<(String, syn::DeriveInput)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/src");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "rs"))
        .collect();
    paths.sort();
    let mut inputs = Vec::new();
    for path in paths {
        let source = std::fs::read_to_string(&path).expect("model source");
        let file = syn::parse_file(&source)
            .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
        for item in file.items {
            if let syn::Item::Struct(s) = item {
                if s.attrs.iter().any(|a| a.path().is_ident("model")) {
                    let stem = path.file_stem().expect("file name").to_string_lossy().into_owned();
                    let input = syn::parse2(quote!(#s)).expect("a struct is a derive input");
                    inputs.push((stem, input));
                }
            }
        }
    }
    inputs
}

/// A spatial chain of `n` links with every parameter symbolic.
fn spatial_chain(n: usize) -> syn::DeriveInput {
    let name = format_ident!("SpatialChain{n}");
    let coordinates: Vec<_> = (0..n).map(|i| format_ident!("q{i}")).collect();
    let mut bodies = Vec::new();
    let mut fields = Vec::new();
    for (i, q) in coordinates.iter().enumerate() {
        let id = |prefix: &str| format_ident!("{prefix}{i}");
        let (link, a, d, m) = (id("l"), id("a"), id("d"), id("m"));
        let (cx, cy, cz) = (id("cx"), id("cy"), id("cz"));
        let (ixx, iyy, izz, ixy, ixz, iyz) =
            (id("ixx"), id("iyy"), id("izz"), id("ixy"), id("ixz"), id("iyz"));
        let rot = format_ident!("rot_{}", AXES[i]);
        let parent = (i > 0).then(|| {
            let p = format_ident!("l{}", i - 1);
            quote!(parent = #p,)
        });
        bodies.push(quote! {
            #[body(name = #link, #parent frame = [trans_x(#a), trans_z(#d), #rot(#q)],
                mass = #m, com = [#cx, #cy, #cz],
                inertia = [[#ixx, #ixy, #ixz], [#ixy, #iyy, #iyz], [#ixz, #iyz, #izz]])]
        });
        fields.extend([a, d, m, cx, cy, cz, ixx, iyy, izz, ixy, ixz, iyz]);
    }
    let tokens: TokenStream = quote! {
        #[model(coordinates(#(#coordinates),*), gravity = [0, 0, -g])]
        #(#bodies)*
        pub struct #name {
            #(pub #fields: f64,)*
            pub g: f64,
        }
    };
    syn::parse2(tokens).expect("the generated chain is a derive input")
}

/// Expands once, checking that the engine produced an impl, not errors; returns the time taken.
fn pilot(id: &str, input: &syn::DeriveInput) -> Duration {
    let start = Instant::now();
    let tokens = wip_derive_core::expand(input).to_string();
    let elapsed = start.elapsed();
    assert!(!tokens.contains("compile_error"), "{id}: the engine reported errors: {tokens}");
    elapsed
}

/// Where criterion writes its estimates, found as criterion finds it: `CRITERION_HOME`, else
/// `$CARGO_TARGET_DIR/criterion`, else the target directory `cargo metadata` reports.
fn criterion_dir() -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return home.into();
    }
    if let Some(target) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(target).join("criterion");
    }
    let metadata = std::env::var_os("CARGO").and_then(|cargo| {
        std::process::Command::new(cargo)
            .args(["metadata", "--format-version", "1", "--no-deps"])
            .output()
            .ok()
    });
    let target = metadata.and_then(|out| {
        let text = String::from_utf8(out.stdout).ok()?;
        let key = "\"target_directory\":";
        let rest = text[text.find(key)? + key.len()..].trim_start().strip_prefix('"')?;
        Some(PathBuf::from(&rest[..rest.find('"')?]))
    });
    target.unwrap_or_else(|| PathBuf::from("target")).join("criterion")
}

/// The median point estimate (ns per iteration) criterion wrote for `GROUP/id`, if it was written
/// after `since`, i.e. by this run. A few lines of string search instead of a JSON dependency: the
/// file is criterion's `{"mean":{..},"median":{"confidence_interval":{..},"point_estimate":x,..},..}`.
fn median_ns(dir: &Path, id: &str, since: SystemTime) -> Option<f64> {
    let path = dir.join(GROUP).join(id).join("new").join("estimates.json");
    if std::fs::metadata(&path).ok()?.modified().ok()? < since {
        return None;
    }
    let text = std::fs::read_to_string(&path).ok()?;
    let median = &text[text.find("\"median\":")?..];
    let key = "\"point_estimate\":";
    let value = &median[median.find(key)? + key.len()..];
    value[..value.find([',', '}'])?].trim().parse().ok()
}

fn main() {
    let since = SystemTime::now();
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .without_plots()
        .configure_from_args();
    let mut cases: Vec<(String, syn::DeriveInput)> =
        model_files().into_iter().map(|(stem, input)| (format!("file_{stem}"), input)).collect();
    cases.extend(LINKS.map(|n| (format!("chain_{n}"), spatial_chain(n))));

    let mut group = c.benchmark_group(GROUP);
    group.sampling_mode(SamplingMode::Flat);
    for (id, input) in &cases {
        // About 12 expansions per benchmark, at least 1 s: enough for 10 flat samples.
        group.measurement_time((pilot(id, input) * 12).max(Duration::from_secs(1)));
        group.bench_function(id.as_str(), |b| b.iter(|| wip_derive_core::expand(input)));
    }
    group.finish();
    c.final_summary();

    // Only a real benchmark run (`cargo bench`, which passes `--bench`) writes estimates.
    if !std::env::args().any(|a| a == "--bench") {
        return;
    }
    let dir = criterion_dir();
    println!();
    println!("Median expansion time in this run (ms, machine-dependent) and, for the chains, the");
    println!(
        "ratio of the medians of n and n - 1 links (machine-independent). Data: {}",
        dir.display()
    );
    println!();
    println!("{:<26} {:>10} {:>12} {:>14}", "input", "median ms", "tokens [kB]", "vs n-1 links");
    let mut previous = None;
    for (id, input) in &cases {
        let median = median_ns(&dir, id, since);
        let kb = wip_derive_core::expand(input).to_string().len() as f64 / 1e3;
        let growth = match (id.starts_with("chain_"), median, previous) {
            (true, Some(t), Some(p)) => format!("{:.2}", t / p),
            _ => "-".to_owned(),
        };
        if id.starts_with("chain_") {
            previous = median;
        }
        let cell = median.map_or_else(|| "-".to_owned(), |t| format!("{:.2}", t / 1e6));
        println!("{id:<26} {cell:>10} {kb:>12.1} {growth:>14}");
    }
}
