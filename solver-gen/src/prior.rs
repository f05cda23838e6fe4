//! Priors on the calibration matrix: the five-character names of SM Tables 1, 4 and 5
//! (formulation.md §2).
//!
//! Positions are `(f, g, u, v, s)`. A letter is an unknown; `f` in position 2 means `g = f`;
//! `0` a known zero (u, v, s, after the normalisation of SM §7); `1` a known focal length
//! normalised to 1 (SM §7.1); `*` in position 5 a known non-zero skew ratio `s* = s/g`, which
//! becomes a parameter of the system (SM §7.3, Table 5).

use crate::error::Error;
use std::fmt;
use std::str::FromStr;

/// The focal length `f` (position 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Focal {
    Unknown,
    /// Known, normalised to 1 (SM eq. (13)).
    One,
}

/// The second focal length `g` (position 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SecondFocal {
    Unknown,
    /// Square pixels: `g = f`.
    EqualF,
    /// Known, normalised to 1 (SM eq. (14)).
    One,
}

/// The skew (position 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Skew {
    Unknown,
    Zero,
    /// `s* = s/g` known and non-zero: a parameter of the system (SM §7.3).
    KnownNonzero,
}

/// A prior on `K`, parsed from its five-character name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Prior {
    pub f: Focal,
    pub g: SecondFocal,
    /// `true` if the principal point coordinate `u` is unknown (else known, normalised to 0).
    pub u: bool,
    /// `true` if `v` is unknown (else known, normalised to 0).
    pub v: bool,
    pub s: Skew,
}

/// Sizes of the problem for a prior and a number of views.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// Number of views `M`.
    pub views: usize,
    /// Number of points `N`.
    pub points: usize,
    /// Unknowns `n = k + M·N − 1`.
    pub unknowns: usize,
    /// All depth equations: `(M − 1)·C(N, 2)`.
    pub equations: usize,
}

impl Prior {
    /// Number of unknown intrinsics `k`.
    pub fn k(&self) -> usize {
        usize::from(self.f == Focal::Unknown)
            + usize::from(self.g == SecondFocal::Unknown)
            + usize::from(self.u)
            + usize::from(self.v)
            + usize::from(self.s == Skew::Unknown)
    }

    /// Independent sign changes of the K parametrization's unknowns that leave ω fixed, so that
    /// every ω solution is `2^this` K solutions (docs/tables/README.md §Table 1 and Table 4).
    /// `ω = K⁻ᵀK⁻¹` is invariant under `K → K·D`, `D = diag(d₁, d₂, 1)`, `dᵢ = ±1`, which maps
    /// `(f, g, s) → (d₁f, d₂g, d₂s)` and keeps `u`, `v` and the ratio `s/g`: `d₁` is free when
    /// `f` is an unknown, `d₂` when `g` is an unknown of its own, and with `g = f` the one
    /// unknown allows `d₁ = d₂` only. So the count is the number of unknown focal lengths.
    pub fn focal_sign_symmetries(&self) -> u32 {
        u32::from(self.f == Focal::Unknown) + u32::from(self.g == SecondFocal::Unknown)
    }

    /// Number of known (linear) constraints on K, `L = 5 − k` (formulation.md §2).
    pub fn l(&self) -> usize {
        5 - self.k()
    }

    /// The number of points of the minimal problem (derived in formulation.md §2):
    /// M = 3: N = 4 if k ≤ 1, 5 if 2 ≤ k ≤ 4, 6 if k = 5; M = 2: N = k + 5 for k ≤ 2, else none.
    pub fn points(&self, views: usize) -> Result<Option<usize>, Error> {
        let k = self.k();
        match views {
            3 => Ok(Some(match k {
                0 | 1 => 4,
                2..=4 => 5,
                _ => 6,
            })),
            2 => Ok((k <= 2).then_some(k + 5)),
            m => Err(Error::InvalidViews(m)),
        }
    }

