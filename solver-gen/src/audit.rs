//! What backs a monodromy count besides stagnation: an audit of a search's state
//! ([`GraphState`], the loop state `cargo xtask tables --counts` saves after every loop), for
//! a count that disagrees with a published value (docs/tables/README.md §Session 20).
//!
//! Four kinds of evidence, each per fibre (the base node and the other node):
//! - **pairing:** every edge is a bijection between the two fibres, so a genuine point of the
//!   component is paired on every edge whose path from or to it was tracked without a re-run;
//!   a solution paired on many edges was reached consistently along many loops;
//! - **the seed's orbit:** a loop is a path along one edge and back along another, so the
//!   solutions that loops carry the seed to (base solution 0) are those connected to it in
//!   the graph whose vertices are the solutions of both fibres and whose edges are the
//!   recorded pairs. Each recorded pair was confirmed by the path back along its edge
//!   ([`crate::monodromy`]'s jump guard), so every solution in the orbit lies on the seed's
//!   irreducible component: the orbit's size is a lower bound of the component's degree that
//!   rests on no unconfirmed endpoint (re-runs along other bends join a fibre unconfirmed);
//! - **duplicates:** the closest two solutions, against the dedup distance
//!   [`DEDUP_TOL`]: an ill-conditioned solution reached twice can come back at a distance a
//!   little above it and be counted twice;
//! - **mirror components:** negating the depths of a view maps solutions to solutions
//!   ([`crate::formulation::Formulation::depth_sign_symmetries`]), and a component either
//!   contains the mirror image of each of its points or of none of them (SM §9's 640 is
//!   closed under one product of flips, `11000` M = 2 under none: tests in
//!   `tests/monodromy.rs`). So a number of mirrored solutions other than 0 or all says that
//!   paths jumped from the component into its mirror image.

use crate::monodromy::{relative_distance, scale, GraphState, DEDUP_TOL};
use num_complex::Complex64 as C64;
use petgraph::unionfind::UnionFind;

/// The audit of one fibre of a search.
#[derive(Clone, Debug, PartialEq)]
pub struct FibreAudit {
    pub solutions: usize,
    /// `paired_on[k]`: the solutions paired with the other fibre on exactly `k` edges.
    pub paired_on: Vec<usize>,
    /// Whether each solution of this fibre is in the seed's orbit (module docs).
    pub in_orbit: Vec<bool>,
    /// The 50, 90, 99 and 100 % quantiles of `‖x‖_∞` (`NaN` for an empty fibre).
    pub norm_quantiles: [f64; 4],
    /// The smallest [`relative_distance`] between two solutions (∞ with fewer than two).
    pub closest: f64,
    /// For each non-empty product of depth flips (bit `j` of the index + 1: flip `j`), the
    /// solutions whose mirror image is *another* solution of the fibre (within
    /// [`DEDUP_TOL`]). A solution that is its own mirror image to that tolerance (the flipped
    /// depths tiny against `‖x‖_∞`, as near the degenerate solutions with a view's depths at
    /// zero) is not counted: it says nothing about components.
    pub mirrored: Vec<usize>,
}

impl FibreAudit {
    /// The number of solutions in the seed's orbit.
    pub fn orbit(&self) -> usize {
        self.in_orbit.iter().filter(|&&o| o).count()
    }
}

/// Audits both fibres of `state` (base first) under the depth flips `flips` (index sets of
/// unknowns negated together, e.g. `Formulation::depth_sign_symmetries`).
pub fn audit(state: &GraphState, flips: &[Vec<usize>]) -> [FibreAudit; 2] {
    let [(_, base), (_, node)] = state.fibres();
    let (mut on_base, mut on_node) = (vec![0; base.len()], vec![0; node.len()]);
    for &(a, b) in state.pairs.iter().flatten() {
        on_base[a] += 1;
        on_node[b] += 1;
    }
    let edges = state.pairs.len();
    let [orbit_base, orbit_node] = seed_orbit(state);
    [
        fibre(&base, &on_base, orbit_base, edges, flips),
        fibre(&node, &on_node, orbit_node, edges, flips),
    ]
}

/// The seed's orbit in the base and the node fibre: the connected component of base
/// solution 0 in the graph of recorded pairs (base solution `a` is vertex `a`, node solution
/// `b` vertex `|A| + b`).
fn seed_orbit(state: &GraphState) -> [Vec<bool>; 2] {
    let (na, nb) = (state.solutions.len(), state.node_solutions.len());
    if na == 0 {
        return [vec![], vec![false; nb]];
    }
    let mut sets = UnionFind::<usize>::new(na + nb);
    for &(a, b) in state.pairs.iter().flatten() {
        sets.union(a, na + b);
    }
    let seed = sets.find(0);
    let in_orbit = |v: usize| sets.find(v) == seed;
    [
        (0..na).map(in_orbit).collect(),
        (na..na + nb).map(in_orbit).collect(),
    ]
}

fn fibre(
    points: &[Vec<C64>],
    paired: &[usize],
    in_orbit: Vec<bool>,
    edges: usize,
    flips: &[Vec<usize>],
) -> FibreAudit {
    let mut paired_on = vec![0; edges + 1];
    for &k in paired {
        paired_on[k.min(edges)] += 1;
    }
    let scales: Vec<f64> = points.iter().map(|x| scale(x)).collect();
    FibreAudit {
        solutions: points.len(),
        paired_on,
        in_orbit,
        norm_quantiles: norm_quantiles(points),
        closest: closest_pair(points, &scales),
        mirrored: (1..1usize << flips.len())
            .map(|mask| mirrored(points, &scales, flips, mask))
            .collect(),
    }
}

