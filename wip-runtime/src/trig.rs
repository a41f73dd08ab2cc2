//! `sin` and `cos` of one angle in one inlined call, for the generated code's `f64` path.
//!
//! Every generated function starts with the sines and cosines of its joint angles. Through
//! `f64::sin_cos` they are an out-of-line call each (LLVM fuses the pair into glibc's `sincos`),
//! 38–54 ns a pair on the test machine in a loop of their own; here the reduction is shared and
//! the two polynomials are straight-line code the compiler interleaves with the caller's, 22–28 ns
//! in the same loop. In the generated functions the gain measured about a tenth (see the README's
//! comparison with Pinocchio).
//!
//! Method (Cody and Waite, *Software Manual for the Elementary Functions*, 1980, ch. 8): with
//! `k` the integer nearest `x · 2/π`, `r = x − k π/2` lies in `[−π/4, π/4]`, computed as
//! `((x − k P1) − k P2) − k P3` with `π/2 = P1 + P2 + P3` (P1 and P2 of 33 significant bits, so
//! `k P1` and `k P2` are exact for `|k| < 2²⁰`; the three parts differ from π/2 by 1e-37). On
//! that interval the Taylor series, to r¹⁷ for the sine and r¹⁶ for the cosine, is within 1e-19
//! and 2e-18 of the functions (the first omitted terms at π/4), below a tenth of an ulp, so the
//! result is off by the rounding of the final sums, about an ulp; the quadrant `k mod 4` swaps
//! and negates. Outside `|x| ≤ 1e5` (a wheel after 10 km at 10 cm radius), and for NaN and
//! infinities, the platform's functions take over.

/// The parts of π/2 (see the module docs): `0x1.921fb544p0`, `0x1.0b4611a6p-34` and the rest.
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds a number below 2⁵¹ to the nearest integer, and
/// the sum's low mantissa bits hold that integer modulo 4.
const ROUNDER: f64 = 6_755_399_441_055_744.0;
/// Beyond this the reduction's `k P1` would need more care; the platform's functions take over.
const REDUCED_RANGE: f64 = 1.0e5;

/// Taylor coefficients of `sin r / r − 1` in `z = r²`: `−1/3!, 1/5!, …, 1/17!`.
const SIN: [f64; 8] = [
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5_040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    -1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];
/// Taylor coefficients of `(cos r − 1 + z/2) / z²` in `z = r²`: `1/4!, −1/6!, …, 1/16!`.
const COS: [f64; 7] = [
    1.0 / 24.0,
    -1.0 / 720.0,
    1.0 / 40_320.0,
    -1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    -1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// `c[0] + z (c[1] + z (c[2] + …))`, written out and always inlined. In a generated function of
/// thousands of operations LLVM's inliner declines calls it may decline (a slice fold here was
/// 11 % of the comparison's whole run, out of line), and an out-of-line call there costs more
/// than the polynomial: every floating-point register is caller-saved, so all the caller's live
/// values are spilled around it.
macro_rules! horner {
    ($z:expr, $c:expr; $i:literal) => { $c[$i] };
    ($z:expr, $c:expr; $i:literal, $($rest:literal),+) => {
        $c[$i] + $z * horner!($z, $c; $($rest),+)
    };
}

/// Out of line, so that the hundreds of inlined call sites carry a call, not the platform's code.
#[cold]
#[inline(never)]
fn platform_sin_cos(x: f64) -> (f64, f64) {
    <f64 as nalgebra::ComplexField>::sin_cos(x)
}

/// `(sin x, cos x)`.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    let magnitude = f64::from_bits(x.to_bits() & !(1 << 63));
    // NaN fails the comparison too.
    if magnitude.is_nan() || magnitude > REDUCED_RANGE {
        return platform_sin_cos(x);
    }
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUNDER;
    let quadrant = shifted.to_bits() & 3;
    let k = shifted - ROUNDER;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let s = r + r * z * horner!(z, SIN; 0, 1, 2, 3, 4, 5, 6, 7);
    let c = 1.0 - 0.5 * z + z * z * horner!(z, COS; 0, 1, 2, 3, 4, 5, 6);
    // Quadrant 1: (cos r, −sin r); 2: (−sin r, −cos r); 3: (−cos r, sin r).
    let (a, b) = if quadrant & 1 == 0 { (s, c) } else { (c, s) };
    let sin = f64::from_bits(a.to_bits() ^ ((quadrant & 2) << 62));
    let cos = f64::from_bits(b.to_bits() ^ (((quadrant + 1) & 2) << 62));
    (sin, cos)
}

