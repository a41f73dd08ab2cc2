//! The implicit midpoint rule in canonical coordinates: a symplectic, symmetric integrator for
//! long unforced runs.

use nalgebra::SVector;

use super::math::abs;
use super::rk4::clamp_step;
use super::system::CanonicalSystem;
use super::{Integrator, IntegratorStats};
use crate::error::Error;

/// The implicit midpoint rule applied to Hamilton's equations in canonical coordinates
/// `(q, p)`, `p = M(q) q̇`, with fixed step `h` (s):
///
/// `q₊ = q + h M(q̄)⁻¹ p̄`, `p₊ = p + h ṗ(t + h/2, q̄, M(q̄)⁻¹ p̄)`, with `q̄ = (q + q₊)/2`,
/// `p̄ = (p + p₊)/2` and `ṗ = Cᵀ q̇ − G + B u + d` ([`super::CanonicalPlant`]).
///
/// It is the one-stage Gauss collocation method: of order 2, symmetric, and symplectic for
/// Hamiltonian systems in canonical coordinates (Hairer, Lubich & Wanner, *Geometric Numerical
/// Integration*, 2nd ed., 2006, §VI.3–VI.4). By backward error analysis (ibid., §IX.8) an
/// unforced run then conserves a modified energy `H̃ = H + O(h²)` over
/// exponentially long times: the energy error oscillates at O(h²) without secular drift. The
/// split `(q, q̇)` form would not be symplectic when M depends on q, hence the momentum form.
///
/// The implicit equations are solved by fixed-point iteration from an explicit Euler
/// predictor, which contracts when `h` is small compared with the system's fastest time scale
/// (`h ‖∂f/∂y‖ < 2`); iteration stops when the update is below `tolerance · (1 + |y_i|)` in
/// every component, or fails with [`Error::NoConvergence`] after `max_iterations`. It also stops
/// when the update no longer shrinks while it is below `STAGNATION` (1e4) times the tolerance: the
/// iterates have reached the rounding floor of the map (Hairer, Lubich & Wanner, §VIII.6.1:
/// iterate until the increment vanishes or stops decreasing), which can lie above the tolerance.
/// A two-link arm that has spun to 300 rad shows it: one ulp of that angle (5.7e-14) flips the
/// iterates between two neighbours 1.2e-14 apart for ever, at a tolerance of 1e-14.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitMidpoint {
    /// Step size `h`, s.
    pub step: f64,
    /// Relative convergence tolerance of the fixed-point iteration (default `1e-14`).
    pub tolerance: f64,
    /// Iteration limit per step (default 100).
    pub max_iterations: usize,
    stats: IntegratorStats,
}

impl ImplicitMidpoint {
    /// The implicit midpoint rule with step `h` (s) and the default iteration settings.
    pub fn new(step: f64) -> Self {
        Self { step, tolerance: 1e-14, max_iterations: 100, stats: IntegratorStats::default() }
    }
}

/// How far above the tolerance an update that stopped shrinking is still accepted as the
/// rounding floor (see [`ImplicitMidpoint`]): 1e-10 relative at the default tolerance, where one
/// ulp of an angle of 1e5 rad is 1.5e-11.
pub const STAGNATION: f64 = 1.0e4;

/// `max_i |a_i − b_i| / (1 + |b_i|)`.
fn relative_change<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> f64 {
    a.iter().zip(b.iter()).fold(0.0, |m, (x, y)| m.max(abs(x - y) / (1.0 + abs(*y))))
}

