//! The wheel-legged robots' set-up: the standing equilibrium at a commanded body height, found on
//! the constraint manifold with the generated functions, and an LQR designed on that manifold.
//!
//! Standing still, a wheel-legged robot's wheels are at rest, so their torques hold nothing and
//! the whole robot balances on its contact point: the body pitch must put the centre of mass
//! straight above it. With ν's first velocity the body pitch θ̇ and the other independent
//! velocities the joints of one leg (and the other leg's hip), S's first column is the rigid
//! rotation of the whole robot about the left contact (joints locked, the wheel rolling), so the
//! generated reduced gravity's first entry Ḡ₀(q) is the gravity moment about the contact, and
//! no input acts on that direction (B̄'s first row is zero at a symmetric pose). The standing
//! pose at height h is the q with z = h, both legs alike, every position constraint φ(q) = 0 and
//! Ḡ₀(q) = 0, solved by Gauss–Newton from the generated `position_residual` and
//! `reduced_gravity`, continued in small steps of height from a pose the leg's geometry gives.

use wip_runtime::control::lqr;
use wip_runtime::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use wip_runtime::{Constrained, ConstrainedPlant, Error};

use super::error::CliError;
use super::scenario::{ControllerKind, Design, Envelope, Scenario};
use crate::{Ascento, Upkie};

/// The start's tilt: the standing robot rotated rigidly about its contact point by this much,
/// rad (forward).
const START_TILT: f64 = 0.1;

/// Steps of the continuation in height, m.
const HEIGHT_STEP: f64 = 0.005;

