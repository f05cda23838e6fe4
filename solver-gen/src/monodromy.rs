//! Monodromy solving (formulation.md §4, docs/homotopy.md §Monodromy): from one
//! problem–solution pair `(x₀, p₀)`, move the parameters around loops in complex parameter
//! space and collect the permuted solutions until no new ones appear, then certify the set with
//! a trace test ([`trace_test`](crate::trace_test)).
//!
//! **Graph.** Two nodes, the base `A = p₀` and a random complex `B`, joined by several edges,
//! each a segment bent by its own random complex vector (its own γ). Every edge is tracked in
//! both directions (as Macaulay2's `NumberOfNodes => 2` graphs): any edge `i` followed by any
//! edge `j ≠ i` backwards is a loop at `A`. Every solution known at a node is tracked along every
//! edge leaving it; when all are (saturation) both sets are closed under the loops. Then a new
//! edge is added; after [`MonodromyOptions::stagnation_loops`] consecutive new edges without a
//! new solution at `A` the search stops.
//!
//! Why both directions: with a single forward edge (the cheaper design of session 1), the
//! solutions at `B` are only the images of `A` along that one edge, so every path that edge
//! loses (a failure, or a retry along another bend landing on a known point) is lost for every
//! loop. Measured on fguv0 (seed 1): `B` stalled at 1872 of 2313 and `A` crept to 2295 after
//! 22 488 paths (docs/homotopy.md §Monodromy).
//!
//! **Determinism.** Each round tracks all pending (solution, edge) pairs in parallel; rayon
//! collects the results in input order and they are merged sequentially in that order, so the
//! result depends only on the seed, never on the number of threads.

use crate::error::Error;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use solvers::homotopy::{
    track_with, ParameterPath, PathResult, PathStatus, System, TrackerOptions, Workspace, C64,
    SINGULAR_CONDITION_AT_NODES,
};
use std::cmp::Ordering;
use std::collections::{BTreeSet, HashMap};

/// Two endpoints are the same solution when their relative ∞-distance
/// `‖x − y‖_∞ / max(1, ‖y‖_∞)` is below this. Endpoints are Newton-refined to
/// [`solvers::homotopy::FINAL_TOL`] and have condition below `SINGULAR_CONDITION`; at the
/// conditions met in practice (≤ 1e6) two arrivals at the same solution agree to ~1e-10, while
/// distinct solutions of a generic complex instance are separated by far more than 1e-6 (a
/// separation that small would need a near-collision of probability ~1e-12 per pair). An
/// erroneous merge or a duplicate would break the linearity of the trace, so the trace test
/// also guards this choice.
pub const DEDUP_TOL: f64 = 1e-6;

/// Consecutive new loops without a new solution before the search stops.
pub const STAGNATION_LOOPS: usize = 2;

/// Initial number of edges between the two nodes (two loops).
pub const INITIAL_EDGES: usize = 3;

/// Upper bound on the number of edges (loops + 1); a run that needs more is reported as is.
pub const MAX_EDGES: usize = 12;

/// Draws a random node of parameter space (see [`MonodromyOptions::node_sampler`]).
pub type NodeSampler = std::sync::Arc<dyn Fn(&mut ChaCha8Rng) -> Vec<C64> + Send + Sync>;

/// A snapshot of a running search, passed to [`MonodromyOptions::progress`] after each batch.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Solutions known at the base node `A` and at the node `B`.
    pub at_base: usize,
    pub at_node: usize,
    /// Paths tracked so far (re-runs included) and of those, failed.
    pub paths: usize,
    pub failed: usize,
    /// Loops available (edges − 1).
    pub loops: usize,
    /// Whether the search is a trace test's witness search: its counts are then witnesses
    /// (points of the test's curve on a slice), not solutions.
    pub witnesses: bool,
}

/// Receives a [`Progress`] after each batch of paths.
pub type ProgressHook = std::sync::Arc<dyn Fn(&Progress) + Send + Sync>;

/// Receives the current [`MonodromyResult`] after each batch that found new solutions at the
/// base node (see [`MonodromyOptions::checkpoint`]).
pub type CheckpointHook = std::sync::Arc<dyn Fn(&MonodromyResult) + Send + Sync>;

/// Receives the [`GraphState`] after each loop of [`Monodromy::run`] (see
/// [`MonodromyOptions::loop_checkpoint`]).
pub type LoopCheckpointHook = std::sync::Arc<dyn Fn(&GraphState) + Send + Sync>;

/// Settings of a monodromy run.
#[derive(Clone)]
pub struct MonodromyOptions {
    /// Edges between the two nodes at the start (≥ 2).
    pub initial_edges: usize,
    /// Stop after this many consecutive new loops that bring no new solution.
    pub stagnation_loops: usize,
    /// Never use more edges than this.
    pub max_edges: usize,
    /// Relative distance under which two solutions are identified.
    pub dedup_tol: f64,
    /// Seed of the random node and bends.
    pub seed: u64,
    /// Tracker settings of every edge. The default re-runs failed paths along new random bends
    /// (`rerun_bend`): an edge's endpoints need only be solutions at its target node, not a
    /// bijection with its starts; and accepts endpoints up to
    /// [`SINGULAR_CONDITION_AT_NODES`] (nodes are generic).
    pub tracker: TrackerOptions,
    /// How random nodes (node `B` and the nodes the edges bend through) are drawn; `None`:
    /// [`random_node`]. A problem-specific sampler (the parameters of another random complex
    /// problem–solution pair) gives instances whose solutions are of moderate size, which
    /// keeps paths short.
    pub node_sampler: Option<NodeSampler>,
    /// Called after each batch (e.g. to print progress); `None`: silent.
    pub progress: Option<ProgressHook>,
    /// Called after each batch that grew the solution set at the base node, with the state so
    /// far (e.g. to save it, so an interrupted run loses no solution and resumes with
    /// [`Monodromy::from_solutions`]); `None`: nothing is saved before the end.
    pub checkpoint: Option<CheckpointHook>,
    /// Called after each saturation of [`Monodromy::run`] with the whole state of the search,
    /// from which [`Monodromy::from_state`] continues exactly where it was (e.g. to save it, so
    /// an interrupted run loses at most the loop in flight); `None`: nothing is saved.
    pub loop_checkpoint: Option<LoopCheckpointHook>,
    /// Called by `trace_test::solve_certified` after each loop of its monodromy and of its
    /// witness search, and after each failed round, with the whole state of the run, from
    /// which `trace_test::resume_certified` continues exactly where it was; `None`: nothing is
    /// saved.
    pub certify_checkpoint: Option<crate::trace_test::CertifyCheckpointHook>,
    /// Sign symmetries of the system (each as the unknowns it negates) known to map the
    /// component searched to other components. A node that comes to hold both `x` and `σ(x)`
    /// proves that a path jumped between the two (both cannot lie on one component), and the
    /// search stops there ([`MonodromyResult::foreign_pairs`]): the trace test's slice search
    /// (docs/homotopy.md §Jumps onto a mirror component). Empty: no check.
    pub foreign_symmetries: Vec<Vec<usize>>,
    /// The most trace tests of `trace_test::solve_certified`, each after one more monodromy
    /// loop (while [`Monodromy::can_grow`]; past the edge bound only the witness search goes
    /// on) and with the witness search continued: the default `trace_test::CERTIFY_ROUNDS`;
    /// more spends more CPU on a set whose missing witnesses come late (docs/tables/README.md
    /// §Session 32).
    pub certify_rounds: usize,
}

