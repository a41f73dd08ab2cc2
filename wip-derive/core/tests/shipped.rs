//! The plan stage on its own, without tokens (what it chooses and what it counts), and the
//! recursive forms (composite rigid bodies, Newton–Euler) against the Lagrangian ones (trace
//! formula 3.48, Christoffel symbols 3.57/3.60, G = ∂P/∂q): two independent derivations of the
//! same quantities, evaluated at seeded random parameters and states, for every model the
//! `models` crate ships.
//!
//! One test per model, each deriving it once: the engine is unoptimized in test builds, where a
//! derivation is most of a test's time, so the test threads share the models instead of every
//! check looping over all of them.

use wip_derive_core::check::from_derive_input;
use wip_derive_core::dynamics::{derive, Derived};
use wip_derive_core::plan::{plan, sparse_factorization, Body, Form, Output, Plan};
use wip_derive_core::schedule::{count_ops, Operand};
use wip_derive_core::sym::eval::Env;
use wip_derive_core::sym::rational::Rational;
use wip_rng::Rng;

mod common;
use common::models;

/// The shipped models with closed forms whose trees admit the pair forms (every joint one
/// coordinate, subtrees numbered consecutively); the check must not pass by finding none.
const PAIR_FORMS: &[&str] = &["Puma560", "SpatialChain6", "ThreeLinkArm", "TwoLinkArm"];

/// One test per shipped model. `closed_form`: it has the Lagrangian forms (at most
/// `LAGRANGIAN_MAX_JOINTS` joints; larger models are checked by the tests crate against the
/// numerical reference and finite differences of M); `newton_euler_regressor`: its regressor is
/// the Newton–Euler one, whose columns [`regressor_is_the_inverse_dynamics`] checks.
macro_rules! shipped {
    ($($test:ident: $name:literal, closed_form = $lag:literal, newton_euler_regressor = $ne:literal;)*) => {
        $(
            #[test]
            fn $test() {
                check($name, Expect { closed_form: $lag, newton_euler_regressor: $ne });
            }
        )*
        const SHIPPED: &[&str] = &[$($name),*];
    };
}

shipped! {
    ascento: "Ascento", closed_form = false, newton_euler_regressor = true;
    asymmetric_wip: "AsymmetricWip", closed_form = true, newton_euler_regressor = false;
    cart_pole: "CartPole", closed_form = true, newton_euler_regressor = false;
    double_pendulum_wip: "DoublePendulumWip", closed_form = true, newton_euler_regressor = false;
    full_wip: "FullWip", closed_form = true, newton_euler_regressor = false;
    full_wip_chapter: "FullWipChapter", closed_form = true, newton_euler_regressor = false;
    incline_wip: "InclineWip", closed_form = true, newton_euler_regressor = false;
    mobile_manipulator: "MobileManipulator", closed_form = true, newton_euler_regressor = false;
    mobile_platform: "MobilePlatform", closed_form = true, newton_euler_regressor = false;
    pendulum: "Pendulum", closed_form = true, newton_euler_regressor = false;
    planar_wip: "PlanarWip", closed_form = true, newton_euler_regressor = false;
    planar_wip_chapter: "PlanarWipChapter", closed_form = true, newton_euler_regressor = false;
    puma560: "Puma560", closed_form = true, newton_euler_regressor = true;
    spatial_chain6: "SpatialChain6", closed_form = true, newton_euler_regressor = true;
    telescoping_wip: "TelescopingWip", closed_form = true, newton_euler_regressor = false;
    three_link_arm: "ThreeLinkArm", closed_form = true, newton_euler_regressor = false;
    two_link_arm: "TwoLinkArm", closed_form = true, newton_euler_regressor = false;
    upkie: "Upkie", closed_form = false, newton_euler_regressor = true;
    urdf_wip: "UrdfWip", closed_form = true, newton_euler_regressor = false;
    wip_arm: "WipArm", closed_form = false, newton_euler_regressor = true;
}

