//! Enumeration of the minimal relaxations of a (prior, M) problem up to isomorphism
//! (formulation.md §3, SM §10).
//!
//! The square subsystems are the `C(E, n)` choices of `n` kept equations out of `E`; we walk
//! their complements (the `E − n` dropped equations) in colex order with a visited bitset indexed
//! by the colex rank. Each unvisited subset starts a new orbit: all `|G|` group elements
//! (`Group`) are applied, the images marked visited; the orbit size is the number of distinct
//! images and the canonical representative the image whose sorted kept-index list is
//! lexicographically smallest. This costs `#orbits × |G|` instead of `#subsystems × #classes`
//! isomorphism tests. Minimality is invariant under the group, so one [`RankTest`] per orbit
//! decides it for the whole orbit, in both parametrizations (which must agree).
//!
//! As an independent check, the labelled line graphs of the minimal representatives (SM §10) are
//! confirmed pairwise non-isomorphic with VF2 (also against the τ-image), bucketed by
//! [`Coloring::invariant`] so that VF2 only runs between colorings the invariant cannot separate.
//! [`baseline`] is the straightforward method (rank per subsystem, VF2 against every class found
//! so far), kept for the comparison reported in docs/enumeration.md.

use crate::coloring::{Coloring, Group};
use crate::error::Error;
use crate::formulation::Parametrization;
use crate::prior::Prior;
use crate::rank::RankTest;
use petgraph::algo::is_isomorphic_matching;
use petgraph::graph::UnGraph;
use rayon::prelude::*;
use std::collections::HashMap;

/// The largest number of square subsystems the visited bitset is allowed to index.
pub const MAX_SUBSYSTEMS: u64 = 1 << 32;

/// An isomorphism class of minimal relaxations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Class {
    /// Position in the deterministic order of the classes: by canonical representative.
    pub index: usize,
    /// The canonical representative: the lexicographically smallest sorted kept-equation list
    /// (formulation.md §1 index order) in the orbit.
    pub representative_kept: Vec<usize>,
    /// Number of square subsystems in the class.
    pub orbit_size: usize,
}

/// Everything the enumeration of one (prior, M) finds.
#[derive(Clone, Debug)]
pub struct Enumeration {
    /// Square subsystems, `C(E, n)`.
    pub balanced: u64,
    /// Minimal square subsystems (sum of the orbit sizes of the classes).
    pub minimal: u64,
    /// Orbits of all square subsystems, minimal or not.
    pub orbits: usize,
    /// The isomorphism classes of minimal ones.
    pub classes: Vec<Class>,
    /// VF2 calls spent confirming the classes pairwise non-isomorphic.
    pub vf2_calls: usize,
}

/// The classes of minimal relaxations of `prior` with `views` views, by canonical
/// representative (minimality decided in parametrization `param`).
pub fn classes(prior: Prior, views: usize, param: Parametrization) -> Result<Vec<Class>, Error> {
    Ok(run(prior, views, &[param])?.classes)
}

/// The full enumeration, with minimality decided in both parametrizations; an orbit on which
/// they disagree is an [`Error::Inconsistent`].
pub fn enumerate(prior: Prior, views: usize) -> Result<Enumeration, Error> {
    run(prior, views, &[Parametrization::K, Parametrization::Omega])
}

/// The canonical form of the square relaxation keeping `kept` (formulation.md §1 order): the
/// lexicographically smallest sorted kept list in its orbit under the group of SM §10, i.e.
/// [`Class::representative_kept`] of its class when it is minimal. Two relaxations are
/// isomorphic exactly when their canonical forms are equal.
pub fn canonical_kept(prior: Prior, views: usize, kept: &[usize]) -> Result<Vec<usize>, Error> {
    let space = Space::new(prior, views)?;
    let mut sorted = kept.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    if let Some(&bad) = sorted.iter().find(|&&e| e >= space.equations) {
        return Err(Error::InvalidEquation {
            name: format!("#{bad}"),
            reason: format!("there are only {} equations", space.equations),
        });
    }
    if sorted.len() + space.dropped != space.equations || sorted.len() != kept.len() {
        return Err(Error::NotSquare {
            kept: kept.len(),
            unknowns: space.equations - space.dropped,
        });
    }
    let all = u64::MAX >> (64 - space.equations);
    let mask = sorted.iter().fold(all, |m, &e| m & !(1 << e));
    let group = Group::new(space.points, views);
    let mut best = mask;
    for g in 0..group.order() {
        let image = group.act(g, mask);
        if kept_lex_less(image, best) {
            best = image;
        }
    }
    Ok(space.kept(best))
}

/// A (dropped-equation mask, size) orbit of square subsystems.
struct Orbit {
    /// The canonical representative's dropped equations.
    dropped: u64,
    size: u64,
}

