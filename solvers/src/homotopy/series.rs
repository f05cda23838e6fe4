//! Truncated power series `a(s) = a₀ + a₁s + a₂s² + a₃s³ + O(s⁴)` with complex coefficients,
//! the number type in which a system is evaluated along a predicted path to get the Taylor
//! coefficients of the solution path `x(t + s)` (docs/homotopy.md §Predictor).
//!
//! Evaluating `F` on series gives `F(x(s); p(s))` to the order kept: every operation is the
//! truncated Cauchy product (Griewank & Walther, *Evaluating Derivatives*, §13.2), exact in the
//! coefficients kept, so no step size or difference quotient enters.

use super::C64;
use std::ops::{Add, Mul, Neg, Sub};

/// Number of coefficients kept (`s⁰ … s³`): enough for the Padé(2, 1) predictor.
pub const SERIES_LEN: usize = 4;

/// A power series in `s` truncated after `s^{L−1}`: by default after `s³` ([`SERIES_LEN`]);
/// `Series<3>` (after `s²`) is the cheaper number type of the order-2 pass of the Taylor
/// coefficients ([`System::evaluate_series2`](super::System::evaluate_series2)), which needs
/// no `s³` term: a product costs 6 complex products instead of 10, and its coefficients are the
/// first three of the longer series' bit for bit (each is the same sum in the same order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Series<const L: usize = SERIES_LEN>(pub [C64; L]);

impl<const L: usize> Default for Series<L> {
    fn default() -> Self {
        Series([C64::new(0.0, 0.0); L])
    }
}

impl<const L: usize> Series<L> {
    /// The constant series `c`.
    pub fn constant(c: C64) -> Self {
        let mut a = [C64::new(0.0, 0.0); L];
        a[0] = c;
        Series(a)
    }

    /// The first `K` coefficients (the series truncated after `s^{K−1}`, `K ≤ L`).
    pub fn truncate<const K: usize>(&self) -> Series<K> {
        Series(std::array::from_fn(|k| self.0[k]))
    }
}

/// The operations a generated straight-line program uses: ring operations, and mixed
/// operations with `f64` constants (`2.0 * a`, `a + 1.0`, `1.0 - a`). Implemented by `C64`
/// (values) and [`Series`] (Taylor coefficients).
pub trait Ring:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// The constant `c`.
    fn constant(c: f64) -> Self;
}

impl Ring for C64 {
    fn constant(c: f64) -> Self {
        C64::new(c, 0.0)
    }
}

impl<const L: usize> Ring for Series<L> {
    fn constant(c: f64) -> Self {
        Series::constant(C64::new(c, 0.0))
    }
}

impl<const L: usize> Add for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn add(self, b: Series<L>) -> Series<L> {
        Series(std::array::from_fn(|k| self.0[k] + b.0[k]))
    }
}

impl<const L: usize> Sub for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn sub(self, b: Series<L>) -> Series<L> {
        Series(std::array::from_fn(|k| self.0[k] - b.0[k]))
    }
}

impl<const L: usize> Neg for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn neg(self) -> Series<L> {
        Series(self.0.map(|c| -c))
    }
}

impl<const L: usize> Mul for Series<L> {
    type Output = Series<L>;
    /// The Cauchy product `c_k = Σ_{i ≤ k} a_i b_{k−i}`, truncated after `s^{L−1}`; each sum
    /// from `i = 0` up, so a shorter series has the same leading coefficients bit for bit.
    #[inline]
    fn mul(self, b: Series<L>) -> Series<L> {
        let (a, b) = (self.0, b.0);
        Series(std::array::from_fn(|k| {
            let mut c = a[0] * b[k];
            for i in 1..=k {
                c += a[i] * b[k - i];
            }
            c
        }))
    }
}

impl<const L: usize> Add<f64> for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn add(mut self, c: f64) -> Series<L> {
        self.0[0] += c;
        self
    }
}