/// A model added to `models/src` gets its test here, or this fails.
#[test]
fn every_shipped_model_has_its_test() {
    let mut found: Vec<String> = models().iter().map(|i| i.ident.to_string()).collect();
    found.sort();
    let mut listed: Vec<&str> = SHIPPED.to_vec();
    listed.sort_unstable();
    assert_eq!(found, listed);
}

/// The models whose joints are not their coordinates one to one, so the articulated-body
/// recursion does not apply: planar WIPs whose wheel angle is `x / r − θ` (two coordinates in one
/// joint). Every other model, the spatial WIPs among them (their base is a chain of joints
/// `x, y, ψ, θ` and the constraints act on top), gets it.
const NOT_ARTICULATED: &[&str] =
    &["DoublePendulumWip", "InclineWip", "PlanarWip", "PlanarWipChapter", "TelescopingWip"];

/// What a model's derivation holds besides the forms every model gets.
struct Expect {
    closed_form: bool,
    newton_euler_regressor: bool,
}

fn check(name: &str, expect: Expect) {
    let input = models().into_iter().find(|i| i.ident == name);
    let input = input.unwrap_or_else(|| panic!("{name} is in models/src"));
    let model = from_derive_input(&input).unwrap_or_else(|_| panic!("{name} checks"));
    let d = derive(&model).unwrap_or_else(|_| panic!("{name} derives"));
    let p = plan(&d);
    every_function_is_planned_and_counted(name, &p);
    assert_eq!(d.lagrangian.is_some(), expect.closed_form, "{name}: Lagrangian forms");
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    let params = model.parameters.len();
    if d.lagrangian.is_some() {
        recursive_forms_equal_the_lagrangian_ones(name, &d, params, &mut rng);
    }
    let columns = d.regressor.as_ref().and_then(|r| r.recursive.as_ref());
    assert_eq!(columns.is_some(), expect.newton_euler_regressor, "{name}: Newton–Euler regressor");
    if columns.is_some() && d.lagrangian.is_some() {
        regressor_is_the_inverse_dynamics(name, &d, params, &mut rng);
    }
    assert_eq!(
        d.recursive.forward_dynamics.is_some(),
        !NOT_ARTICULATED.contains(&name),
        "{name}: articulated-body forward dynamics"
    );
    if d.recursive.forward_dynamics.is_some() {
        articulated_body_inverts_the_dynamics(name, &d, params, &mut rng);
    }
    match name {
        "PlanarWip" => {
            assert_eq!(p.get("mass_matrix").map(|f| f.form), Some(Form::Lagrangian));
        }
        "Puma560" => {
            assert_eq!(p.get("mass_matrix").map(|f| f.form), Some(Form::CompositeRigidBody));
            assert_eq!(p.get("coriolis_matrix").map(|f| f.form), Some(Form::CoriolisRecursion));
        }
        "WipArm" => {
            assert_eq!(p.get("christoffel").map(|f| f.form), Some(Form::Composed));
            for f in ["reduced_mass_matrix", "reduced_coriolis_matrix", "reduced_nonlinear_effects"]
            {
                assert_eq!(p.get(f).map(|f| f.form), Some(Form::Composed), "{f}");
            }
            forward_dynamics_follows_the_tree(&p);
        }
        _ => {}
    }
}

