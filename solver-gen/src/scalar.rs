//! The number types the formulation is evaluated over: `f64`, `Complex64`, the prime field
//! `F_p`, `p = 2⁶¹ − 1`, used for the exact rank test of minimality, and truncated complex
//! power series (`solvers::homotopy::Series`), which give the tracker's Padé predictor the
//! Taylor coefficients of a path.

use num_complex::Complex64;
use rand::Rng;
use solvers::homotopy::{Cdd, Dd, Series};
use std::fmt::Debug;
use std::ops::{Add, Mul, Neg, Sub};

/// A commutative ring in which the depth equations can be evaluated: a field, except for
/// truncated power series, whose units are the series with a non-zero constant term.
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
{
    fn zero() -> Self;
    fn one() -> Self;
    fn from_i64(v: i64) -> Self;
    /// Multiplicative inverse; `None` for zero.
    fn inv(self) -> Option<Self>;
    /// A random element drawn from a distribution whose generic points avoid any fixed proper
    /// subvariety with probability one (resp. with probability ≥ 1 − d/p in `F_p`).
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self;
    fn is_zero(self) -> bool {
        self == Self::zero()
    }
}

impl Scalar for f64 {
    fn zero() -> Self {
        0.0
    }
    fn one() -> Self {
        1.0
    }
    fn from_i64(v: i64) -> Self {
        v as f64
    }
    fn inv(self) -> Option<Self> {
        (self != 0.0).then(|| 1.0 / self)
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        rng.gen_range(-1.0..1.0)
    }
}

impl Scalar for Complex64 {
    fn zero() -> Self {
        Complex64::new(0.0, 0.0)
    }
    fn one() -> Self {
        Complex64::new(1.0, 0.0)
    }
    fn from_i64(v: i64) -> Self {
        Complex64::new(v as f64, 0.0)
    }
    fn inv(self) -> Option<Self> {
        (self.norm_sqr() != 0.0).then(|| Complex64::new(1.0, 0.0) / self)
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        // Uniform on the unit circle times a modulus in [0.5, 1.5]: well-conditioned and generic.
        let theta: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let r: f64 = rng.gen_range(0.5..1.5);
        Complex64::from_polar(r, theta)
    }
}

impl<const L: usize> Scalar for Series<L> {
    fn zero() -> Self {
        Series::default()
    }
    fn one() -> Self {
        Series::constant(Complex64::one())
    }
    fn from_i64(v: i64) -> Self {
        Series::constant(Complex64::from_i64(v))
    }
    /// The reciprocal series: `b₀ = 1/a₀`, `b_k = −(Σ_{1≤i≤k} a_i b_{k−i})/a₀`.
    fn inv(self) -> Option<Self> {
        let a = self.0;
        let b0 = a[0].inv()?;
        let mut b = [Complex64::zero(); L];
        b[0] = b0;
        for k in 1..L {
            let sum: Complex64 = (1..=k).map(|i| a[i] * b[k - i]).sum();
            b[k] = -sum * b0;
        }
        Some(Series(b))
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        Series(std::array::from_fn(|_| Complex64::random(rng)))
    }
}

/// Double-double complex numbers: the formulation's residual in extended precision
/// (`System::evaluate_value_extended`, docs/homotopy.md §Extended precision).
impl Scalar for Cdd {
    fn zero() -> Self {
        Cdd::default()
    }
    fn one() -> Self {
        Cdd::from(Complex64::one())
    }
    fn from_i64(v: i64) -> Self {
        let hi = v as f64;
        let lo = (v as i128 - hi as i128) as f64;
        Cdd {
            re: Dd { hi, lo },
            im: Dd::default(),
        }
    }
    /// `z̄/|z|²`, the reciprocal of `|z|²` by one Newton step `y₀ + y₀(1 − n·y₀)` from the f64
    /// reciprocal (doubling its ~53 correct bits).
    fn inv(self) -> Option<Self> {
        let n = self.re * self.re + self.im * self.im;
        if n.hi == 0.0 {
            return None;
        }
        let y0 = 1.0 / n.hi;
        let y = (Dd::from_f64(1.0) - n * y0) * y0 + y0;
        Some(Cdd {
            re: self.re * y,
            im: -(self.im * y),
        })
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        Cdd::from(Complex64::random(rng))
    }
}