    /// `N`, `n` and the number of equations for `views` views, or `None` where two views never
    /// suffice (the tables' ∞ rows).
    pub fn sizes(&self, views: usize) -> Result<Option<Sizes>, Error> {
        Ok(self.points(views)?.map(|n_pts| Sizes {
            views,
            points: n_pts,
            unknowns: self.k() + views * n_pts - 1,
            equations: (views - 1) * n_pts * (n_pts - 1) / 2,
        }))
    }

    /// Whether generic image data are consistent with a scene: the scene's degrees of freedom
    /// (N points, M − 1 relative poses, less the global scale, and the k intrinsics) equal the
    /// 2MN image coordinates, `3N + 6(M − 1) − 1 + k = 2MN`. Then the full system, although it
    /// has more equations than unknowns, has finitely many solutions for generic data, and
    /// every minimal class of the row has exactly those solutions (docs/tables/README.md §Two
    /// views): every M = 2 row, and the M = 3 rows with N = 4, k = 1 or N = 5, k = 4. `None`
    /// where `views` views never suffice.
    pub fn consistent_data(&self, views: usize) -> Result<Option<bool>, Error> {
        Ok(self.sizes(views)?.map(|s| {
            let scene = 3 * s.points + 6 * (views - 1) + self.k() - 1;
            scene == 2 * views * s.points
        }))
    }

    /// The known intrinsics and the value they are substituted by, as `(name, value)`;
    /// `g = f` appears as `("g", "f")` and the known skew ratio as `("s/g", "s*")`.
    pub fn substitutions(&self) -> Vec<(&'static str, &'static str)> {
        let mut out = Vec::new();
        if self.f == Focal::One {
            out.push(("f", "1"));
        }
        match self.g {
            SecondFocal::EqualF => out.push(("g", "f")),
            SecondFocal::One => out.push(("g", "1")),
            SecondFocal::Unknown => {}
        }
        if !self.u {
            out.push(("u", "0"));
        }
        if !self.v {
            out.push(("v", "0"));
        }
        match self.s {
            Skew::Zero => out.push(("s", "0")),
            Skew::KnownNonzero => out.push(("s/g", "s*")),
            Skew::Unknown => {}
        }
        out
    }

    /// Names of the unknown intrinsics in the unknown-vector order of formulation.md §1:
    /// `(u, v, w_f, w_g, σ)` for ω, `(u, v, 1/f, 1/g, s)` for K.
    pub fn unknown_intrinsics(&self, omega: bool) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.u {
            out.push("u");
        }
        if self.v {
            out.push("v");
        }
        if self.f == Focal::Unknown {
            out.push(if omega { "w_f" } else { "1/f" });
        }
        if self.g == SecondFocal::Unknown {
            out.push(if omega { "w_g" } else { "1/g" });
        }
        if self.s == Skew::Unknown {
            out.push(if omega { "sigma" } else { "s" });
        }
        out
    }
}

impl FromStr for Prior {
    type Err = Error;
    fn from_str(name: &str) -> Result<Self, Error> {
        let err = |reason: String| Error::InvalidPrior {
            name: name.to_string(),
            reason,
        };
        let c: Vec<char> = name.chars().collect();
        if c.len() != 5 {
            return Err(err(format!("it has {} characters, not 5", c.len())));
        }
        let bad = |pos: usize, allowed: &str| {
            err(format!(
                "character {} is `{}`, expected one of `{}`",
                pos + 1,
                c[pos],
                allowed
            ))
        };
        let f = match c[0] {
            'f' => Focal::Unknown,
            '1' => Focal::One,
            _ => return Err(bad(0, "f1")),
        };
        let g = match c[1] {
            'g' => SecondFocal::Unknown,
            'f' if f == Focal::Unknown => SecondFocal::EqualF,
            'f' => {
                return Err(err(
                    "`g = f` needs an unknown f; write `11…` for f = g = 1".into()
                ))
            }
            '1' => SecondFocal::One,
            _ => return Err(bad(1, "gf1")),
        };
        let u = match c[2] {
            'u' => true,
            '0' => false,
            _ => return Err(bad(2, "u0")),
        };
        let v = match c[3] {
            'v' => true,
            '0' => false,
            _ => return Err(bad(3, "v0")),
        };
        let s = match c[4] {
            's' => Skew::Unknown,
            '0' => Skew::Zero,
            '*' => Skew::KnownNonzero,
            _ => return Err(bad(4, "s0*")),
        };
        Ok(Prior { f, g, u, v, s })
    }
}