impl<S, const N: usize> Integrator<S, N, N> for ImplicitMidpoint
where
    S: CanonicalSystem<N> + ?Sized,
{
    fn step(
        &mut self,
        system: &S,
        t: f64,
        q: &mut SVector<f64, N>,
        v: &mut SVector<f64, N>,
        t_end: f64,
    ) -> Result<f64, Error> {
        if !(self.step > 0.0 && self.step.is_finite()) {
            return Err(Error::InvalidArgument { what: "step", reason: "must be positive" });
        }
        let (h, last) = clamp_step(t, t_end, self.step);
        let t_mid = t + 0.5 * h;
        let p0 = system.momentum(q, v);
        // Explicit Euler predictor.
        let mut q1 = *q + *v * h;
        let mut p1 = p0 + system.momentum_rate(t, q, v)? * h;
        self.stats.evaluations += 1;
        let mut previous = f64::INFINITY;
        for iteration in 1..=self.max_iterations {
            let q_mid = (*q + q1) * 0.5;
            let v_mid = system.velocity(&q_mid, &((p0 + p1) * 0.5))?;
            let q_next = *q + v_mid * h;
            let p_next = p0 + system.momentum_rate(t_mid, &q_mid, &v_mid)? * h;
            self.stats.evaluations += 1;
            let change = relative_change(&q_next, &q1).max(relative_change(&p_next, &p1));
            q1 = q_next;
            p1 = p_next;
            let floor = change >= previous && change <= STAGNATION * self.tolerance;
            previous = change;
            if change <= self.tolerance || floor {
                let v1 = system.velocity(&q1, &p1)?;
                *q = q1;
                *v = v1;
                self.stats.steps += 1;
                return Ok(if last { t_end } else { t + h });
            }
            if !change.is_finite() || iteration == self.max_iterations {
                break;
            }
        }
        Err(Error::NoConvergence { what: "implicit midpoint", iterations: self.max_iterations })
    }

    fn reset(&mut self) {}

    fn stats(&self) -> IntegratorStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use core::cell::Cell;

    use super::*;
    use crate::simulate::OdeSystem;

    /// A unit oscillator, `H = (p² + q²)/2`, whose force is off by `±noise`, alternating from
    /// one evaluation to the next: a map with a rounding floor of about `h · noise`.
    struct NoisyOscillator {
        noise: f64,
        calls: Cell<u64>,
    }

    impl OdeSystem<1, 1> for NoisyOscillator {
        fn derivatives(
            &self,
            t: f64,
            q: &SVector<f64, 1>,
            v: &SVector<f64, 1>,
        ) -> Result<(SVector<f64, 1>, SVector<f64, 1>), Error> {
            Ok((*v, self.momentum_rate(t, q, v)?))
        }
    }

    impl CanonicalSystem<1> for NoisyOscillator {
        fn momentum(&self, _: &SVector<f64, 1>, v: &SVector<f64, 1>) -> SVector<f64, 1> {
            *v
        }
        fn velocity(
            &self,
            _: &SVector<f64, 1>,
            p: &SVector<f64, 1>,
        ) -> Result<SVector<f64, 1>, Error> {
            Ok(*p)
        }
        fn momentum_rate(
            &self,
            _: f64,
            q: &SVector<f64, 1>,
            _: &SVector<f64, 1>,
        ) -> Result<SVector<f64, 1>, Error> {
            let k = self.calls.get();
            self.calls.set(k + 1);
            let sign = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
            Ok(-*q + SVector::from([sign * self.noise]))
        }
    }

    fn one_step(noise: f64) -> Result<f64, Error> {
        let system = NoisyOscillator { noise, calls: Cell::new(0) };
        let (mut q, mut v) = (SVector::from([1.0]), SVector::from([0.0]));
        ImplicitMidpoint::new(0.1).step(&system, 0.0, &mut q, &mut v, 1.0)
    }

    /// Noise of 1e-12 at h = 0.1 keeps the iterates 2e-13 apart, above the tolerance of 1e-14 but
    /// at the floor: the step is taken. Noise of 1e-7 (updates of 2e-8, past the 1e-10 that
    /// stagnation accepts) is not a floor, and the step fails as before.
    #[test]
    fn a_step_stops_at_the_rounding_floor_and_not_above_it() {
        assert_eq!(one_step(0.0).unwrap(), 0.1);
        assert_eq!(one_step(1e-12).unwrap(), 0.1);
        assert!(matches!(
            one_step(1e-7),
            Err(Error::NoConvergence { what: "implicit midpoint", iterations: 100 })
        ));
    }
}