fn run(prior: Prior, views: usize, params: &[Parametrization]) -> Result<Enumeration, Error> {
    let space = Space::new(prior, views)?;
    let group = Group::new(space.points, views);
    let orbits = space.orbits(&group);
    let tests = params
        .iter()
        .map(|&param| RankTest::new(prior, views, param, seed(prior, views, param)))
        .collect::<Result<Vec<_>, _>>()?;
    let verdicts = orbits
        .par_iter()
        .map(|orbit| {
            let kept = space.kept(orbit.dropped);
            let minimal: Vec<bool> = tests.iter().map(|t| t.is_minimal(&kept)).collect();
            if minimal.iter().any(|&m| m != minimal[0]) {
                return Err(Error::Inconsistent {
                    prior: prior.to_string(),
                    views,
                    what: format!(
                        "the parametrizations disagree on the minimality of kept {kept:?}"
                    ),
                });
            }
            Ok(minimal[0])
        })
        .collect::<Result<Vec<bool>, Error>>()?;
    let mut minimal: Vec<&Orbit> = orbits
        .iter()
        .zip(&verdicts)
        .filter_map(|(o, &m)| m.then_some(o))
        .collect();
    minimal.sort_by_key(|o| space.kept(o.dropped));
    let classes: Vec<Class> = minimal
        .iter()
        .enumerate()
        .map(|(index, o)| Class {
            index,
            representative_kept: space.kept(o.dropped),
            orbit_size: o.size as usize,
        })
        .collect();
    let vf2_calls = confirm_distinct(prior, views, space.points, &classes)?;
    Ok(Enumeration {
        balanced: space.subsets,
        minimal: minimal.iter().map(|o| o.size).sum(),
        orbits: orbits.len(),
        classes,
        vf2_calls,
    })
}

/// A deterministic seed per (prior, M, parametrization) (FNV-1a of the row's name).
fn seed(prior: Prior, views: usize, param: Parametrization) -> u64 {
    format!("{prior}/{views}/{param}")
        .bytes()
        .fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
}

/// The square subsystems of one (prior, M): `n` kept out of `E` equations.
struct Space {
    points: usize,
    equations: usize,
    dropped: usize,
    subsets: u64,
    /// `binom[a][b] = C(a, b)` for `a ≤ E`.
    binom: Vec<Vec<u64>>,
}

impl Space {
    fn new(prior: Prior, views: usize) -> Result<Space, Error> {
        let sizes = prior.sizes(views)?.ok_or(Error::NoMinimalProblem {
            prior: prior.to_string(),
            views,
        })?;
        let (equations, kept) = (sizes.equations, sizes.unknowns);
        let binom: Vec<Vec<u64>> = (0..=equations)
            .map(|a| {
                (0..=equations)
                    .map(|b| binomial(a as u64, b as u64))
                    .collect()
            })
            .collect();
        let subsets = binom[equations][kept];
        if equations > 64 || subsets > MAX_SUBSYSTEMS {
            return Err(Error::TooManySubsystems {
                equations,
                kept,
                subsets,
                limit: MAX_SUBSYSTEMS,
            });
        }
        Ok(Space {
            points: sizes.points,
            equations,
            dropped: equations - kept,
            subsets,
            binom,
        })
    }

    /// The sorted kept-equation list of a dropped mask.
    fn kept(&self, dropped: u64) -> Vec<usize> {
        (0..self.equations)
            .filter(|e| dropped & (1 << e) == 0)
            .collect()
    }

    /// Colex rank of a mask with `self.dropped` bits: `Σ C(c_i, i)` over its bits `c_1 < c_2 < …`.
    #[inline]
    fn colex_rank(&self, mut mask: u64) -> u64 {
        let (mut rank, mut i) = (0, 1);
        while mask != 0 {
            rank += self.binom[mask.trailing_zeros() as usize][i];
            i += 1;
            mask &= mask - 1;
        }
        rank
    }

    /// All dropped masks in colex order.
    fn masks(&self) -> impl Iterator<Item = u64> {
        let first = (1u64 << self.dropped) - 1;
        let count = self.subsets;
        std::iter::successors(Some(first), |&x| (x != 0).then(|| next_colex(x)))
            .take(count as usize)
    }

    /// The orbits of the square subsystems under `group` (module documentation).
    fn orbits(&self, group: &Group) -> Vec<Orbit> {
        let mut visited = vec![0u64; self.subsets.div_ceil(64) as usize];
        let mut orbits = Vec::new();
        for (rank, mask) in self.masks().enumerate() {
            if visited[rank / 64] & (1 << (rank % 64)) != 0 {
                continue;
            }
            let (mut best, mut size) = (mask, 0);
            for g in 0..group.order() {
                let image = group.act(g, mask);
                let r = self.colex_rank(image) as usize;
                let bit = 1 << (r % 64);
                if visited[r / 64] & bit == 0 {
                    visited[r / 64] |= bit;
                    size += 1;
                    if kept_lex_less(image, best) {
                        best = image;
                    }
                }
            }
            orbits.push(Orbit {
                dropped: best,
                size,
            });
        }
        orbits
    }
}

