//! `sin` and `cos` of one angle in one inlined call, for the generated code's `f64` path.
//!
//! Every generated function starts with the sines and cosines of its joint angles. Through
//! `f64::sin_cos` they are an out-of-line call each (LLVM fuses the pair into glibc's `sincos`),
//! 38–54 ns a pair on the test machine in a loop of their own; here the reduction is shared and
//! the two polynomials are straight-line code the compiler interleaves with the caller's, 22–28 ns
//! in the same loop. In the generated functions the first version gained only about a tenth,
//! because its polynomials stayed out-of-line calls there (see [`estrin8`]); written out, G took
//! 0.42–0.78 of the time (the README's comparison with Pinocchio). The generated functions now
//! take the sines and cosines of all their joint angles from one [`sin_cos_all`], whose loop
//! the compiler vectorises, each result bit for bit the same as [`sin_cos_f64`]'s.
//!
//! Method (Cody and Waite, *Software Manual for the Elementary Functions*, 1980, ch. 8): with
//! `k` the integer nearest `x · 2/π`, `r = x − k π/2` lies in `[−π/4, π/4]`, computed as
//! `((x − k P1) − k P2) − k P3` with `π/2 = P1 + P2 + P3` (P1 and P2 of 33 significant bits, so
//! `k P1` and `k P2` are exact for `|k| < 2²⁰`; the three parts differ from π/2 by 1e-37). On
//! that interval the Taylor series, to r¹⁷ for the sine and r¹⁶ for the cosine, is within 1e-19
//! and 2e-18 of the functions (the first omitted terms at π/4), below a tenth of an ulp, so the
//! result is off by the rounding of the final sums, about an ulp; the quadrant `k mod 4` swaps
//! and negates. The polynomials are evaluated by Estrin's scheme, with fused multiply-adds where
//! the target has them: in an interleaved A/B of the Pinocchio comparison binaries (12 rounds,
//! `-C target-cpu=native`) G took 0.77–0.88 of the time it took with Horner's rule. Outside
//! `|x| ≤ 1e5` (a wheel after 10 km at 10 cm radius), and for NaN and infinities, the platform's
//! functions take over.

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

/// `a · b + c`: fused, with one rounding, where the target has FMA (and `std`, whose
/// `f64::mul_add` it is; without the instruction that would be a call into a software `fma`);
/// `a * b + c` otherwise. The one definition of the fused path, for [`sin_cos_f64`] and
/// [`crate::__private::mul_add`].
#[inline(always)]
pub(crate) fn madd(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(all(target_feature = "fma", feature = "std"))]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(all(target_feature = "fma", feature = "std")))]
    {
        a * b + c
    }
}

/// `Σ c_i zⁱ` for eight coefficients by Estrin's scheme: pairs `c_2k + c_2k+1 z`, combined with
/// `z²` and then `z⁴` (computed alongside), three dependent multiply-adds where Horner's rule
/// takes seven in a row. In a generated function every joint's sine waits on this, so its latency, not its
/// operation count, is what a short function pays. Written out and always inlined: a slice fold
/// here stayed out of line in the large generated functions (11 % of the Pinocchio comparison's
/// whole run) and every call spilled the caller's live registers, all of them caller-saved.
#[inline(always)]
fn estrin8(z: f64, z2: f64, z4: f64, c: &[f64; 8]) -> f64 {
    let low = madd(madd(c[3], z, c[2]), z2, madd(c[1], z, c[0]));
    let high = madd(madd(c[7], z, c[6]), z2, madd(c[5], z, c[4]));
    madd(high, z4, low)
}

/// The same for seven coefficients.
#[inline(always)]
fn estrin7(z: f64, z2: f64, z4: f64, c: &[f64; 7]) -> f64 {
    let low = madd(madd(c[3], z, c[2]), z2, madd(c[1], z, c[0]));
    let high = madd(c[6], z2, madd(c[5], z, c[4]));
    madd(high, z4, low)
}

/// Out of line, so that the hundreds of inlined call sites carry a call, not the platform's code.
#[cold]
#[inline(never)]
fn platform_sin_cos(x: f64) -> (f64, f64) {
    <f64 as nalgebra::ComplexField>::sin_cos(x)
}

/// `(sin x, cos x)` for `|x| ≤ REDUCED_RANGE`, without a branch: the quadrant's swap and signs are
/// bit selections, so a loop of these (in [`sin_cos_f64_all`]) vectorises.
#[inline(always)]
fn reduced(x: f64) -> (f64, f64) {
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUNDER;
    let quadrant = shifted.to_bits() & 3;
    let k = shifted - ROUNDER;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    let (z2, z4) = (z * z, (z * z) * (z * z));
    let s = madd(r * z, estrin8(z, z2, z4, &SIN), r);
    let c = madd(z2, estrin7(z, z2, z4, &COS), madd(-0.5, z, 1.0));
    // Quadrant 1: (cos r, −sin r); 2: (−sin r, −cos r); 3: (−cos r, sin r).
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let (a, b) = ((sb & !swap) | (cb & swap), (cb & !swap) | (sb & swap));
    let sin = f64::from_bits(a ^ ((quadrant & 2) << 62));
    let cos = f64::from_bits(b ^ (((quadrant + 1) & 2) << 62));
    (sin, cos)
}

/// Whether the reduction covers `x` (NaN fails the comparison too).
#[inline(always)]
fn in_range(x: f64) -> bool {
    f64::from_bits(x.to_bits() & !(1 << 63)) <= REDUCED_RANGE
}

