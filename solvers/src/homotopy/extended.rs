//! Double-double complex arithmetic for residuals in extended precision (docs/homotopy.md
//! §Extended precision).
//!
//! Newton's method with an exact residual and a Jacobian accurate to a few digits converges to
//! full working precision (iterative refinement): the limit of the corrections is the error of
//! the *residual*, `κ·ε·‖terms‖`, not of the Jacobian. Solution paths of the depth equations
//! pass where `κ ≈ 1e9–1e11` (fguv0: ω near rank one, a view's depths near zero), where an f64
//! residual leaves corrections of `1e-7`, the corrector's tolerance, so the step controller
//! starves (Timme 2021, "Mixed precision path tracking for polynomial homotopy continuation",
//! §5). Evaluating `F` alone in double-double (about 32 digits) removes that floor at the price
//! of one more evaluation of `F` per Newton iteration, only where it is needed.
//!
//! A double-double `hi + lo` with `|lo| ≤ ulp(hi)/2` is an unevaluated sum of two f64; the
//! error-free transformations are Knuth's two-sum and the exact product (FMA, or Dekker's split)
//! (Hida, Li & Bailey, "Algorithms for quad-double precision floating point arithmetic", 2001,
//! §2–3, in the "IEEE" variant of addition). Only the ring operations are needed: a generated
//! system evaluates `F` over any [`Ring`](super::Ring).

use super::{Ring, C64};
use std::ops::{Add, Mul, Neg, Sub};

/// `s + e = a + b` exactly, `s = fl(a + b)` (Knuth's two-sum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `s + e = a + b` exactly when `|a| ≥ |b|` (Dekker's fast two-sum).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// `p + e = a·b` exactly, `p = fl(a·b)`: the rounding error of a product by one fused
/// multiply–add where the target has it (`-C target-feature=+fma`) …
#[cfg(target_feature = "fma")]
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// … and by Dekker's splitting otherwise (the default x86-64 target has no FMA, and a libm
/// `fma` call per product cost a quarter of a fguv0 solve). Exact for `|a|, |b| < 2⁹⁹⁶`.
#[cfg(not(target_feature = "fma"))]
#[inline(always)]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let ((ah, al), (bh, bl)) = (split(a), split(b));
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

/// `a = hi + lo` with both halves of at most 26 significant bits (Dekker 1971).
#[cfg(not(target_feature = "fma"))]
#[inline(always)]
fn split(a: f64) -> (f64, f64) {
    const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1
    let t = SPLITTER * a;
    let hi = t - (t - a);
    (hi, a - hi)
}

/// A double-double real number `hi + lo`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

impl Dd {
    pub const fn from_f64(a: f64) -> Self {
        Dd { hi: a, lo: 0.0 }
    }

    /// The nearest f64.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    fn renormalised(hi: f64, lo: f64) -> Self {
        let (hi, lo) = fast_two_sum(hi, lo);
        Dd { hi, lo }
    }
}

/// The "sloppy" addition of Hida, Li & Bailey (2001, §3): one two-sum of the high parts, the
/// low parts added in f64. Its error is `O(ε²·(|a| + |b|))`, relative to the *operands*
/// rather than to the sum (the "IEEE" variant, which two-sums the low parts too, bounds it by
/// `O(ε²·|a + b|)`). A residual needs no more: the f64 floor it removes is `κ·ε` relative to
/// the terms of `F`, and this leaves `κ·ε²` relative to the same terms
/// (`sums_are_accurate_relative_to_their_terms`). It halves the cost of an addition, and
/// additions are about half of a double-double residual's operations (docs/homotopy.md
/// §Extended precision).
impl Add for Dd {
    type Output = Dd;
    #[inline(always)]
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        Dd::renormalised(s, e + (self.lo + b.lo))
    }
}

impl Add<f64> for Dd {
    type Output = Dd;
    #[inline(always)]
    fn add(self, b: f64) -> Dd {
        let (s, e) = two_sum(self.hi, b);
        Dd::renormalised(s, e + self.lo)
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline(always)]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline(always)]
    fn sub(self, b: Dd) -> Dd {
        self + -b
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline(always)]
    fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        Dd::renormalised(p, e + (self.hi * b.lo + self.lo * b.hi))
    }
}

impl Mul<f64> for Dd {
    type Output = Dd;
    #[inline(always)]
    fn mul(self, b: f64) -> Dd {
        let (p, e) = two_prod(self.hi, b);
        Dd::renormalised(p, e + self.lo * b)
    }
}

/// A complex number with double-double parts: the number type of
/// [`System::evaluate_value_extended`](super::System::evaluate_value_extended).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cdd {
    pub re: Dd,
    pub im: Dd,
}

impl Cdd {
    /// The nearest `C64`.
    pub fn to_c64(self) -> C64 {
        C64::new(self.re.to_f64(), self.im.to_f64())
    }
}

impl From<C64> for Cdd {
    fn from(z: C64) -> Self {
        Cdd {
            re: Dd::from_f64(z.re),
            im: Dd::from_f64(z.im),
        }
    }
}

impl Add for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn add(self, b: Cdd) -> Cdd {
        Cdd {
            re: self.re + b.re,
            im: self.im + b.im,
        }
    }
}

impl Sub for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn sub(self, b: Cdd) -> Cdd {
        Cdd {
            re: self.re - b.re,
            im: self.im - b.im,
        }
    }
}

impl Neg for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn neg(self) -> Cdd {
        Cdd {
            re: -self.re,
            im: -self.im,
        }
    }
}

impl Mul for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn mul(self, b: Cdd) -> Cdd {
        Cdd {
            re: self.re * b.re - self.im * b.im,
            im: self.re * b.im + self.im * b.re,
        }
    }
}