/// The next mask with the same number of bits in increasing numeric (= colex) order (Gosper).
fn next_colex(x: u64) -> u64 {
    let low = x & x.wrapping_neg();
    let ripple = x + low;
    (((ripple ^ x) >> 2) / low) | ripple
}

/// `true` when the kept list of dropped mask `a` is lexicographically smaller than that of `b`:
/// the first equation where they differ is kept in `a`, i.e. dropped in `b`.
fn kept_lex_less(a: u64, b: u64) -> bool {
    let diff = a ^ b;
    diff & diff.wrapping_neg() & b != 0
}

fn binomial(a: u64, b: u64) -> u64 {
    if b > a {
        return 0;
    }
    (0..b.min(a - b)).fold(1, |acc, i| acc * (a - i) / (i + 1))
}

/// Labelled isomorphism of line graphs (SM §10): colors must match.
fn isomorphic(
    a: &UnGraph<crate::coloring::Color, ()>,
    b: &UnGraph<crate::coloring::Color, ()>,
) -> bool {
    is_isomorphic_matching(a, b, |x, y| x == y, |_: &(), _: &()| true)
}

/// Confirms with VF2 on labelled line graphs that no two class representatives are isomorphic
/// (up to τ for M = 3), running VF2 only inside buckets of equal [`Coloring::invariant`].
/// Returns the number of VF2 calls.
fn confirm_distinct(
    prior: Prior,
    views: usize,
    points: usize,
    classes: &[Class],
) -> Result<usize, Error> {
    let colorings: Vec<Coloring> = classes
        .iter()
        .map(|c| Coloring::from_kept(points, &c.representative_kept))
        .collect();
    let mut buckets: HashMap<Vec<[u8; 3]>, Vec<usize>> = HashMap::new();
    for (i, c) in colorings.iter().enumerate() {
        buckets.entry(c.invariant()).or_default().push(i);
    }
    let buckets: Vec<Vec<usize>> = buckets.into_values().filter(|b| b.len() > 1).collect();
    let calls = buckets
        .par_iter()
        .map(|bucket| {
            let graphs: Vec<_> = bucket
                .iter()
                .map(|&i| {
                    (
                        colorings[i].line_graph(),
                        colorings[i].swapped().line_graph(),
                    )
                })
                .collect();
            let mut calls = 0;
            for (a, (ga, _)) in bucket.iter().zip(&graphs) {
                for (b, (gb, gb_tau)) in bucket.iter().zip(&graphs).filter(|(b, _)| *b > a) {
                    calls += 1;
                    let mut same = isomorphic(ga, gb);
                    if !same && views == 3 {
                        calls += 1;
                        same = isomorphic(ga, gb_tau);
                    }
                    if same {
                        return Err(Error::Inconsistent {
                            prior: prior.to_string(),
                            views,
                            what: format!(
                                "classes {a} and {b} have isomorphic labelled line graphs"
                            ),
                        });
                    }
                }
            }
            Ok(calls)
        })
        .collect::<Result<Vec<usize>, Error>>()?;
    Ok(calls.iter().sum())
}

/// What the straightforward method finds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Baseline {
    pub balanced: u64,
    pub minimal: u64,
    pub classes: usize,
}

/// The straightforward method, for comparison only: every square subsystem gets its own rank
/// test; every minimal one is compared by VF2 (and VF2 against the τ-image) with the line graph
/// of every class found so far, and starts a new class if none matches.
pub fn baseline(prior: Prior, views: usize, param: Parametrization) -> Result<Baseline, Error> {
    let space = Space::new(prior, views)?;
    let test = RankTest::new(prior, views, param, seed(prior, views, param))?;
    let mut classes: Vec<(UnGraph<_, ()>, UnGraph<_, ()>)> = Vec::new();
    let mut minimal = 0;
    for mask in space.masks() {
        let kept = space.kept(mask);
        if !test.is_minimal(&kept) {
            continue;
        }
        minimal += 1;
        let coloring = Coloring::from_kept(space.points, &kept);
        let graph = coloring.line_graph();
        let known = classes
            .iter()
            .any(|(g, g_tau)| isomorphic(&graph, g) || (views == 3 && isomorphic(&graph, g_tau)));
        if !known {
            classes.push((graph, coloring.swapped().line_graph()));
        }
    }
    Ok(Baseline {
        balanced: space.subsets,
        minimal,
        classes: classes.len(),
    })
}

#[cfg(test)]
mod tests;
