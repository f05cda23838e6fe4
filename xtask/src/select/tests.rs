use super::*;
use solvers::evaluate::Metrics;

fn fguv0() -> Problem {
    problem("fguv0", 3, Parametrization::Omega).unwrap()
}

/// The kept equations of the SM's fguv0 relaxation (drop d12_45, d13_45: indices 9, 19).
fn sm_kept() -> Vec<usize> {
    (0..20).filter(|&e| e != 9 && e != 19).collect()
}

/// A fresh empty directory under the system temporary directory.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("autocal-select-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Start data of the relaxation keeping `kept` with `solutions` made-up start solutions
/// (sizes right, values irrelevant to the lookup).
fn fake_start(problem: &Problem, kept: &[usize], solutions: usize) -> StartData {
    let form = problem.formulation(kept).unwrap();
    StartData {
        schema_version: solvers::start_data::SCHEMA_VERSION,
        generator_version: "test".into(),
        name: problem.label(kept).unwrap(),
        prior: problem.prior.to_string(),
        views: problem.views,
        points: problem.points,
        parametrization: problem.param.to_string(),
        kept: kept.to_vec(),
        dropped: form.dropped_names(),
        seed: 0,
        start_parameters: vec![(0.5, -0.25); form.nparams()],
        solutions: vec![vec![(1.0, 0.5); form.nvars()]; solutions],
        solution_count: solutions,
        trace_residual: f64::NAN,
    }
}

fn row(solver: &str, scene: usize, re: Option<f64>, delta_fg: f64) -> Row {
    Row {
        solver: solver.into(),
        layout: Layout::General,
        sigma: 1.0,
        scene,
        failed: !(re.is_some() && delta_fg <= evaluate::FAILURE_DELTA_FG),
        metrics: re.map(|re| Metrics {
            delta_fg,
            delta_uv: 0.0,
            delta_s: 0.0,
            re,
            re_gt: re,
            eps_r: 0.0,
            eps_c: 0.0,
        }),
        candidates: usize::from(re.is_some()),
        closest_k: None,
        seconds: 0.0,
    }
}

#[test]
fn the_least_mean_wins_nan_never_and_ties_go_to_the_first() {
    assert_eq!(choose(&[0.52, 0.51, 0.515]), Some(1));
    // Equal means: the first in class order.
    assert_eq!(choose(&[0.6, 0.5, 0.5]), Some(1));
    // A class without any candidate (NaN mean) or an infinite mean never wins…
    assert_eq!(choose(&[f64::NAN, 0.9, f64::INFINITY]), Some(1));
    assert_eq!(choose(&[0.9, f64::NAN]), Some(0));
    // … and when no class has a finite mean there is nothing to choose.
    assert_eq!(choose(&[f64::NAN, f64::NAN]), None);
    assert_eq!(choose(&[]), None);
}

#[test]
fn equal_means_go_to_the_class_with_fewer_failures() {
    // Session 4's reference run: three means equal to 2.2e-13, failures 6, 7, 7.
    let means = [4.508947151953723, 4.508947151953948, 4.508947151954723];
    assert_eq!(choose_with_failures(&means, &[7, 6, 7]), Some(1));
    assert_eq!(choose_with_failures(&means, &[6, 7, 7]), Some(0));
    // A real difference in the means wins over failures.
    assert_eq!(choose_with_failures(&[4.6, 4.5], &[0, 9]), Some(1));
    // Failures never make a NaN mean win.
    assert_eq!(choose_with_failures(&[f64::NAN, 1.0], &[0, 5]), Some(1));
    assert_eq!(choose_with_failures(&[f64::NAN], &[0]), None);
}

#[test]
fn relative_differences_are_to_the_best_mean() {
    let means = [0.505, 0.5, f64::NAN, 0.502];
    let d = relative_differences(&means, 0.5);
    assert!((d[0] - 0.01).abs() < 1e-12 && d[1] == 0.0 && d[2].is_nan());
    assert!((d[3] - 0.004).abs() < 1e-12);
    assert!((max_relative_difference(&d) - 0.01).abs() < 1e-12);
    // A best mean of exactly 0: equal means differ by 0, others by ∞.
    assert_eq!(relative_differences(&[0.0, 0.1], 0.0), [0.0, f64::INFINITY]);
    assert!(max_relative_difference(&[f64::NAN]).is_nan());
    assert_eq!(max_relative_difference(&[0.0]), 0.0);
}