/// Every program's reported counts are its own instructions' (plus, for the regressors, the
/// final assembly, which is not an instruction), `coriolis_vector` never costs more than
/// `nonlinear_effects`, and every model gets every function of the `Model` trait.
fn every_function_is_planned_and_counted(name: &str, p: &Plan) {
    for f in [
        "mass_matrix",
        "nonlinear_effects",
        "coriolis_matrix",
        "coriolis_vector",
        "gravity",
        "christoffel",
        "forward_dynamics",
        "potential_energy",
        "frame_arguments",
        "pseudo_inertias",
        "constants",
    ] {
        assert!(p.get(f).is_some(), "{name}: no plan for {f}");
    }
    node_frame_inertias_are_constants(name, p);
    for f in &p.functions {
        if let Body::Program { instrs, output, .. } = &f.body {
            if matches!(output, Output::PairLoop { .. }) {
                // The loops' operations (over the nodes and the pairs) come on top.
                let own = count_ops(instrs);
                assert!(own.mul < f.ops.mul && own.add < f.ops.add, "{name}: {}", f.name);
            } else if !f.name.contains("regressor") {
                assert_eq!(count_ops(instrs), f.ops, "{name}: {}", f.name);
            }
        }
    }
    let cv = p.get("coriolis_vector").expect("planned").ops.cost();
    let nle = p.get("nonlinear_effects").expect("planned").ops.cost();
    assert!(cv <= nle, "{name}: C q̇ costs {cv}, C q̇ + G {nle}");
}

/// The node kernels read the node-frame inertias from the constants: every node-loop program's
/// families `Σ` and `(h, m)` have a block there, and each of the block's entries is the value
/// the program would have stored (the slot it copies, a literal, or zero for the padding).
fn node_frame_inertias_are_constants(name: &str, p: &Plan) {
    let Some(Body::Program { output: Output::Constants(slots), .. }) =
        p.get("constants").map(|f| &f.body)
    else {
        panic!("{name}: no constants");
    };
    for f in &p.functions {
        let Body::Program {
            output: Output::PairLoop { kernel, n, entries, constant_families, .. },
            ..
        } = &f.body
        else {
            continue;
        };
        let computed = kernel.computed_vectors();
        if computed == kernel.vectors() {
            assert_eq!(*constant_families, None, "{name}: {}", f.name);
            continue;
        }
        let start =
            constant_families.unwrap_or_else(|| panic!("{name}: {} keeps its inertias", f.name));
        let stored = kernel.stored_nodes(*n);
        let block = &slots[start..start + (kernel.vectors() - computed) * 6 * stored];
        let zero = Operand::Lit(Rational::ZERO);
        let mut expected = vec![zero; block.len()];
        for &(v, c, node, op) in entries.iter().filter(|e| e.0 >= computed) {
            expected[((v - computed) * 6 + c) * stored + node] = match op {
                Operand::Const(i) => slots[i],
                other => other,
            };
        }
        assert_eq!(block, &expected[..], "{name}: {}", f.name);
        assert!(block.iter().any(|op| *op != zero), "{name}: {} has inertias", f.name);
    }
}

/// The largest `|lagrangian − recursive|` over `pairs`, and the largest `|lagrangian|` (at least
/// one): the relative error's two sides.
fn worst(pairs: impl IntoIterator<Item = (f64, f64)>) -> (f64, f64) {
    pairs.into_iter().fold((0.0, 1.0), |(worst, scale), (lag, rec)| {
        (worst.max((lag - rec).abs()), scale.max(lag.abs()))
    })
}

/// Random parameters, coordinates and `rates` velocity atoms (q̇, then q̈ or τ where a test reads
/// them as atoms n + j). Positive parameters keep masses and radii away from zero (divisions by r).
fn random_point(
    rng: &mut Rng,
    params: usize,
    n: usize,
    rates: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let params = (0..params).map(|_| rng.uniform(0.2, 2.0)).collect();
    let q = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let rates = (0..rates).map(|_| rng.uniform(-2.0, 2.0)).collect();
    (params, q, rates)
}

