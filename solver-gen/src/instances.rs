//! Start data tracked to random real instances: the check of issue 3 that at least 99.9 % of
//! the paths end with a status that is not a failure and that the true solution is always
//! among the endpoints (docs/homotopy.md §Real instances).
//!
//! Instance `i` of seed `s` is a random real problem–solution pair of the relaxation
//! ([`synthetic::pair`], its own random generator seeded from `(s, i)`), so every run, shard
//! and resumed job sees the same instances; one result per instance, so a job can write them
//! one by one and skip finished ones.

use crate::formulation::Formulation;
use crate::monodromy::relative_distance;
use crate::synthetic;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use solvers::homotopy::{duplicates, passes, track_all, track_passes, HomotopyError};
use solvers::homotopy::{PathResult, PathStatus, System, TrackerOptions};
use solvers::homotopy::{C64, DUPLICATE_TOL};
use std::collections::BTreeMap;

/// How one instance went.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InstanceResult {
    /// Name of the start data (`StartData::name`).
    pub start: String,
    pub seed: u64,
    pub index: usize,
    pub paths: usize,
    /// Paths whose status is a tracking failure ([`PathStatus::is_failure`]).
    pub failures: usize,
    /// Paths per status (`Success`, `AtInfinity`, …).
    pub statuses: BTreeMap<String, usize>,
    /// Successful endpoints that an earlier path had reached (re-runs along other paths).
    pub duplicates: usize,
    /// Accepted steps over all paths.
    pub steps: usize,
    /// Accepted steps of the paths of each status.
    pub steps_by_status: BTreeMap<String, usize>,
    /// The `t` at which each failed path stopped (a failure at `t ≈ 1` is an endpoint the
    /// endgame could not classify, one before is a failure of the tracking itself).
    pub failed_at: Vec<f64>,
    /// Whether a successful endpoint is the true solution (relative distance ≤
    /// [`DUPLICATE_TOL`], the distance under which two endpoints are one solution).
    pub found: bool,
    /// The relative distance of the closest successful endpoint to the true solution.
    pub closest: f64,
    pub seconds: f64,
    /// Height of the first pass's arc through complex `t` ([`InstanceOptions::arc_height`];
    /// `0`, the straight segment, in files written before it was recorded).
    #[serde(default)]
    pub arc_height: f64,
    /// Whether every start solution was tracked a second time, along the other path of
    /// [`passes`] (the online solvers' `Passes::second_pass`); the figures above are
    /// then over both passes.
    #[serde(default)]
    pub second_pass: bool,
    /// With the second pass: [`Self::closest`] over the first pass's endpoints alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_pass_closest: Option<f64>,
}

/// How [`run_instance`] tracks: the tracker's options, the first pass's path and whether a
/// second pass follows ([`passes`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InstanceOptions {
    pub tracker: TrackerOptions,
    /// Height of the first pass's arc through complex `t` (`0`: the straight segment).
    pub arc_height: f64,
    pub second_pass: bool,
}

impl InstanceOptions {
    /// What a user of the online solvers gets: their tracker options (re-runs through complex
    /// `t`, [`repair_detours`](solvers::homotopy::repair_detours)), their first pass and, if asked, their second pass.
    pub fn online(second_pass: bool) -> Self {
        let solve = solvers::online::SolveOptions::default();
        InstanceOptions {
            tracker: solve.tracker,
            arc_height: solve.passes.arc_height,
            second_pass,
        }
    }
}

/// Instance `index` of `seed` of `form`: a random real problem–solution pair drawn from its own
/// generator (independent ChaCha8 streams per instance).
pub fn instance(form: &Formulation, seed: u64, index: usize) -> synthetic::Pair<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64);
    synthetic::pair::<f64, _>(form, &mut rng)
}

/// The relative distance of the closest successful endpoint of `results` to the real point
/// `truth` (`∞` without a successful endpoint).
pub fn closest_to(results: &[PathResult], truth: &[f64]) -> f64 {
    let truth: Vec<C64> = truth.iter().map(|&v| C64::new(v, 0.0)).collect();
    results
        .iter()
        .filter(|r| r.status == PathStatus::Success)
        .map(|r| relative_distance(&r.x, &truth))
        .fold(f64::INFINITY, f64::min)
}

