//! Fast `(sin, cos)` for forward kinematics and IK: the hot trigonometry of every FK call,
//! bit-for-bit reproducible on any x86-64 (no libm call).

// The kernel coefficients are fdlibm's published literals, kept verbatim.
#![allow(clippy::excessive_precision)]

// fdlibm's sin/cos kernel coefficients and three-part π/2, published literals kept verbatim.
const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
// Round to nearest without a libm call (`f64::round` is not inlined on baseline x86-64):
// adding 1.5·2⁵² drops the fraction bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// Cody–Waite reduction by the nearest multiple k of π/2: `(x·2/π + ROUNDER, k, r)` with
/// r = x − k·π/2 in three parts (k·PIO2_1 and k·PIO2_2 are exact for |k| < 2²⁰). The first
/// value is 1.5·2⁵² + k exactly, so its low mantissa bits are k mod 4.
#[inline(always)]
fn reduce(x: f64) -> (f64, f64, f64) {
    let kr = x * FRAC_2_PI + ROUNDER;
    let k = kr - ROUNDER;
    (kr, k, ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T)
}

/// fdlibm's minimax kernels on |r| ≤ π/4 (error below 2⁻⁵⁸ relative): `(sin r, cos r)`.
#[inline(always)]
fn kernels(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    (s, c)
}

/// `(sin x, cos x)` to within a few ulp, about three times faster than libm's
/// `sin_cos` (which dominated forward kinematics). Reduces x by multiples of
/// π/2 (Cody–Waite, three-part π/2) to |r| ≤ π/4 and evaluates fdlibm's
/// sin/cos kernels there; non-finite x gives NaN.
///
/// The scalar reference for [`sin_cos_n`] (which FK and IK use).
#[cfg(test)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    let (_, k, r) = reduce(x);
    let (s, c) = kernels(r);
    // Rotate (s, c) by k quarter turns without branches: the quadrant of a
    // random angle is unpredictable, and a mispredicted branch costs more than
    // this arithmetic (multiplying by 0 or 1 and adding is exact).
    let quadrant = k as i64;
    let odd = (quadrant & 1) as f64;
    let even = 1.0 - odd;
    let sign = 1.0 - 2.0 * ((quadrant >> 1) & 1) as f64;
    (sign * (s * even + c * odd), sign * (c * even - s * odd))
}

/// [`sin_cos`] of every element, written so that the compiler vectorises it:
/// the quadrant is read from the bits of the rounded value and applied with
/// bit selects and a sign flip instead of integer conversions (which have no
/// packed form on baseline x86-64). Bit-for-bit the same results as
/// [`sin_cos`].
#[inline(always)]
pub(crate) fn sin_cos_n<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for i in 0..N {
        let (kr, _, r) = reduce(x[i]);
        let (s, c) = kernels(r);
        // The low mantissa bits of kr are k mod 4 (see `reduce`).
        let bits = kr.to_bits();
        let odd = 0u64.wrapping_sub(bits & 1); // all ones in odd quadrants
        let flip = (bits & 2) << 62; // the sign bit in quadrants 2 and 3
        let (sb, cb, nsb) = (s.to_bits(), c.to_bits(), (-s).to_bits());
        sin[i] = f64::from_bits(((sb & !odd) | (cb & odd)) ^ flip);
        cos[i] = f64::from_bits(((cb & !odd) | (nsb & odd)) ^ flip);
    }
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos_n};

    #[test]
    fn vector_sin_cos_is_bitwise_the_scalar_one() {
        let xs: [f64; 12] = [
            0.0, -0.0, 0.3, -0.3, 1.0, 2.5, -2.5, 3.9, -3.9, 7.0, -1e3, 1e4,
        ];
        let (s, c) = sin_cos_n(&xs);
        for (k, &x) in xs.iter().enumerate() {
            let (s1, c1) = sin_cos(x);
            assert_eq!(
                (s[k].to_bits(), c[k].to_bits()),
                (s1.to_bits(), c1.to_bits()),
                "{x}"
            );
        }
        let (s, c) = sin_cos_n(&[f64::NAN, f64::INFINITY]);
        assert!(s.iter().chain(&c).all(|v| v.is_nan()));
    }

    #[test]
    fn fast_sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * i as f64 / n as f64;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 1e-15, "worst error {worst}");
        for x in [
            0.0,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
            -3.0,
            1e4,
        ] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-12 && (c - x.cos()).abs() < 1e-12,
                "{x}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