#[test]
fn statistics_cover_the_chosen_candidates_of_one_solver() {
    let rows = [
        row("a", 0, Some(1.0), 0.1),
        row("a", 1, Some(3.0), 0.3),
        row("a", 2, None, 0.0),
        row("a", 3, Some(8.0), 0.9),
        row("b", 0, Some(100.0), 0.0),
    ];
    let a = statistics(&rows, "a", &[0, 3]);
    // Scene 2 has no candidate: out of the means and medians, in the failures; scene 3's
    // candidate is a failure (Δfg > 0.5) but is what the user got, so its Re counts.
    assert_eq!((a.mean_re, a.median_re, a.median_delta_fg), (4.0, 3.0, 0.3));
    assert_eq!(a.common_mean_re, 4.5);
    assert_eq!((a.failures, a.scenes), (2, 4));
    let c = statistics(&rows, "c", &[0]);
    assert!(c.mean_re.is_nan() && c.median_re.is_nan());
    assert_eq!((c.failures, c.scenes), (0, 0));
}

/// The reference run's trap: `b` loses its candidate on the hard scene 1 and so has the lower
/// mean of its own scenes, but on the scenes both solved `a` is better.
#[test]
fn the_choice_compares_means_on_common_scenes() {
    let rows = [
        row("a", 0, Some(1.0), 0.1),
        row("a", 1, Some(9.0), 0.1),
        row("a", 2, Some(2.0), 0.1),
        row("b", 0, Some(1.5), 0.1),
        row("b", 1, None, 0.0),
        row("b", 2, Some(2.0), 0.1),
    ];
    let labels = ["a".to_string(), "b".to_string()];
    let common = common_scenes(&rows, &labels);
    assert_eq!(common, [0, 2]);
    let (a, b) = (
        statistics(&rows, "a", &common),
        statistics(&rows, "b", &common),
    );
    assert!(b.mean_re < a.mean_re);
    assert_eq!(choose(&[a.common_mean_re, b.common_mean_re]), Some(0));
    assert!(common_scenes(&rows, &["a".to_string(), "c".to_string()]).is_empty());
}

#[test]
fn ties_are_the_minimal_counts() {
    assert_eq!(tied(&[2313, 2313, 2313]), Some((2313, vec![0, 1, 2])));
    assert_eq!(tied(&[9686, 33606, 9686]), Some((9686, vec![0, 2])));
    assert_eq!(tied(&[5, 4]), Some((4, vec![1])));
    assert_eq!(tied(&[]), None);
}