/// Tracks every start solution of `starts` at `p0` to instance `index` of `seed` of `form`,
/// evaluated by `system` (the formulation itself or its generated module), with `opts` (and,
/// where they take detours, `repair_detours` after a pass along the segment, as the online
/// solvers do): the passes of [`passes`] for `opts.arc_height` and `opts.second_pass`, through
/// [`track_passes`].
pub fn run_instance(
    form: &Formulation,
    system: &dyn System,
    name: &str,
    (p0, starts): (&[C64], &[Vec<C64>]),
    seed: u64,
    index: usize,
    opts: &InstanceOptions,
) -> Result<InstanceResult, HomotopyError> {
    let clock = std::time::Instant::now();
    let pair = instance(form, seed, index);
    let p1: Vec<C64> = pair.p.iter().map(|&v| C64::new(v, 0.0)).collect();
    let tracker = &opts.tracker;
    let paths = passes(p0.to_vec(), p1, opts.arc_height, opts.second_pass);
    let (results, first) = track_passes(system, starts, &paths, tracker, |path| {
        track_all(system, starts, path, tracker)
    })?;
    let first_pass_closest = opts
        .second_pass
        .then(|| closest_to(&results[..first], &pair.x));
    let (mut statuses, mut steps_by_status) = (BTreeMap::new(), BTreeMap::new());
    for r in &results {
        let key = format!("{:?}", r.status);
        *steps_by_status.entry(key.clone()).or_insert(0) += r.steps;
        *statuses.entry(key).or_insert(0) += 1;
    }
    let failed_at: Vec<f64> = results
        .iter()
        .filter(|r| r.status.is_failure())
        .map(|r| r.t)
        .collect();
    let closest = closest_to(&results, &pair.x);
    Ok(InstanceResult {
        start: name.to_string(),
        seed,
        index,
        paths: results.len(),
        failures: failed_at.len(),
        duplicates: duplicates(&results).iter().filter(|&&d| d).count(),
        statuses,
        steps: results.iter().map(|r| r.steps).sum(),
        steps_by_status,
        failed_at,
        found: closest <= DUPLICATE_TOL,
        closest,
        seconds: clock.elapsed().as_secs_f64(),
        arc_height: opts.arc_height,
        second_pass: opts.second_pass,
        first_pass_closest,
    })
}

/// The figures of a set of instances.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Summary {
    pub instances: usize,
    pub paths: usize,
    pub failures: usize,
    /// `failures / paths`.
    pub failure_rate: f64,
    /// Instances whose true solution is not among the successful endpoints.
    pub missed: usize,
    /// Instances whose true solution the first pass missed (= `missed` without second passes).
    pub first_pass_missed: usize,
    pub steps_per_path: f64,
    /// Paths per status over all instances.
    pub statuses: BTreeMap<String, usize>,
    /// Successful endpoints an earlier path of their instance had reached.
    pub duplicates: usize,
    /// The largest number of failed paths of one instance.
    pub worst_instance_failures: usize,
    pub seconds: f64,
}