/// `(sin x, cos x)` for any scalar: [`sin_cos_f64`] for `f64`, the scalar's own otherwise (f32,
/// dual numbers). The type test is resolved at compile time.
#[inline(always)]
pub fn sin_cos<T: crate::Scalar>(x: T) -> (T, T) {
    use core::any::Any;
    if let Some(&v) = (&x as &dyn Any).downcast_ref::<f64>() {
        let (s, c) = sin_cos_f64(v);
        if let (Some(&s), Some(&c)) =
            ((&s as &dyn Any).downcast_ref::<T>(), (&c as &dyn Any).downcast_ref::<T>())
        {
            return (s, c);
        }
    }
    <T as nalgebra::ComplexField>::sin_cos(x)
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// The platform's functions, for comparison, and the larger of the two errors in ulps of
    /// the larger of the value and 2⁻⁵⁰ (near a zero of sin or cos an absolute error of 1e-16 is
    /// what any method gives: the argument itself is only known to half an ulp).
    fn ulps(x: f64) -> f64 {
        let (s, c) = sin_cos_f64(x);
        let (rs, rc) = (x.sin(), x.cos());
        let err = |a: f64, b: f64| (a - b).abs() / (b.abs().max(2f64.powi(-50)) * f64::EPSILON);
        err(s, rs).max(err(c, rc))
    }

    #[test]
    fn agrees_with_the_platform_to_an_ulp_or_two() {
        let mut rng = wip_rng::Rng::new(17);
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            worst = worst.max(ulps(rng.uniform(-7.0, 7.0)));
        }
        for _ in 0..50_000 {
            worst = worst.max(ulps(rng.uniform(-1.0e5, 1.0e5)));
        }
        assert!(worst <= 2.0, "{worst} ulps from the platform's sin/cos");
    }

    #[test]
    fn quadrant_edges_small_and_exact_arguments() {
        let mut worst: f64 = 0.0;
        for k in -40_000i32..40_000 {
            let x = f64::from(k) * core::f64::consts::FRAC_PI_4;
            for d in [-1.0e-9, -1.0e-15, 0.0, 1.0e-15, 1.0e-9] {
                worst = worst.max(ulps(x + d));
            }
        }
        assert!(worst <= 2.0, "{worst} ulps near multiples of π/4");
        assert_eq!(sin_cos_f64(0.0), (0.0, 1.0));
        let (s, c) = sin_cos_f64(1.0e-300);
        assert_eq!((s, c), (1.0e-300, 1.0));
    }

    #[test]
    fn outside_the_range_the_platform_answers() {
        for x in [1.0e5 + 1.0, -3.0e7, 1.0e300, f64::MAX] {
            assert_eq!(sin_cos_f64(x), (x.sin(), x.cos()), "{x}");
        }
        let (s, c) = sin_cos_f64(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos_f64(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn every_scalar_gets_its_own_sine() {
        let (s, c) = sin_cos(0.5f32);
        assert!(
            (s - 0.5f32.sin()).abs() <= f32::EPSILON && (c - 0.5f32.cos()).abs() <= f32::EPSILON
        );
        assert_eq!(sin_cos(0.5f64), sin_cos_f64(0.5));
    }
}