#[test]
fn fguv0_classes_tie_at_2313_by_sm_table_6_unless_a_certified_count_says_otherwise() {
    let p = fguv0();
    assert_eq!(p.classes.len(), 3);
    assert!(p.classes.iter().any(|c| c.representative_kept == sm_kept()));
    // SM Table 6 (solver-gen/data/tables/table6_omega_class_counts.csv): 2313 2313 2313.
    let published = published_count(&p).unwrap();
    assert_eq!(published, Some(2313));
    let results = tmp("results");
    let count = |c: &Class| count_of(&p, c, &results, published, None).unwrap().unwrap();
    let counts: Vec<u64> = p.classes.iter().map(|c| count(c).0).collect();
    assert_eq!(tied(&counts), Some((2313, vec![0, 1, 2])));
    assert!(p
        .classes
        .iter()
        .all(|c| count(c).1 == CountSource::Published));
    // A result file of class 1 (the format of `cargo xtask tables --counts`): an uncertified
    // count does not override the published one, a certified one does, and breaks the tie.
    let class = &p.classes[1];
    let path = results.join("table1/fguv0_M3/class_00001.json");
    let write = |solutions: u64, certified: bool| {
        let r = ClassResult {
            version: counts::RESULT_VERSION,
            generator_version: "test".into(),
            table: 1,
            param: "omega".into(),
            prior: "fguv0".into(),
            views: 3,
            class: 1,
            classes_in_row: 3,
            kept: class.representative_kept.clone(),
            orbit_size: class.orbit_size,
            seed: 1,
            solutions,
            certified,
            trace_residual: certified.then_some(1e-12),
            trace_residual_wide: certified.then_some(3e-13),
            trace_coordinates: certified.then(|| vec![0]),
            paths_tracked: 0,
            stagnation_loops: Some(2),
            certify_rounds: certified.then_some(3),
            failed_paths: Some(0),
            edge_conflicts: Some(0),
            proven: None,
            wall_seconds: 0.0,
            cpu_seconds: 0.0,
        };
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, serde_json::to_string(&r).unwrap()).unwrap();
    };
    write(2400, false);
    assert_eq!(count(class), (2313, CountSource::Published));
    write(2400, true);
    assert_eq!(count(class), (2400, CountSource::Certified(path.clone())));
    let counts: Vec<u64> = p.classes.iter().map(|c| count(c).0).collect();
    assert_eq!(tied(&counts), Some((2313, vec![0, 2])));
    // Without a published count, an uncertified file is the last resort before monodromy,
    // after the start data.
    write(2400, false);
    let start = Located {
        path: PathBuf::from("s.ron"),
        data: fake_start(&p, &class.representative_kept, 7),
    };
    assert_eq!(
        count_of(&p, class, &results, None, Some(&start)).unwrap(),
        Some((7, CountSource::StartData(PathBuf::from("s.ron"))))
    );
    assert_eq!(
        count_of(&p, class, &results, None, None).unwrap(),
        Some((2400, CountSource::ResultFile(path)))
    );
    assert_eq!(
        count_of(&p, &p.classes[0], &results, None, None).unwrap(),
        None
    );
    std::fs::remove_dir_all(&results).unwrap();
}

