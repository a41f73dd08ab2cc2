//! The recursive forms (composite rigid bodies, Newton–Euler) against the Lagrangian ones (trace
//! formula 3.48, Christoffel symbols 3.57/3.60, G = ∂P/∂q) for every model the `models` crate
//! ships: two independent derivations of the same quantities, evaluated at seeded random
//! parameters and states.

use wip_derive_core::check::from_derive_input;
use wip_derive_core::dynamics::derive;
use wip_derive_core::sym::eval::Env;
use wip_rng::Rng;

mod common;
use common::models;

#[test]
fn recursive_forms_equal_the_lagrangian_ones_for_every_model() {
    let inputs = models();
    assert!(inputs.len() >= 12, "found only {} models", inputs.len());
    let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
    let mut compared = 0;
    for input in &inputs {
        let model = from_derive_input(input).unwrap_or_else(|_| panic!("{} checks", input.ident));
        let d = derive(&model).unwrap_or_else(|_| panic!("{} derives", input.ident));
        let n = d.n;
        // Models past `LAGRANGIAN_MAX_JOINTS` have no closed form to compare with; the tests
        // crate checks them against the numerical reference and finite differences of M.
        let Some(lag) = d.lagrangian.as_ref() else { continue };
        compared += 1;
        for _ in 0..3 {
            // Positive values keep masses and radii away from zero (divisions by r).
            let params: Vec<f64> =
                (0..model.parameters.len()).map(|_| rng.uniform(0.2, 2.0)).collect();
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let env = Env { params: &params, q: &q, qd: &qd };
            let mut scale = 1.0f64;
            let mut worst = 0.0f64;
            for j in 0..n {
                for k in 0..n {
                    let lag = d.sym.eval(&lag.mass_matrix[j][k], &env);
                    let rec = d.sym.eval(&d.recursive.mass_matrix[j][k], &env);
                    scale = scale.max(lag.abs());
                    worst = worst.max((lag - rec).abs());
                }
            }
            assert!(
                worst <= 1e-11 * scale,
                "{}: composite-rigid-body M differs from eq. 3.48 by {worst:e} (scale {scale:e})",
                input.ident
            );
            let mut scale = 1.0f64;
            let mut worst = 0.0f64;
            for k in 0..n {
                let lag =
                    d.sym.eval(&lag.coriolis_vector[k], &env) + d.sym.eval(&d.gravity[k], &env);
                let rec = d.sym.eval(&d.recursive.nonlinear_effects[k], &env);
                scale = scale.max(lag.abs());
                worst = worst.max((lag - rec).abs());
                let g = d.sym.eval(&d.gravity[k], &env);
                worst = worst.max((g - d.sym.eval(&d.recursive.gravity[k], &env)).abs());
            }
            assert!(
                worst <= 1e-11 * scale,
                "{}: Newton–Euler C q̇ + G differs from eqs. 3.60 and 3.58 by {worst:e} \
                 (scale {scale:e})",
                input.ident
            );
            let mut scale = 1.0f64;
            let mut worst = 0.0f64;
            for k in 0..n {
                let lag_value = d.sym.eval(&lag.coriolis_vector[k], &env);
                let rec = d.sym.eval(&d.recursive.coriolis_vector[k], &env);
                scale = scale.max(lag_value.abs());
                worst = worst.max((lag_value - rec).abs());
                for j in 0..n {
                    let lag = d.sym.eval(&lag.coriolis_matrix[k][j], &env);
                    let rec = d.sym.eval(&d.recursive.coriolis_matrix[k][j], &env);
                    scale = scale.max(lag.abs());
                    worst = worst.max((lag - rec).abs());
                }
            }
            assert!(
                worst <= 1e-11 * scale,
                "{}: the recursive Christoffel C (Echeandia-Wensing) or Newton-Euler C q̇ differs \
                 from eqs. 3.57/3.60 by {worst:e} (scale {scale:e})",
                input.ident
            );
        }
    }
    assert!(compared >= 14, "only {compared} models have the Lagrangian forms to compare with");
}

#[test]
fn newton_euler_regressor_times_standard_parameters_is_the_inverse_dynamics() {
    let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
    let mut checked = 0;
    for input in &models() {
        let model = from_derive_input(input).unwrap_or_else(|_| panic!("{} checks", input.ident));
        let d = derive(&model).unwrap_or_else(|_| panic!("{} derives", input.ident));
        let Some(r) = &d.regressor else { continue };
        let Some(columns) = &r.recursive else { continue };
        let Some(lag) = d.lagrangian.as_ref() else { continue };
        checked += 1;
        let n = d.n;
        for _ in 0..3 {
            let params: Vec<f64> =
                (0..model.parameters.len()).map(|_| rng.uniform(0.2, 2.0)).collect();
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
            // q̇ then q̈: the regressor reads q̈ as the velocity atoms n + j.
            let rates: Vec<f64> = (0..2 * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let env = Env { params: &params, q: &q, qd: &rates };
            let standard: Vec<f64> = r.standard.iter().map(|p| d.sym.eval(p, &env)).collect();
            let mut scale = 1.0f64;
            let mut worst = 0.0f64;
            for k in 0..n {
                let y: f64 =
                    columns.iter().zip(&standard).map(|(c, p)| d.sym.eval(&c[k], &env) * p).sum();
                let mut tau =
                    d.sym.eval(&lag.coriolis_vector[k], &env) + d.sym.eval(&d.gravity[k], &env);
                for j in 0..n {
                    tau += d.sym.eval(&lag.mass_matrix[k][j], &env) * rates[n + j];
                }
                scale = scale.max(tau.abs());
                worst = worst.max((y - tau).abs());
            }
            assert!(
                worst <= 1e-11 * scale,
                "{}: Y P differs from M q̈ + C q̇ + G by {worst:e} (scale {scale:e})",
                input.ident
            );
        }
    }
    assert!(checked >= 2, "only {checked} models have a Newton–Euler regressor");
}