impl Add<f64> for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn add(self, b: f64) -> Cdd {
        Cdd {
            re: self.re + b,
            im: self.im,
        }
    }
}

impl Sub<f64> for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn sub(self, b: f64) -> Cdd {
        self + -b
    }
}

impl Mul<f64> for Cdd {
    type Output = Cdd;
    #[inline(always)]
    fn mul(self, b: f64) -> Cdd {
        Cdd {
            re: self.re * b,
            im: self.im * b,
        }
    }
}

impl Add<Cdd> for f64 {
    type Output = Cdd;
    #[inline(always)]
    fn add(self, a: Cdd) -> Cdd {
        a + self
    }
}

impl Sub<Cdd> for f64 {
    type Output = Cdd;
    #[inline(always)]
    fn sub(self, a: Cdd) -> Cdd {
        -a + self
    }
}

impl Mul<Cdd> for f64 {
    type Output = Cdd;
    #[inline(always)]
    fn mul(self, a: Cdd) -> Cdd {
        a * self
    }
}

impl Ring for Cdd {
    fn constant(c: f64) -> Self {
        Cdd::from(C64::new(c, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn dd_exact(a: Dd) -> i128 {
        // Both parts are integers below 2^100 in these tests: exact in i128.
        a.hi as i128 + a.lo as i128
    }

    /// Products and sums of integers up to 2⁵⁰ are exact in double-double (≤ 106 bits), so
    /// they must agree with i128 arithmetic to the last unit, where f64 loses ~50 bits.
    #[test]
    fn integer_arithmetic_is_exact_to_106_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..1000 {
            let [a, b, c]: [i64; 3] =
                std::array::from_fn(|_| rng.gen_range(-(1_i64 << 50)..(1_i64 << 50)));
            let (da, db, dc) = (
                Dd::from_f64(a as f64),
                Dd::from_f64(b as f64),
                Dd::from_f64(c as f64),
            );
            let exact = a as i128 * b as i128 - c as i128 * (1 << 40);
            let got = da * db - dc * (1u64 << 40) as f64;
            assert_eq!(dd_exact(got), exact, "{a}·{b} − {c}·2⁴⁰");
            let sum = (da * db + dc) - da * db;
            assert_eq!(dd_exact(sum), c as i128);
        }
    }

    /// What a residual needs of the (sloppy) addition: a sum of products that cancels to a
    /// tiny remainder is accurate to `O(ε²)` relative to its terms, where f64 leaves `O(ε)`.
    /// Inputs `k/2⁵²` with integer `k`, so every product is `k₁k₂/2¹⁰⁴` and the exact sum an
    /// integer multiple of `2⁻¹⁰⁴` in i128.
    #[test]
    fn sums_are_accurate_relative_to_their_terms() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let scale = 2f64.powi(52);
        let eps = 2f64.powi(-53);
        let (mut worst_dd, mut worst_f64) = (0.0_f64, 0.0_f64);
        for _ in 0..1000 {
            let k: [(i64, i64); 8] = std::array::from_fn(|_| {
                let r = 1_i64 << 52;
                (rng.gen_range(-r..r), rng.gen_range(-r..r))
            });
            let ab = k.map(|(a, b)| (a as f64 / scale, b as f64 / scale));
            // Σ aᵢbᵢ minus its f64 value: the cancellation of a residual near a root.
            let f64_sum: f64 = ab.iter().map(|&(a, b)| a * b).sum();
            let dd_sum = ab.iter().fold(Dd::default(), |s, &(a, b)| {
                s + Dd::from_f64(a) * Dd::from_f64(b)
            }) - Dd::from_f64(f64_sum);
            let exact = k.iter().map(|&(a, b)| a as i128 * b as i128).sum::<i128>()
                - (f64_sum * 2f64.powi(104)) as i128;
            let exact = exact as f64 / 2f64.powi(104);
            let terms: f64 = ab.iter().map(|&(a, b)| (a * b).abs()).sum();
            worst_dd = worst_dd.max((dd_sum.to_f64() - exact).abs() / (eps * eps * terms));
            worst_f64 = worst_f64.max(exact.abs() / (eps * terms));
        }
        assert!(
            worst_dd <= 16.0,
            "double-double error {worst_dd} ε²·Σ|terms|"
        );
        // The f64 sum is off by up to ~ε·Σ|terms|: what the double-double removes.
        assert!(worst_f64 > 1.0, "f64 error only {worst_f64} ε·Σ|terms|");
    }

    /// The cancellation an f64 residual suffers: `(1 + δ)² − 1 − 2δ = δ²` for `δ = 2⁻³⁰` is
    /// lost entirely in f64 and exact in double-double, over the complex numbers too.
    #[test]
    fn complex_cancellation_keeps_the_small_term() {
        let d = 2f64.powi(-30);
        let z = Cdd::from(C64::new(1.0 + d, 0.0));
        let w = z * z - 1.0 - 2.0 * Cdd::from(C64::new(d, 0.0));
        assert_eq!(w.to_c64(), C64::new(d * d, 0.0));
        let f = C64::new(1.0 + d, 0.0);
        assert_eq!(f * f - 1.0 - 2.0 * d, C64::new(0.0, 0.0));
        // i·i = −1 and (a + ib)(a − ib) = a² + b² exactly for small integers.
        let i = Cdd::from(C64::new(0.0, 1.0));
        assert_eq!((i * i).to_c64(), C64::new(-1.0, 0.0));
        let a = Cdd::from(C64::new(3.0, 4.0));
        let b = Cdd::from(C64::new(3.0, -4.0));
        assert_eq!((a * b).to_c64(), C64::new(25.0, 0.0));
    }
}