fn recursive_forms_equal_the_lagrangian_ones(
    name: &str,
    d: &Derived,
    params: usize,
    rng: &mut Rng,
) {
    let (n, lag) = (d.n, d.lagrangian.as_ref().expect("compared only with a closed form"));
    for _ in 0..3 {
        let (params, q, qd) = random_point(rng, params, n, n);
        let env = Env { params: &params, q: &q, qd: &qd };
        let value = |p| d.sym.eval(p, &env);
        let (w, scale) =
            worst((0..n).flat_map(|j| (0..n).map(move |k| (j, k))).map(|(j, k)| {
                (value(&lag.mass_matrix[j][k]), value(&d.recursive.mass_matrix[j][k]))
            }));
        assert!(
            w <= 1e-11 * scale,
            "{name}: composite-rigid-body M differs from eq. 3.48 by {w:e} (scale {scale:e})"
        );
        let (w, scale) = worst((0..n).flat_map(|k| {
            let g = value(&d.gravity[k]);
            [
                (value(&lag.coriolis_vector[k]) + g, value(&d.recursive.nonlinear_effects[k])),
                (g, value(&d.recursive.gravity[k])),
            ]
        }));
        assert!(
            w <= 1e-11 * scale,
            "{name}: Newton–Euler C q̇ + G differs from eqs. 3.60 and 3.58 by {w:e} \
             (scale {scale:e})"
        );
        let (w, scale) = worst((0..n).flat_map(|k| {
            let vector = (value(&lag.coriolis_vector[k]), value(&d.recursive.coriolis_vector[k]));
            std::iter::once(vector).chain((0..n).map(move |j| {
                (value(&lag.coriolis_matrix[k][j]), value(&d.recursive.coriolis_matrix[k][j]))
            }))
        }));
        assert!(
            w <= 1e-11 * scale,
            "{name}: the recursive Christoffel C (Echeandia-Wensing) or Newton-Euler C q̇ differs \
             from eqs. 3.57/3.60 by {w:e} (scale {scale:e})"
        );
        pair_forms_equal_the_lagrangian_ones(name, d, &env);
    }
}

/// The pair forms of C and M (`dynamics::coriolis::CoriolisPairs`: per-node vectors whose dot
/// products over the ancestor pairs are the entries, what `wip_runtime::__private::
/// coriolis_pairs` and `mass_pairs` compute) against eqs. 3.60 and 3.48, where the model has
/// them; entries of pairs that are not ancestor and descendant must be zero.
fn pair_forms_equal_the_lagrangian_ones(name: &str, d: &Derived, env: &Env<'_>) {
    let value = |p: &wip_derive_core::sym::Poly| d.sym.eval(p, env);
    let lag = d.lagrangian.as_ref().expect("compared only with a closed form");
    let n = d.n;
    let (Some(c), Some(m)) = (&d.recursive.coriolis_pairs, &d.recursive.mass_pairs) else {
        assert!(!PAIR_FORMS.contains(&name), "{name}: no pair forms");
        return;
    };
    assert_eq!(c.ends, m.ends, "{name}");
    let vectors = |family: &[[wip_derive_core::sym::Poly; 6]]| -> Vec<[f64; 6]> {
        family.iter().map(|v| std::array::from_fn(|i| value(&v[i]))).collect()
    };
    let [s, sd, f, a, b] = &c.vectors;
    let (s, sd, f, a, b) = (vectors(s), vectors(sd), vectors(f), vectors(a), vectors(b));
    let (ms, ma) = (vectors(&m.vectors[0]), vectors(&m.vectors[1]));
    let dot = |x: &[f64; 6], y: &[f64; 6]| -> f64 { (0..6).map(|i| x[i] * y[i]).sum() };
    let below = |j: usize, k: usize| j <= k && k < c.ends[j];
    let mut pairs = Vec::new();
    for j in 0..n {
        for k in 0..n {
            let (cjk, mjk) = if below(j, k) {
                (dot(&s[j], &f[k]), dot(&ms[j], &ma[k]))
            } else if below(k, j) {
                (dot(&a[j], &sd[k]) + dot(&b[j], &s[k]), dot(&ms[k], &ma[j]))
            } else {
                (0.0, 0.0)
            };
            pairs.push((value(&lag.coriolis_matrix[j][k]), cjk));
            pairs.push((value(&lag.mass_matrix[j][k]), mjk));
        }
    }
    let (w, scale) = worst(pairs);
    assert!(
        w <= 1e-11 * scale,
        "{name}: the pair forms of C and M differ from eqs. 3.60 and 3.48 by {w:e} (scale {scale:e})"
    );
}