#[test]
fn start_data_of_the_sm_class_is_start_data_fguv0_ron_others_are_in_dir() {
    let p = fguv0();
    let practical = crate::generate::root().join("start-data");
    let dir = tmp("lookup");
    let (sm, others): (Vec<&Class>, Vec<&Class>) = p
        .classes
        .iter()
        .partition(|c| c.representative_kept == sm_kept());
    let found = find_start_data(&p, sm[0], &practical, &dir)
        .unwrap()
        .unwrap();
    assert_eq!(found.path, practical.join("fguv0.ron"));
    assert_eq!(found.data.kept, sm_kept());
    // Another class: nothing until its file is in DIR, under <prior>-<dropped>.ron.
    let other = others[0];
    assert!(find_start_data(&p, other, &practical, &dir)
        .unwrap()
        .is_none());
    let path = dir_file(&p, other, &dir).unwrap();
    let dropped = p
        .formulation(&other.representative_kept)
        .unwrap()
        .dropped_names()
        .join(",");
    assert_eq!(path, dir.join(format!("fguv0-{dropped}.ron")));
    let data = fake_start(&p, &other.representative_kept, 3);
    save_start_data(&data, &path).unwrap();
    let found = find_start_data(&p, other, &practical, &dir)
        .unwrap()
        .unwrap();
    // (RON text: the made-up data's NaN trace residual is not equal to itself.)
    assert_eq!(
        (found.path, found.data.to_ron()),
        (path.clone(), data.to_ron())
    );
    // The SM class is found in start-data/ even with a DIR file for it.
    let sm_path = dir_file(&p, sm[0], &dir).unwrap();
    save_start_data(&fake_start(&p, &sm_kept(), 1), &sm_path).unwrap();
    let found = find_start_data(&p, sm[0], &practical, &dir)
        .unwrap()
        .unwrap();
    assert_eq!(found.path, practical.join("fguv0.ron"));
    // A DIR file holding another class is an error, not silently replaced.
    save_start_data(&fake_start(&p, &others[1].representative_kept, 1), &path).unwrap();
    assert!(matches!(
        find_start_data(&p, other, &practical, &dir),
        Err(SelectError::File { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_isomorphic_image_of_the_class_counts_as_the_class() {
    // ffuv0's practical relaxation (drop d12_45, d13_45, d12_35) is the τ-image of its class
    // representative (drop d12_45, d13_35, d13_45): start-data/ffuv0.ron would serve the class.
    let p = problem("ffuv0", 3, Parametrization::Omega).unwrap();
    let sm: Vec<usize> = (0..20).filter(|e| ![8, 9, 19].contains(e)).collect();
    let rep: Vec<usize> = (0..20).filter(|e| ![9, 18, 19].contains(e)).collect();
    let class = p
        .classes
        .iter()
        .find(|c| c.representative_kept == rep)
        .unwrap();
    assert!(p.holds(class, &fake_start(&p, &sm, 1)));
    let other = p
        .classes
        .iter()
        .find(|c| c.representative_kept != rep)
        .unwrap();
    assert!(!p.holds(other, &fake_start(&p, &sm, 1)));
    let dir = tmp("ffuv0");
    std::fs::write(dir.join("ffuv0.ron"), fake_start(&p, &sm, 2).to_ron()).unwrap();
    let found = find_start_data(&p, class, &dir, &dir.join("none"))
        .unwrap()
        .unwrap();
    assert_eq!((found.path, found.data.kept), (dir.join("ffuv0.ron"), sm));
    assert!(find_start_data(&p, other, &dir, &dir.join("none"))
        .unwrap()
        .is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn with_start_data_on_disk_the_tied_classes_need_no_monodromy() {
    let p = fguv0();
    let dir = tmp("tied");
    for c in p
        .classes
        .iter()
        .filter(|c| c.representative_kept != sm_kept())
    {
        let path = dir_file(&p, c, &dir).unwrap();
        save_start_data(&fake_start(&p, &c.representative_kept, 2), &path).unwrap();
    }
    let paths = Paths {
        practical: crate::generate::root().join("start-data"),
        dir: dir.clone(),
        results: dir.join("no-results"),
    };
    // A monodromy run would need ~20 min; none runs, so none can be asked for.
    let Tie { counts, tied } = tied_start_data(&p, &paths, &MonodromyOptions::default()).unwrap();
    assert!(counts.iter().all(|c| *c == (2313, CountSource::Published)));
    assert_eq!(tied.iter().map(|t| t.0).collect::<Vec<_>>(), [0, 1, 2]);
    for (i, s) in &tied {
        assert!(p.holds(&p.classes[*i], &s.data));
        let expected = if s.data.kept == sm_kept() {
            paths.practical.join("fguv0.ron")
        } else {
            dir_file(&p, &p.classes[*i], &dir).unwrap()
        };
        assert_eq!(s.path, expected);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The `‖F‖_∞` of `form` at `x`, relative to `max(1, ‖x‖²_∞)` (the equations are quadratic
/// forms in the depths), evaluated independently of the tracker.
fn relative_residual(form: &Formulation, x: &[C64], p: &[C64]) -> f64 {
    let mut f = vec![C64::new(0.0, 0.0); form.nvars()];
    form.evaluate_value(x, p, &mut f);
    let scale = x.iter().map(|z| z.norm()).fold(1.0, f64::max).powi(2);
    f.iter().map(|z| z.norm()).fold(0.0, f64::max) / scale
}

#[test]
fn the_other_fguv0_classes_get_all_2313_solutions_of_the_sm_class_without_monodromy() {
    let p = fguv0();
    let practical = crate::generate::root().join("start-data");
    let sm = p
        .classes
        .iter()
        .find(|c| c.representative_kept == sm_kept())
        .unwrap();
    let source = find_start_data(&p, sm, &practical, &tmp("none"))
        .unwrap()
        .unwrap();
    let dir = tmp("derive");
    for class in p.classes.iter().filter(|c| c.index != sm.index) {
        let derived = derive_start_data(&p, class, &source, &dir).unwrap();
        assert_eq!(derived.path, dir_file(&p, class, &dir).unwrap());
        assert!(p.holds(class, &derived.data));
        assert_eq!(
            StartData::load(&derived.path).unwrap().to_ron(),
            derived.data.to_ron()
        );
        let (d, s) = (&derived.data, &source.data);
        assert_eq!(
            (d.solution_count, d.solutions.len(), &d.start_parameters),
            (s.solution_count, s.solutions.len(), &s.start_parameters)
        );
        assert_ne!(d.kept, s.kept);
        // Each derived solution is its source solution, and solves the new relaxation.
        let form = p.formulation(&d.kept).unwrap();
        let p0 = d.start_parameters_c();
        let worst = d
            .solutions_c()
            .iter()
            .zip(s.solutions_c())
            .map(|(x, y)| {
                let moved = x
                    .iter()
                    .zip(&y)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max);
                assert!(moved < 1e-9, "a solution moved by {moved:e}");
                relative_residual(&form, x, &p0)
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "residual {worst:e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn start_data_are_derived_only_from_true_solutions_of_rows_with_consistent_data() {
    // fguv0: made-up "solutions" are not solutions of another class; nothing is written.
    let p = fguv0();
    let dir = tmp("derive-bad");
    let other = p
        .classes
        .iter()
        .find(|c| c.representative_kept != sm_kept())
        .unwrap();
    let fake = Located {
        path: dir.join("fake.ron"),
        data: fake_start(&p, &sm_kept(), 2),
    };
    let err = derive_start_data(&p, other, &fake, &dir).unwrap_err();
    assert!(
        matches!(&err, SelectError::Derive { message, .. } if message.starts_with("2 of 2 solutions")),
        "{err}"
    );
    assert!(!dir_file(&p, other, &dir).unwrap().exists());
    // ffuv0 M = 3 (k = 3, N = 5): inconsistent data, its classes have different solutions.
    let q = problem("ffuv0", 3, Parametrization::Omega).unwrap();
    let (a, b) = (&q.classes[0], &q.classes[1]);
    let src = Located {
        path: dir.join("ffuv0.ron"),
        data: fake_start(&q, &a.representative_kept, 1),
    };
    let err = derive_start_data(&q, b, &src, &dir).unwrap_err();
    assert!(err.to_string().contains("inconsistent data"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_sm_class_tracks_on_the_compiled_module_the_others_on_the_formulation() {
    let p = fguv0();
    for c in &p.classes {
        let form = p.formulation(&c.representative_kept).unwrap();
        let ev = Evaluator::of(form.clone());
        assert_eq!(
            matches!(ev, Evaluator::Compiled(_)),
            c.representative_kept == sm_kept()
        );
        // Either way the evaluator is the formulation's system.
        let (n, m) = (form.nvars(), form.nparams());
        let x: Vec<C64> = (0..n)
            .map(|i| C64::new((i as f64).sin(), (2.0 * i as f64).cos()))
            .collect();
        let q: Vec<C64> = (0..m)
            .map(|i| C64::new((3.0 * i as f64).cos(), (i as f64 + 0.5).sin()))
            .collect();
        let (mut f1, mut j1) = (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n * n]);
        let (mut f2, mut j2) = (f1.clone(), j1.clone());
        ev.evaluate(&x, &q, &mut f1, &mut j1);
        System::evaluate(&form, &x, &q, &mut f2, &mut j2);
        let close = |a: &[C64], b: &[C64]| {
            a.iter()
                .zip(b)
                .all(|(u, v)| (u - v).norm() <= 1e-12 * (1.0 + v.norm()))
        };
        assert!(close(&f1, &f2) && close(&j1, &j2));
        // Series evaluation is forwarded too (else the tracker would drop Padé for RK4).
        let series = |v: &[C64]| -> Vec<Series> {
            v.iter()
                .map(|&z| Series([z, 0.5 * z, C64::new(0.0, 0.25), C64::new(0.1, 0.0)]))
                .collect()
        };
        let (xs, qs) = (series(&x), series(&q));
        let zero = Series([C64::new(0.0, 0.0); 4]);
        let (mut s1, mut s2) = (vec![zero; n], vec![zero; n]);
        assert!(ev.evaluate_series(&xs, &qs, &mut s1));
        assert!(System::evaluate_series(&form, &xs, &qs, &mut s2));
        let flat = |v: &[Series]| v.iter().flat_map(|s| s.0).collect::<Vec<C64>>();
        assert!(close(&flat(&s1), &flat(&s2)));
    }
}

#[test]
fn a_class_solver_is_built_from_consistent_data_only() {
    let p = fguv0();
    let data = fake_start(&p, &sm_kept(), 2);
    let solver = class_solver(&p, "fguv0-d12_45,d13_45", &data).unwrap();
    assert_eq!(
        (solver.name(), solver.sample_size(), solver.prior()),
        ("fguv0-d12_45,d13_45", 5, solvers::Prior::Fguv0)
    );
    let bad = StartData {
        start_parameters: data.start_parameters[1..].to_vec(),
        ..data.clone()
    };
    assert!(matches!(
        class_solver(&p, "x", &bad),
        Err(SelectError::Solver(SolveError::StartData { .. }))
    ));
    let ffuv0 = StartData {
        prior: "ffuv0".into(),
        ..data
    };
    assert!(matches!(
        class_solver(&p, "x", &ffuv0),
        Err(SelectError::Solver(SolveError::StartData { .. }))
    ));
}

#[test]
fn requests_select_cannot_serve_are_typed_errors() {
    let err = |prior: &str, views, param| problem(prior, views, param).err().unwrap();
    let omega = Parametrization::Omega;
    assert!(matches!(
        err("fgxv0", 3, omega),
        SelectError::Input(solver_gen::Error::InvalidPrior { .. })
    ));
    assert!(matches!(
        err("fg000", 3, omega),
        SelectError::NoOnlineSolver { .. }
    ));
    assert!(matches!(
        err("fguv0", 2, omega),
        SelectError::NoMinimalClass { views: 2, .. }
    ));
    assert!(matches!(
        err("fguv0", 3, Parametrization::K),
        SelectError::Unsupported { .. }
    ));
    assert!(matches!(
        err("fguv0", 5, omega),
        SelectError::Input(solver_gen::Error::InvalidViews(5))
    ));
}

fn summary(class: usize, dropped: &str, mean_re: f64) -> ClassSummary {
    ClassSummary {
        class,
        dropped: dropped.into(),
        count: 2313,
        source: CountSource::Published,
        start_data: PathBuf::from(format!("{dropped}.ron")),
        start_solutions: 2313,
        stats: Statistics {
            mean_re,
            median_re: mean_re,
            common_mean_re: mean_re,
            median_delta_fg: 0.1,
            failures: 1,
            scenes: 20,
        },
    }
}

#[test]
fn the_json_object_names_the_choice_and_has_no_nan() {
    let means = [0.505, 0.5, f64::NAN];
    let report = Report {
        prior: "fguv0".into(),
        views: 3,
        param: Parametrization::Omega,
        scenes: 20,
        sigma: 1.0,
        seed: 0,
        counts: vec![(2313, CountSource::Published); 3],
        count: 2313,
        common_scenes: 19,
        classes: vec![
            summary(0, "d12_45,d13_45", means[0]),
            summary(1, "d12_35,d13_45", means[1]),
            summary(2, "d12_34,d13_45", means[2]),
        ],
        chosen: choose(&means).unwrap(),
        relative: relative_differences(&means, 0.5),
    };
    let j = report.json();
    assert_eq!(j["chosen"], "d12_35,d13_45");
    assert_eq!(
        (j["count"].as_u64(), j["count_certified"].as_bool()),
        (Some(2313), Some(true))
    );
    assert!((j["max_relative_difference"].as_f64().unwrap() - 0.01).abs() < 1e-12);
    let classes = j["classes"].as_array().unwrap();
    assert_eq!(classes.len(), 3);
    assert_eq!(classes[0]["dropped"], "d12_45,d13_45");
    // NaN is no JSON number: a class without candidates has nulls.
    assert!(classes[2]["mean_re"].is_null() && classes[2]["relative_difference"].is_null());
    assert!(serde_json::from_str::<serde_json::Value>(&j.to_string()).is_ok());
    let table = report.table();
    assert!(table.contains("| 1 * | d12_35,d13_45 |"), "{table}");
    assert!(table.contains("chosen: d12_35,d13_45"), "{table}");
}