impl fmt::Display for Prior {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        let f = match self.f {
            Focal::Unknown => 'f',
            Focal::One => '1',
        };
        let g = match self.g {
            SecondFocal::Unknown => 'g',
            SecondFocal::EqualF => 'f',
            SecondFocal::One => '1',
        };
        let s = match self.s {
            Skew::Unknown => 's',
            Skew::Zero => '0',
            Skew::KnownNonzero => '*',
        };
        let u = if self.u { 'u' } else { '0' };
        let v = if self.v { 'v' } else { '0' };
        write!(out, "{f}{g}{u}{v}{s}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_round_trip() {
        for name in [
            "fguvs", "ffuv0", "1g0v0", "11000", "fguv*", "ff0v*", "110v*", "f1u0s",
        ] {
            let p: Prior = name.parse().unwrap();
            assert_eq!(p.to_string(), name);
        }
    }

    #[test]
    fn sizes_follow_formulation_md() {
        let p: Prior = "fguv0".parse().unwrap();
        assert_eq!((p.k(), p.l()), (4, 1));
        let s = p.sizes(3).unwrap().unwrap();
        assert_eq!((s.points, s.unknowns, s.equations), (5, 18, 20));
        assert!(p.sizes(2).unwrap().is_none());
        let s = "fguvs".parse::<Prior>().unwrap().sizes(3).unwrap().unwrap();
        assert_eq!((s.points, s.unknowns, s.equations), (6, 22, 30));
        let s = "11000".parse::<Prior>().unwrap().sizes(2).unwrap().unwrap();
        assert_eq!((s.points, s.unknowns, s.equations), (5, 9, 10));
        assert_eq!("fguv*".parse::<Prior>().unwrap().k(), 4);
    }

    #[test]
    fn sign_symmetries_count_the_unknown_focal_lengths() {
        for (name, signs) in [
            ("fguv0", 2),
            ("ffuv0", 1),
            ("f1u00", 1),
            ("1g0v0", 1),
            ("11000", 0),
            ("fguv*", 2),
        ] {
            assert_eq!(
                name.parse::<Prior>().unwrap().focal_sign_symmetries(),
                signs
            );
        }
    }

    #[test]
    fn consistent_data_rows_are_the_two_view_rows_and_the_three_view_k1_k4_rows() {
        let all = [
            "fguvs", "fguv0", "fgu00", "fg000", "ff000", "11000", "1g0v0", "fguv*", "110v*",
        ];
        let mut rows = Vec::new();
        for name in all {
            let p: Prior = name.parse().unwrap();
            for views in [2, 3] {
                if p.consistent_data(views).unwrap() == Some(true) {
                    rows.push(format!("{name} M={views}"));
                }
            }
        }
        assert_eq!(
            rows,
            [
                "fguv0 M=3",
                "fg000 M=2",
                "ff000 M=2",
                "ff000 M=3",
                "11000 M=2",
                "1g0v0 M=2",
                "fguv* M=3",
                "110v* M=2",
                "110v* M=3"
            ]
        );
    }

    #[test]
    fn invalid_names_say_what_a_valid_one_looks_like() {
        for bad in ["fguv", "fguvx", "xguvs", "1fuvs", "fguv00", ""] {
            let e = bad.parse::<Prior>().unwrap_err().to_string();
            assert!(e.contains("e.g. `fguv0`"), "{e}");
        }
    }
}
