//! Relaxations as edge colorings of the complete graph `K_N` (formulation.md §3, SM §10), and
//! the group that acts on them.
//!
//! Edge `pq` of an M = 3 relaxation is *blue* if both `d_{1,2,pq}` and `d_{1,3,pq}` are kept,
//! *red* if only `d_{1,2,pq}`, *green* if only `d_{1,3,pq}`, *white* if neither. An M = 2
//! relaxation has no `d_{1,3}` equations, so it is the 2-coloring red/white.
//!
//! Two relaxations are isomorphic when a permutation of the points, optionally followed (M = 3)
//! by the swap τ of red and green (views 2 and 3), maps one to the other. The gauge `λ_11 = 1`
//! breaks the point symmetry of the equations but not of minimality: moving the gauge to another
//! point rescales the depths, an invertible change of coordinates.
//!
//! A relaxation is stored as the bitmask of its *dropped* equations (bit `e` = equation `e` in
//! the index order of formulation.md §1); the `Group` acts on these masks.

use crate::formulation::pair_index;
use petgraph::graph::UnGraph;

/// The color of an edge of `K_N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Color {
    /// Neither equation of the pair kept.
    White,
    /// Only `d_{1,2,pq}` kept.
    Red,
    /// Only `d_{1,3,pq}` kept.
    Green,
    /// Both kept.
    Blue,
}

impl Color {
    /// The lower-case English name, as used in SVG classes.
    pub fn name(self) -> &'static str {
        match self {
            Color::White => "white",
            Color::Red => "red",
            Color::Green => "green",
            Color::Blue => "blue",
        }
    }

    /// The image under τ (views 2 and 3 swapped).
    pub fn swapped(self) -> Color {
        match self {
            Color::Red => Color::Green,
            Color::Green => Color::Red,
            c => c,
        }
    }
}

/// The edge coloring of `K_N` defined by a set of kept equations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Coloring {
    points: usize,
    /// Indexed by the pair index of formulation.md §1.
    colors: Vec<Color>,
}

impl Coloring {
    /// The coloring of the relaxation keeping `kept` (equation indices of formulation.md §1) of
    /// a problem with `points` points; equations `≥ C(N, 2)` are the `d_{1,3}` ones.
    pub fn from_kept(points: usize, kept: &[usize]) -> Coloring {
        let pairs = points * (points - 1) / 2;
        let mut has = vec![[false; 2]; pairs];
        for &e in kept {
            has[e % pairs][e / pairs] = true;
        }
        let colors = has
            .iter()
            .map(|h| match *h {
                [true, true] => Color::Blue,
                [true, false] => Color::Red,
                [false, true] => Color::Green,
                [false, false] => Color::White,
            })
            .collect();
        Coloring { points, colors }
    }

    /// Number of points `N`.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The color of edge `pq` (0-based, `p ≠ q`).
    pub fn color(&self, p: usize, q: usize) -> Color {
        let (p, q) = if p < q { (p, q) } else { (q, p) };
        self.colors[pair_index(p, q, self.points)]
    }

    /// All edges `(p, q, color)` with `p < q`, in pair order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize, Color)> + '_ {
        let n = self.points;
        (0..n)
            .flat_map(move |p| (p + 1..n).map(move |q| (p, q)))
            .zip(self.colors.iter())
            .map(|((p, q), &c)| (p, q, c))
    }

    /// The image under τ.
    pub fn swapped(&self) -> Coloring {
        Coloring {
            points: self.points,
            colors: self.colors.iter().map(|c| c.swapped()).collect(),
        }
    }

    /// The labelled line graph `L(c)` of SM §10: one vertex per non-white edge, labelled by its
    /// color, two vertices adjacent when their edges share a point.
    pub fn line_graph(&self) -> UnGraph<Color, ()> {
        let edges: Vec<(usize, usize, Color)> =
            self.edges().filter(|e| e.2 != Color::White).collect();
        let mut graph = UnGraph::with_capacity(edges.len(), 0);
        let nodes: Vec<_> = edges.iter().map(|e| graph.add_node(e.2)).collect();
        for (i, a) in edges.iter().enumerate() {
            for (j, b) in edges.iter().enumerate().skip(i + 1) {
                if a.0 == b.0 || a.0 == b.1 || a.1 == b.0 || a.1 == b.1 {
                    graph.add_edge(nodes[i], nodes[j], ());
                }
            }
        }
        graph
    }

    /// A cheap invariant of the isomorphism class (point permutations and τ): the sorted list of
    /// per-point `(blue, red, green)` degrees, the smaller of it and its τ-image. Isomorphic
    /// colorings have equal invariants, so only colorings with equal invariants need VF2.
    pub fn invariant(&self) -> Vec<[u8; 3]> {
        let mut degrees = vec![[0u8; 3]; self.points];
        for (p, q, c) in self.edges() {
            let slot = match c {
                Color::Blue => 0,
                Color::Red => 1,
                Color::Green => 2,
                Color::White => continue,
            };
            degrees[p][slot] += 1;
            degrees[q][slot] += 1;
        }
        let mut plain = degrees.clone();
        plain.sort_unstable();
        let mut swapped: Vec<[u8; 3]> = degrees.iter().map(|d| [d[0], d[2], d[1]]).collect();
        swapped.sort_unstable();
        plain.min(swapped)
    }
}

