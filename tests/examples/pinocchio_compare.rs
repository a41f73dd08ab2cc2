//! Our side of the comparison with Pinocchio in `scripts/pinocchio/` (issue 11, item 6):
//! `cargo run --release -p wip-tests --features large-models --example pinocchio_compare -- <command>`.
//!
//! - `dump <dir>`: for each model writes the description Pinocchio builds its model from, the
//!   state pool both sides time, and our results at the first states for the equality check;
//! - `time <batches>`: times our generated functions over the same pool;
//! - `counts`: prints each model's [`Model::OPERATION_COUNTS`];
//! - `repeat <model> <quantity> <calls>`: calls one function `calls` times over the pool and
//!   nothing else, for counters that are exact where the timers are noisy: `valgrind
//!   --tool=cachegrind` of `repeat … 0` and `repeat … 1000` gives the instructions and cache
//!   misses of 1000 calls by difference (`scripts/pinocchio/cachegrind.sh`).
//!
//! The description is read from the model itself, so both sides see the same physical system:
//! the links and their elementary transforms ([`Mechanism::LINKS`]), each factor's argument from
//! [`Model::frame_arguments_with`] (a zero gradient is a constant, a unit gradient on coordinate
//! j is joint j plus the value at q = 0 as an offset; anything else is refused), the
//! pseudo-inertias ([`Mechanism::pseudo_inertias`]) and gravity ([`Mechanism::gravity_vector`]).
//! This is exactly what `wip_runtime::reference` runs its CRBA and RNEA on.
//!
//! Files, plain text, whitespace-separated, numbers in Rust's shortest round-trip form:
//!
//! - `<Model>.model`: `model <name>`, `dof <N>`, `gravity <gx> <gy> <gz>`, `links <L>`, then per
//!   link `link <index> <parent or -1> <factors> <name>`, one line per factor, `<R|T> <axis>
//!   const <value>` or `<R|T> <axis> joint <j> <offset>`, and `J <16 entries, row-major>`;
//! - `<Model>.states`: `states <count> <N>`, then per state one line `q q̇ τ` (3N numbers);
//! - `<Model>.wip`: `check <count> <N>`, then per state `M`, `C` (N·N, row-major), `G`, `nle`
//!   (C q̇ + G), `cv` (C q̇), `fd` (q̈ = M⁻¹(τ − C q̇ − G)), each label followed by its numbers.
//!
//! Timing: for each function, one warm-up pass over the pool, then `batches` passes, each timed
//! as a whole and divided by the pool size; printed as `time wip <model> <quantity> <median>
//! <first quartile> <third quartile>` (ns per call, over the batches). Inputs and outputs go
//! through `black_box`; the constants are prepared once ([`Model::prepare`]). Quantities: `M`,
//! `nle` (C q̇ + G), `C`, `G`, `cv` (C q̇), `fd` (forward dynamics: `M`, `nle`, then nalgebra's
//! Cholesky solve) and `chol` (that solve alone, on `M` and `τ − C q̇ − G` computed beforehand).

use std::fmt::Write as _;
use std::fs;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

use wip_models::{Puma560, SpatialChain6};
use wip_runtime::nalgebra::{Cholesky, Matrix4, SMatrix, SVector};
use wip_runtime::{ElementaryKind, FrameArgument, Mechanism, Model, Prepared};
use wip_tests::{Rng, SampleVector};

include!(concat!(env!("OUT_DIR"), "/chains.rs"));
include!(concat!(env!("OUT_DIR"), "/large_chains.rs"));

/// Size of the state pool both sides time.
const POOL: usize = 1000;
/// How many of the pool's states the equality check uses.
const CHECKED: usize = 64;
/// Seed of the pool.
const SEED: u64 = 20_261_216;

/// One pre-drawn state: q ∈ [−π, π), q̇ ∈ [−2, 2), τ ∈ [−10, 10).
struct State<const N: usize> {
    q: SVector<f64, N>,
    qd: SVector<f64, N>,
    tau: SVector<f64, N>,
}

fn pool<const N: usize>() -> Vec<State<N>> {
    let mut rng = Rng::new(SEED);
    (0..POOL)
        .map(|_| State {
            q: rng.vector(std::f64::consts::PI),
            qd: rng.vector(2.0),
            tau: rng.vector(10.0),
        })
        .collect()
}

/// Forward dynamics from the generated `M` and `C q̇ + G` and nalgebra's dense Cholesky solve,
/// for comparison with the generated `forward_dynamics` (its sparse `Lᵀ D L`).
fn forward_dynamics<M: Model<N>, const N: usize>(
    p: &Prepared<M, f64, N>,
    s: &State<N>,
) -> SVector<f64, N> {
    let m = p.mass_matrix(&s.q);
    let bias = p.nonlinear_effects(&s.q, &s.qd);
    Cholesky::new_unchecked(m).solve(&(s.tau - bias))
}

