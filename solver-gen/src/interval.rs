//! Interval arithmetic with outward rounding, real and complex (rectangular), the number type
//! of the Krawczyk test ([`crate::certify`]).
//!
//! Every operation returns an interval that contains the exact result for every choice of
//! arguments in its operands. IEEE 754 arithmetic rounds to nearest, so a computed endpoint is
//! within half an ulp of the exact one, and one step outward (`next_down` / `next_up`) contains
//! it; this needs no control of the rounding mode. A NaN endpoint (from `0 · ∞`) makes every
//! inclusion test false, so an overflow can only fail a certificate, never fake one.
//!
//! [`Dyadic`] and [`ExactComplex`] are exact: a double is `m·2^e` with integer `m`, and sums
//! and products of such numbers stay of that form, with big-integer mantissas. Evaluated on
//! them, a polynomial with integer coefficients at double-precision points has no rounding
//! error at all; only the final conversion to an [`Interval`] rounds (outward).

use crate::scalar::Scalar;
use num_bigint::BigInt;
use num_complex::Complex64;
use rand::Rng;
use std::ops::{Add, Mul, Neg, Sub};

/// A closed real interval `[lo, hi]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
}

impl Interval {
    /// The point interval `[x, x]`.
    pub fn point(x: f64) -> Self {
        Interval { lo: x, hi: x }
    }

    /// `[lo, hi]` widened by one ulp each way: contains the exact values of two rounded
    /// endpoints.
    fn outward(lo: f64, hi: f64) -> Self {
        Interval {
            lo: lo.next_down(),
            hi: hi.next_up(),
        }
    }

    /// `[c − r, c + r]`, rounded outward.
    pub fn around(c: f64, r: f64) -> Self {
        Interval::outward(c - r, c + r)
    }

    pub fn contains_zero(self) -> bool {
        self.lo <= 0.0 && 0.0 <= self.hi
    }

    /// `self ⊂ int(other)`.
    pub fn strictly_inside(self, other: Interval) -> bool {
        other.lo < self.lo && self.hi < other.hi
    }

    pub fn disjoint(self, other: Interval) -> bool {
        self.hi < other.lo || other.hi < self.lo
    }

    /// `{x² : x ∈ self}`, tighter than `self · self` when the interval contains 0.
    fn sqr(self) -> Interval {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.contains_zero() {
            Interval {
                lo: 0.0,
                hi: a.max(b).next_up(),
            }
        } else {
            Interval::outward(a.min(b), a.max(b))
        }
    }

    /// `{1/x : x ∈ self}`, or `None` if the interval contains 0.
    fn recip(self) -> Option<Interval> {
        (!self.contains_zero()).then(|| Interval::outward(1.0 / self.hi, 1.0 / self.lo))
    }
}

impl Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        Interval::outward(self.lo + o.lo, self.hi + o.hi)
    }
}

impl Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        Interval::outward(self.lo - o.hi, self.hi - o.lo)
    }
}

impl Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        // `f64::min`/`max` would drop a NaN (from 0 · ∞); keep it, so the result fails tests.
        if p.iter().any(|v| v.is_nan()) {
            return Interval {
                lo: f64::NAN,
                hi: f64::NAN,
            };
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval::outward(lo, hi)
    }
}

/// A rectangular complex interval `re + i·im`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComplexInterval {
    pub re: Interval,
    pub im: Interval,
}

impl ComplexInterval {
    /// The point `z`.
    pub fn point(z: Complex64) -> Self {
        ComplexInterval {
            re: Interval::point(z.re),
            im: Interval::point(z.im),
        }
    }

    /// The square of half-width `r` centred at `z`, rounded outward.
    pub fn square(z: Complex64, r: f64) -> Self {
        ComplexInterval {
            re: Interval::around(z.re, r),
            im: Interval::around(z.im, r),
        }
    }

    /// `self ⊂ int(other)`.
    pub fn strictly_inside(self, other: ComplexInterval) -> bool {
        self.re.strictly_inside(other.re) && self.im.strictly_inside(other.im)
    }

    pub fn disjoint(self, other: ComplexInterval) -> bool {
        self.re.disjoint(other.re) || self.im.disjoint(other.im)
    }

    /// The centre of the rectangle.
    pub fn mid(self) -> Complex64 {
        Complex64::new(
            0.5 * (self.re.lo + self.re.hi),
            0.5 * (self.im.lo + self.im.hi),
        )
    }
}

