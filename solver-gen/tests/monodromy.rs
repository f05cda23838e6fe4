//! Monodromy solution counts of issue 3 (formulation.md §3, SM §9, Tables 4 and 6).

use solver_gen::formulation::{Formulation, Parametrization};
use solver_gen::monodromy::{relative_distance, MonodromyOptions};
use solver_gen::trace_test::solve_formulation;

type C64 = num_complex::Complex64;

fn count(prior: &str, views: usize, param: Parametrization, drop: &[&str], seed: u64) -> usize {
    solve(prior, views, param, drop, seed).2.len()
}

/// The formulation and the solutions monodromy finds, each checked to solve the system, no two
/// coinciding.
fn solve(
    prior: &str,
    views: usize,
    param: Parametrization,
    drop: &[&str],
    seed: u64,
) -> (Formulation, Vec<C64>, Vec<Vec<C64>>) {
    let form = Formulation::dropping(prior.parse().unwrap(), views, param, drop).unwrap();
    let opts = MonodromyOptions {
        seed,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let (res, _) = solve_formulation(&form, &opts, false).unwrap();
    eprintln!(
        "{prior} M={views} {param} drop {drop:?} seed {seed}: {} solutions, {} paths ({} failed), {:.1} steps/path, {} loops, {:.2?}",
        res.solutions.len(),
        res.paths_tracked,
        res.failed_paths,
        res.steps as f64 / res.paths_tracked as f64,
        res.loops,
        t.elapsed()
    );
    // Every solution solves the system and no two coincide.
    let mut f = vec![C64::new(0.0, 0.0); form.nvars()];
    for (i, x) in res.solutions.iter().enumerate() {
        form.evaluate(x, &res.parameters, &mut f, None, None);
        assert!(f.iter().all(|r| r.norm() < 1e-8), "residual {f:?}");
        for y in &res.solutions[..i] {
            assert!(relative_distance(x, y) > 1e-6);
        }
    }
    (form, res.parameters, res.solutions)
}

/// For each non-empty product of the depth flips of views 2, …, M
/// ([`Formulation::depth_sign_symmetries`]), how many mirrored solutions are in the set. Every
/// mirror image is checked to solve the system too.
fn mirrors_found(form: &Formulation, p: &[C64], solutions: &[Vec<C64>]) -> Vec<usize> {
    let flips = form.depth_sign_symmetries();
    let mut f = vec![C64::new(0.0, 0.0); form.nvars()];
    (1..1usize << flips.len())
        .map(|mask| {
            solutions
                .iter()
                .filter(|x| {
                    let mut y = (*x).clone();
                    for (j, set) in flips.iter().enumerate() {
                        if mask >> j & 1 == 1 {
                            set.iter().for_each(|&i| y[i] = -y[i]);
                        }
                    }
                    form.evaluate(&y, p, &mut f, None, None);
                    assert!(f.iter().all(|r| r.norm() < 1e-8), "mirror residual {f:?}");
                    solutions.iter().any(|z| relative_distance(&y, z) <= 1e-6)
                })
                .count()
        })
        .collect()
}

/// Also: the mirror images behind camera 2 (all its depths negated) solve the system too but
/// form another component, which monodromy from the seed never reaches.
#[test]
fn calibrated_two_views_five_points_has_20_solutions_for_two_seeds() {
    for seed in [1, 2] {
        let (form, p, solutions) = solve("11000", 2, Parametrization::Omega, &["d12_45"], seed);
        assert_eq!(solutions.len(), 20);
        assert_eq!(mirrors_found(&form, &p, &solutions), [0]);
    }
    assert_eq!(
        count("11000", 2, Parametrization::Omega, &["d12_13"], 3),
        20
    );
}

/// SM §9: "640 = 2 × 320 solutions and a two-way symmetry that sends λ_2p → −λ_2p". The
/// component monodromy saturates is closed under one product of view flips and disjoint from
/// its other images (the mirror components a path jump can reach, docs/tables/README.md), so
/// counting "up to depth flips" would halve the count (320): the counts are plain.
#[test]
fn calibrated_three_views_four_points_has_640_solutions() {
    let (form, p, solutions) = solve("11000", 3, Parametrization::Omega, &["d12_12"], 1);
    assert_eq!(solutions.len(), 640);
    let mut mirrors = mirrors_found(&form, &p, &solutions);
    mirrors.sort_unstable();
    assert_eq!(mirrors, [0, 0, 640], "flips of views 2, 3 and both");
}

#[test]
#[ignore = "about a minute per run in --release on 2 cores"]
fn ff000_has_668_omega_and_1336_k_solutions() {
    for seed in [1, 2] {
        assert_eq!(count("ff000", 3, Parametrization::Omega, &[], seed), 668);
    }
    assert_eq!(count("ff000", 3, Parametrization::K, &[], 1), 1336);
}

#[test]
#[ignore = "minutes per run in --release on 2 cores"]
fn fguv0_has_2313_solutions() {
    for seed in [1, 2] {
        let n = count(
            "fguv0",
            3,
            Parametrization::Omega,
            &["d12_45", "d13_45"],
            seed,
        );
        assert_eq!(n, 2313);
    }
}

/// `11000` M = 2 without `d12_45`: 20 solutions, a search of about a second.
fn two_view_11000() -> Formulation {
    Formulation::dropping(
        "11000".parse().unwrap(),
        2,
        Parametrization::Omega,
        &["d12_45"],
    )
    .unwrap()
}

/// `extend_formulation` (`cargo xtask monodromy --resume`): from 5 of the 20 solutions of
/// `11000` M = 2, new loops of another seed recover all 20, and the known ones are kept as
/// they were (same base node, same points).
#[test]
fn an_extended_run_recovers_the_missing_solutions() {
    use solver_gen::trace_test::extend_formulation;
    let form = two_view_11000();
    let opts = MonodromyOptions {
        seed: 1,
        ..Default::default()
    };
    let (full, _) = solve_formulation(&form, &opts, false).unwrap();
    assert_eq!(full.solutions.len(), 20);
    let known = &full.solutions[..5];
    let opts = MonodromyOptions { seed: 7, ..opts };
    let extended = extend_formulation(&form, &form, &full.parameters, known, &opts).unwrap();
    assert_eq!(extended.solutions.len(), 20);
    assert_eq!(&extended.solutions[..5], known);
    for x in &full.solutions {
        assert!(extended
            .solutions
            .iter()
            .any(|y| relative_distance(x, y) <= solver_gen::monodromy::DEDUP_TOL));
    }
}

/// Two views, `N = k + 5` points (every M = 2 row of Tables 4 and 5): the full system of all
/// `C(N, 2)` distance equations is itself minimal (3N − 6 independent distances per view pair
/// fix the 2N − 1 + k unknowns), so the seed's component of the full system is a component of
/// every square relaxation, and monodromy on any class from the same seed pair must find the
/// same solutions, each of which solves the dropped equations too (docs/tables/README.md).
/// `ff000` M = 2 (k = 1, N = 6): 4 classes; SM Table 4 gives 60 in K, 30 in ω by the sign
/// symmetry.
#[test]
fn two_view_classes_share_the_full_systems_solutions() {
    use solver_gen::enumeration;
    let prior = "ff000".parse().unwrap();
    let full = Formulation::full(prior, 2, Parametrization::Omega).unwrap();
    let classes = enumeration::classes(prior, 2, Parametrization::Omega).unwrap();
    assert_eq!(classes.len(), 4);
    let opts = MonodromyOptions {
        seed: 7,
        stagnation_loops: 6,
        ..Default::default()
    };
    let mut first: Option<(Vec<_>, Vec<Vec<_>>)> = None;
    for class in &classes {
        let form = Formulation::new(
            prior,
            2,
            Parametrization::Omega,
            class.representative_kept.clone(),
        )
        .unwrap();
        let (res, _) = solve_formulation(&form, &opts, false).unwrap();
        assert_eq!(res.solutions.len(), 30, "class {}", class.index);
        let mut f = vec![num_complex::Complex64::new(0.0, 0.0); full.kept().len()];
        for x in &res.solutions {
            full.evaluate(x, &res.parameters, &mut f, None, None);
            let worst = f.iter().map(|r| r.norm()).fold(0.0, f64::max);
            assert!(
                worst < 1e-8,
                "class {}: a dropped equation is off by {worst:e}",
                class.index
            );
        }
        match &first {
            None => first = Some((res.parameters.clone(), res.solutions.clone())),
            Some((p, xs)) => {
                assert_eq!(p, &res.parameters, "the classes share the base node");
                for x in &res.solutions {
                    assert!(
                        xs.iter().any(|y| relative_distance(x, y) < 1e-8),
                        "class {} found a solution class 0 did not",
                        class.index
                    );
                }
            }
        }
    }
}

/// A search saved between two loops (through RON, as `tables --counts` saves it) and continued
/// from that state ends exactly as the uninterrupted search: same solutions bit for bit, same
/// paths, steps and losses.
#[test]
fn a_search_resumed_from_its_saved_state_ends_as_the_uninterrupted_one() {
    use solver_gen::monodromy::GraphState;
    use std::sync::{Arc, Mutex};
    let form = two_view_11000();
    let saved: Arc<Mutex<Vec<GraphState>>> = Arc::default();
    let sink = saved.clone();
    let plain = MonodromyOptions {
        seed: 3,
        ..Default::default()
    };
    let opts = MonodromyOptions {
        loop_checkpoint: Some(Arc::new(move |s: &GraphState| {
            sink.lock().unwrap().push(s.clone())
        })),
        ..plain.clone()
    };
    let (full, _) = solve_formulation(&form, &opts, false).unwrap();
    let states = saved.lock().unwrap().clone();
    assert_eq!(states.len(), full.loops - 1, "one state per saturation");
    for state in [&states[0], &states[states.len() / 2]] {
        let text = ron::to_string(state).unwrap();
        let back: GraphState = ron::from_str(&text).unwrap();
        assert_eq!(&back, state, "RON round trip");
        let resumed =
            solver_gen::trace_test::resume_formulation(&form, &form, &back, &plain).unwrap();
        assert_eq!(resumed.solutions, full.solutions);
        assert_eq!(resumed.node_solutions, full.node_solutions);
        assert_eq!(
            (
                resumed.paths_tracked,
                resumed.steps,
                resumed.failed_paths,
                resumed.loops
            ),
            (
                full.paths_tracked,
                full.steps,
                full.failed_paths,
                full.loops
            )
        );
        assert_eq!(resumed.lost_per_edge, full.lost_per_edge);
        assert_eq!(resumed.edge_conflicts, full.edge_conflicts);
    }
    let other = MonodromyOptions { seed: 4, ..plain };
    assert!(solver_gen::trace_test::resume_formulation(&form, &form, &states[0], &other).is_err());
}