/// `(sin x, cos x)`.
///
/// Inlined only in builds without debug assertions (release): its 45 operations at each of the
/// thousands of call sites in a test build at opt-level 1 cost a clean `cargo test` about a
/// minute of compiling `wip-models` (its test build took 165 s inlined, 118 s out of line), for
/// tests that run in seconds.
#[cfg_attr(not(debug_assertions), inline(always))]
#[cfg_attr(debug_assertions, inline(never))]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    if !in_range(x) {
        return platform_sin_cos(x);
    }
    reduced(x)
}

/// The sines and cosines of `K` angles, each exactly [`sin_cos_f64`]'s. Where every angle is in
/// the reduction's range (one test for all of them) the reductions and polynomials run as one
/// loop, which the compiler vectorises: 30 angles took 0.38–0.50 of the time of 30 inlined
/// [`sin_cos_f64`]s at `-C target-cpu=native` (four lanes, fused multiply-adds) and 0.68–0.80 at
/// rustc's default x86-64 target (two lanes), medians of 21 batches in a loop of their own.
#[cfg_attr(not(debug_assertions), inline)]
#[cfg_attr(debug_assertions, inline(never))]
pub fn sin_cos_f64_all<const K: usize>(x: &[f64; K]) -> ([f64; K], [f64; K]) {
    let (mut sin, mut cos) = ([0.0; K], [0.0; K]);
    if x.iter().fold(true, |all, &v| all & in_range(v)) {
        for i in 0..K {
            (sin[i], cos[i]) = reduced(x[i]);
        }
    } else {
        for i in 0..K {
            (sin[i], cos[i]) = sin_cos_f64(x[i]);
        }
    }
    (sin, cos)
}

/// `(sin x, cos x)` for any scalar: `sin_cos_f64` for `f64`, the scalar's own otherwise (f32,
/// dual numbers). The type test is resolved at compile time.
#[inline(always)]
pub fn sin_cos<T: crate::Scalar>(x: T) -> (T, T) {
    if let Some(v) = as_f64(&x) {
        let (s, c) = sin_cos_f64(v);
        if let (Some(s), Some(c)) = (from_f64::<T>(s), from_f64::<T>(c)) {
            return (s, c);
        }
    }
    <T as nalgebra::ComplexField>::sin_cos(x)
}

/// The sines and cosines of `K` angles, as [`sin_cos`] gives each: for `f64` by
/// `sin_cos_f64_all`, the scalar's own otherwise. The generated functions compute the sines
/// and cosines of their joint angles with one call. The type test is resolved at compile time.
#[inline(always)]
pub fn sin_cos_all<T: crate::Scalar, const K: usize>(x: [T; K]) -> ([T; K], [T; K]) {
    use core::any::Any;
    if let Some(v) = (&x as &dyn Any).downcast_ref::<[f64; K]>() {
        let both = sin_cos_f64_all(v);
        if let Some(&(s, c)) = (&both as &dyn Any).downcast_ref::<([T; K], [T; K])>() {
            return (s, c);
        }
    }
    let (mut sin, mut cos) = (x, x);
    for i in 0..K {
        (sin[i], cos[i]) = <T as nalgebra::ComplexField>::sin_cos(x[i]);
    }
    (sin, cos)
}

/// `x` itself if `T` is `f64`: the type test is resolved at compile time, so the `f64` paths of
/// [`sin_cos`] and [`crate::__private::mul_add`] cost nothing for other scalars and the test
/// nothing for `f64`.
#[inline(always)]
pub(crate) fn as_f64<T: 'static + Copy>(x: &T) -> Option<f64> {
    (x as &dyn core::any::Any).downcast_ref::<f64>().copied()
}

/// `x` as a `T` if `T` is `f64` (see [`as_f64`]).
#[inline(always)]
pub(crate) fn from_f64<T: 'static + Copy>(x: f64) -> Option<T> {
    (&x as &dyn core::any::Any).downcast_ref::<T>().copied()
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

    /// The batch gives each angle's `sin_cos_f64` to the bit, on the vector path (every angle in
    /// range, all four quadrants, both signs, exact zeros) and on the per-angle path (one angle
    /// out of range, or NaN, sends the whole batch there); other scalars get their own.
    #[test]
    fn the_batch_is_each_angle_s_own() {
        let angles: [f64; 11] = [0.0, -0.0, 0.3, -1.2, 2.0, -2.9, 4.5, -5.5, 100.25, -7.0e4, 1.0e5];
        let check = |x: &[f64; 11]| {
            let (s, c) = sin_cos_f64_all(x);
            for i in 0..11 {
                let (es, ec) = sin_cos_f64(x[i]);
                assert_eq!(
                    (s[i].to_bits(), c[i].to_bits()),
                    (es.to_bits(), ec.to_bits()),
                    "angle {}",
                    x[i]
                );
            }
            let (gs, gc) = sin_cos_all(*x);
            let bits = |v: [f64; 11]| v.map(f64::to_bits);
            assert_eq!((bits(gs), bits(gc)), (bits(s), bits(c)));
        };
        check(&angles);
        for odd in [3.0e5, f64::NAN, f64::INFINITY] {
            let mut x = angles;
            x[4] = odd;
            check(&x);
            let (s, c) = sin_cos_f64_all(&x);
            let undefined = !odd.is_finite();
            assert_eq!((s[4].is_nan(), c[4].is_nan()), (undefined, undefined));
            assert_eq!(s[2], 0.3f64.sin(), "the others still exact on the per-angle path");
        }
        let (s, c) = sin_cos_all([0.5f32, -2.0]);
        assert_eq!((s, c), ([0.5f32.sin(), (-2.0f32).sin()], [0.5f32.cos(), (-2.0f32).cos()]));
    }
}