/// Gauss–Newton on `y` for `residual(y) = 0` (more equations than unknowns allowed when they are
/// consistent), with a central-difference Jacobian; at most 50 iterations, to max |residual| ≤
/// `tolerance`. Returns the final max |residual|.
fn gauss_newton(
    residual: &dyn Fn(&[f64]) -> Vec<f64>,
    y: &mut [f64],
    tolerance: f64,
) -> Result<f64, String> {
    let h = 1e-7;
    for _ in 0..50 {
        let r = residual(y);
        let worst = r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if !worst.is_finite() {
            return Err("the residual is not finite".into());
        }
        if worst <= tolerance {
            return Ok(worst);
        }
        let mut jacobian = DMatrix::<f64>::zeros(r.len(), y.len());
        for j in 0..y.len() {
            let mut plus = y.to_vec();
            let mut minus = y.to_vec();
            plus[j] += h;
            minus[j] -= h;
            let (rp, rm) = (residual(&plus), residual(&minus));
            for i in 0..r.len() {
                jacobian[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
        let step = jacobian
            .svd(true, true)
            .solve(&DVector::from_vec(r), 1e-12)
            .map_err(|e| format!("the Jacobian is singular: {e}"))?;
        for (yj, dj) in y.iter_mut().zip(step.iter()) {
            *yj -= dj;
        }
    }
    let worst = residual(y).iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if worst <= tolerance {
        Ok(worst)
    } else {
        Err(format!("no convergence in 50 iterations (max |residual| {worst:.1e})"))
    }
}

/// The standing equilibrium: the pose `pose(h, y)` built from the unknowns `y` at height `h`,
/// with every position constraint closed, Ḡ₀ = 0 and the `extra` conditions of the leg's shape;
/// continued from `(h0, y0)` (a pose that closes the constraints) to `height`.
fn standing<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    model: &M,
    height: f64,
    (h0, y0): (f64, Vec<f64>),
    pose: &dyn Fn(f64, &[f64]) -> SVector<f64, N>,
    extra: &dyn Fn(&[f64]) -> Vec<f64>,
) -> Result<SVector<f64, N>, String>
where
    M: Constrained<N, NV, NC, NU> + Weight,
{
    let mut y = y0;
    let steps = ((height - h0).abs() / HEIGHT_STEP).ceil().max(1.0) as usize;
    for k in 1..=steps {
        let h = h0 + (height - h0) * k as f64 / steps as f64;
        let residual = |y: &[f64]| {
            let q = pose(h, y);
            let mut r: Vec<f64> = model.position_residual(&q).iter().copied().collect();
            // Ḡ₀ / (m g) is the centre of mass's horizontal offset from the contact, in m as φ.
            r.push(model.reduced_gravity(&q)[0] / model.weight());
            r.extend(extra(y));
            r
        };
        gauss_newton(&residual, &mut y, 1e-13)
            .map_err(|e| format!("no standing pose at a height of {h:.4} m: {e}"))?;
    }
    Ok(pose(height, &y))
}

/// A robot's weight.
trait Weight {
    /// Total mass times gravity, N.
    fn weight(&self) -> f64;
}

impl Weight for Upkie {
    fn weight(&self) -> f64 {
        (self.m_b + 2.0 * (self.m_t + self.m_s + self.m_w)) * self.g
    }
}

impl Weight for Ascento {
    fn weight(&self) -> f64 {
        (self.m_b + 2.0 * (self.m_1 + self.m_2 + self.m_3 + self.m_w)) * self.g
    }
}

/// The heights (m) at which the Upkie's hips can stand: the legs between 40 % and 88 % of their
/// full length (at 0.365 m, 90 %, the run from the tilted start diverges: the legs near the
/// straight, singular pose).
pub fn upkie_heights(model: &Upkie) -> (f64, f64) {
    let reach = model.l_t + model.l_s;
    (model.r + 0.4 * reach, model.r + 0.88 * reach)
}

/// The Upkie standing at hip height `height` (m): both legs alike, the wheel axle on the body's
/// z axis (l_t sin hip + l_s sin(hip + knee) = 0, so hip = −knee/2 for equal links: the leg
/// shape Upkie's own controller keeps), knees bent forward, the body pitched to put the centre
/// of mass over the contact; x = 0 and the wheel angles 0.
///
/// # Errors
/// The height outside [`upkie_heights`], or no pose found there.
pub fn upkie_standing(model: &Upkie, height: f64) -> Result<SVector<f64, 9>, String> {
    let (lower, upper) = upkie_heights(model);
    if !(lower..=upper).contains(&height) {
        return Err(format!(
            "--height {height}: the Upkie's hips stand from {lower:.3} m to {upper:.3} m above \
             the ground with these links (40 % to 88 % of the legs' length)"
        ));
    }
    let (l_t, l_s) = (model.l_t, model.l_s);
    let pose = |h: f64, y: &[f64]| SVector::from([0.0, h, y[0], y[1], y[2], 0.0, y[1], y[2], 0.0]);
    // Straight down the body's axis at θ = 0 the leg's hip–axle distance d = h − r gives, by
    // the law of cosines, the knee; the hip then puts the axle on the axis.
    let h0 = model.r + 0.7 * (l_t + l_s);
    let d = h0 - model.r;
    let knee = ((d * d - l_t * l_t - l_s * l_s) / (2.0 * l_t * l_s)).clamp(-1.0, 1.0).acos();
    let hip = -(l_s * knee.sin()).atan2(l_t + l_s * knee.cos());
    let axis = move |y: &[f64]| vec![l_t * y[1].sin() + l_s * (y[1] + y[2]).sin()];
    standing(model, height, (h0, vec![0.0, hip, knee]), &pose, &axis)
}

/// The heights (m) at which the Ascento's hips can stand: the crank from about 30° to about 65°
/// forward of the body's axis with the default links (higher, the cranks near the vertical,
/// where they stop setting the wheels' height, `NULL_SPACE_SINGULAR`; lower, the body leans
/// forward to keep the centre of mass over the wheels and the cranks run into the loop's fold).
pub fn ascento_heights(model: &Ascento) -> (f64, f64) {
    let base = model.r + model.l_2;
    (base + 0.72 * model.l_1, base + model.l_1)
}

/// The Ascento standing at hip height `height` (m): both legs alike, every loop closed, the
/// wheels on the ground, the body pitched to put the centre of mass over the contact; x = 0 and
/// the wheel angles 0. The four-bar leaves one degree of freedom per leg, so the height, the
/// loops, the contact and Ḡ₀ = 0 fix (θ, hip, knee, rock) with nothing more.
///
/// # Errors
/// The height outside [`ascento_heights`], or no pose found there.
pub fn ascento_standing(model: &Ascento, height: f64) -> Result<SVector<f64, 11>, String> {
    let (lower, upper) = ascento_heights(model);
    if !(lower..=upper).contains(&height) {
        return Err(format!(
            "--height {height}: the Ascento's hips stand from {lower:.3} m to {upper:.3} m \
             above the ground with these links"
        ));
    }
    let pose = |h: f64, y: &[f64]| {
        SVector::from([0.0, h, y[0], y[1], y[2], y[3], 0.0, y[1], y[2], y[3], 0.0])
    };
    // The continuation starts mid-range from the default links' standing pose there (θ, hip,
    // knee, rock = 5°, −50°, 34°, −52°, found offline), which Gauss–Newton refines for the
    // links given.
    let h0 = model.r + model.l_2 + 0.83 * model.l_1;
    let y0 = [5.1f64, -50.0, 34.3, -52.2].map(f64::to_radians).to_vec();
    standing(model, height, (h0, y0), &pose, &|_| Vec::new())
}

/// The standing pose tilted by `angle` (rad): the body pitched with the joints held, the
/// height re-solved so that the wheels stay on the ground (the whole robot turned about its
/// contact point, which the rolling wheels allow).
fn tilted<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    model: &M,
    standing: &SVector<f64, N>,
    angle: f64,
) -> Result<SVector<f64, N>, String>
where
    M: Constrained<N, NV, NC, NU>,
{
    let mut q = *standing;
    q[2] += angle;
    let mut z = [q[1]];
    let residual = |z: &[f64]| {
        let mut q = q;
        q[1] = z[0];
        model.position_residual(&q).iter().copied().collect()
    };
    gauss_newton(&residual, &mut z, 1e-13)?;
    q[1] = z[0];
    Ok(q)
}

/// LQR on the constraint manifold: the state (q_I, ν), q_I the coordinates ν names (whose rates
/// ν are, H S = I), of dimension `NR = 2 NV`; `Q = diag(weights)`, `R = r I`.
///
/// The linearization in (q, ν) has directions off the manifold (a change of z alone lifts a
/// wheel), which no input can reach and which drive ν̇: neither `lqr` nor `lqr_subset` applies.
/// On the manifold δq = S(q*) δq_I, and at rest δq̇_I = H (∂(Sν)/∂q δq + S δν) = δν, so with
/// T = diag(S, I) and P = diag(H, I) the reduced system is (P A T, P B) and the gain on the full
/// state K P (zero on the dependent coordinates).
pub(crate) fn manifold_lqr<
    M,
    const N: usize,
    const NV: usize,
    const NC: usize,
    const NU: usize,
    const NX: usize,
    const NR: usize,
>(
    model: M,
    weights: [f64; NR],
    r: f64,
) -> Design<NX, NU>
where
    M: Constrained<N, NV, NC, NU> + 'static,
{
    Box::new(move |lin| {
        if NR != 2 * NV || NX != N + NV {
            return Err(Error::InvalidArgument {
                what: "weights",
                reason: "one weight per independent coordinate and per independent velocity",
            });
        }
        let mut p = SMatrix::<f64, NR, NX>::zeros();
        for (i, name) in M::VELOCITIES.iter().enumerate() {
            let j =
                M::COORDINATES.iter().position(|c| c == name).ok_or(Error::InvalidArgument {
                    what: "velocities",
                    reason: "each independent velocity must be a coordinate's rate",
                })?;
            p[(i, j)] = 1.0;
            p[(NV + i, N + i)] = 1.0;
        }
        let q = lin.x.fixed_rows::<N>(0).into_owned();
        let s = model.null_space_basis(&q);
        let mut t = SMatrix::<f64, NX, NR>::zeros();
        t.view_mut((0, 0), (N, NV)).copy_from(&s);
        for i in 0..NV {
            t[(N + i, NV + i)] = 1.0;
        }
        let a = p * lin.a * t;
        let b = p * lin.b;
        let q_weights = SMatrix::<f64, NR, NR>::from_diagonal(&SVector::from(weights));
        let gain = lqr(&a, &b, &q_weights, &(SMatrix::<f64, NU, NU>::identity() * r))?.gain;
        Ok(gain * p)
    })
}

/// `(a, b, c)` in degrees, one decimal.
fn degrees(values: &[f64]) -> String {
    let items: Vec<String> = values.iter().map(|x| format!("{:.1}°", x.to_degrees())).collect();
    items.join(", ")
}

/// The Upkie balancing at hip height `height` (m) from a 0.1 rad (5.7°) forward tilt.
pub(crate) fn upkie(
    model: Upkie,
    height: f64,
) -> Result<Scenario<ConstrainedPlant<Upkie, 9, 5, 4, 6>, 9, 5, 6, 14>, CliError> {
    let standing = upkie_standing(&model, height).map_err(CliError::input)?;
    model
        .try_null_space_basis(&standing, 1e-9)
        .map_err(|e| CliError::input(format!("--height {height}: {e}")))?;
    let start = tilted(&model, &standing, START_TILT).map_err(CliError::input)?;
    let mut s = Scenario::constrained(model.clone());
    s.set_point = standing;
    s.q0 = start;
    let weights = [100.0, 10.0, 10.0, 10.0, 0.01, 1.0, 1.0, 1.0, 1.0, 1.0];
    s.lqr = manifold_lqr::<Upkie, 9, 5, 4, 6, 14, 10>(model, weights, 1.0);
    s.lqr_description = format!(
        "on the constraint manifold (θ, hip_l, knee_l, hip_r, spin_l, ν) about the standing \
         pose at z = {height} m (θ, hip, knee = {}), Q = diag(100, 10, 10, 10, 0.01, 1, 1, 1, \
         1, 1), R = I",
        degrees(&[standing[2], standing[3], standing[4]])
    );
    s.limit = 16.0;
    s.tilt = Some(2);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.solve_tilt = false;
    s.default_controller = ControllerKind::Lqr;
    Ok(s)
}

/// The Ascento balancing at hip height `height` (m) from a 0.1 rad (5.7°) forward tilt.
pub(crate) fn ascento(
    model: Ascento,
    height: f64,
) -> Result<Scenario<ConstrainedPlant<Ascento, 11, 3, 8, 4>, 11, 3, 4, 14>, CliError> {
    let standing = ascento_standing(&model, height).map_err(CliError::input)?;
    model
        .try_null_space_basis(&standing, 1e-9)
        .map_err(|e| CliError::input(format!("--height {height}: {e}")))?;
    let start = tilted(&model, &standing, START_TILT).map_err(CliError::input)?;
    let mut s = Scenario::constrained(model.clone());
    s.set_point = standing;
    s.q0 = start;
    let weights = [100.0, 10.0, 0.01, 1.0, 1.0, 1.0];
    s.lqr = manifold_lqr::<Ascento, 11, 3, 8, 4, 14, 6>(model, weights, 1.0);
    s.lqr_description = format!(
        "on the constraint manifold (θ, hip_l, spin_l, ν) about the standing pose at z = \
         {height} m (θ, hip, knee, rock = {}), Q = diag(100, 10, 0.01, 1, 1, 1), R = I",
        degrees(&[standing[2], standing[3], standing[4], standing[5]])
    );
    s.limit = 16.0;
    s.tilt = Some(2);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.solve_tilt = false;
    s.default_controller = ControllerKind::Lqr;
    Ok(s)
}