impl Add for ComplexInterval {
    type Output = ComplexInterval;
    fn add(self, o: ComplexInterval) -> ComplexInterval {
        ComplexInterval {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
}

impl Sub for ComplexInterval {
    type Output = ComplexInterval;
    fn sub(self, o: ComplexInterval) -> ComplexInterval {
        ComplexInterval {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
}

impl Neg for ComplexInterval {
    type Output = ComplexInterval;
    fn neg(self) -> ComplexInterval {
        ComplexInterval {
            re: -self.re,
            im: -self.im,
        }
    }
}

impl Mul for ComplexInterval {
    type Output = ComplexInterval;
    fn mul(self, o: ComplexInterval) -> ComplexInterval {
        ComplexInterval {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

impl Scalar for ComplexInterval {
    fn zero() -> Self {
        ComplexInterval::point(Complex64::new(0.0, 0.0))
    }
    fn one() -> Self {
        ComplexInterval::point(Complex64::new(1.0, 0.0))
    }
    fn from_i64(v: i64) -> Self {
        let x = v as f64;
        // Exact below 2⁵³; beyond, the nearest double may be off by half an ulp.
        let re = if x.abs() < 9_007_199_254_740_992.0 {
            Interval::point(x)
        } else {
            Interval::outward(x, x)
        };
        ComplexInterval {
            re,
            im: Interval::point(0.0),
        }
    }
    /// `1/z = z̄ / |z|²`; `None` if `|z|²`'s enclosure contains 0.
    fn inv(self) -> Option<Self> {
        let r = (self.re.sqr() + self.im.sqr()).recip()?;
        Some(ComplexInterval {
            re: self.re * r,
            im: -(self.im * r),
        })
    }
    fn random<R: Rng + ?Sized>(rng: &mut R) -> Self {
        ComplexInterval::point(Complex64::random(rng))
    }
}

/// The exact number `m · 2^e`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dyadic {
    m: BigInt,
    e: i64,
}

impl Dyadic {
    pub fn zero() -> Self {
        Dyadic {
            m: BigInt::from(0),
            e: 0,
        }
    }

    pub fn int(v: i64) -> Self {
        Dyadic {
            m: BigInt::from(v),
            e: 0,
        }
    }

    /// The exact value of a finite double; `None` for ∞ and NaN.
    pub fn of(x: f64) -> Option<Self> {
        if !x.is_finite() {
            return None;
        }
        let bits = x.to_bits();
        let (biased, fraction) = ((bits >> 52) & 0x7ff, bits & ((1 << 52) - 1));
        let (m, e) = if biased == 0 {
            (fraction, -1074)
        } else {
            (fraction | 1 << 52, biased as i64 - 1075)
        };
        let m = BigInt::from(m);
        Some(Dyadic {
            m: if x < 0.0 { -m } else { m },
            e,
        })
    }

    pub fn add(&self, o: &Dyadic) -> Dyadic {
        let e = self.e.min(o.e);
        Dyadic {
            m: (&self.m << (self.e - e) as usize) + (&o.m << (o.e - e) as usize),
            e,
        }
    }

    pub fn neg(&self) -> Dyadic {
        Dyadic {
            m: -&self.m,
            e: self.e,
        }
    }

    pub fn mul(&self, o: &Dyadic) -> Dyadic {
        Dyadic {
            m: &self.m * &o.m,
            e: self.e + o.e,
        }
    }

    /// The tightest interval of doubles around the value, up to one ulp each way. The top 64
    /// bits of `|m|`, `t`, give `|value| ∈ [t, t + 1]·2^k`; converting `t` rounds by at most half
    /// an ulp, and `t + 1` is within `2⁻⁶³` of `t`, so one ulp outward contains the value (as
    /// long as the result is a normal number; beyond the range the interval is infinite or
    /// NaN, which fails every test).
    pub fn enclose(&self) -> Interval {
        let (sign, magnitude) = (self.m.sign(), self.m.magnitude());
        let bits = magnitude.bits() as i64;
        if bits == 0 {
            return Interval::point(0.0);
        }
        let shift = (bits - 64).max(0);
        let top = (magnitude >> shift as usize)
            .iter_u64_digits()
            .next()
            .unwrap_or(0) as f64;
        let k = self.e + shift;
        // 2^k in two halves, so that neither factor leaves the range of doubles first.
        let v = top * 2f64.powi((k / 2) as i32) * 2f64.powi((k - k / 2) as i32);
        let v = if sign == num_bigint::Sign::Minus {
            -v
        } else {
            v
        };
        Interval::outward(v, v)
    }
}

/// An exact complex number with [`Dyadic`] parts.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactComplex {
    pub re: Dyadic,
    pub im: Dyadic,
}

impl ExactComplex {
    pub fn int(v: i64) -> Self {
        ExactComplex {
            re: Dyadic::int(v),
            im: Dyadic::zero(),
        }
    }

    /// The exact value of a complex double; `None` if a part is not finite.
    pub fn of(z: Complex64) -> Option<Self> {
        Some(ExactComplex {
            re: Dyadic::of(z.re)?,
            im: Dyadic::of(z.im)?,
        })
    }

    pub fn add(&self, o: &ExactComplex) -> ExactComplex {
        ExactComplex {
            re: self.re.add(&o.re),
            im: self.im.add(&o.im),
        }
    }

    pub fn sub(&self, o: &ExactComplex) -> ExactComplex {
        self.add(&o.neg())
    }

    pub fn neg(&self) -> ExactComplex {
        ExactComplex {
            re: self.re.neg(),
            im: self.im.neg(),
        }
    }

    pub fn mul(&self, o: &ExactComplex) -> ExactComplex {
        ExactComplex {
            re: self.re.mul(&o.re).add(&self.im.mul(&o.im).neg()),
            im: self.re.mul(&o.im).add(&self.im.mul(&o.re)),
        }
    }

    pub fn enclose(&self) -> ComplexInterval {
        ComplexInterval {
            re: self.re.enclose(),
            im: self.im.enclose(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn contains(i: ComplexInterval, z: Complex64) -> bool {
        i.re.lo <= z.re && z.re <= i.re.hi && i.im.lo <= z.im && z.im <= i.im.hi
    }

    /// Products, sums and inverses of random boxes contain the results of every sampled point
    /// of the operands: the enclosure property, checked where it is easiest to break (corners
    /// and interiors, operands straddling 0).
    #[test]
    fn operations_enclose_every_pointwise_result() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let (a, b) = (Complex64::random(&mut rng), Complex64::random(&mut rng));
            let (ra, rb) = (rng.gen_range(0.0..0.6), rng.gen_range(0.0..0.6));
            let (ia, ib) = (
                ComplexInterval::square(a, ra),
                ComplexInterval::square(b, rb),
            );
            for _ in 0..8 {
                let pick = |c: Complex64, r: f64, rng: &mut rand_chacha::ChaCha8Rng| {
                    c + Complex64::new(rng.gen_range(-r..=r), rng.gen_range(-r..=r))
                };
                let (x, y) = (pick(a, ra, &mut rng), pick(b, rb, &mut rng));
                assert!(contains(ia * ib, x * y));
                assert!(contains(ia + ib, x + y));
                assert!(contains(ia - ib, x - y));
                if let Some(inv) = ia.inv() {
                    assert!(contains(inv, 1.0 / x));
                }
            }
        }
    }

    /// The enclosure survives rounding: `1 + 2⁻⁶⁰` rounds to `1`, so an interval sum without
    /// the outward step would be `[1, 1]` and miss the exact value.
    #[test]
    fn outward_rounding_keeps_the_exact_sum() {
        let tiny = 2f64.powi(-60);
        assert_eq!(1.0 + tiny, 1.0);
        let s = Interval::point(1.0) + Interval::point(tiny);
        assert!(s.lo <= 1.0 && 1.0 < s.hi, "{s:?}");
        let nan = Interval::point(0.0) * Interval::point(f64::INFINITY);
        assert!(!nan.strictly_inside(Interval::around(0.0, 1.0)));
        assert!(ComplexInterval::square(Complex64::new(0.0, 0.0), 1.0)
            .inv()
            .is_none());
    }

    /// Exact arithmetic sees what doubles lose: `(1 + 2⁻⁶⁰)² − 1 − 2⁻⁵⁹` is `2⁻¹²⁰` exactly,
    /// while in doubles it is `−2⁻⁵⁹`; the enclosure holds `2⁻¹²⁰` and excludes 0.
    #[test]
    fn exact_arithmetic_keeps_what_doubles_round_away() {
        let tiny = 2f64.powi(-60);
        let one = Dyadic::of(1.0).unwrap();
        let x = one.add(&Dyadic::of(tiny).unwrap());
        let r = x
            .mul(&x)
            .add(&one.neg())
            .add(&Dyadic::of(2.0 * tiny).unwrap().neg());
        let i = r.enclose();
        let exact = 2f64.powi(-120);
        assert!(
            i.lo <= exact && exact <= i.hi && !i.contains_zero(),
            "{i:?}"
        );
        assert!(i.hi - i.lo <= 4.0 * f64::EPSILON * exact);
        assert_eq!((1.0 + tiny) * (1.0 + tiny) - 1.0 - 2.0 * tiny, -2.0 * tiny);
        // Round trips and signs, a subnormal, and a product of large and small numbers.
        for v in [0.3, -7.25e10, 5e-324, -1e-300 * 1e-8] {
            let e = Dyadic::of(v).unwrap().enclose();
            assert!(e.lo <= v && v <= e.hi, "{v}: {e:?}");
        }
        let big = Dyadic::of(1e200).unwrap().mul(&Dyadic::of(1e-250).unwrap());
        let e = big.enclose();
        assert!(
            e.lo <= 1e-50 * 1.000001 && 1e-50 * 0.999999 <= e.hi,
            "{e:?}"
        );
        assert_eq!(Dyadic::of(f64::NAN), None);
    }
}