/// The Mersenne prime `2⁶¹ − 1`.
pub const P: u64 = (1 << 61) - 1;

/// An element of the prime field `F_p`, `p = 2⁶¹ − 1`, kept reduced in `[0, p)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Fp(pub u64);

impl Fp {
    pub fn new(v: u64) -> Self {
        Fp(v % P)
    }
    fn reduce128(v: u128) -> u64 {
        // 2⁶¹ ≡ 1 (mod p): fold the high bits twice.
        let lo = (v as u64) & P;
        let hi = (v >> 61) as u64;
        let s = lo + (hi & P) + (hi >> 61);
        let s = (s & P) + (s >> 61);
        if s >= P {
            s - P
        } else {
            s
        }
    }
    pub fn pow(self, mut e: u64) -> Self {
        let mut base = self;
        let mut acc = Fp(1);
        while e > 0 {
            if e & 1 == 1 {
                acc = acc * base;
            }
            base = base * base;
            e >>= 1;
        }
        acc
    }
}

impl Add for Fp {
    type Output = Fp;
    fn add(self, o: Fp) -> Fp {
        let s = self.0 + o.0;
        Fp(if s >= P { s - P } else { s })
    }
}
impl Sub for Fp {
    type Output = Fp;
    fn sub(self, o: Fp) -> Fp {
        Fp(if self.0 >= o.0 {
            self.0 - o.0
        } else {
            self.0 + P - o.0
        })
    }
}
impl Mul for Fp {
    type Output = Fp;
    fn mul(self, o: Fp) -> Fp {
        Fp(Fp::reduce128(self.0 as u128 * o.0 as u128))
    }
}
impl Neg for Fp {
    type Output = Fp;
    fn neg(self) -> Fp {
        Fp(if self.0 == 0 { 0 } else { P - self.0 })
    }
}

impl Scalar for Fp {
    fn zero() -> Self {
        Fp(0)
    }
    fn one() -> Self {
        Fp(1)
    }
    fn from_i64(v: i64) -> Self {
        if v >= 0 {
            Fp::new(v as u64)
        } else {
            -Fp::new(v.unsigned_abs())
        }
    }
    fn inv(self) -> Option<Self> {
        // Fermat: a^(p−2) = a⁻¹ for a ≠ 0.
        (self.0 != 0).then(|| self.pow(P - 2))
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        Fp(rng.gen_range(0..P))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn fp_field_axioms_against_u128_arithmetic() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..10_000 {
            let a = Fp::random(&mut rng);
            let b = Fp::random(&mut rng);
            let direct = ((a.0 as u128 * b.0 as u128) % P as u128) as u64;
            assert_eq!((a * b).0, direct);
            assert_eq!((a + b - b), a);
            assert_eq!(a + (-a), Fp(0));
            if let Some(ai) = a.inv() {
                assert_eq!(a * ai, Fp(1));
            }
        }
        assert_eq!(Fp(P - 1) * Fp(P - 1), Fp(1));
    }

    /// `z·z⁻¹ = 1` to double-double accuracy (f64 would leave ~1e-16), and `from_i64` is exact
    /// beyond 2⁵³.
    #[test]
    fn a_double_double_times_its_reciprocal_is_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..1000 {
            let z = Cdd::random(&mut rng) * Cdd::from(Complex64::new(1.0, 1.0 / 3.0));
            let e = z * z.inv().unwrap() - Cdd::one();
            let err = e.re.hi.abs() + e.re.lo.abs() + e.im.hi.abs() + e.im.lo.abs();
            assert!(err < 1e-30, "{z:?}: {err:e}");
        }
        assert!(Cdd::zero().inv().is_none());
        let big = (1_i64 << 60) + 1;
        let d = Cdd::from_i64(big).re;
        assert_eq!(d.hi as i128 + d.lo as i128, big as i128);
    }

    #[test]
    fn a_series_times_its_reciprocal_is_one() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        for _ in 0..100 {
            let a: Series = Series::random(&mut rng);
            let one = a * a.inv().unwrap();
            assert!((one.0[0] - Complex64::one()).norm() < 1e-12);
            assert!(one.0[1..].iter().all(|c| c.norm() < 1e-12), "{one:?}");
        }
        assert_eq!(<Series>::zero().inv(), None);
    }
}
