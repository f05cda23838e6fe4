//! Tracking start data to real instances (issue 3): every real instance's true solution must be
//! among the endpoints, and almost no path may fail.

use num_complex::Complex64;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use solver_gen::formulation::Formulation;
use solver_gen::monodromy::relative_distance;
use solver_gen::synthetic;
use solvers::homotopy::{track_all, ParameterPath, PathStatus, TrackerOptions};
use solvers::start_data::StartData;

/// `START=<file.ron> INSTANCES=<n> cargo test --release -p solver-gen --test online -- --ignored`
#[test]
#[ignore = "needs start data (cargo xtask monodromy --save) and minutes per instance batch"]
fn start_data_tracks_to_real_instances() {
    let path = std::env::var("START").expect("START=<start data RON>");
    let instances: usize = std::env::var("INSTANCES").map_or(10, |v| v.parse().unwrap());
    let data = StartData::load(std::path::Path::new(&path)).unwrap();
    let names: Vec<&str> = data.dropped.iter().map(String::as_str).collect();
    let form = Formulation::dropping(
        data.prior.parse().unwrap(),
        data.views,
        data.parametrization.parse().unwrap(),
        &names,
    )
    .unwrap();
    let (p0, starts) = (data.start_parameters_c(), data.solutions_c());
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let opts = TrackerOptions::default();
    let (mut failures, mut paths, mut steps, mut missed) = (0, 0, 0, 0);
    let t = std::time::Instant::now();
    for _ in 0..instances {
        let pair = synthetic::pair::<f64, _>(&form, &mut rng);
        let p1: Vec<Complex64> = pair.p.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let truth: Vec<Complex64> = pair.x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let res = track_all(
            &form,
            &starts,
            &ParameterPath::segment(p0.clone(), p1),
            &opts,
        )
        .unwrap();
        paths += res.len();
        steps += res.iter().map(|r| r.steps).sum::<usize>();
        failures += res.iter().filter(|r| r.status.is_failure()).count();
        if !res
            .iter()
            .any(|r| r.status == PathStatus::Success && relative_distance(&r.x, &truth) < 1e-6)
        {
            missed += 1;
        }
    }
    let secs = t.elapsed().as_secs_f64();
    eprintln!(
        "{instances} instances, {paths} paths: {failures} failures ({:.3} %), true solution missed {missed} times, {:.1} steps/path, {:.0} µs/path wall",
        100.0 * failures as f64 / paths as f64,
        steps as f64 / paths as f64,
        1e6 * secs / paths as f64
    );
    assert!(failures as f64 <= 1e-3 * paths as f64);
    assert_eq!(missed, 0);
}

/// The start data of the three tied fguv0 classes (SM Table 6: 2313 each) solve the equations
/// their relaxation drops, to rounding: the monodromy orbit of a genuine problem–solution pair
/// stays on the component of the incidence variety where all 20 depth equations hold (the
/// Cayley–Menger relation of five points in 3-space, see solver-gen's
/// `fguv0_relaxations_keep_the_solution_of_all_equations`). So the three relaxations have the same
/// 2313 solutions, those of the full fguv0 problem, and differ only numerically
/// (docs/evaluation.md §Choice among tied relaxations).
#[test]
fn tied_fguv0_start_solutions_solve_the_dropped_equations() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../start-data");
    for file in [
        "fguv0.ron",
        "select/fguv0-d12_45,d13_35.ron",
        "select/fguv0-d12_45,d13_23.ron",
    ] {
        let data = StartData::load(&dir.join(file)).unwrap();
        let (prior, param) = (
            data.prior.parse().unwrap(),
            data.parametrization.parse().unwrap(),
        );
        let full = Formulation::full(prior, data.views, param).unwrap();
        let dropped = data
            .dropped
            .iter()
            .map(|n| full.parse_equation(n).unwrap())
            .collect();
        let only_dropped = Formulation::new(prior, data.views, param, dropped).unwrap();
        let kept = Formulation::new(prior, data.views, param, data.kept.clone()).unwrap();
        let p0 = data.start_parameters_c();
        let mut f = vec![Complex64::new(0.0, 0.0); data.dropped.len()];
        let mut g = vec![Complex64::new(0.0, 0.0); kept.nvars()];
        let (mut worst_dropped, mut worst_kept) = (0.0_f64, 0.0_f64);
        for x in data.solutions_c() {
            // The equations are quadratic in the unknowns: residuals relative to ‖x‖²_∞.
            let scale = x.iter().map(|z| z.norm()).fold(1.0, f64::max).powi(2);
            only_dropped.evaluate(&x, &p0, &mut f, None, None);
            kept.evaluate(&x, &p0, &mut g, None, None);
            let max = |v: &[Complex64]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
            worst_dropped = worst_dropped.max(max(&f) / scale);
            worst_kept = worst_kept.max(max(&g) / scale);
        }
        // Measured: 1.4e-12 (dropped) at worst, the same order as the kept equations.
        assert!(worst_dropped < 1e-10, "{file}: dropped {worst_dropped:e}");
        assert!(
            worst_dropped < 1e3 * worst_kept.max(1e-15),
            "{file}: {worst_dropped:e} vs kept {worst_kept:e}"
        );
    }
}