fn max_norm(x: &[C64]) -> f64 {
    x.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

fn norm_quantiles(points: &[Vec<C64>]) -> [f64; 4] {
    let mut norms: Vec<f64> = points.iter().map(|x| max_norm(x)).collect();
    norms.sort_by(f64::total_cmp);
    let n = norms.len();
    [0.5, 0.9, 0.99, 1.0].map(|q| {
        if n == 0 {
            f64::NAN
        } else {
            norms[((q * n as f64).ceil() as usize).clamp(1, n) - 1]
        }
    })
}

/// A lower bound of `relative_distance(x, y)` from the first coordinates alone, `scale_y` =
/// `scale(y)`.
fn first_coordinate_bound(x: &[C64], y: &[C64], scale_y: f64) -> f64 {
    (x[0] - y[0]).l1_norm() / std::f64::consts::SQRT_2 / scale_y
}

/// All pairs, skipping those whose first coordinates are already too far apart; `scales[i]` =
/// `scale(points[i])`.
fn closest_pair(points: &[Vec<C64>], scales: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, x) in points.iter().enumerate() {
        for (y, &sy) in points[..i].iter().zip(scales) {
            if first_coordinate_bound(x, y, sy) < best {
                best = best.min(relative_distance(x, y));
            }
        }
    }
    best
}

fn mirrored(points: &[Vec<C64>], scales: &[f64], flips: &[Vec<usize>], mask: usize) -> usize {
    let image = |x: &[C64]| {
        let mut y = x.to_vec();
        for (j, set) in flips.iter().enumerate() {
            if mask >> j & 1 == 1 {
                set.iter().for_each(|&i| y[i] = -y[i]);
            }
        }
        y
    };
    points
        .iter()
        .enumerate()
        .filter(|(i, x)| {
            let y = image(x);
            relative_distance(&y, x) > DEDUP_TOL
                && points.iter().enumerate().any(|(j, z)| {
                    j != *i
                        && first_coordinate_bound(&y, z, scales[j]) <= DEDUP_TOL
                        && relative_distance(&y, z) <= DEDUP_TOL
                })
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(
        base: Vec<Vec<[f64; 2]>>,
        node: Vec<Vec<[f64; 2]>>,
        pairs: Vec<Vec<(usize, usize)>>,
    ) -> GraphState {
        GraphState {
            seed: 0,
            parameters: vec![],
            node_parameters: vec![],
            solutions: base,
            node_solutions: node,
            edges: pairs.len(),
            stagnant: 0,
            paths: 0,
            failed: 0,
            steps: 0,
            failures: [0; 4],
            rejected: 0,
            lost_per_edge: vec![0; pairs.len()],
            foreign_pairs: 0,
            edge_conflicts: 0,
            pairs,
        }
    }

    /// Three unknowns `(ω, λ₂, λ₃)`, flips of `λ₂` and of `λ₃`: the node holds a point and its
    /// `λ₂`-mirror (a jump), and a point with `λ₂ = 0`, its own mirror image, which must not
    /// count; the base holds two points `1e-5` apart (a suspect duplicate).
    #[test]
    fn an_audit_counts_mirror_pairs_pairings_and_near_duplicates() {
        let re = |v: [f64; 3]| v.iter().map(|&a| [a, 0.0]).collect::<Vec<_>>();
        let base = vec![
            re([1.0, 2.0, 3.0]),
            re([1.0, 2.0, 3.00001]),
            re([5.0, 1.0, 1.0]),
        ];
        let node = vec![
            re([4.0, 2.0, -1.0]),
            re([4.0, -2.0, -1.0]),
            re([7.0, 0.0, 2.0]),
        ];
        let pairs = vec![vec![(0, 0), (2, 2)], vec![(0, 0), (1, 1)]];
        let flips = vec![vec![1], vec![2]];
        let [b, n] = audit(&state(base.clone(), node.clone(), pairs), &flips);
        assert_eq!((b.solutions, &b.paired_on), (3, &vec![0, 2, 1]));
        assert_eq!((n.solutions, &n.paired_on), (3, &vec![0, 2, 1]));
        // No loop moves the seed: base 1 and 2 are paired, but only with node 1 and 2.
        assert_eq!((b.orbit(), n.orbit()), (1, 1));
        // Edge 1 joins base 0 and node 1 too, so the loop (edge 0, back along edge 1) takes
        // base 0 to base 1; base 2 stays outside.
        let joined = vec![vec![(0, 0), (2, 2)], vec![(0, 1), (1, 0)]];
        let [b, n] = audit(&state(base, node, joined), &flips);
        assert_eq!((b.orbit(), n.orbit()), (2, 2));
        assert_eq!(b.in_orbit, [true, true, false]);
        assert!((b.closest - 1e-5 / 3.0).abs() < 1e-12, "{}", b.closest);
        assert_eq!(b.mirrored, [0, 0, 0]);
        // Flip of λ₂: points 0 and 1 are each other's mirror; point 2 is its own. Flip of
        // λ₃ and of both: no mirror image in the fibre.
        assert_eq!(n.mirrored, [2, 0, 0]);
        assert_eq!(n.norm_quantiles, [4.0, 7.0, 7.0, 7.0]);
    }
}