fn push_numbers<'a>(out: &mut String, label: &str, values: impl IntoIterator<Item = &'a f64>) {
    out.push_str(label);
    for v in values {
        let _ = write!(out, " {v:?}");
    }
    out.push('\n');
}

fn push_matrix<const R: usize, const C: usize>(
    out: &mut String,
    label: &str,
    m: &SMatrix<f64, R, C>,
) {
    let row_major: Vec<f64> = m.transpose().iter().copied().collect();
    push_numbers(out, label, &row_major);
}

/// The description of `M` in the `.model` format (see the module docs).
///
/// # Panics
/// If a frame argument is neither constant nor one coordinate plus a constant: Pinocchio's
/// elementary joints cannot express it.
fn describe<M: Model<N> + Default, const N: usize>() -> String {
    let model = M::default();
    let k = model.constants::<f64>();
    let mut at_zero = vec![FrameArgument::<f64, N>::default(); M::FRAME_ARGUMENTS];
    let mut at_q = at_zero.clone();
    let zero = SVector::zeros();
    let q = SVector::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    M::frame_arguments_with(&k, &zero, &zero, &mut at_zero);
    M::frame_arguments_with(&k, &q, &zero, &mut at_q);
    let mut inertias = vec![Matrix4::zeros(); M::LINKS.len()];
    model.pseudo_inertias(&mut inertias);
    let g = model.gravity_vector::<f64>();
    let mut out = String::new();
    let _ = writeln!(out, "model {}\ndof {N}\ngravity {:?} {:?} {:?}", M::NAME, g.x, g.y, g.z);
    let _ = writeln!(out, "links {}", M::LINKS.len());
    for (i, link) in M::LINKS.iter().enumerate() {
        let parent = link.parent.map_or(-1, |p| p as i64);
        let _ = writeln!(out, "link {i} {parent} {} {}", link.frame.len(), link.name);
        for e in link.frame {
            let kind = match e.kind {
                ElementaryKind::Rotation => 'R',
                ElementaryKind::Translation => 'T',
            };
            let a = &at_zero[e.argument];
            let nonzero: Vec<usize> = (0..N).filter(|&j| a.gradient[j] != 0.0).collect();
            match nonzero[..] {
                [] => {
                    let _ = writeln!(out, "{kind} {} const {:?}", e.axis, a.value);
                }
                [j] if a.gradient[j] == 1.0
                    && (at_q[e.argument].value - a.value - q[j]).abs() < 1e-14 =>
                {
                    let _ = writeln!(out, "{kind} {} joint {j} {:?}", e.axis, a.value);
                }
                _ => panic!(
                    "{}: link `{}` has a frame argument that is not a constant or one coordinate \
                     plus a constant",
                    M::NAME,
                    link.name
                ),
            }
        }
        let j = &inertias[i];
        let row_major: Vec<f64> = j.transpose().iter().copied().collect();
        push_numbers(&mut out, "J", &row_major);
    }
    out
}

/// Writes `<dir>/<Model>.{model,states,wip}`.
fn dump<M: Model<N> + Default, const N: usize>(dir: &Path) {
    let p = M::default().prepare::<f64>();
    let states = pool::<N>();
    let mut text = format!("states {POOL} {N}\n");
    for s in &states {
        let line: Vec<f64> = s.q.iter().chain(&s.qd).chain(&s.tau).copied().collect();
        push_numbers(&mut text, "", &line);
    }
    let mut results = format!("check {CHECKED} {N}\n");
    for s in &states[..CHECKED] {
        push_matrix(&mut results, "M", &p.mass_matrix(&s.q));
        push_matrix(&mut results, "C", &p.coriolis_matrix(&s.q, &s.qd));
        push_matrix(&mut results, "G", &p.gravity(&s.q));
        push_matrix(&mut results, "nle", &p.nonlinear_effects(&s.q, &s.qd));
        push_matrix(&mut results, "cv", &p.coriolis_vector(&s.q, &s.qd));
        push_matrix(&mut results, "fd", &p.forward_dynamics(&s.q, &s.qd, &s.tau));
    }
    let write = |ext: &str, contents: &str| {
        let path = dir.join(format!("{}.{ext}", M::NAME));
        fs::write(&path, contents).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
    };
    write("model", &describe::<M, N>());
    write("states", &text);
    write("wip", &results);
}

/// Times `f` over the pool, `batches` times; prints the median and quartiles of ns per call.
fn time_one<const N: usize, R>(
    model: &str,
    quantity: &str,
    states: &[State<N>],
    batches: usize,
    mut f: impl FnMut(&State<N>) -> R,
) {
    for s in states {
        black_box(f(black_box(s)));
    }
    let mut ns: Vec<f64> = (0..batches)
        .map(|_| {
            let start = Instant::now();
            for s in states {
                black_box(f(black_box(s)));
            }
            start.elapsed().as_secs_f64() * 1e9 / states.len() as f64
        })
        .collect();
    ns.sort_by(f64::total_cmp);
    let at = |p: f64| ns[(p * (batches - 1) as f64).round() as usize];
    println!("time\twip\t{model}\t{quantity}\t{:.2}\t{:.2}\t{:.2}", at(0.5), at(0.25), at(0.75));
}