/// The group of point permutations (times `{1, τ}` for M = 3) acting on equation indices.
pub(crate) struct Group {
    equations: usize,
    /// Row `g` is the image of every equation index under group element `g`.
    images: Vec<u8>,
}

impl Group {
    /// `S_N` (and, for M = 3, `S_N × {1, τ}`) acting on the `(M − 1)·C(N, 2)` equations.
    pub(crate) fn new(points: usize, views: usize) -> Group {
        let pairs = points * (points - 1) / 2;
        let equations = (views - 1) * pairs;
        let swaps: &[bool] = if views == 3 { &[false, true] } else { &[false] };
        let mut images = Vec::new();
        for perm in permutations(points) {
            for &tau in swaps {
                for e in 0..equations {
                    let (view, pair) = (e / pairs, e % pairs);
                    let (p, q) = pair_points(pair, points);
                    let (a, b) = (perm[p].min(perm[q]), perm[p].max(perm[q]));
                    let view = if tau { 1 - view } else { view };
                    images.push((view * pairs + pair_index(a, b, points)) as u8);
                }
            }
        }
        Group { equations, images }
    }

    /// The order `|G|`.
    pub(crate) fn order(&self) -> usize {
        self.images.len() / self.equations
    }

    /// The image of an equation bitmask under element `g`.
    #[inline]
    pub(crate) fn act(&self, g: usize, mut mask: u64) -> u64 {
        let row = &self.images[g * self.equations..(g + 1) * self.equations];
        let mut image = 0;
        while mask != 0 {
            image |= 1 << row[mask.trailing_zeros() as usize];
            mask &= mask - 1;
        }
        image
    }
}

/// The points `(p, q)` of pair index `pair` (inverse of [`pair_index`]).
pub(crate) fn pair_points(pair: usize, points: usize) -> (usize, usize) {
    let mut rest = pair;
    for p in 0..points {
        let row = points - p - 1;
        if rest < row {
            return (p, p + 1 + rest);
        }
        rest -= row;
    }
    unreachable!("pair index {pair} out of range for {points} points")
}

/// All permutations of `0..n` (lexicographic order).
fn permutations(n: usize) -> Vec<Vec<usize>> {
    let mut perm: Vec<usize> = (0..n).collect();
    let mut out = vec![perm.clone()];
    loop {
        let Some(i) = (1..n).rev().find(|&i| perm[i - 1] < perm[i]) else {
            return out;
        };
        let j = (i..n).rev().find(|&j| perm[j] > perm[i - 1]).unwrap();
        perm.swap(i - 1, j);
        perm[i..].reverse();
        out.push(perm.clone());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_orders_and_bijections() {
        for (points, views, order) in [(4, 3, 48), (5, 3, 240), (6, 3, 1440), (7, 2, 5040)] {
            let group = Group::new(points, views);
            assert_eq!(group.order(), order);
            let all = (1u64 << group.equations) - 1;
            for g in 0..order {
                assert_eq!(group.act(g, all), all, "element {g} is not a bijection");
            }
        }
    }

    #[test]
    fn pair_points_inverts_pair_index() {
        for n in 2..8 {
            for p in 0..n {
                for q in p + 1..n {
                    assert_eq!(pair_points(pair_index(p, q, n), n), (p, q));
                }
            }
        }
    }

    #[test]
    fn colors_follow_formulation_md() {
        // fguv0 dropping d12_45, d13_45 (indices 9 and 19): edge 45 white, all others blue.
        let kept: Vec<usize> = (0..20).filter(|&e| e != 9 && e != 19).collect();
        let c = Coloring::from_kept(5, &kept);
        assert_eq!(c.color(3, 4), Color::White);
        assert_eq!(c.color(4, 3), Color::White);
        assert_eq!(c.edges().filter(|e| e.2 == Color::Blue).count(), 9);
        // Dropping d12_45 only leaves 45 green; τ makes it red.
        let kept: Vec<usize> = (0..20).filter(|&e| e != 9).collect();
        let c = Coloring::from_kept(5, &kept);
        assert_eq!(c.color(3, 4), Color::Green);
        assert_eq!(c.swapped().color(3, 4), Color::Red);
        assert_eq!(c.line_graph().node_count(), 10);
        // K_5's line graph: every edge meets 6 others.
        assert_eq!(c.line_graph().edge_count(), 10 * 6 / 2);
    }

    #[test]
    fn invariant_is_tau_and_permutation_invariant() {
        let kept: Vec<usize> = (0..20).filter(|&e| ![3, 9, 14].contains(&e)).collect();
        let c = Coloring::from_kept(5, &kept);
        let group = Group::new(5, 3);
        let dropped: u64 = (1 << 3) | (1 << 9) | (1 << 14);
        for g in 0..group.order() {
            let image = group.act(g, dropped);
            let kept: Vec<usize> = (0..20).filter(|&e| image & (1 << e) == 0).collect();
            assert_eq!(Coloring::from_kept(5, &kept).invariant(), c.invariant());
        }
        assert_eq!(c.swapped().invariant(), c.invariant());
    }
}