impl std::fmt::Debug for MonodromyOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MonodromyOptions")
            .field("initial_edges", &self.initial_edges)
            .field("stagnation_loops", &self.stagnation_loops)
            .field("max_edges", &self.max_edges)
            .field("dedup_tol", &self.dedup_tol)
            .field("seed", &self.seed)
            .field("tracker", &self.tracker)
            .field("node_sampler", &self.node_sampler.is_some())
            .field("progress", &self.progress.is_some())
            .field("checkpoint", &self.checkpoint.is_some())
            .field("loop_checkpoint", &self.loop_checkpoint.is_some())
            .field("certify_checkpoint", &self.certify_checkpoint.is_some())
            .field("certify_rounds", &self.certify_rounds)
            .finish()
    }
}

impl Default for MonodromyOptions {
    fn default() -> Self {
        MonodromyOptions {
            initial_edges: INITIAL_EDGES,
            stagnation_loops: STAGNATION_LOOPS,
            max_edges: MAX_EDGES,
            dedup_tol: DEDUP_TOL,
            seed: 1,
            tracker: TrackerOptions {
                rerun_bend: true,
                singular_condition: SINGULAR_CONDITION_AT_NODES,
                ..TrackerOptions::default()
            },
            node_sampler: None,
            progress: None,
            checkpoint: None,
            loop_checkpoint: None,
            certify_checkpoint: None,
            foreign_symmetries: Vec::new(),
            certify_rounds: crate::trace_test::CERTIFY_ROUNDS,
        }
    }
}

/// Solutions at the base parameters and how they were found.
#[derive(Clone, Debug, Default)]
pub struct MonodromyResult {
    /// The base parameters `p₀`.
    pub parameters: Vec<C64>,
    /// Every solution found at `p₀`, in order of discovery.
    pub solutions: Vec<Vec<C64>>,
    /// The other node `B`.
    pub node_parameters: Vec<C64>,
    /// Solutions found at `B`. Both sets are lower bounds of the generic solution count; `B`
    /// can hold more when a solution at `p₀` is so ill-conditioned that every path towards it
    /// ends `Singular` (see [`MonodromyResult::count`], [`MonodromyResult::based_at_larger_fibre`]).
    pub node_solutions: Vec<Vec<C64>>,
    /// Paths tracked (each re-run counts as one more).
    pub paths_tracked: usize,
    /// Paths that did not end in a regular solution.
    pub failed_paths: usize,
    /// Accepted steps over all paths.
    pub steps: usize,
    /// How the failed paths ended: (at infinity, singular, step-size underflow, max steps).
    pub failures: [usize; 4],
    /// Loops used (edges − 1).
    pub loops: usize,
    /// Edge pairs that share one end with another pair of the same edge ([`EdgeMaps`]): path
    /// jumps onto known solutions (jumps onto new ones are [`MonodromyResult::rejected`]).
    pub edge_conflicts: usize,
    /// New endpoints dropped by the jump guard ([`Monodromy::saturate`]): the path back along
    /// the same edge did not return to where they came from.
    pub rejected: usize,
    /// Per edge, the paths whose pair of the edge's bijection stayed unknown: failed, re-run
    /// along another bend, or dropped by the jump guard ([`MonodromyResult::may_hide_solutions`]).
    pub lost_per_edge: Vec<usize>,
    /// Solutions admitted while the same node held their image under one of
    /// [`MonodromyOptions::foreign_symmetries`]: proven path jumps, after which the search
    /// stopped.
    pub foreign_pairs: usize,
}

impl MonodromyResult {
    /// The largest fibre found, `max(|A|, |B|)`: a lower bound of the generic solution count
    /// (every point of either set is a regular solution at its node), and the count a
    /// solution-count job reports. Measured on `f1u00` M = 2 (docs/tables/README.md): two
    /// solutions at one base node had every path towards them end `Singular`, so `A` stayed at
    /// 16 while `B` held all 18.
    pub fn count(&self) -> usize {
        self.solutions.len().max(self.node_solutions.len())
    }

    /// The same result based at the node with more solutions (unchanged when the base has
    /// at least as many): the more complete start data of an uncertified run. A checkpoint
    /// stays at the base, so that a run resumed with the same seed continues the same graph.
    /// Whether the lost paths could hide solutions that a run without losses would have found,
    /// so that another graph is worth its cost. Exact, no threshold: each edge `e` is a
    /// bijection between the fibres at `A` and `B`, and saturation tracks every found solution
    /// along every edge both ways. Let `U_A, U_B` be the solutions not found. An edge that lost
    /// no path maps the found sets into each other both ways, so `e(U_A) = U_B`; an edge that
    /// lost one path either does the same or makes `|U_B| − |U_A| = ±1`. So unless some edge
    /// lost two or more paths, or every edge lost at least one, every edge maps `U_A` onto
    /// `U_B`: the solutions not found are closed under every loop of the graph, exactly as
    /// after a run without losses, and a second graph is needed no more than there (test
    /// `a_single_lost_path_per_edge_cannot_hide_a_solution`).
    pub fn may_hide_solutions(&self) -> bool {
        losses_may_hide_solutions(&self.lost_per_edge)
    }

