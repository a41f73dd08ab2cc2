//! Velocity constraints: the chapter's mobile platform symbolically against eqs. 3.5, 3.8,
//! 3.10, 3.11 and 3.14; A S = 0, the reduced dynamics' structure and the constraints along a
//! simulated run for every constrained model; the chapter report's conclusions.

use wip_derive_core::sym::{Poly, Rational, Sym};
use wip_models::verify::{chapter_report, Verdict};
use wip_models::{FullWip, MobilePlatform};
use wip_runtime::nalgebra::SVector;
use wip_runtime::Constrained;
use wip_tests::{check_against_multipliers, check_reduced, reduced_rk4_step};

/// Derives a model file through the engine (front end and all), as the macro does.
fn derive_source(
    source: &str,
) -> (wip_derive_core::model::Model, wip_derive_core::dynamics::Derived) {
    let file = syn::parse_file(source).expect("parses");
    let item = file
        .items
        .into_iter()
        .find_map(|i| match i {
            syn::Item::Struct(s) if s.attrs.iter().any(|a| a.path().is_ident("model")) => Some(s),
            _ => None,
        })
        .expect("a model struct");
    let input: syn::DeriveInput =
        syn::parse2(quote::ToTokens::to_token_stream(&item)).expect("input");
    let model = wip_derive_core::check::from_derive_input(&input).expect("checks");
    let derived = wip_derive_core::dynamics::derive(&model).expect("derives");
    (model, derived)
}

fn param(sym: &mut Sym, model: &wip_derive_core::model::Model, name: &str) -> Poly {
    let i = model.parameters.iter().position(|p| p.ident == name).expect("parameter");
    sym.param(i)
}

#[test]
fn mobile_platform_matches_chapter_eqs_3_5_3_8_3_10_3_11_3_14() {
    let (model, mut d) = derive_source(include_str!("../../../models/src/mobile_platform.rs"));
    let c = d.constrained.take().expect("constrained");
    let sym = &mut d.sym;
    let (r, dd) = (param(sym, &model, "r"), param(sym, &model, "d"));
    let theta = sym.coord(2);
    let (s, co) = sym.sin_cos(&theta).unwrap();
    let half = Rational::new(1, 2).unwrap();
    let inv_d = sym.recip(&dd).unwrap();
    let r_half = sym.scale(&r, half);
    let r_over_d = sym.mul(&r, &inv_d);
    // eq. 3.8: s1 = (r/2 cos θ, r/2 sin θ, r/d, 1, 0), s2 = (r/2 cos θ, r/2 sin θ, −r/d, 0, 1)
    let rc = sym.mul(&r_half, &co);
    let rs = sym.mul(&r_half, &s);
    let neg_rd = sym.neg(&r_over_d);
    let s1 = [rc.clone(), rs.clone(), r_over_d.clone(), Poly::one(), Poly::zero()];
    let s2 = [rc, rs, neg_rd, Poly::zero(), Poly::one()];
    for i in 0..5 {
        assert_eq!(c.null_space[i][0], s1[i], "S[{i}][0] differs from eq. 3.8");
        assert_eq!(c.null_space[i][1], s2[i], "S[{i}][1] differs from eq. 3.8");
    }
    // eq. 3.10: s3 = [s1, s2] = (−r²/d sin θ, r²/d cos θ, 0, 0, 0)
    let r2d = sym.mul(&r, &r_over_d);
    let a = sym.mul(&r2d, &s);
    let a = sym.neg(&a);
    let b = sym.mul(&r2d, &co);
    let s3 = vec![a, b, Poly::zero(), Poly::zero(), Poly::zero()];
    assert_eq!(c.fields[2].bracket_of, Some((0, 1)));
    assert_eq!(c.fields[2].components, s3, "[s1, s2] differs from eq. 3.10");
    // eq. 3.11: s4 = [s1, s3] = (−r³/d² cos θ, −r³/d² sin θ, 0, 0, 0)
    let r3d2 = sym.mul(&r2d, &r_over_d);
    let a = sym.mul(&r3d2, &co);
    let a = sym.neg(&a);
    let b = sym.mul(&r3d2, &s);
    let b = sym.neg(&b);
    let s4 = vec![a, b, Poly::zero(), Poly::zero(), Poly::zero()];
    assert_eq!(c.fields[3].bracket_of, Some((0, 2)));
    assert_eq!(c.fields[3].components, s4, "[s1, s3] differs from eq. 3.11");
    assert_eq!(c.fields.len(), 4, "Δ* = span{{s1, s2, s3, s4}} (eq. 3.12)");
    // Remark 3.1: dim Δ* = 4 = 5 − 1, so one holonomic and two nonholonomic constraints.
    assert_eq!((c.closure_dimension, c.holonomic, c.nonholonomic), (4, 1, 2));
    assert_eq!(<MobilePlatform as Constrained<5, 2, 3, 2>>::HOLONOMIC, 1);
    assert_eq!(<MobilePlatform as Constrained<5, 2, 3, 2>>::NONHOLONOMIC, 2);
    // eq. 3.14: θ = r/d (θ_r − θ_l)
    let [h] = c.integrated.as_slice() else { panic!("one integrated constraint expected") };
    assert_eq!(h.solved_for, 2);
    let tr = sym.coord(3);
    let tl = sym.coord(4);
    let diff = sym.sub(&tr, &tl);
    let want = sym.mul(&r_over_d, &diff);
    assert_eq!(h.solution, want, "integrated constraint differs from eq. 3.14");
    // eq. 3.5, row by row.
    let neg_s = sym.neg(&s);
    let d_half = sym.scale(&dd, half);
    let neg_d_half = sym.neg(&d_half);
    let neg_r = sym.neg(&r);
    let rows = [
        vec![neg_s, co.clone(), Poly::zero(), Poly::zero(), Poly::zero()],
        vec![co.clone(), s.clone(), d_half, neg_r.clone(), Poly::zero()],
        vec![co, s, neg_d_half, Poly::zero(), neg_r],
    ];
    assert_eq!(c.constraint_matrix, rows, "A(q) differs from eq. 3.5");
}