fn time<M: Model<N> + Default, const N: usize>(batches: usize) {
    let p = black_box(M::default().prepare::<f64>());
    let states = pool::<N>();
    let name = M::NAME;
    time_one(name, "M", &states, batches, |s| p.mass_matrix(&s.q));
    time_one(name, "nle", &states, batches, |s| p.nonlinear_effects(&s.q, &s.qd));
    time_one(name, "C", &states, batches, |s| p.coriolis_matrix(&s.q, &s.qd));
    time_one(name, "G", &states, batches, |s| p.gravity(&s.q));
    time_one(name, "cv", &states, batches, |s| p.coriolis_vector(&s.q, &s.qd));
    time_one(name, "fd", &states, batches, |s| p.forward_dynamics(&s.q, &s.qd, &s.tau));
    time_one(name, "fd_dense", &states, batches, |s| forward_dynamics(&p, s));
    // The dense Cholesky factorization and solve alone, on M and C q̇ + G computed beforehand:
    // the part of "fd_dense" that is not generated code.
    let solves: Vec<_> = states
        .iter()
        .map(|s| (p.mass_matrix(&s.q), s.tau - p.nonlinear_effects(&s.q, &s.qd)))
        .collect();
    let mut next = 0;
    time_one(name, "chol", &states, batches, |_| {
        let (m, rhs) = &solves[next];
        next = (next + 1) % solves.len();
        Cholesky::new_unchecked(*m).solve(rhs)
    });
}

/// Calls `quantity` of `M` `calls` times, cycling over the pool, if `model` is `M`.
fn repeat<M: Model<N> + Default, const N: usize>(model: &str, quantity: &str, calls: usize) {
    if model != M::NAME {
        return;
    }
    let p = black_box(M::default().prepare::<f64>());
    let states = pool::<N>();
    let call = |s: &State<N>| -> f64 {
        match quantity {
            "M" => p.mass_matrix(&s.q)[(0, 0)],
            "nle" => p.nonlinear_effects(&s.q, &s.qd)[0],
            "C" => p.coriolis_matrix(&s.q, &s.qd)[(0, 0)],
            "G" => p.gravity(&s.q)[0],
            "cv" => p.coriolis_vector(&s.q, &s.qd)[0],
            "fd" => p.forward_dynamics(&s.q, &s.qd, &s.tau)[0],
            _ => {
                eprintln!("quantity: one of M, nle, C, G, cv, fd");
                std::process::exit(2);
            }
        }
    };
    let mut total = 0.0;
    for i in 0..calls {
        total += black_box(call(black_box(&states[i % states.len()])));
    }
    println!("repeat\t{model}\t{quantity}\t{calls}\t{total}");
}

fn counts<M: Model<N>, const N: usize>() {
    for (function, [mul, add, div, sin_cos]) in M::OPERATION_COUNTS {
        println!("counts\t{}\t{function}\t{mul}\t{add}\t{div}\t{sin_cos}", M::NAME);
    }
}

/// Runs `$body::<Model, N>(args)` for every model of the comparison.
macro_rules! for_each_model {
    ($body:ident ( $($arg:expr),* )) => {{
        $body::<Puma560, 6>($($arg),*);
        $body::<SpatialChain6, 6>($($arg),*);
        $body::<Chain10, 10>($($arg),*);
        $body::<Chain20, 20>($($arg),*);
        $body::<Chain30, 30>($($arg),*);
    }};
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["dump", dir] => {
            let dir = Path::new(dir);
            fs::create_dir_all(dir).unwrap_or_else(|e| panic!("creating {}: {e}", dir.display()));
            for_each_model!(dump(dir));
        }
        ["time", batches] => {
            let batches = batches.parse().expect("batches: a positive integer");
            for_each_model!(time(batches));
        }
        ["counts"] => for_each_model!(counts()),
        ["repeat", model, quantity, calls] => {
            let calls = calls.parse().expect("calls: a non-negative integer");
            let models = [
                <Puma560 as Mechanism<6>>::NAME,
                <SpatialChain6 as Mechanism<6>>::NAME,
                <Chain10 as Mechanism<10>>::NAME,
                <Chain20 as Mechanism<20>>::NAME,
                <Chain30 as Mechanism<30>>::NAME,
            ];
            if !models.contains(&model) {
                eprintln!("model: one of {}", models.join(", "));
                std::process::exit(2);
            }
            for_each_model!(repeat(model, quantity, calls));
        }
        _ => {
            eprintln!(
                "usage: pinocchio_compare dump <dir> | time <batches> | counts | repeat <model> \
                 <quantity> <calls>"
            );
            std::process::exit(2);
        }
    }
}
