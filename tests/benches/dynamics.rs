//! Run time of the generated dynamics against baselines measured in the same run:
//! `cargo bench -p wip-tests --features bench --bench dynamics`.
//!
//! For the planar WIP, the two-link arm and the 6-link spatial chain, criterion times one call of
//! each implementation of M(q) and of C(q, q̇) q̇ + G(q):
//!
//! - `generated_prepared`: the generated code through [`Model::prepare`] (the fast path); for
//!   C q̇ + G that is `nonlinear_effects`, whose code the macro takes from the Christoffel form or
//!   from its symbolic Newton–Euler recursion, whichever is cheaper (see `EQUATIONS_TEXT`);
//! - `generated_direct`: the trait's direct methods, which recompute the constants every call;
//! - `hand`: the hand-written closed forms of [`hand`] (`tests/hand.rs`) (WIP and arm only), with C q̇ + G
//!   as one function, and `hand_separate` as the two calls the generated code makes;
//! - `crba` / `rnea`: the numerical reference algorithms of [`wip_runtime::reference`];
//!
//! the Christoffel form's two calls (`generated_prepared_separate`, C q̇ from the Christoffel
//! symbols plus G) and each alone (`generated_prepared_coriolis_vector`,
//! `generated_prepared_gravity`), and the generated C(q, q̇) and Christoffel symbols on the fast
//! path. Each iteration is one call
//! on the next of 64 pre-drawn random states, passed through `black_box`, as are the model, the
//! prepared constants and the workspace, so nothing is hoisted out of the timing loop.
//!
//! For the full WIP, the reduced M̄ and C̄ν + Ḡ against the hand-written
//! [`hand::HandFullWip`], and the simulator: a 1 s Dopri5 run and 10 s of RK4 at
//! 1 kHz (steps per second).
//!
//! Times depend on the machine; the table printed at the end gives the medians (ns per call) and,
//! as the machine-independent quantity, their ratios, all from this run's criterion estimates
//! (`<criterion dir>/<group>/<function>/new/estimates.json`). Benchmarks a filter skipped show `-`.

mod common;
#[path = "../hand.rs"]
mod hand;

use std::hint::black_box;
use std::time::{Duration, SystemTime};

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion};
use wip_models::{PlanarWip, SpatialChain6, TwoLinkArm};
use wip_runtime::nalgebra::SVector;
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::Model;

use common::{criterion_dir, median_ns};
use hand::{HandPlanarWip, HandTwoLinkArm};
use wip_tests::{Rng, SampleVector};

/// Number of pre-drawn states; a power of two so the next index is a mask, not a division.
const STATES: usize = 64;

type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>);
type States<const N: usize> = [State<N>; STATES];
type Group<'a> = BenchmarkGroup<'a, WallTime>;

const PREPARED: &str = "generated_prepared";
const DIRECT: &str = "generated_direct";
const PREPARED_SEPARATE: &str = "generated_prepared_separate";
const PREPARED_CORIOLIS: &str = "generated_prepared_coriolis_vector";
const PREPARED_GRAVITY: &str = "generated_prepared_gravity";
const HAND: &str = "hand";
const HAND_SEPARATE: &str = "hand_separate";
const CRBA: &str = "crba";
const RNEA: &str = "rnea";

const HAND_REDUCED_MASS: &str = "hand_reduced_mass_matrix";
const HAND_REDUCED_NONLINEAR: &str = "hand_reduced_nonlinear_effects";
const RK4_10S: &str = "rk4_10s_1khz";

const MASS_MATRIX: &str = "mass_matrix";
const NONLINEAR: &str = "nonlinear_effects";
const CORIOLIS_MATRIX: &str = "coriolis_matrix";
const CHRISTOFFEL: &str = "christoffel";

/// `(name in the table, criterion group prefix)`.
const MODELS: [(&str, &str); 5] = [
    ("planar WIP", "planar_wip"),
    ("two-link arm", "two_link_arm"),
    ("6-link chain", "chain6"),
    ("full WIP", "full_wip"),
    ("PUMA 560", "puma560"),
];