#[test]
fn full_wip_classification_matches_the_platform() {
    // Rolling wheels on a common axle: the same three independent constraints (the two lateral
    // rows coincide), one of them holonomic (θ = r/d (θ_r − θ_l)), two nonholonomic.
    assert_eq!(<FullWip as Constrained<6, 3, 3, 4>>::HOLONOMIC, 1);
    assert_eq!(<FullWip as Constrained<6, 3, 3, 4>>::NONHOLONOMIC, 2);
    assert_eq!(<FullWip as Constrained<6, 3, 3, 4>>::CLOSURE_DIMENSION, 5);
    assert!(<FullWip as Constrained<6, 3, 3, 4>>::CLASSIFICATION
        .contains("theta = r*theta_r/d - r*theta_l/d"));
}

#[test]
fn reduced_dynamics_structure() {
    check_reduced(&MobilePlatform::default(), 31);
    check_reduced(&FullWip::default(), 32);
    let p = FullWip { i_xz: -0.02, l: 0.5, ..Default::default() };
    check_reduced(&p, 33);
}

/// The reduced equations against M q̈ − Aᵀλ = B u − h with the reference CRBA/RNEA: the
/// constraint forces are real (|λ| well above rounding) and the accelerations agree.
#[test]
fn reduced_dynamics_match_the_multiplier_solution() {
    assert!(check_against_multipliers(&MobilePlatform::default(), 34) > 1e-3);
    assert!(check_against_multipliers(&FullWip::default(), 35) > 1e-3);
    let p = FullWip { i_xz: -0.02, l: 0.5, ..Default::default() };
    assert!(check_against_multipliers(&p, 36) > 1e-3);
}

