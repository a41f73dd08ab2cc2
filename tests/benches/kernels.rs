//! Run time of the pair and node kernels the generated C(q, q̇) and M(q) of the large trees
//! finish with (`wip_runtime::__private::{coriolis_nodes, mass_nodes, coriolis_pairs,
//! mass_pairs}`), on chains of 6, 10, 20 and 30 nodes, against a baseline measured in the same
//! run: nalgebra's dense product `Sᵀ (I^C S)` of the same two 6 × N families, which computes
//! every one of the N² dot products `mass_pairs` computes for a chain (a chain's every pair is
//! an ancestor pair), with no tree to follow.
//!
//! `cargo bench -p wip-tests --features bench --bench kernels`; the table printed at the end gives
//! the medians (ns per call) and the ratios to the dense product, from this run's criterion
//! estimates. The families are fixed pseudo-random numbers (a dominant diagonal for the
//! pseudo-inertias), passed through `black_box` with the tree, so nothing is folded.

mod common;

use std::hint::black_box;
use std::time::SystemTime;

use criterion::{criterion_group, criterion_main, Criterion};
use wip_runtime::__private::nalgebra::SMatrix;
use wip_runtime::__private::{coriolis_nodes, coriolis_pairs, mass_nodes, mass_pairs};

use common::{criterion_dir, median_ns};

type Family<const P: usize> = [[f64; P]; 6];

/// Family `f` of a chain of `N` nodes stored for `P`: fixed numbers in [−1, 1], zero padding.
fn family<const N: usize, const P: usize>(f: usize) -> Family<P> {
    core::array::from_fn(|c| {
        core::array::from_fn(|k| {
            if k < N {
                ((f * 37 + c * 11 + k * 5) % 17) as f64 / 7.0 - 1.0
            } else {
                0.0
            }
        })
    })
}

/// Node-frame second moments with a dominant diagonal, and first moments and masses.
fn inertias<const N: usize, const P: usize>() -> [Family<P>; 2] {
    let mut sigma = family::<N, P>(5);
    let mut moment = family::<N, P>(6);
    for k in 0..N {
        for (c, row) in sigma.iter_mut().take(3).enumerate() {
            row[k] = 1.5 + 0.1 * c as f64;
        }
        moment[3][k] = 2.0 + 0.05 * k as f64;
        moment[4][k] = 0.0;
        moment[5][k] = 0.0;
    }
    [sigma, moment]
}

const NAMES: [&str; 5] = ["coriolis_nodes", "mass_nodes", "coriolis_pairs", "mass_pairs", "dense"];

fn bench_chain<const N: usize, const P: usize>(c: &mut Criterion) {
    let ends = [N; N];
    let parents: [usize; N] = core::array::from_fn(|k| k.saturating_sub(1));
    let [sigma, moment] = inertias::<N, P>();
    let (s, sd, twist, pa, pb) = (
        family::<N, P>(0),
        family::<N, P>(1),
        family::<N, P>(2),
        family::<N, P>(3),
        family::<N, P>(4),
    );
    let nodes_c = [s, sd, twist, pa, pb, sigma, moment];
    let nodes_m = [s, pa, pb, sigma, moment];
    let pairs_c = [s, sd, twist, pa, pb];
    let pairs_m = [s, pa];
    let dense_s = SMatrix::<f64, 6, N>::from_fn(|c, k| s[c][k]);
    let dense_a = SMatrix::<f64, 6, N>::from_fn(|c, k| pa[c][k]);
    let mut g = c.benchmark_group(format!("pair_kernels_{N}"));
    g.bench_function(NAMES[0], |b| {
        b.iter(|| coriolis_nodes(black_box(&nodes_c), black_box(&ends), black_box(&parents)))
    });
    g.bench_function(NAMES[1], |b| {
        b.iter(|| mass_nodes(black_box(&nodes_m), black_box(&ends), black_box(&parents)))
    });
    g.bench_function(NAMES[2], |b| {
        b.iter(|| coriolis_pairs(black_box(&pairs_c), black_box(&ends)))
    });
    g.bench_function(NAMES[3], |b| b.iter(|| mass_pairs(black_box(&pairs_m), black_box(&ends))));
    g.bench_function(NAMES[4], |b| {
        b.iter(|| black_box(&dense_s).transpose() * black_box(&dense_a))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    let since = SystemTime::now();
    bench_chain::<6, 8>(c);
    bench_chain::<10, 12>(c);
    bench_chain::<20, 20>(c);
    bench_chain::<30, 32>(c);
    print_table(since);
}

fn print_table(since: SystemTime) {
    let dir = criterion_dir();
    println!("\nmedians, ns per call (ratio to the dense Sᵀ (I^C S) of the same families)");
    println!(
        "{:>6} {:>22} {:>22} {:>22} {:>22} {:>10}",
        "nodes", NAMES[0], NAMES[1], NAMES[2], NAMES[3], NAMES[4]
    );
    for n in [6, 10, 20, 30] {
        let group = format!("pair_kernels_{n}");
        let median = |name: &str| median_ns(&dir, &group, name, since);
        let dense = median(NAMES[4]);
        let cell = |name: &str| match (median(name), dense) {
            (Some(t), Some(d)) => format!("{t:.0} ({:.2})", t / d),
            (Some(t), None) => format!("{t:.0}"),
            _ => "-".to_string(),
        };
        let d = dense.map_or("-".to_string(), |d| format!("{d:.0}"));
        println!(
            "{n:>6} {:>22} {:>22} {:>22} {:>22} {d:>10}",
            cell(NAMES[0]),
            cell(NAMES[1]),
            cell(NAMES[2]),
            cell(NAMES[3])
        );
    }
}

criterion_group!(kernels, benches);
criterion_main!(kernels);