    pub fn based_at_larger_fibre(mut self) -> Self {
        if self.node_solutions.len() > self.solutions.len() {
            std::mem::swap(&mut self.parameters, &mut self.node_parameters);
            std::mem::swap(&mut self.solutions, &mut self.node_solutions);
        }
        self
    }
}

/// [`MonodromyResult::may_hide_solutions`] from the lost paths of each edge.
pub fn losses_may_hide_solutions(lost_per_edge: &[usize]) -> bool {
    lost_per_edge.iter().any(|&l| l >= 2) || lost_per_edge.iter().all(|&l| l >= 1)
}

/// Draws a generic complex parameter vector of the size of `like`: independent entries
/// `r·e^{iθ}·max(1, rms(like))` with `r ∈ [0.5, 1.5]`, θ uniform (the distribution of
/// [`crate::scalar::Scalar::random`], rescaled). Nodes are thus unrelated to the base, as in
/// HomotopyContinuation.jl's `independent_normal` sampler, so loops through them wind around
/// the discriminant in many ways.
pub fn random_node(like: &[C64], rng: &mut ChaCha8Rng) -> Vec<C64> {
    let rms = (like.iter().map(|z| z.norm_sqr()).sum::<f64>() / like.len().max(1) as f64).sqrt();
    let s = rms.max(1.0);
    like.iter()
        .map(|_| {
            C64::from_polar(
                s * rng.gen_range(0.5..1.5),
                rng.gen_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect()
}

/// The bend of an edge `a → b` that passes through the node `c` at `t = ½`:
/// `p(½) = (a + b)/2 + bend/4 = c`. With `c` random, different edges are as far apart as
/// independent random nodes, so the loops they form enclose branch points of the discriminant
/// with high probability.
pub fn bend_through(a: &[C64], b: &[C64], c: &[C64]) -> Vec<C64> {
    let mid: Vec<C64> = a.iter().zip(b).map(|(x, y)| (x + y) * 0.5).collect();
    c.iter().zip(&mid).map(|(c, m)| (c - m) * 4.0).collect()
}

/// A random node by the options' sampler, or [`random_node`] shaped like `like`.
fn sample(opts: &MonodromyOptions, like: &[C64], rng: &mut ChaCha8Rng) -> Vec<C64> {
    match &opts.node_sampler {
        Some(f) => f(rng),
        None => random_node(like, rng),
    }
}

/// `‖x‖_∞` with the floor 1 used by all relative distances.
/// `x` with the unknowns `negated` negated (a sign symmetry applied to a solution).
pub fn negated(x: &[C64], negated: &[usize]) -> Vec<C64> {
    let mut y = x.to_vec();
    for &j in negated {
        y[j] = -y[j];
    }
    y
}

/// `max(1, ‖x‖_∞)`, the scale of [`relative_distance`].
pub(crate) fn scale(x: &[C64]) -> f64 {
    x.iter().map(|z| z.norm()).fold(1.0, f64::max)
}

/// Relative ∞-distance `‖x − y‖_∞ / max(1, ‖y‖_∞)`.
pub fn relative_distance(x: &[C64], y: &[C64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max)
        / scale(y)
}

/// A key for range queries: the real part of a random linear functional `c·x`.
#[derive(Clone, Copy, Debug)]
struct Key(f64, usize);

impl PartialEq for Key {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

/// A set of solutions with deduplication by [`relative_distance`]: candidates are found by a
/// range query on `Re(c·x)` (`|c_i| = 1/n`, so `|Re(c·(x − y))| ≤ ‖x − y‖_∞`), then compared
/// exactly. Insertion is `O(log N)` plus the few candidates in range.
#[derive(Clone, Debug)]
pub struct SolutionSet {
    points: Vec<Vec<C64>>,
    functional: Vec<C64>,
    index: BTreeSet<Key>,
    tol: f64,
}

impl SolutionSet {
    /// An empty set for vectors of length `n`; `seed` fixes the functional.
    pub fn new(n: usize, tol: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xd1b5_4a32_d192_ed03);
        let functional = (0..n)
            .map(|_| C64::from_polar(1.0 / n as f64, rng.gen_range(0.0..std::f64::consts::TAU)))
            .collect();
        SolutionSet {
            points: Vec::new(),
            functional,
            index: BTreeSet::new(),
            tol,
        }
    }

    fn key(&self, x: &[C64]) -> f64 {
        x.iter()
            .zip(&self.functional)
            .map(|(a, c)| (a * c).re)
            .sum()
    }

    /// The index of a stored solution within the tolerance of `x`.
    pub fn find(&self, x: &[C64]) -> Option<usize> {
        let k = self.key(x);
        // ‖x − y‖_∞ ≤ tol·max(1, ‖y‖_∞) ≤ tol·(max(1, ‖x‖_∞) + ‖x − y‖_∞) bounds the key gap.
        let r = self.tol * scale(x) / (1.0 - self.tol);
        self.index
            .range(Key(k - r, 0)..=Key(k + r, usize::MAX))
            .map(|key| key.1)
            .find(|&i| relative_distance(x, &self.points[i]) <= self.tol)
    }

    /// Inserts `x` unless already present; returns `true` if it was new.
    pub fn insert(&mut self, x: Vec<C64>) -> bool {
        self.insert_index(x).1
    }

    /// Inserts `x` unless already present; returns its index and whether it was new.
    pub fn insert_index(&mut self, x: Vec<C64>) -> (usize, bool) {
        if let Some(i) = self.find(&x) {
            return (i, false);
        }
        let i = self.points.len();
        self.index.insert(Key(self.key(&x), i));
        self.points.push(x);
        (i, true)
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    pub fn points(&self) -> &[Vec<C64>] {
        &self.points
    }
}

/// A regular endpoint to accept: the tracker's final Newton refinement reached
/// `FINAL_TOL` and the condition is below `SINGULAR_CONDITION`.
fn accepted(r: &PathResult) -> bool {
    r.status == PathStatus::Success
}

/// One pending path along an edge, in a direction: a known solution sent on, or a candidate
/// new solution sent back to confirm it.
#[derive(Clone, Copy)]
struct Task {
    edge: usize,
    /// `true`: `A → B`; `false`: `B → A`.
    forward: bool,
    kind: TaskKind,
}

#[derive(Clone, Copy)]
enum TaskKind {
    /// Track solution `i` of the source node.
    Send(usize),
    /// Track candidate `i` (found at this task's source node by the opposite path) back.
    Confirm(usize),
}

/// An endpoint not yet in its node's set: `x`, reached at the target of `edge` (direction
/// `forward`) from solution `source` of the other node. It joins the set when the path back
/// along the same edge returns to `source` ([`Monodromy::saturate`]).
struct Candidate {
    edge: usize,
    forward: bool,
    source: usize,
    x: Vec<C64>,
    /// Other arrivals `(edge, source)` at the same new `x` in the same batch (within the dedup
    /// distance): one return path confirms them all, so each new solution costs one
    /// confirmation however many edges reach it at once. If it is rejected, the first of them
    /// becomes the candidate of the next batch.
    also: Vec<(usize, usize)>,
}

/// Adds candidate `c` to the batch `next`, or, when a candidate at the same node already holds
/// the same point (within `tol`, [`relative_distance`]), to that one's other arrivals. A linear
/// scan: a batch holds at most the new solutions of one saturation round, and each costs a
/// path (~10 ms), far more than the comparisons.
fn propose(next: &mut Vec<Candidate>, c: Candidate, tol: f64) {
    match next
        .iter_mut()
        .find(|o| o.forward == c.forward && relative_distance(&o.x, &c.x) <= tol)
    {
        Some(o) => {
            o.also.push((c.edge, c.source));
            o.also.extend(c.also);
        }
        None => next.push(c),
    }
}

/// What each edge did to the solutions it carried, to detect path jumps: tracked without a
/// re-run, edge `e` is a bijection between the two fibres (analytic continuation along a path
/// that avoids the discriminant), so every pair `(A_i, B_j)` it links, forward or backward, must
/// share neither `i` nor `j` with another of its pairs. A contradiction means a path jumped to
/// another solution (or another component). Re-runs take other bends and are not recorded.
#[derive(Clone, Debug, Default)]
pub struct EdgeMaps {
    /// Per edge: `i ↦ j` and `j ↦ i` of the pairs recorded.
    by_a: Vec<HashMap<usize, usize>>,
    by_b: Vec<HashMap<usize, usize>>,
    conflicts: usize,
}

impl EdgeMaps {
    /// Records that edge `edge` linked solution `a` of `A` with solution `b` of `B` (in either
    /// direction); returns `true` if this contradicts a pair recorded before.
    pub fn record(&mut self, edge: usize, a: usize, b: usize) -> bool {
        if self.by_a.len() <= edge {
            self.by_a.resize_with(edge + 1, HashMap::new);
            self.by_b.resize_with(edge + 1, HashMap::new);
        }
        let old_b = *self.by_a[edge].entry(a).or_insert(b);
        let old_a = *self.by_b[edge].entry(b).or_insert(a);
        let conflict = old_b != b || old_a != a;
        self.conflicts += usize::from(conflict);
        conflict
    }

    /// Contradictions recorded so far.
    pub fn conflicts(&self) -> usize {
        self.conflicts
    }
}

/// The two nodes' solution sets and the edges between them.
struct Graph {
    edges: Vec<ParameterPath>,
    back: Vec<ParameterPath>,
    a: SolutionSet,
    b: SolutionSet,
    maps: EdgeMaps,
}

/// Tracks `tasks` in parallel; results in task order.
fn run_batch<S: System + ?Sized>(
    sys: &S,
    tasks: &[Task],
    g: &Graph,
    candidates: &[Candidate],
    opts: &TrackerOptions,
    first_index: u64,
) -> Result<Vec<PathResult>, Error> {
    tasks
        .par_iter()
        .enumerate()
        .map_init(
            || Workspace::new(sys),
            |ws, (i, t)| {
                let (path, from) = if t.forward {
                    (&g.edges[t.edge], &g.a)
                } else {
                    (&g.back[t.edge], &g.b)
                };
                let start = match t.kind {
                    TaskKind::Send(s) => &from.points()[s],
                    TaskKind::Confirm(c) => &candidates[c].x,
                };
                track_with(sys, ws, start, path, opts, first_index + i as u64)
                    .map_err(|e| Error::Homotopy(e.to_string()))
            },
        )
        .collect()
}

/// A complex number as `[re, im]`, the form of the saved states.
fn pair(z: &C64) -> [f64; 2] {
    [z.re, z.im]
}

fn pairs(x: &[C64]) -> Vec<[f64; 2]> {
    x.iter().map(pair).collect()
}

fn complex(x: &[[f64; 2]]) -> Vec<C64> {
    x.iter().map(|&[re, im]| C64::new(re, im)).collect()
}

/// The whole state of a search between two loops (after a saturation): every found solution
/// has been tracked along every edge, so [`Monodromy::from_state`] rebuilds the same graph
/// (edges are drawn from the seed in order) and continues with the next loop, as if it had
/// never stopped. Complex numbers are `[re, im]`.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraphState {
    pub seed: u64,
    /// The base `A` and the node `B`, and their solutions in order of discovery.
    pub parameters: Vec<[f64; 2]>,
    pub node_parameters: Vec<[f64; 2]>,
    pub solutions: Vec<Vec<[f64; 2]>>,
    pub node_solutions: Vec<Vec<[f64; 2]>>,
    /// Edges drawn so far (loops + 1) and consecutive loops without a new solution.
    pub edges: usize,
    pub stagnant: usize,
    /// The counters of [`MonodromyResult`].
    pub paths: usize,
    pub failed: usize,
    pub steps: usize,
    pub failures: [usize; 4],
    pub rejected: usize,
    pub lost_per_edge: Vec<usize>,
    pub edge_conflicts: usize,
    /// Per edge, the pairs `(a, b)` of the edge's bijection recorded so far, sorted.
    pub pairs: Vec<Vec<(usize, usize)>>,
    /// [`MonodromyResult::foreign_pairs`] (0 in files written before session 35): a search
    /// resumed after a proven jump stays stopped.
    #[serde(default)]
    pub foreign_pairs: usize,
}

impl GraphState {
    /// The base fibre and the node fibre, each as `(parameters, solutions)` in complex form.
    pub fn fibres(&self) -> [(Vec<C64>, Vec<Vec<C64>>); 2] {
        let fibre = |p: &[[f64; 2]], x: &[Vec<[f64; 2]>]| {
            (complex(p), x.iter().map(|s| complex(s)).collect())
        };
        [
            fibre(&self.parameters, &self.solutions),
            fibre(&self.node_parameters, &self.node_solutions),
        ]
    }
}

/// A monodromy computation in progress (resumable: the trace-test driver adds loops when the
/// certificate fails).
pub struct Monodromy<'a, S: ?Sized> {
    sys: &'a S,
    p0: Vec<C64>,
    node_b: Vec<C64>,
    rng: ChaCha8Rng,
    g: Graph,
    /// Solutions at A already sent along each edge `A → B`.
    sent_forward: Vec<usize>,
    /// Solutions at B already sent back along each edge `B → A`.
    sent_back: Vec<usize>,
    paths: usize,
    failed: usize,
    steps: usize,
    failures: [usize; 4],
    rejected: usize,
    /// [`MonodromyResult::lost_per_edge`].
    lost: Vec<usize>,
    /// Consecutive loops of [`Monodromy::run`] without a new solution.
    stagnant: usize,
    /// [`MonodromyResult::foreign_pairs`].
    foreign_pairs: usize,
    opts: MonodromyOptions,
}

impl<'a, S: System + ?Sized> Monodromy<'a, S> {
    /// Starts from the seed pair `(x₀, p₀)`.
    pub fn new(sys: &'a S, p0: &[C64], x0: &[C64], opts: &MonodromyOptions) -> Result<Self, Error> {
        let n = sys.nvars();
        if x0.len() != n || p0.len() != sys.nparams() {
            return Err(Error::Homotopy(format!(
                "seed pair has {} unknowns and {} parameters, the system {} and {}",
                x0.len(),
                p0.len(),
                n,
                sys.nparams()
            )));
        }
        Self::from_solutions(sys, p0, std::slice::from_ref(&x0.to_vec()), opts)
    }

    /// Continues from solutions already known at `p₀` (e.g. saved start data): a fresh node
    /// `B` and fresh edges drawn from `opts.seed`, so a run with a new seed extends an earlier
    /// one with new loops.
    pub fn from_solutions(
        sys: &'a S,
        p0: &[C64],
        known: &[Vec<C64>],
        opts: &MonodromyOptions,
    ) -> Result<Self, Error> {
        let n = sys.nvars();
        if known.is_empty() || known.iter().any(|x| x.len() != n) || p0.len() != sys.nparams() {
            return Err(Error::Homotopy(format!(
                "known solutions need {n} unknowns each and {} parameters",
                sys.nparams()
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
        let node_b = sample(opts, p0, &mut rng);
        let mut a = SolutionSet::new(n, opts.dedup_tol, opts.seed);
        for x in known {
            a.insert(x.clone());
        }
        let mut m = Monodromy {
            sys,
            p0: p0.to_vec(),
            node_b,
            rng,
            g: Graph {
                edges: Vec::new(),
                back: Vec::new(),
                a,
                b: SolutionSet::new(n, opts.dedup_tol, opts.seed),
                maps: EdgeMaps::default(),
            },
            sent_forward: Vec::new(),
            sent_back: Vec::new(),
            paths: 0,
            failed: 0,
            steps: 0,
            failures: [0; 4],
            rejected: 0,
            lost: Vec::new(),
            stagnant: 0,
            foreign_pairs: 0,
            opts: opts.clone(),
        };
        for _ in 0..opts.initial_edges.max(2) {
            m.add_loop();
        }
        Ok(m)
    }

    /// Adds an edge `A — B` with its own random bend: one more loop at `A`.
    pub fn add_loop(&mut self) {
        let c = sample(&self.opts, &self.p0, &mut self.rng);
        let bend = bend_through(&self.p0, &self.node_b, &c);
        let e = ParameterPath::bent(self.p0.clone(), self.node_b.clone(), bend);
        self.g.back.push(e.reversed());
        self.g.edges.push(e);
        self.sent_forward.push(0);
        self.sent_back.push(0);
        self.lost.push(0);
    }

    /// Tracks every pending (solution, edge) pair until saturation; returns the number of new
    /// solutions at `A` and `B` together (either is progress: a solution new at `B` is new to
    /// the search even when the path back to `A` fails).
    ///
    /// **Jump guard.** An endpoint that is not yet known joins its node's set only after the
    /// path back along the same edge returns to the solution it came from (an edge tracked
    /// without re-runs is a bijection between the fibres, [`EdgeMaps`]). A path that jumped to
    /// another component, or to a spurious solution, comes back elsewhere, so its endpoint is
    /// dropped ([`MonodromyResult::rejected`]) instead of seeding that component. Measured on
    /// `f1000` M = 3 (docs/tables/README.md §Over-counts): unguarded, three jumps made 848 of
    /// the 668. Endpoints of re-runs (other bends) have no return path and join unconfirmed.
    pub fn saturate(&mut self) -> Result<usize, Error> {
        let before = self.g.a.len() + self.g.b.len();
        let mut candidates: Vec<Candidate> = Vec::new();
        loop {
            let (na, nb) = (self.g.a.len(), self.g.b.len());
            let mut tasks: Vec<Task> = candidates
                .iter()
                .enumerate()
                .map(|(i, c)| Task {
                    edge: c.edge,
                    forward: !c.forward,
                    kind: TaskKind::Confirm(i),
                })
                .collect();
            for (e, sent) in self.sent_forward.iter_mut().enumerate() {
                tasks.extend((*sent..na).map(|s| Task {
                    edge: e,
                    forward: true,
                    kind: TaskKind::Send(s),
                }));
                *sent = na;
            }
            for (e, sent) in self.sent_back.iter_mut().enumerate() {
                tasks.extend((*sent..nb).map(|s| Task {
                    edge: e,
                    forward: false,
                    kind: TaskKind::Send(s),
                }));
                *sent = nb;
            }
            if tasks.is_empty() {
                return Ok(self.g.a.len() + self.g.b.len() - before);
            }
            let results = run_batch(
                self.sys,
                &tasks,
                &self.g,
                &candidates,
                &self.opts.tracker,
                self.paths as u64,
            )?;
            self.paths += results.len();
            let known = self.g.a.len();
            let mut next = Vec::new();
            for (task, r) in tasks.iter().zip(results) {
                self.paths += r.attempts - 1;
                self.steps += r.steps;
                if !accepted(&r) {
                    self.count_failure(&r);
                    self.lost[task.edge] += 1;
                    continue;
                }
                match task.kind {
                    TaskKind::Send(source) => {
                        if let Some(c) = self.arrive(task, source, r) {
                            self.propose(&mut next, c);
                        }
                    }
                    TaskKind::Confirm(i) => {
                        if let Some(c) = self.confirm(&mut candidates[i], &r.x) {
                            self.propose(&mut next, c);
                        }
                    }
                }
            }
            candidates = next;
            if self.foreign_pairs > 0 {
                // A proven jump: what is found from here on may lie on the other component.
                return Ok(self.g.a.len() + self.g.b.len() - before);
            }
            if let Some(hook) = &self.opts.progress {
                hook(&Progress {
                    at_base: self.g.a.len(),
                    at_node: self.g.b.len(),
                    paths: self.paths,
                    failed: self.failed,
                    loops: self.loops(),
                    witnesses: false,
                });
            }
            if let Some(hook) = self
                .opts
                .checkpoint
                .as_ref()
                .filter(|_| self.g.a.len() > known)
            {
                hook(&self.result());
            }
        }
    }

    fn count_failure(&mut self, r: &PathResult) {
        self.failed += 1;
        let k = match r.status {
            PathStatus::AtInfinity => 0,
            PathStatus::Singular => 1,
            PathStatus::StepSizeUnderflow => 2,
            _ => 3,
        };
        self.failures[k] += 1;
    }

    /// The sets `(source node, target node)` of a path in direction `forward`.
    fn nodes(&mut self, forward: bool) -> (&mut SolutionSet, &mut SolutionSet) {
        if forward {
            (&mut self.g.a, &mut self.g.b)
        } else {
            (&mut self.g.b, &mut self.g.a)
        }
    }

    /// Records the pair `(source, target index)` of edge `edge` (`forward`: source at `A`).
    fn record(&mut self, edge: usize, forward: bool, source: usize, target: usize) {
        let (a, b) = if forward {
            (source, target)
        } else {
            (target, source)
        };
        self.g.maps.record(edge, a, b);
    }

    /// A regular endpoint of solution `source` sent along `task`'s edge: a known solution
    /// (recorded), an unconfirmed re-run endpoint (inserted), or a candidate to confirm.
    fn arrive(&mut self, task: &Task, source: usize, r: PathResult) -> Option<Candidate> {
        let (_, target) = self.nodes(task.forward);
        match (target.find(&r.x), r.attempts > 1) {
            (Some(j), false) => self.record(task.edge, task.forward, source, j),
            (Some(_), true) => self.lost[task.edge] += 1,
            (None, true) => {
                self.admit(task.forward, r.x);
                self.lost[task.edge] += 1;
            }
            (None, false) => {
                return Some(Candidate {
                    edge: task.edge,
                    forward: task.forward,
                    source,
                    x: r.x,
                    also: Vec::new(),
                })
            }
        }
        None
    }

    /// Inserts a new solution at the target node of direction `forward` and returns its
    /// index, counting a foreign pair when that node holds its image under one of
    /// [`MonodromyOptions::foreign_symmetries`].
    fn admit(&mut self, forward: bool, x: Vec<C64>) -> usize {
        let target = if forward { &self.g.b } else { &self.g.a };
        if self
            .opts
            .foreign_symmetries
            .iter()
            .any(|s| target.find(&negated(&x, s)).is_some())
        {
            self.foreign_pairs += 1;
        }
        let (_, target) = self.nodes(forward);
        target.insert_index(x).0
    }

    /// [`propose`] with the dedup distance of the run.
    fn propose(&self, next: &mut Vec<Candidate>, c: Candidate) {
        propose(next, c, self.opts.dedup_tol);
    }

    /// The path back from candidate `c` ended at `back`: `c` joins its node's set if that is
    /// the solution it came from, with the pairs of its other arrivals recorded; otherwise it
    /// is a rejected jump, and the first other arrival (if any) is returned to be confirmed
    /// in the next batch.
    fn confirm(&mut self, c: &mut Candidate, back: &[C64]) -> Option<Candidate> {
        let tol = self.opts.dedup_tol;
        let (source, _) = self.nodes(c.forward);
        if relative_distance(back, &source.points()[c.source]) > tol {
            self.rejected += 1;
            self.lost[c.edge] += 1;
            if c.also.is_empty() {
                return None;
            }
            let (edge, source) = c.also.remove(0);
            return Some(Candidate {
                edge,
                forward: c.forward,
                source,
                x: std::mem::take(&mut c.x),
                also: std::mem::take(&mut c.also),
            });
        }
        let j = self.admit(c.forward, std::mem::take(&mut c.x));
        self.record(c.edge, c.forward, c.source, j);
        for (edge, source) in std::mem::take(&mut c.also) {
            self.record(edge, c.forward, source, j);
        }
        None
    }

    /// Saturates, adding loops until [`MonodromyOptions::stagnation_loops`] consecutive new
    /// loops bring nothing (or [`MonodromyOptions::max_edges`] is reached).
    /// A search resumed by [`Monodromy::from_state`] goes on with its stagnation count.
    pub fn run(&mut self) -> Result<(), Error> {
        self.run_until(self.opts.stagnation_loops)
    }

    /// [`Monodromy::run`] with `stagnation_loops` in place of the options' count; a later call
    /// with a larger count goes on where this one stopped (the trace test's early check).
    pub fn run_until(&mut self, stagnation_loops: usize) -> Result<(), Error> {
        self.saturate()?;
        self.loop_done();
        while self.stagnant < stagnation_loops && self.can_grow() {
            self.add_loop();
            if self.saturate()? == 0 {
                self.stagnant += 1;
            } else {
                self.stagnant = 0;
            }
            self.loop_done();
        }
        Ok(())
    }

    fn loop_done(&self) {
        if let Some(hook) = &self.opts.loop_checkpoint {
            hook(&self.state());
        }
    }

    /// The state of the search; complete (resumable by [`Monodromy::from_state`]) between loops.
    pub fn state(&self) -> GraphState {
        let maps = &self.g.maps;
        GraphState {
            seed: self.opts.seed,
            parameters: pairs(&self.p0),
            node_parameters: pairs(&self.node_b),
            solutions: self.g.a.points().iter().map(|x| pairs(x)).collect(),
            node_solutions: self.g.b.points().iter().map(|x| pairs(x)).collect(),
            edges: self.g.edges.len(),
            stagnant: self.stagnant,
            paths: self.paths,
            failed: self.failed,
            steps: self.steps,
            failures: self.failures,
            rejected: self.rejected,
            lost_per_edge: self.lost.clone(),
            edge_conflicts: maps.conflicts,
            foreign_pairs: self.foreign_pairs,
            pairs: (0..self.g.edges.len())
                .map(|e| {
                    let mut p: Vec<(usize, usize)> = maps
                        .by_a
                        .get(e)
                        .map(|m| m.iter().map(|(&a, &b)| (a, b)).collect())
                        .unwrap_or_default();
                    p.sort_unstable();
                    p
                })
                .collect(),
        }
    }

    /// Continues a search from its [`GraphState`] between two loops, with the options (seed,
    /// node sampler) it ran with: the same node `B` and edges are drawn again and every found
    /// solution counts as tracked along them. A state of other options, or of another system,
    /// is an error.
    pub fn from_state(
        sys: &'a S,
        state: &GraphState,
        opts: &MonodromyOptions,
    ) -> Result<Self, Error> {
        let mismatch = |what: &str| Error::Homotopy(format!("saved monodromy state: {what}"));
        if state.seed != opts.seed {
            return Err(mismatch(&format!(
                "seed {} is not this run's seed {}",
                state.seed, opts.seed
            )));
        }
        let base: Vec<Vec<C64>> = state.solutions.iter().map(|x| complex(x)).collect();
        let mut m = Self::from_solutions(sys, &complex(&state.parameters), &base, opts)?;
        if m.node_b != complex(&state.node_parameters) || m.g.a.len() != base.len() {
            return Err(mismatch("not a graph of this seed and node sampler"));
        }
        if state.edges < m.g.edges.len()
            || state.edges > opts.max_edges.max(m.g.edges.len())
            || state.lost_per_edge.len() != state.edges
            || state.pairs.len() != state.edges
        {
            return Err(mismatch("inconsistent edge counts"));
        }
        while m.g.edges.len() < state.edges {
            m.add_loop();
        }
        for x in &state.node_solutions {
            if x.len() != sys.nvars() {
                return Err(mismatch("a node solution of another size"));
            }
            m.g.b.insert(complex(x));
        }
        if m.g.b.len() != state.node_solutions.len() {
            return Err(mismatch("node solutions that coincide"));
        }
        let (na, nb) = (m.g.a.len(), m.g.b.len());
        m.sent_forward.iter_mut().for_each(|s| *s = na);
        m.sent_back.iter_mut().for_each(|s| *s = nb);
        for (e, edge_pairs) in state.pairs.iter().enumerate() {
            for &(a, b) in edge_pairs {
                m.g.maps.record(e, a, b);
            }
        }
        m.g.maps.conflicts = state.edge_conflicts;
        m.paths = state.paths;
        m.failed = state.failed;
        m.steps = state.steps;
        m.failures = state.failures;
        m.rejected = state.rejected;
        m.lost = state.lost_per_edge.clone();
        m.stagnant = state.stagnant;
        m.foreign_pairs = state.foreign_pairs;
        Ok(m)
    }

    /// Number of solutions found at `A`.
    pub fn len(&self) -> usize {
        self.g.a.len()
    }
    pub fn is_empty(&self) -> bool {
        self.g.a.is_empty()
    }
    /// Loops available (edges − 1).
    pub fn loops(&self) -> usize {
        self.g.edges.len() - 1
    }
    /// Whether another loop may be added.
    /// Whether another loop may be added: below the edge bound, and no proven jump
    /// ([`MonodromyResult::foreign_pairs`]).
    pub fn can_grow(&self) -> bool {
        self.g.edges.len() < self.opts.max_edges && self.foreign_pairs == 0
    }

    /// The current state as a result.
    pub fn result(&self) -> MonodromyResult {
        MonodromyResult {
            parameters: self.p0.clone(),
            solutions: self.g.a.points().to_vec(),
            node_parameters: self.node_b.clone(),
            node_solutions: self.g.b.points().to_vec(),
            paths_tracked: self.paths,
            failed_paths: self.failed,
            steps: self.steps,
            failures: self.failures,
            loops: self.loops(),
            edge_conflicts: self.g.maps.conflicts(),
            rejected: self.rejected,
            lost_per_edge: self.lost.clone(),
            foreign_pairs: self.foreign_pairs,
        }
    }
}

/// Solves `F(x; p₀) = 0` by monodromy from the seed solution `x₀` (no certificate; see
/// [`crate::trace_test::solve_certified`]).
pub fn monodromy_solve<S: System + ?Sized>(
    sys: &S,
    p0: &[C64],
    x0: &[C64],
    opts: &MonodromyOptions,
) -> Result<MonodromyResult, Error> {
    let mut m = Monodromy::new(sys, p0, x0, opts)?;
    m.run()?;
    Ok(m.result())
}

#[cfg(test)]
mod tests {
    use super::{losses_may_hide_solutions, propose, Candidate, EdgeMaps, C64};
    use rand::{Rng, SeedableRng};
    use solvers::homotopy::System;
    use std::collections::HashSet;

    /// `x² = p₀ + p₁y, y² = 1`: two components, `y = 1` and `y = −1`, with two solutions each,
    /// swapped by `σ: y ↦ −y`; `x ↦ −x` preserves each.
    struct TwoComponents;
    impl System for TwoComponents {
        fn nvars(&self) -> usize {
            2
        }
        fn nparams(&self) -> usize {
            2
        }
        fn evaluate(&self, x: &[C64], p: &[C64], f: &mut [C64], jac: &mut [C64]) {
            self.evaluate_value(x, p, f);
            jac.copy_from_slice(&[x[0] * 2.0, -p[1], C64::new(0.0, 0.0), x[1] * 2.0]);
        }
        fn evaluate_value(&self, x: &[C64], p: &[C64], f: &mut [C64]) {
            f[0] = x[0] * x[0] - p[0] - p[1] * x[1];
            f[1] = x[1] * x[1] - 1.0;
        }
        fn evaluate_dp(&self, x: &[C64], _p: &[C64], dp: &[C64], out: &mut [C64]) {
            out[0] = -dp[0] - dp[1] * x[1];
            out[1] = C64::new(0.0, 0.0);
        }
    }

    #[test]
    fn a_node_holding_a_solution_and_its_foreign_image_stops_the_search() {
        let p0 = [C64::new(0.7, 0.2), C64::new(0.3, -0.4)];
        let x0 = [(p0[0] + p0[1]).sqrt(), C64::new(1.0, 0.0)];
        let run = |foreign: Vec<Vec<usize>>| {
            let opts = super::MonodromyOptions {
                foreign_symmetries: foreign,
                ..Default::default()
            };
            let mut m = super::Monodromy::new(&TwoComponents, &p0, &x0, &opts).unwrap();
            m.run().unwrap();
            (m.result(), m.can_grow())
        };
        // Confined to y = 1: both of its solutions, and no image under y ↦ −y.
        let (confined, _) = run(vec![vec![1]]);
        assert_eq!(confined.solutions.len(), 2, "{confined:?}");
        assert_eq!(confined.foreign_pairs, 0);
        assert!(confined
            .solutions
            .iter()
            .all(|x| (x[1] - 1.0).norm() < 1e-9));
        // x ↦ −x maps the component to itself: declared foreign, the pair it finds is taken
        // for a jump and the search stops there.
        let (stopped, can_grow) = run(vec![vec![0]]);
        assert_eq!(stopped.foreign_pairs, 1, "{stopped:?}");
        assert!(!can_grow);
    }

    /// Saturation on a two-node graph whose edges are the permutations `edges` of `0..d`, from
    /// solution 0 at `A`, where the paths in `lost` (edge, forward, source) end unknown: the
    /// found sets and the lost paths actually tracked, per edge.
    fn saturate(
        edges: &[Vec<usize>],
        lost: &HashSet<(usize, bool, usize)>,
    ) -> (HashSet<usize>, HashSet<usize>, Vec<usize>) {
        let (mut a, mut b) = (HashSet::from([0]), HashSet::new());
        loop {
            let before = (a.len(), b.len());
            for (e, map) in edges.iter().enumerate() {
                b.extend(
                    a.iter()
                        .filter(|&&s| !lost.contains(&(e, true, s)))
                        .map(|&s| map[s]),
                );
                let back: Vec<usize> = (0..map.len())
                    .filter(|&s| b.contains(&map[s]) && !lost.contains(&(e, false, map[s])))
                    .collect();
                a.extend(back);
            }
            if (a.len(), b.len()) == before {
                break;
            }
        }
        let tracked = (0..edges.len())
            .map(|e| {
                lost.iter()
                    .filter(|&&(l, forward, s)| {
                        l == e
                            && if forward {
                                a.contains(&s)
                            } else {
                                b.contains(&s)
                            }
                    })
                    .count()
            })
            .collect();
        (a, b, tracked)
    }

    #[test]
    fn a_single_lost_path_per_edge_cannot_hide_a_solution() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let (mut spared, mut hidden) = (0, 0);
        for _ in 0..4000 {
            let d = rng.gen_range(2..9);
            let k = rng.gen_range(2..5);
            let edges: Vec<Vec<usize>> = (0..k)
                .map(|_| {
                    let mut p: Vec<usize> = (0..d).collect();
                    for i in (1..d).rev() {
                        p.swap(i, rng.gen_range(0..=i));
                    }
                    p
                })
                .collect();
            let lost: HashSet<(usize, bool, usize)> = (0..rng.gen_range(1..5))
                .map(|_| (rng.gen_range(0..k), rng.gen(), rng.gen_range(0..d)))
                .collect();
            let (a0, b0, _) = saturate(&edges, &HashSet::new());
            let (a, b, tracked) = saturate(&edges, &lost);
            let missed = (a, b) != (a0, b0);
            if !losses_may_hide_solutions(&tracked) {
                assert!(!missed, "edges {edges:?}, lost {lost:?}");
                spared += usize::from(tracked.iter().sum::<usize>() > 0);
            } else {
                hidden += usize::from(missed);
            }
        }
        // Neither side of the rule is vacuous here.
        assert!(spared > 100 && hidden > 100, "{spared} {hidden}");
    }

    /// A bijective edge records no conflict whichever direction comes first; a second start
    /// sent to the same endpoint, or an endpoint sent back elsewhere, is one conflict each.
    #[test]
    fn arrivals_at_one_new_point_in_a_batch_share_one_confirmation() {
        let point = |v: f64| vec![C64::new(v, 0.5), C64::new(-1.0, v)];
        let cand = |edge, forward, source, x| Candidate {
            edge,
            forward,
            source,
            x,
            also: Vec::new(),
        };
        let mut next = Vec::new();
        propose(&mut next, cand(0, true, 3, point(2.0)), 1e-6);
        // The same point from another edge (within the distance), and from another node.
        propose(&mut next, cand(2, true, 7, point(2.0 + 1e-9)), 1e-6);
        propose(&mut next, cand(1, false, 3, point(2.0)), 1e-6);
        // Another point.
        propose(&mut next, cand(1, true, 4, point(2.1)), 1e-6);
        let summary: Vec<_> = next
            .iter()
            .map(|c| (c.edge, c.forward, c.source, c.also.clone()))
            .collect();
        assert_eq!(
            summary,
            [
                (0, true, 3, vec![(2, 7)]),
                (1, false, 3, vec![]),
                (1, true, 4, vec![]),
            ]
        );
    }

    #[test]
    fn an_edge_that_is_not_a_bijection_is_a_path_jump() {
        let mut m = EdgeMaps::default();
        assert!(!m.record(0, 0, 1));
        assert!(!m.record(0, 0, 1), "the same pair, backward");
        assert!(!m.record(2, 0, 0), "another edge");
        assert!(!m.record(0, 1, 0));
        assert_eq!(m.conflicts(), 0);
        assert!(m.record(0, 2, 1), "A_2 → B_1, but B_1 belongs to A_0");
        assert!(m.record(0, 1, 3), "B_3 → A_1, but A_1 belongs to B_0");
        assert_eq!(m.conflicts(), 2);
    }
}