impl<const L: usize> Sub<f64> for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn sub(mut self, c: f64) -> Series<L> {
        self.0[0] -= c;
        self
    }
}

impl<const L: usize> Mul<f64> for Series<L> {
    type Output = Series<L>;
    #[inline]
    fn mul(self, c: f64) -> Series<L> {
        Series(self.0.map(|a| a * c))
    }
}

impl<const L: usize> Add<Series<L>> for f64 {
    type Output = Series<L>;
    #[inline]
    fn add(self, a: Series<L>) -> Series<L> {
        a + self
    }
}

impl<const L: usize> Sub<Series<L>> for f64 {
    type Output = Series<L>;
    #[inline]
    fn sub(self, a: Series<L>) -> Series<L> {
        -a + self
    }
}

impl<const L: usize> Mul<Series<L>> for f64 {
    type Output = Series<L>;
    #[inline]
    fn mul(self, a: Series<L>) -> Series<L> {
        a * self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> C64 {
        C64::new(re, im)
    }

    /// The coefficients of a polynomial in `s` evaluated on series agree with its expansion
    /// computed independently (the binomial theorem for `(a₀ + a₁ s)^k`).
    #[test]
    fn products_are_truncated_cauchy_products() {
        let (a0, a1) = (c(0.3, -1.2), c(2.0, 0.5));
        let a = Series([a0, a1, c(0.0, 0.0), c(0.0, 0.0)]);
        let cube = a * a * a;
        let binom = [1.0, 3.0, 3.0, 1.0];
        for (k, &b) in binom.iter().enumerate() {
            let expect = a0.powi(3 - k as i32) * a1.powi(k as i32) * b;
            assert!((cube.0[k] - expect).norm() < 1e-12, "{k}: {:?}", cube.0[k]);
        }
        // Mixed f64 operations: 2 − 3a + 1 = 3 − 3a.
        let m = 2.0 - 3.0 * a + 1.0;
        assert!((m.0[0] - (c(3.0, 0.0) - a0 * 3.0)).norm() < 1e-15);
        assert!((m.0[1] + a1 * 3.0).norm() < 1e-15);
        assert_eq!(m.0[2], c(0.0, 0.0));
    }

    /// Series arithmetic is the Taylor expansion: `f(s) = (1 + s)·e(s)` with `e` the truncated
    /// exponential gives `f_k = 1/k! + 1/(k−1)!`.
    #[test]
    fn the_product_rule_holds_coefficientwise() {
        let e = Series([c(1.0, 0.0), c(1.0, 0.0), c(0.5, 0.0), c(1.0 / 6.0, 0.0)]);
        let one_plus_s = Series([c(1.0, 0.0), c(1.0, 0.0), c(0.0, 0.0), c(0.0, 0.0)]);
        let f = one_plus_s * e;
        let expect = [1.0, 2.0, 1.5, 1.0 / 6.0 + 0.5];
        for (got, want) in f.0.iter().zip(expect) {
            assert!((got.re - want).abs() < 1e-15 && got.im == 0.0);
        }
    }

    /// The order-2 pass may run on `Series<3>`: its coefficients are the first three of the
    /// four-term evaluation exactly (same sums, same order), for products, sums and constants.
    #[test]
    fn a_shorter_series_has_the_same_leading_coefficients_bit_for_bit() {
        let a = Series([c(0.3, -1.2), c(2.0, 0.5), c(-0.7, 0.1), c(0.4, 0.9)]);
        let b = Series([c(-1.1, 0.2), c(0.6, -0.3), c(1.5, 2.5), c(-0.2, 0.05)]);
        let long = (a * b - 2.0 * a) * (b + 1.0) * a - b;
        let (a3, b3): (Series<3>, Series<3>) = (a.truncate(), b.truncate());
        let short = (a3 * b3 - 2.0 * a3) * (b3 + 1.0) * a3 - b3;
        assert_eq!(short.0, long.truncate::<3>().0);
        assert_ne!(long.0[3], c(0.0, 0.0));
    }
}