/// RK4 on q̇ = S ν, M̄ ν̇ = B̄ u − C̄ν − Ḡ with constant wheel torques: the holonomic constraint
/// θ − r/d (θ_r − θ_l) stays at its initial value, and each wheel's contact point, computed from
/// the reference kinematics (independent of the generated S), does not slip.
#[test]
fn constraints_hold_along_a_simulated_run() {
    use wip_runtime::reference::{self, ReferenceWorkspace};
    let p = FullWip::default();
    let mut q = SVector::<f64, 6>::from_column_slice(&[0.0, 0.0, 0.0, 0.05, 0.0, 0.0]);
    let mut nu = SVector::<f64, 3>::new(0.2, 0.5, 0.0);
    let u = SVector::<f64, 4>::new(0.05, -0.03, 0.0, 0.0);
    let dt = 1e-3;
    let holonomic = |q: &SVector<f64, 6>| q[2] - p.r / p.d * (q[4] - q[5]);
    let h0 = holonomic(&q);
    let mut ws = ReferenceWorkspace::<f64, 6>::new::<FullWip>();
    let mut worst_slip = 0.0f64;
    for step in 0..500 {
        reduced_rk4_step(&p, (&mut q, &mut nu), &u, dt);
        if step % 50 == 0 {
            // Contact point of each wheel: the material point at (0, 0, −r) in world orientation
            // below the centre; its velocity by central differences of the reference kinematics.
            let qd = p.null_space_basis(&q) * nu;
            let h = 1e-6;
            for wheel in [2usize, 3] {
                let mut pos = |q: &SVector<f64, 6>, contact_of: &SVector<f64, 6>| {
                    reference::forward_kinematics(&p, &mut ws, contact_of);
                    let tc = ws.link_transform(wheel);
                    // body-frame coordinates of the contact point at `contact_of`
                    let local = tc.fixed_view::<3, 3>(0, 0).transpose()
                        * wip_runtime::nalgebra::Vector3::new(0.0, 0.0, -p.r);
                    reference::forward_kinematics(&p, &mut ws, q);
                    let t2 = ws.link_transform(wheel);
                    t2.fixed_view::<3, 3>(0, 0) * local + t2.fixed_view::<3, 1>(0, 3)
                };
                let v = (pos(&(q + qd * h), &q) - pos(&(q - qd * h), &q)) / (2.0 * h);
                worst_slip = worst_slip.max(v.norm());
            }
        }
    }
    assert!(
        (holonomic(&q) - h0).abs() < 1e-9,
        "holonomic constraint drifted by {}",
        holonomic(&q) - h0
    );
    assert!(worst_slip < 1e-8, "contact point slips at {worst_slip} m/s");
}

#[test]
fn chapter_report_conclusions() {
    let lines = chapter_report(100);
    let find = |eq: &str, row: &str, term: &str| {
        lines
            .iter()
            .find(|l| l.equation == eq && l.row == row && l.term == term)
            .unwrap_or_else(|| panic!("{eq} {row} {term}"))
    };
    // Agreement where the chapter is right.
    assert_eq!(find("3.78 / 3.106", "v", "inertia M̄ ν̇").verdict, Verdict::Agrees);
    assert_eq!(find("3.78 / 3.106", "v", "input τ_r").verdict, Verdict::Agrees);
    assert_eq!(find("3.80 / 3.107", "α̇", "inertia M̄ ν̇").verdict, Verdict::Agrees);
    assert_eq!(find("3.80 / 3.107", "α̇", "gravity Ḡ").verdict, Verdict::Agrees);
    // Differences, each accounted for by the named terms to 1e-10.
    for (eq, row, term) in [
        ("3.78 / 3.106", "v", "velocity terms C̄ ν"),
        ("3.79, d = half track", "ω", "inertia M̄ ν̇"),
        ("3.79, d = full track", "ω", "inertia M̄ ν̇"),
        ("3.79, d = half track", "ω", "input τ_r"),
        ("3.97, d = half track", "ω", "input τ_r"),
        ("3.97, d = half track", "ω", "inertia M̄ ν̇"),
        ("3.80 / 3.107", "α̇", "velocity terms C̄ ν"),
        ("3.80 / 3.107", "α̇", "input τ_r"),
    ] {
        let l = find(eq, row, term);
        assert_eq!(l.verdict, Verdict::Explained, "{eq} {row} {term}: {l:?}");
        assert!(l.difference > 1e-3, "{eq} {row} {term}: a real difference, not rounding");
    }
    assert!(
        lines.iter().all(|l| l.verdict != Verdict::Unexplained),
        "every difference must be explained"
    );
}