/// Sums `results` up.
pub fn summarize(results: &[InstanceResult]) -> Summary {
    let paths: usize = results.iter().map(|r| r.paths).sum();
    let failures: usize = results.iter().map(|r| r.failures).sum();
    let steps: usize = results.iter().map(|r| r.steps).sum();
    let mut statuses = BTreeMap::new();
    for (k, v) in results.iter().flat_map(|r| &r.statuses) {
        *statuses.entry(k.clone()).or_insert(0) += v;
    }
    Summary {
        instances: results.len(),
        paths,
        failures,
        failure_rate: failures as f64 / paths.max(1) as f64,
        missed: results.iter().filter(|r| !r.found).count(),
        first_pass_missed: results
            .iter()
            .filter(|r| r.first_pass_closest.map_or(!r.found, |c| c > DUPLICATE_TOL))
            .count(),
        steps_per_path: steps as f64 / paths.max(1) as f64,
        statuses,
        duplicates: results.iter().map(|r| r.duplicates).sum(),
        worst_instance_failures: results.iter().map(|r| r.failures).max().unwrap_or(0),
        seconds: results.iter().map(|r| r.seconds).sum(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formulation::Parametrization;
    use crate::monodromy::{MonodromyOptions, MonodromyResult};
    use crate::trace_test::solve_formulation;

    /// `11000` M = 2 without `d12_45` and its 20 solutions by monodromy.
    fn calibrated_two_views() -> (Formulation, MonodromyResult) {
        let form = Formulation::dropping(
            "11000".parse().unwrap(),
            2,
            Parametrization::Omega,
            &["d12_45"],
        )
        .unwrap();
        let (mono, _) = solve_formulation(&form, &MonodromyOptions::default(), false).unwrap();
        assert_eq!(mono.solutions.len(), 20);
        (form, mono)
    }

    /// `11000` M = 2 (20 solutions): complete start data by monodromy, then three real
    /// instances, each found by a successful path; the same instance is drawn again for the
    /// same `(seed, index)` and another one for another index.
    #[test]
    fn complete_start_data_find_the_true_solution_of_each_instance() {
        let (form, mono) = calibrated_two_views();
        let (p0, starts) = (mono.parameters.clone(), mono.solutions.clone());
        let opts = InstanceOptions::default();
        let results: Vec<InstanceResult> = (0..3)
            .map(|i| run_instance(&form, &form, "t", (&p0, &starts), 7, i, &opts).unwrap())
            .collect();
        let again = run_instance(&form, &form, "t", (&p0, &starts), 7, 1, &opts).unwrap();
        assert_eq!(again.closest, results[1].closest);
        assert_ne!(results[0].closest, results[1].closest);
        let s = summarize(&results);
        assert_eq!((s.instances, s.paths, s.missed), (3, 60, 0));
        assert!(results.iter().all(|r| r.found && r.closest < 1e-10));
        assert_eq!(s.statuses.values().sum::<usize>(), 60);
    }

    /// With the second pass the first pass is unchanged (its closest endpoint is recorded
    /// apart and equals the one-pass run's), every path is tracked twice, and the truth the
    /// first pass found is still found.
    #[test]
    fn a_second_pass_tracks_every_path_again_and_keeps_the_first() {
        let (form, mono) = calibrated_two_views();
        let (p0, starts) = (mono.parameters.clone(), mono.solutions.clone());
        let two = InstanceOptions {
            second_pass: true,
            ..InstanceOptions::default()
        };
        for i in 0..2 {
            let run = |o| run_instance(&form, &form, "t", (&p0, &starts), 7, i, o).unwrap();
            let (a, b) = (run(&InstanceOptions::default()), run(&two));
            assert_eq!((a.paths, b.paths), (20, 40));
            assert_eq!(
                (a.first_pass_closest, b.first_pass_closest),
                (None, Some(a.closest))
            );
            assert!(b.found && b.closest <= a.closest && b.second_pass);
            // Complete start data: the arc reaches the same 20 solutions, all duplicates.
            assert_eq!(b.duplicates, a.duplicates + 20);
            assert_eq!(summarize(&[a, b]).first_pass_missed, 0);
        }
    }

    /// Without the true solution's path the instance is reported missed.
    #[test]
    fn an_instance_is_missed_when_no_start_solution_leads_to_the_truth() {
        let (form, mono) = calibrated_two_views();
        let p0 = mono.parameters.clone();
        let opts = InstanceOptions::default();
        let full = run_instance(&form, &form, "t", (&p0, &mono.solutions), 3, 0, &opts).unwrap();
        assert!(full.found);
        // Drop the start solution whose path reaches the truth (the closest endpoint).
        let path_of_truth = (0..mono.solutions.len())
            .find(|&k| {
                let one = [mono.solutions[k].clone()];
                let r = run_instance(&form, &form, "t", (&p0, &one), 3, 0, &opts).unwrap();
                r.found
            })
            .unwrap();
        let mut rest = mono.solutions.clone();
        rest.remove(path_of_truth);
        let partial = run_instance(&form, &form, "t", (&p0, &rest), 3, 0, &opts).unwrap();
        assert!(
            !partial.found && partial.closest > 1e-3,
            "{}",
            partial.closest
        );
        assert_eq!(summarize(&[full, partial]).missed, 1);
    }
}