/// Y(q, q̇, q̈) P = M q̈ + C q̇ + G with the Newton–Euler columns and the standard parameters.
fn regressor_is_the_inverse_dynamics(name: &str, d: &Derived, params: usize, rng: &mut Rng) {
    let (n, lag) = (d.n, d.lagrangian.as_ref().expect("compared only with a closed form"));
    let r = d.regressor.as_ref().expect("a regressor");
    let columns = r.recursive.as_ref().expect("Newton–Euler columns");
    for _ in 0..3 {
        // q̇ then q̈: the regressor reads q̈ as the velocity atoms n + j.
        let (params, q, rates) = random_point(rng, params, n, 2 * n);
        let env = Env { params: &params, q: &q, qd: &rates };
        let value = |p| d.sym.eval(p, &env);
        let standard: Vec<f64> = r.standard.iter().map(value).collect();
        let (w, scale) = worst((0..n).map(|k| {
            let mut tau = value(&lag.coriolis_vector[k]) + value(&d.gravity[k]);
            for j in 0..n {
                tau += value(&lag.mass_matrix[k][j]) * rates[n + j];
            }
            let y: f64 = columns.iter().zip(&standard).map(|(c, p)| value(&c[k]) * p).sum();
            (tau, y)
        }));
        assert!(
            w <= 1e-11 * scale,
            "{name}: Y P differs from M q̈ + C q̇ + G by {w:e} (scale {scale:e})"
        );
    }
}

/// `M q̈ + C q̇ + G = τ` for the articulated-body q̈(q, q̇, τ), with M by composite rigid bodies and
/// C q̇ + G by Newton–Euler: three derivations that share only the joint tree.
fn articulated_body_inverts_the_dynamics(name: &str, d: &Derived, params: usize, rng: &mut Rng) {
    let n = d.n;
    let qdd = d.recursive.forward_dynamics.as_ref().expect("articulated-body forward dynamics");
    for _ in 0..3 {
        // q̇ then τ: the recursion reads τ as the velocity atoms n + j.
        let (params, q, rates) = random_point(rng, params, n, 2 * n);
        let env = Env { params: &params, q: &q, qd: &rates };
        let value = |p| d.sym.eval(p, &env);
        let acc: Vec<f64> = qdd.iter().map(value).collect();
        let (w, scale) = worst((0..n).map(|k| {
            let inertial: f64 =
                d.recursive.mass_matrix[k].iter().zip(&acc).map(|(m, a)| value(m) * a).sum();
            (rates[n + k], value(&d.recursive.nonlinear_effects[k]) + inertial)
        }));
        assert!(
            w <= 1e-11 * scale,
            "{name}: M q̈ + C q̇ + G differs from τ by {w:e} (scale {scale:e}) for the \
             articulated-body q̈"
        );
    }
}

/// The sparse factorization of M follows the tree: for the arm on the WIP base
/// (coordinates x, y, θ, α, θ_r, θ_l, q1…q7) the wheels' rows are empty (their spin couples to no
/// other coordinate in M) and an arm joint's row holds only coordinates on its path to the base
/// (base coordinates, the tilt, the arm joints before it), never a wheel: no fill beyond the
/// tree. M's own zeros stay zeros (q7's row lacks q6: a rod symmetric about its own axis).
fn forward_dynamics_follows_the_tree(p: &Plan) {
    let (fill, _) = sparse_factorization(p, 13);
    assert!(fill[4].is_empty() && fill[5].is_empty(), "wheel rows: {:?} {:?}", fill[4], fill[5]);
    for (k, row) in fill.iter().enumerate().skip(6) {
        for &j in row {
            assert!(j < 4 || (6..k).contains(&j), "arm joint {k}'s row holds {j}: {row:?}");
        }
        assert!(row.contains(&3), "arm joint {k}'s row lacks the tilt: {row:?}");
    }
    assert!(!fill[12].contains(&11), "M[q7][q6] is zero for a rod about its own axis");
}
