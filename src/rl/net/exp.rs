//! e^x over a slice, bit for bit what `f32::exp` gives, many at a time.
//!
//! Why? The host copy of the network takes an exponential for every attention edge and head
//! (softmax), every ELU below zero and every tanh: on a Brandimarte shop that is a sixth of a
//! greedy decision, spent in one call of libm's `expf` per number. `f32::exp` is glibc's
//! `expf`, and on a CPU with FMA and AVX2 glibc runs its `__expf_fma` variant: a table of 32
//! powers 2^(i/32) and a cubic, in double precision with fused multiply-adds. Here is that
//! algorithm written out in Rust, compiled for those features (the compiler then computes
//! four numbers at a time in double precision), and picked at run time under the same
//! condition as glibc picks its variant; elsewhere each number goes to libm as before. So the
//! arithmetic of training and planning does not change: the same weights, the same plans.
//!
//! Invariant: on a CPU with FMA and AVX2, [`exp`] equals `f32::exp` bit for bit on every
//! finite input (tested on a sample of 4 M bit patterns in the default tier, and on all 4.28 G
//! finite floats in the heavy tier).

/// Replaces each `x` by e^x, as `f32::exp` would.
pub fn exp(xs: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2")
        {
            // SAFETY: the CPU has the features `exp_fma` is compiled for (checked just above).
            unsafe { exp_fma(xs) };
            return;
        }
    }
    xs.iter_mut().for_each(|x| *x = x.exp());
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn exp_fma(xs: &mut [f32]) {
    xs.iter_mut().for_each(|x| *x = expf(*x));
}

/// glibc's `expf` as its FMA build computes it (sysdeps/ieee754/flt-32/e_expf.c, from Arm's
/// optimized-routines): x·32/ln 2 = k + r with integer k and |r| ≤ 1/2, e^x = 2^(k/32) ·
/// 2^(r/32), the first factor from the table with k's high bits added to its exponent, the
/// second a cubic in r. glibc's compiler fused both uses of x·32/ln 2 into multiply-adds, and
/// so does this (checked on every input of the normal range: without those two fusions, 2 of
/// its 2.24 G inputs differ).
#[inline(always)]
fn expf(x: f32) -> f32 {
    let xd = f64::from(x);
    let kd = INV_LN2_N.mul_add(xd, SHIFT);
    let ki = kd.to_bits();
    let k = kd - SHIFT;
    let r = INV_LN2_N.mul_add(xd, -k);
    let s = f64::from_bits(TABLE[(ki % 32) as usize].wrapping_add(ki << 47));
    let z = C0.mul_add(r, C1);
    let r2 = r * r;
    let y = C2.mul_add(r, 1.0);
    let y = z.mul_add(r2, y) * s;
    // glibc's special cases: overflow above log(2^128), zero below log(2^-150); a NaN stays
    // one through the arithmetic.
    let y = if x > OVERFLOW { f64::INFINITY } else { y };
    (if x < UNDERFLOW { 0.0 } else { y }) as f32
}

/// 32 / ln 2.
const INV_LN2_N: f64 = f64::from_bits(0x4047_1547_652b_82fe);
/// 1.5 · 2^52: adding it rounds to an integer, kept in the low bits.
const SHIFT: f64 = f64::from_bits(0x4338_0000_0000_0000);
/// The cubic's coefficients, scaled by 32^-3, 32^-2, 32^-1.
const C0: f64 = f64::from_bits(0x3ebc_6af8_4b91_2394);
const C1: f64 = f64::from_bits(0x3f2e_bfce_50fa_c4f3);
const C2: f64 = f64::from_bits(0x3f96_2e42_ff0c_52d6);
/// log(2^128) rounded down to a float: above it e^x overflows.
const OVERFLOW: f32 = f32::from_bits(0x42b1_7217);
/// log(2^-150) rounded up: below it e^x rounds to zero.
const UNDERFLOW: f32 = f32::from_bits(0xc2cf_f1b4);
/// The bits of 2^(i/32) (correctly rounded) less i · 2^47, so that adding k · 2^47 puts
/// k / 32's integer part into the exponent.
const TABLE: [u64; 32] = [
    0x3ff0_0000_0000_0000,
    0x3fef_d9b0_d315_8574,
    0x3fef_b558_6cf9_890f,
    0x3fef_9301_d012_5b51,
    0x3fef_72b8_3c7d_517b,
    0x3fef_5487_3168_b9aa,
    0x3fef_387a_6e75_6238,
    0x3fef_1e9d_f51f_dee1,
    0x3fef_06fe_0a31_b715,
    0x3fee_f1a7_373a_a9cb,
    0x3fee_dea6_4c12_3422,
    0x3fee_ce08_6061_892d,
    0x3fee_bfda_d536_2a27,
    0x3fee_b42b_569d_4f82,
    0x3fee_ab07_dd48_5429,
    0x3fee_a47e_b03a_5585,
    0x3fee_a09e_667f_3bcd,
    0x3fee_9f75_e8ec_5f74,
    0x3fee_a114_73eb_0187,
    0x3fee_a589_994c_ce13,
    0x3fee_ace5_422a_a0db,
    0x3fee_b737_b0cd_c5e5,
    0x3fee_c491_82a3_f090,
    0x3fee_d503_b23e_255d,
    0x3fee_e89f_995a_d3ad,
    0x3fee_ff76_f2fb_5e47,
    0x3fef_199b_dd85_529c,
    0x3fef_3720_dcef_9069,
    0x3fef_5818_dcfb_a487,
    0x3fef_7c97_337b_9b5f,
    0x3fef_a4af_a2a4_90da,
    0x3fef_d076_5b6e_4540,
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Every `step`-th bit pattern, through [`exp`] a million at a time, against `f32::exp`.
    fn agrees_every(step: usize) {
        let mut all = (0..=u32::MAX)
            .step_by(step)
            .map(f32::from_bits)
            .filter(|x| x.is_finite());
        loop {
            let xs: Vec<f32> = all.by_ref().take(1 << 20).collect();
            if xs.is_empty() {
                return;
            }
            let mut ys = xs.clone();
            exp(&mut ys);
            let differ: Vec<(f32, f32, f32)> = xs
                .iter()
                .zip(&ys)
                .filter(|(x, y)| y.to_bits() != x.exp().to_bits())
                .map(|(&x, &y)| (x, y, x.exp()))
                .take(5)
                .collect();
            assert!(
                differ.is_empty(),
                "exp differs from libm (x, ours, libm): {differ:?}"
            );
        }
    }

    #[test]
    fn exp_equals_libm_bit_for_bit_on_a_sample_of_every_range() {
        agrees_every(1021);
        let mut edges = [
            f32::NEG_INFINITY,
            f32::INFINITY,
            OVERFLOW,
            f32::from_bits(OVERFLOW.to_bits() + 1),
            UNDERFLOW,
            f32::from_bits(UNDERFLOW.to_bits() + 1),
            -0.0,
            0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
        ];
        let want: Vec<u32> = edges.iter().map(|x| x.exp().to_bits()).collect();
        exp(&mut edges);
        assert_eq!(edges.map(f32::to_bits).to_vec(), want);
        let mut nan = [f32::NAN];
        exp(&mut nan);
        assert!(nan[0].is_nan());
    }

    #[test]
    #[ignore = "takes 50 s: every finite float"]
    fn exp_equals_libm_bit_for_bit_on_every_input() {
        agrees_every(1);
    }
}