/// States with |q| < 3 rad and |q̇| < 2 rad/s.
fn draw<const N: usize>(seed: u64) -> States<N> {
    let mut rng = Rng::new(seed);
    core::array::from_fn(|_| (rng.vector(3.0), rng.vector(2.0)))
}

/// Benchmarks one call of `f` per iteration, cycling through `states`.
fn per_call<const N: usize, R>(
    group: &mut Group<'_>,
    id: &str,
    states: &States<N>,
    mut f: impl FnMut(&State<N>) -> R,
) {
    group.bench_function(id, |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & (STATES - 1);
            f(black_box(&states[i]))
        })
    });
}

/// The generated code and the reference algorithms of one model; `hand_mass` and `hand_nonlinear`
/// add the hand-written baselines to the M and C q̇ + G groups.
fn bench_model<M: Model<N>, const N: usize>(
    c: &mut Criterion,
    prefix: &str,
    model: &M,
    states: &States<N>,
    hand_mass: impl FnOnce(&mut Group<'_>, &States<N>),
    hand_nonlinear: impl FnOnce(&mut Group<'_>, &States<N>),
) {
    let prepared = model.prepare::<f64>();
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();

    let mut g = c.benchmark_group(format!("{prefix}.{MASS_MATRIX}"));
    per_call(&mut g, PREPARED, states, |(q, _)| black_box(&prepared).mass_matrix(q));
    per_call(&mut g, DIRECT, states, |(q, _)| black_box(model).mass_matrix(q));
    hand_mass(&mut g, states);
    per_call(&mut g, CRBA, states, |(q, _)| {
        reference::mass_matrix(black_box(model), black_box(&mut ws), q)
    });
    g.finish();

    let mut g = c.benchmark_group(format!("{prefix}.{NONLINEAR}"));
    per_call(&mut g, PREPARED, states, |(q, qd)| black_box(&prepared).nonlinear_effects(q, qd));
    per_call(&mut g, DIRECT, states, |(q, qd)| black_box(model).nonlinear_effects(q, qd));
    per_call(&mut g, PREPARED_SEPARATE, states, |(q, qd)| {
        let p = black_box(&prepared);
        p.coriolis_vector(q, qd) + p.gravity(q)
    });
    per_call(&mut g, PREPARED_CORIOLIS, states, |(q, qd)| {
        black_box(&prepared).coriolis_vector(q, qd)
    });
    per_call(&mut g, PREPARED_GRAVITY, states, |(q, _)| black_box(&prepared).gravity(q));
    hand_nonlinear(&mut g, states);
    per_call(&mut g, RNEA, states, |(q, qd)| {
        reference::nonlinear_effects(black_box(model), black_box(&mut ws), q, qd)
    });
    g.finish();

    let mut g = c.benchmark_group(format!("{prefix}.{CORIOLIS_MATRIX}"));
    per_call(&mut g, PREPARED, states, |(q, qd)| black_box(&prepared).coriolis_matrix(q, qd));
    g.finish();

    let mut g = c.benchmark_group(format!("{prefix}.{CHRISTOFFEL}"));
    per_call(&mut g, PREPARED, states, |(q, _)| black_box(&prepared).christoffel(q));
    g.finish();
}

fn benches(c: &mut Criterion) {
    let wip = PlanarWip::default();
    let hand = HandPlanarWip::new(&wip);
    bench_model(
        c,
        MODELS[0].1,
        &wip,
        &draw(1),
        |g, s| per_call(g, HAND, s, |(q, _)| black_box(&hand).mass_matrix(q)),
        |g, s| {
            per_call(g, HAND, s, |(q, qd)| black_box(&hand).nonlinear_effects(q, qd));
            per_call(g, HAND_SEPARATE, s, |(q, qd)| {
                let h = black_box(&hand);
                h.coriolis_vector(q, qd) + h.gravity(q)
            });
        },
    );

    let arm = TwoLinkArm::default();
    let hand = HandTwoLinkArm::new(&arm);
    bench_model(
        c,
        MODELS[1].1,
        &arm,
        &draw(2),
        |g, s| per_call(g, HAND, s, |(q, _)| black_box(&hand).mass_matrix(q)),
        |g, s| {
            per_call(g, HAND, s, |(q, qd)| black_box(&hand).nonlinear_effects(q, qd));
            per_call(g, HAND_SEPARATE, s, |(q, qd)| {
                let h = black_box(&hand);
                h.coriolis_vector(q, qd) + h.gravity(q)
            });
        },
    );

    bench_model(c, MODELS[2].1, &SpatialChain6::default(), &draw(3), |_, _| {}, |_, _| {});
    let full = wip_models::FullWip::default();
    bench_model(c, MODELS[3].1, &full, &draw(4), |_, _| {}, |_, _| {});
    bench_model(c, MODELS[4].1, &wip_models::Puma560::default(), &draw(5), |_, _| {}, |_, _| {});
    bench_reduced(c, &full);
}

/// The full WIP's reduced dynamics M̄(q) and C̄ν + Ḡ (what the simulator evaluates), and a 1 s
/// unforced run of the simulator (Dopri5 at rtol = atol = 1e-9) from a small tilt.
fn bench_reduced(c: &mut Criterion, full: &wip_models::FullWip) {
    use wip_runtime::simulate::{ConstrainedPlant, Dopri5, Rk4, Simulation};
    use wip_runtime::Constrained;
    let k = full.constants::<f64>();
    let states: States<6> = draw(6);
    let mut g = c.benchmark_group("full_wip.reduced");
    per_call(&mut g, "reduced_mass_matrix", &states, |(q, _)| {
        <wip_models::FullWip as Constrained<6, 3, 3, 4>>::reduced_mass_matrix_with(black_box(&k), q)
    });
    per_call(&mut g, "reduced_nonlinear_effects", &states, |(q, qd)| {
        let nu = qd.fixed_rows::<3>(0).into_owned();
        <wip_models::FullWip as Constrained<6, 3, 3, 4>>::reduced_nonlinear_effects_with(
            black_box(&k),
            q,
            &nu,
        )
    });
    let hand = hand::HandFullWip::new(full);
    per_call(&mut g, HAND_REDUCED_MASS, &states, |(q, _)| black_box(&hand).reduced_mass_matrix(q));
    per_call(&mut g, HAND_REDUCED_NONLINEAR, &states, |(q, qd)| {
        let nu = qd.fixed_rows::<3>(0).into_owned();
        black_box(&hand).reduced_nonlinear_effects(q, &nu)
    });
    g.finish();
    let plant = ConstrainedPlant::<_, 6, 3, 3, 4>::new(full.clone());
    let mut q0 = SVector::<f64, 6>::zeros();
    q0[3] = 0.05;
    let nu0 = SVector::<f64, 3>::new(0.3, 0.2, 0.0);
    let mut g = c.benchmark_group("full_wip.simulate");
    g.sample_size(10);
    g.bench_function("dopri5_1s", |b| {
        b.iter(|| {
            let mut dopri = Dopri5::new(1e-9, 1e-9);
            Simulation::new(black_box(&plant), q0, nu0).until(1.0).record_every(0.1).run(&mut dopri)
        })
    });
    // 10 000 fixed steps of 1 ms: the per-step cost of a real-time simulator loop.
    g.bench_function(RK4_10S, |b| {
        b.iter(|| {
            let mut rk4 = Rk4::new(1e-3);
            Simulation::new(black_box(&plant), q0, nu0).until(10.0).record_every(1.0).run(&mut rk4)
        })
    });
    g.finish();
}

fn print_table(since: SystemTime) {
    let dir = criterion_dir();
    let cell = |t: Option<f64>| t.map_or_else(|| "-".to_owned(), |t| format!("{t:.1}"));
    let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => format!("{:.3}", a / b),
        _ => "-".to_owned(),
    };
    println!();
    println!("Medians of criterion's per-call estimates in this run (ns/call, machine-dependent),");
    println!("and the machine-independent ratios of those medians; prep = generated_prepared,");
    println!("ref = CRBA for M, RNEA for C qd + G. Data: {}", dir.display());
    println!();
    println!(
        "{:<13} {:<16} {:>8} {:>8} {:>8} {:>9} {:>9} | {:>9} {:>9} {:>9} {:>11}",
        "model",
        "quantity",
        "prep",
        "direct",
        "hand",
        "hand_sep",
        "ref",
        "prep/hand",
        "prep/sep",
        "prep/ref",
        "direct/prep"
    );
    let quantities = [
        (MASS_MATRIX, "M", CRBA),
        (NONLINEAR, "C qd + G", RNEA),
        (CORIOLIS_MATRIX, "C", ""),
        (CHRISTOFFEL, "Christoffel", ""),
    ];
    for (model, prefix) in MODELS {
        for (quantity, label, reference) in quantities {
            let group = format!("{prefix}.{quantity}");
            let t = |id: &str| median_ns(&dir, &group, id, since);
            let (prep, direct, hand, sep) = (t(PREPARED), t(DIRECT), t(HAND), t(HAND_SEPARATE));
            let refr = if reference.is_empty() { None } else { t(reference) };
            println!(
                "{:<13} {:<16} {:>8} {:>8} {:>8} {:>9} {:>9} | {:>9} {:>9} {:>9} {:>11}",
                model,
                label,
                cell(prep),
                cell(direct),
                cell(hand),
                cell(sep),
                cell(refr),
                ratio(prep, hand),
                ratio(prep, sep),
                ratio(prep, refr),
                ratio(direct, prep)
            );
        }
    }
    println!();
    println!("C qd + G on the fast path: nonlinear_effects against the Christoffel form's two");
    println!("calls (C qd + G separately) and each alone, against RNEA (ns/call).");
    println!();
    println!(
        "{:<13} {:>9} {:>9} {:>9} {:>9} {:>9} | {:>9} {:>9}",
        "model", "C qd", "G", "C qd + G", "nonlin", "ref", "sep/ref", "nonlin/ref"
    );
    for (model, prefix) in MODELS {
        let group = format!("{prefix}.{NONLINEAR}");
        let t = |id: &str| median_ns(&dir, &group, id, since);
        let (cqd, grav, sep, both, refr) =
            (t(PREPARED_CORIOLIS), t(PREPARED_GRAVITY), t(PREPARED_SEPARATE), t(PREPARED), t(RNEA));
        println!(
            "{:<13} {:>9} {:>9} {:>9} {:>9} {:>9} | {:>9} {:>9}",
            model,
            cell(cqd),
            cell(grav),
            cell(sep),
            cell(both),
            cell(refr),
            ratio(sep, refr),
            ratio(both, refr)
        );
    }
    println!();
    println!("Full WIP, reduced dynamics in ν = (v, ω, α̇) (ns/call), and the simulator.");
    println!();
    let group = "full_wip.reduced";
    let t = |id: &str| median_ns(&dir, group, id, since);
    for (label, generated, hand) in [
        ("M̄", t("reduced_mass_matrix"), t(HAND_REDUCED_MASS)),
        ("C̄ν + Ḡ", t("reduced_nonlinear_effects"), t(HAND_REDUCED_NONLINEAR)),
    ] {
        println!(
            "{label:<8} generated {:>7}  hand {:>7}  generated/hand {:>7}",
            cell(generated),
            cell(hand),
            ratio(generated, hand)
        );
    }
    let t = |id: &str| median_ns(&dir, "full_wip.simulate", id, since);
    if let Some(ns) = t(RK4_10S) {
        println!(
            "RK4, 10 s at 1 kHz: {:.2} ms per run, {:.0} ns per step, {:.2e} steps/s",
            ns * 1e-6,
            ns / 1e4,
            1e4 / (ns * 1e-9)
        );
    }
    if let Some(ns) = t("dopri5_1s") {
        println!("Dopri5 (rtol = atol = 1e-9), 1 s: {:.1} µs per run", ns * 1e-3);
    }
}

fn main() {
    let since = SystemTime::now();
    // Short runs, so the whole `cargo bench -p wip-tests --features bench` takes a few minutes on 2 cores; command
    // line options (`--sample-size`, `--measurement-time`, ...) still override these.
    let mut c = Criterion::default()
        .sample_size(30)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_millis(1500))
        .without_plots()
        .configure_from_args();
    benches(&mut c);
    c.final_summary();
    // Only a real benchmark run (`cargo bench`, which passes `--bench`) writes estimates;
    // `cargo test --benches` runs each benchmark once, untimed.
    if std::env::args().any(|a| a == "--bench") {
        print_table(since);
    }
}
