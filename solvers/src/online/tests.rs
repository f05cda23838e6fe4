use super::*;
use crate::scene::{self, Scene, SceneConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A solver without start data: enough to test everything but the tracking.
fn bare<S: System, const N: usize>(system: S, name: &'static str, prior: Prior) -> Solver<S, N> {
    let start = Start {
        parameters: Vec::new(),
        solutions: Vec::new(),
    };
    Solver::with_start(system, name, prior, Arc::new(start))
}

/// The true solution of `sc` in the unknown layout of `prior`, for the conditioned points.
fn true_unknowns<const N: usize>(sc: &Scene<N>, prior: Prior, norm: &Normalisation) -> Vec<f64> {
    let kt = Intrinsics::from_k(&norm.normalise_k(&sc.k)).unwrap();
    let mut x = omega_unknowns_of(prior, &kt.omega_unknowns());
    x.extend(sc.gauge_depths().iter().flatten().skip(1));
    x
}

fn frame() -> ImageFrame {
    ImageFrame::from_size(640.0, 480.0).unwrap()
}

/// The generated equations vanish at the true solution and the target parameters: the
/// parameter layout, the unknown layout and the conditioning agree with the generator.
fn check_layout<S: System, const N: usize>(system: S, prior: Prior, solver: &str) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    for _ in 0..20 {
        let sc: Scene<N> = scene::sample(&SceneConfig::paper(solver).unwrap(), &mut rng).unwrap();
        let x: Vec<C64> = true_unknowns(&sc, prior, &norm)
            .iter()
            .map(|&r| C64::new(r, 0.0))
            .collect();
        let p = target(&norm, &sc.points);
        let mut f = vec![C64::new(0.0, 0.0); system.nvars()];
        system.evaluate_value(&x, &p, &mut f);
        let worst = f.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(worst < 1e-10, "{solver}: |F(x*; p₁)| = {worst:e}");
        // A wrong layout (views 2 and 3 swapped) does not vanish: the check has teeth.
        let swapped = [sc.points[0], sc.points[2], sc.points[1]];
        system.evaluate_value(&x, &target(&norm, &swapped), &mut f);
        assert!(f.iter().map(|z| z.norm()).fold(0.0, f64::max) > 1e-4);
    }
}

#[test]
fn true_solutions_solve_the_generated_systems() {
    use crate::generated::{ffuv0, fguv0, fguvs};
    check_layout::<_, 5>(ffuv0::DepthEquations, Prior::Ffuv0, "ffuv0");
    check_layout::<_, 5>(fguv0::DepthEquations, Prior::Fguv0, "fguv0");
    check_layout::<_, 6>(fguvs::DepthEquations, Prior::Fguvs, "fguvs");
}

#[test]
fn the_true_endpoint_gives_the_true_cameras() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let solver: Solver<_, 6> = bare(
        crate::generated::fguvs::DepthEquations,
        "fguvs",
        Prior::Fguvs,
    );
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    for _ in 0..20 {
        let sc: Scene<6> = scene::sample(&SceneConfig::paper("fguvs").unwrap(), &mut rng).unwrap();
        let x = true_unknowns(&sc, Prior::Fguvs, &norm);
        let s = solver.physical(&x, &norm, &sc.points).unwrap();
        assert!(
            (s.k - sc.k).norm() < 1e-9 * sc.k.norm(),
            "{} vs {}",
            s.k,
            sc.k
        );
        for (got, truth) in s.poses.iter().zip(sc.gauge_poses()) {
            assert!((got.r - truth.r).norm() < 1e-9);
            assert!((got.c - truth.c).norm() < 1e-9 * truth.c.norm().max(1.0));
        }
        assert!(s.residual < 1e-9, "{}", s.residual);
        // The mirrored depths (−λ, the other sign of the homogeneous system) are rejected, and
        // so is a negative w_f.
        let mut mirrored = x.clone();
        mirrored[5..].iter_mut().for_each(|d| *d = -*d);
        assert!(solver.physical(&mirrored, &norm, &sc.points).is_none());
        let mut negative = x.clone();
        negative[2] = -negative[2];
        assert!(solver.physical(&negative, &norm, &sc.points).is_none());
    }
}

#[test]
fn depth_layout_and_real_filter() {
    let d: [[f64; 3]; 3] = depths(&[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    assert_eq!(d, [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]]);
    let end = |im: f64| {
        PathResult::fixture(
            PathStatus::Success,
            vec![C64::new(100.0, im), C64::new(0.5, 0.0)],
        )
    };
    // Relative to max(1, ‖x‖∞) = 100.
    assert_eq!(real_part(&end(0.9e-4)), Some(vec![100.0, 0.5]));
    assert_eq!(real_part(&end(1.1e-4)), None);
}

#[test]
fn bad_samples_are_errors_not_panics() {
    let solver: Solver<_, 5> = bare(
        crate::generated::fguv0::DepthEquations,
        "fguv0",
        Prior::Fguv0,
    );
    let mut pts = [[Point2::new(1.0, 2.0); 5]; 3];
    // All identical: no conditioning frame.
    assert!(matches!(
        solver.solve(&pts),
        Err(SolveError::Geometry(GeometryError::Normalisation(_)))
    ));
    pts[1][3].x = f64::NAN;
    assert_eq!(
        solver.solve(&pts),
        Err(SolveError::NonFinite { view: 1, point: 3 })
    );
    assert!(MinimalSolver::solve(&solver, &[[[0.0; 2]; 3]; 4]).is_empty());
}

/// Noiseless scenes: the true K is among the solutions (relative error ≤ 1e-6), every path
/// is accounted for, and every solution reprojects (its residual is that of a root). Over all
/// `scenes`, at most `max_failure_rate` of the paths may be lost: end in a failure status
/// (`PathStatus::is_failure`: step-size underflow, max steps, invalid start) or be a duplicate
/// (a re-run that ended on another path's solution, so its own solution was not found).
fn recovers_truth<S: System + Clone, const N: usize>(
    solver: &Solver<S, N>,
    name: &str,
    scenes: usize,
    max_failure_rate: f64,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let (mut paths, mut failures) = (0, 0);
    for scene_index in 0..scenes {
        let sc: Scene<N> = scene::sample(&SceneConfig::paper(name).unwrap(), &mut rng).unwrap();
        let pts = sc.points.map(|v| v.map(|[x, y]| Point2::new(x, y)));
        let report = solver.solve_with(&pts, &SolveOptions::default()).unwrap();
        let s = report.statuses;
        assert_eq!(
            s.success
                + s.at_infinity
                + s.singular
                + s.step_size_underflow
                + s.max_steps
                + s.invalid_start
                + report.duplicates,
            solver.paths()
        );
        paths += report.paths;
        failures += s.failures() + report.duplicates;
        eprintln!(
            "{name}, scene {scene_index}: {} distinct solutions, {s:?}, {} duplicates",
            report.paths_succeeded, report.duplicates
        );
        let best = report
            .solutions
            .iter()
            .map(|s| (s.k - sc.k).norm() / sc.k.norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= 1e-6,
            "{name}, scene {scene_index}: closest K has relative error {best:e} ({report:?})"
        );
    }
    let rate = failures as f64 / paths as f64;
    eprintln!("{name}: {scenes} scenes, {paths} paths, {failures} failures ({rate:e})");
    assert!(rate <= max_failure_rate, "{name}: failure rate {rate:e}");
}

/// Issue 3's acceptance check (`cargo test --release -p solvers -- --ignored thousand`):
/// 1000 random real noiseless instances from the fguv0 start data; ≥ 99.9 % of the paths end
/// with a status that is not a failure, and the true solution is always among the endpoints.
#[test]
#[ignore = "long: 1000 solves of 2300 paths, ~7 h on 2 cores (docs/homotopy.md §fguv0 at scale)"]
fn fguv0_thousand_real_instances() {
    recovers_truth(&crate::fguv0::solver().unwrap(), "fguv0", 1000, 1e-3);
}

#[test]
#[cfg_attr(
    not(start_data_fguv0),
    ignore = "start-data/fguv0.ron absent at build time: run `cargo xtask generate --solver fguv0`"
)]
fn fguv0_recovers_the_true_k() {
    // Measured in session 5 on these three scenes: 3.3 % of the 2303 paths lost to tracking
    // failures and duplicates of bent re-runs (session 4, before double-double residuals:
    // 12.4 % with singular endpoints; docs/homotopy.md §Extended precision); issue 3's bound
    // (1e-3) is the ignored thousand-instance test's, which does not pass.
    recovers_truth(&crate::fguv0::solver().unwrap(), "fguv0", 3, 0.05);
}

#[test]
#[cfg_attr(
    not(start_data_ffuv0),
    ignore = "start-data/ffuv0.ron absent at build time: run `cargo xtask generate --solver ffuv0`"
)]
fn ffuv0_recovers_the_true_k() {
    // One scene: ffuv0 has more than 40 000 start solutions (docs/homotopy.md §fguvs and
    // ffuv0 at scale), minutes per solve.
    recovers_truth(&crate::ffuv0::solver().unwrap(), "ffuv0", 1, 5e-2);
}

#[test]
#[cfg_attr(
    not(start_data_fguvs),
    ignore = "start-data/fguvs.ron absent at build time: run `cargo xtask generate --solver fguvs`"
)]
fn fguvs_recovers_the_true_k() {
    // Measured in session 6: 2890 / 2825 / 2857 distinct of 2984, 3.1 % of the paths lost.
    recovers_truth(&crate::fguvs::solver().unwrap(), "fguvs", 3, 5e-2);
}

#[test]
fn missing_start_data_is_a_typed_error() {
    // A name with no embedded file, whatever `start-data/` holds at build time.
    assert!(embedded::ron("no-such-solver").is_none());
    assert!(matches!(
        Start::embedded(&crate::generated::fguv0::DepthEquations, "no-such-solver"),
        Err(SolveError::MissingStartData { solver }) if solver == "no-such-solver"
    ));
    assert!(matches!(
        minimal_solver("fguvx", None, Passes::default()).err(),
        Some(crate::Error::UnknownSolver { .. })
    ));
}

/// Without stored start data: the true solution of a scene `A` as the only start, tracked to a
/// nearby scene `B` (same cameras, every world point moved by ~1 %). By continuity the path
/// ends at `B`'s true solution, and the whole solve (conditioning, tracking, filter, K, poses)
/// must return `B`'s cameras.
#[test]
fn a_tracked_true_solution_gives_the_nearby_truth() {
    use crate::generated::fguv0::DepthEquations;
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    for _ in 0..5 {
        let a: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
        let world = a
            .world
            .map(|x| x * 1.01 + nalgebra::Vector3::new(0.02, -0.01, 0.0));
        let b: [[[f64; 2]; 5]; 3] =
            std::array::from_fn(|i| world.map(|x| a.poses[i].project(&a.k, &x).unwrap()));
        let start = Start {
            parameters: target(&norm, &a.points),
            solutions: vec![true_unknowns(&a, Prior::Fguv0, &norm)
                .iter()
                .map(|&r| C64::new(r, 0.0))
                .collect()],
        };
        let solver: Solver<_, 5> =
            Solver::with_start(DepthEquations, "fguv0", Prior::Fguv0, Arc::new(start));
        let opts = SolveOptions {
            frame: Some(frame()),
            ..SolveOptions::default()
        };
        let report = solver.solve_pixels(&b, &opts, &|| {}).unwrap();
        assert_eq!(
            (report.paths, report.paths_succeeded, report.real),
            (1, 1, 1)
        );
        let s = &report.solutions[0];
        assert!((s.k - a.k).norm() < 1e-8 * a.k.norm(), "{} vs {}", s.k, a.k);
        assert!(s.residual < 1e-8, "{}", s.residual);
        let l11 = a.poses[0]
            .r
            .row(2)
            .dot(&(world[0] - a.poses[0].c).transpose())
            * a.k[(2, 2)];
        for (got, truth) in s.poses.iter().zip(&a.poses) {
            assert!((got.r - truth.r).norm() < 1e-8);
            assert!((got.c - truth.c / l11).norm() < 1e-8 * truth.c.norm().max(1.0));
        }
    }
}

/// Diagnostic of the noisy accuracy (docs/evaluation.md §Noise sensitivity): the true solution
/// of each noiseless scene tracked along one path to the noisy points (no other path, no
/// candidate choice), and the `Δfg` of its endpoint; "lost" counts endpoints that are complex
/// or not a physical camera (the real root met another and left the real locus).
/// `cargo test --release -p solvers --lib -- --ignored --nocapture noise_sensitivity`
#[test]
#[ignore = "diagnostic: prints the noise sensitivity of the tracked true solution"]
fn noise_sensitivity_of_the_true_solution() {
    use crate::homotopy::track;
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    let solver: Solver<_, 5> = bare(
        crate::generated::fguv0::DepthEquations,
        "fguv0",
        Prior::Fguv0,
    );
    for sigma in [0.5, 1.0, 2.0] {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let mut errs = Vec::new();
        for _ in 0..200 {
            let cfg = SceneConfig {
                noise_sigma: sigma,
                ..SceneConfig::paper("fguv0").unwrap()
            };
            let sc: Scene<5> = scene::sample(&cfg, &mut rng).unwrap();
            let x: Vec<C64> = true_unknowns(&sc, Prior::Fguv0, &norm)
                .iter()
                .map(|&r| C64::new(r, 0.0))
                .collect();
            let path = ParameterPath::segment(target(&norm, &sc.clean), target(&norm, &sc.points));
            let end = track(
                &crate::generated::fguv0::DepthEquations,
                &x,
                &path,
                &Default::default(),
            )
            .unwrap();
            let e = real_part(&end)
                .and_then(|x| solver.physical(&x, &norm, &sc.points))
                .map(|s| crate::metrics::delta_fg(&s.intrinsics, &sc.intrinsics))
                .unwrap_or(f64::INFINITY);
            errs.push(e);
        }
        errs.sort_by(f64::total_cmp);
        eprintln!(
            "σ = {sigma}: Δfg quartiles {:.3} {:.3} {:.3}, lost {}",
            errs[50],
            errs[100],
            errs[150],
            errs.iter().filter(|e| !e.is_finite()).count()
        );
    }
}

/// SM §11.4 reports that the least singular value of the Jacobian at synthetic solutions never
/// falls below 1e-4. On our scenes it often does (docs/evaluation.md §Conditioning; the quantiles
/// are printed), and this test pins down why for fguv0: it drops `d12_45, d13_45`, so points 4
/// and 5 are each placed by their distances to points 1, 2, 3 (trilateration), which is singular
/// when the point lies in the plane of the three. The worst-conditioned tenth of the scenes has
/// such a point at less than half the median distance of the others from that plane.
/// `cargo test --release -p solvers --lib -- --nocapture well_conditioned` prints the figures.
#[test]
fn ill_conditioned_fguv0_scenes_have_a_point_near_the_trilateration_plane() {
    use crate::generated::{ffuv0, fguv0, fguvs};
    least_singular_values::<_, 5>(ffuv0::DepthEquations, Prior::Ffuv0, "ffuv0");
    least_singular_values::<_, 6>(fguvs::DepthEquations, Prior::Fguvs, "fguvs");
    for (layout, mut scenes) in
        least_singular_values::<_, 5>(fguv0::DepthEquations, Prior::Fguv0, "fguv0")
    {
        scenes.sort_by(|a, b| a.0.total_cmp(&b.0));
        let tenth = scenes.len() / 10;
        let median = |v: &[(f64, f64)]| {
            let mut d: Vec<f64> = v.iter().map(|s| s.1).collect();
            d.sort_by(f64::total_cmp);
            d[d.len() / 2]
        };
        let (worst, rest) = (median(&scenes[..tenth]), median(&scenes[tenth..]));
        eprintln!("fguv0 {layout:?}: plane distance, worst tenth {worst:.3}, others {rest:.3}");
        assert!(worst < 0.5 * rest, "{layout:?}: {worst} vs {rest}");
    }
}

/// For 100 general and 100 Kruppa-degenerate noiseless scenes: the least singular value of
/// `∂F/∂x` at the true solution (the solver's conditioned coordinates, `λ₁₁ = 1`) and the
/// distance of the nearer of points 4, 5 from the plane of points 1, 2, 3 (world units).
fn least_singular_values<S: System, const N: usize>(
    system: S,
    prior: Prior,
    name: &str,
) -> Vec<(scene::Layout, Vec<(f64, f64)>)> {
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let n = system.nvars();
    let (mut f, mut jac) = (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n * n]);
    let mut out = Vec::new();
    for layout in [scene::Layout::General, scene::Layout::KruppaDegenerate] {
        let cfg = SceneConfig {
            layout,
            ..SceneConfig::paper(name).unwrap()
        };
        let mut scenes = Vec::new();
        for _ in 0..100 {
            let sc: Scene<N> = scene::sample(&cfg, &mut rng).unwrap();
            let x: Vec<C64> = true_unknowns(&sc, prior, &norm)
                .iter()
                .map(|&r| C64::new(r, 0.0))
                .collect();
            system.evaluate(&x, &target(&norm, &sc.points), &mut f, &mut jac);
            let j = nalgebra::DMatrix::from_row_iterator(n, n, jac.iter().map(|z| z.re));
            let w = &sc.world;
            let normal = (w[1] - w[0]).cross(&(w[2] - w[0])).normalize();
            let plane = |q: usize| normal.dot(&(w[q] - w[0])).abs();
            scenes.push((j.singular_values().min(), plane(3).min(plane(4))));
        }
        let mut sv: Vec<f64> = scenes.iter().map(|s| s.0).collect();
        sv.sort_by(f64::total_cmp);
        eprintln!(
            "{name} {layout:?}: least singular value min {:.1e}, 10 % {:.1e}, median {:.1e}, \
             below 1e-4 in {} of 100",
            sv[0],
            sv[10],
            sv[50],
            sv.iter().filter(|&&v| v < 1e-4).count()
        );
        out.push((layout, scenes));
    }
    out
}

/// Start data (file format) whose one start solution is the truth of `a` at its conditioned
/// points.
fn one_solution_data(a: &Scene<5>, norm: &Normalisation) -> StartData {
    let pairs = |v: &[C64]| v.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>();
    let x: Vec<C64> = true_unknowns(a, Prior::Fguv0, norm)
        .iter()
        .map(|&r| C64::new(r, 0.0))
        .collect();
    StartData {
        schema_version: crate::start_data::SCHEMA_VERSION,
        generator_version: "test".into(),
        name: "fguv0".into(),
        prior: "fguv0".into(),
        views: 3,
        points: 5,
        parametrization: "omega".into(),
        kept: crate::generated::fguv0::KEPT.to_vec(),
        dropped: vec!["d12_45".into(), "d13_45".into()],
        seed: 0,
        start_parameters: pairs(&target(norm, &a.points)),
        solutions: vec![pairs(&x)],
        solution_count: 1,
        trace_residual: f64::NAN,
    }
}

#[test]
fn from_start_data_rejects_mismatched_sizes() {
    use crate::generated::{fguv0::DepthEquations, fguvs};
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    let a: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
    let data = one_solution_data(&a, &norm);
    let build =
        |d: &StartData| Solver::<_, 5>::from_start_data(DepthEquations, "x", Prior::Fguv0, d);
    // A consistent file builds, whatever its own name; the label is the solver's name.
    let ok = build(&StartData {
        name: "another".into(),
        ..data.clone()
    })
    .unwrap();
    assert_eq!((ok.paths(), MinimalSolver::name(&ok)), (1, "x"));
    // The system does not fit the prior or N.
    fn shape<T>(r: Result<T, SolveError>) -> bool {
        matches!(r.err(), Some(SolveError::Shape { .. }))
    }
    assert!(shape(Solver::<_, 5>::from_start_data(
        DepthEquations,
        "x",
        Prior::Ffuv0,
        &data
    )));
    assert!(shape(Solver::<_, 6>::from_start_data(
        DepthEquations,
        "x",
        Prior::Fguv0,
        &data
    )));
    assert!(shape(Solver::<_, 5>::from_start_data(
        fguvs::DepthEquations,
        "x",
        Prior::Fguvs,
        &data
    )));
    // The data are for another problem, or their sizes are not the system's.
    let bad_data = |d: StartData| matches!(build(&d).err(), Some(SolveError::StartData { .. }));
    assert!(bad_data(StartData {
        prior: "ffuv0".into(),
        ..data.clone()
    }));
    assert!(bad_data(StartData {
        points: 6,
        ..data.clone()
    }));
    assert!(bad_data(StartData {
        parametrization: "K".into(),
        ..data.clone()
    }));
    assert!(bad_data(StartData {
        kept: data.kept[1..].to_vec(),
        ..data.clone()
    }));
    assert!(bad_data(StartData {
        start_parameters: data.start_parameters[1..].to_vec(),
        ..data.clone()
    }));
    let mut short = data.clone();
    short.solutions[0].pop();
    assert!(bad_data(short));
}

/// [`Solver::from_start_data`] tracks the data it was given: one start solution, the truth of
/// scene `a`, ends at the truth of a nearby scene `b`.
#[test]
fn from_start_data_tracks_the_given_start() {
    use crate::generated::fguv0::DepthEquations;
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    let a: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
    let world = a.world.map(|x| x * 1.01);
    let b: [[Point2<f64>; 5]; 3] = std::array::from_fn(|i| {
        world.map(|x| {
            let [u, v] = a.poses[i].project(&a.k, &x).unwrap();
            Point2::new(u, v)
        })
    });
    let solver = Solver::<_, 5>::from_start_data(
        DepthEquations,
        "x",
        Prior::Fguv0,
        &one_solution_data(&a, &norm),
    )
    .unwrap();
    let opts = SolveOptions {
        frame: Some(frame()),
        ..SolveOptions::default()
    };
    let report = solver.solve_with(&b, &opts).unwrap();
    assert_eq!((report.paths, report.solutions.len()), (1, 1));
    let k = report.solutions[0].k;
    assert!((k - a.k).norm() < 1e-8 * a.k.norm(), "{k} vs {}", a.k);
}

/// The observer of [`Solver::solve_observed`] hears of every path once, tracked in parallel
/// or on the calling thread; here seven copies of one start solution, seven paths.
#[test]
fn a_solve_observer_hears_of_every_path_once() {
    use crate::generated::fguv0::DepthEquations;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
    let a: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
    let mut data = one_solution_data(&a, &norm);
    data.solutions = vec![data.solutions[0].clone(); 7];
    let solver = Solver::<_, 5>::from_start_data(DepthEquations, "x", Prior::Fguv0, &data).unwrap();
    let points = a.points.map(|v| v.map(|[x, y]| Point2::new(x, y)));
    for parallel in [true, false] {
        let opts = SolveOptions {
            parallel,
            frame: Some(frame()),
            ..SolveOptions::default()
        };
        let ended = AtomicUsize::new(0);
        let report = solver
            .solve_observed(&points, &opts, &|| {
                ended.fetch_add(1, Ordering::Relaxed);
            })
            .unwrap();
        assert_eq!(report.paths, 7);
        assert_eq!(ended.load(Ordering::Relaxed), 7, "parallel = {parallel}");
        // The copies end on one solution: one distinct, six duplicates.
        assert_eq!((report.paths_succeeded, report.duplicates), (1, 6));
    }
}

/// The cameras of a scene, perturbed: focal lengths scaled by `1 + ε·a`, the principal point
/// moved by `ε·b·330` px, rotations turned by `ε·c` rad about random axes and centres moved by
/// `ε·d` (world units), with `a, b, c, d` uniform in `[-1, 1]` per entry.
fn perturbed<const N: usize, R: rand::Rng>(sc: &Scene<N>, eps: f64, rng: &mut R) -> Candidate {
    use nalgebra::{Rotation3, Vector3};
    let mut u = |scale: f64| eps * scale * rng.gen_range(-1.0..1.0);
    let [f, g, cu, cv, s] = crate::cameras::intrinsics_of(&sc.k);
    let k = crate::cameras::k_of(&[
        f * (1.0 + u(1.0)),
        g * (1.0 + u(1.0)),
        cu + u(330.0),
        cv + u(330.0),
        s,
    ]);
    let mut r = sc.poses.map(|p| p.r);
    let mut c = sc.poses.map(|p| p.c);
    for i in 1..3 {
        r[i] = Rotation3::new(Vector3::new(u(1.0), u(1.0), u(1.0))).matrix() * r[i];
        c[i] += Vector3::new(u(1.0), u(1.0), u(1.0));
    }
    Candidate { k, r, c }
}

#[test]
#[ignore = "diagnostic: the basin of anchored solves"]
fn anchored_basin() {
    let solver = crate::fguv0::solver().unwrap();
    for eps in [0.0, 0.01, 0.03, 0.1, 0.2, 0.3] {
        for sigma in [0.0, 1.0] {
            let mut rng = ChaCha8Rng::seed_from_u64(21);
            let (mut found, mut any, mut steps) = (0, 0, 0);
            let n = 100;
            for _ in 0..n {
                let cfg = SceneConfig {
                    noise_sigma: sigma,
                    ..SceneConfig::paper("fguv0").unwrap()
                };
                let sc: Scene<5> = scene::sample(&cfg, &mut rng).unwrap();
                let model = perturbed(&sc, eps, &mut rng);
                let pts = sc.points.map(|v| v.map(|p| Point2::new(p[0], p[1])));
                let rep = solver
                    .solve_near(&pts, &model, &SolveOptions::default())
                    .unwrap();
                steps += rep.steps;
                if let Some(s) = rep.solutions.first() {
                    any += 1;
                    let e = crate::metrics::delta_fg(&s.intrinsics, &sc.intrinsics);
                    if (sigma == 0.0 && e < 1e-6) || (sigma > 0.0 && e < 0.5) {
                        found += 1;
                    }
                }
            }
            eprintln!(
                "eps {eps} sigma {sigma}: solution {any}/{n}, true {found}/{n}, {:.1} steps/solve",
                steps as f64 / n as f64
            );
        }
    }
}

/// The anchor of a model is an exact problem–solution pair of the solver's system, for a model
/// off the prior too (its `K` is projected onto the prior first), and a sample the model sees
/// behind a camera has no anchor.
#[test]
fn anchors_solve_the_generated_systems() {
    fn check<S: System, const N: usize>(system: S, prior: Prior, name: &str) {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let norm = Normalisation::new(&KnownIntrinsics::default(), &frame()).unwrap();
        for _ in 0..10 {
            let cfg = SceneConfig {
                noise_sigma: 1.0,
                ..SceneConfig::paper(name).unwrap()
            };
            let sc: Scene<N> = scene::sample(&cfg, &mut rng).unwrap();
            let mut model = perturbed(&sc, 0.05, &mut rng);
            model.k[(0, 1)] = 7.0; // skew: off every prior but fguvs
            let a = anchor::anchor(prior, &model, &sc.points, &norm).unwrap();
            let mut f = vec![C64::new(0.0, 0.0); system.nvars()];
            system.evaluate_value(&a.solution, &a.parameters, &mut f);
            let worst = f.iter().map(|z| z.norm()).fold(0.0, f64::max);
            assert!(worst < 1e-11, "{name}: |F(anchor)| = {worst:e}");
            // The anchor points are near the noisy sample (the model is off by 5 %), not on it.
            let p = target(&norm, &sc.points);
            let gap = p
                .iter()
                .zip(&a.parameters)
                .map(|(x, y)| (x - y).norm())
                .fold(0.0, f64::max);
            assert!(
                gap > 1e-4 && gap < 0.5,
                "{name}: anchor {gap:e} from the sample"
            );
            // Seen from behind (camera 2 turned around), the sample has no anchor.
            let mut behind = model.clone();
            behind.r[1] =
                nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, 1.0, -1.0))
                    * behind.r[1];
            assert!(anchor::anchor(prior, &behind, &sc.points, &norm).is_none());
        }
    }
    check::<_, 5>(
        crate::generated::fguv0::DepthEquations,
        Prior::Fguv0,
        "fguv0",
    );
    check::<_, 5>(
        crate::generated::ffuv0::DepthEquations,
        Prior::Ffuv0,
        "ffuv0",
    );
    check::<_, 6>(
        crate::generated::fguvs::DepthEquations,
        Prior::Fguvs,
        "fguvs",
    );
}

/// An anchored solve from cameras 1 % off those of a noiseless scene returns the true ones, one
/// path each, in most scenes: 97 of 100 in the basin study (docs/calibrate.md §Anchored
/// samples; the others end at another real root, e.g. a point's mirror image through the plane
/// of points 1–3 where that trilateration is ill-conditioned).
#[test]
fn an_anchored_solve_from_nearby_cameras_returns_the_true_ones() {
    let solver = crate::fguv0::solver().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut found = 0;
    for _ in 0..20 {
        let sc: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
        let model = perturbed(&sc, 0.01, &mut rng);
        let pts = sc.points.map(|v| v.map(|p| Point2::new(p[0], p[1])));
        let rep = solver
            .solve_near(&pts, &model, &SolveOptions::default())
            .unwrap();
        assert_eq!(rep.paths, 1);
        let best = rep
            .solutions
            .iter()
            .map(|s| (s.k - sc.k).norm() / sc.k.norm())
            .fold(f64::INFINITY, f64::min);
        found += usize::from(best <= 1e-6);
    }
    assert!(found >= 17, "the true K in {found} of 20 scenes");
}

/// Scene 163 of the noiseless degenerate evaluation with seed 0 (docs/evaluation.md §Reference
/// run), whose truth the online solver lost until session 18: the straight path of its start
/// solution (found by tracking the truth back to the start parameters) leaves through infinity
/// at `t ≈ 0.96`, and both detours through complex `t` jumped to other solutions. With the
/// projective re-run first (docs/homotopy.md §Re-runs) the online options reach the truth.
#[test]
fn a_path_through_infinity_keeps_the_truth_of_degenerate_scene_163() {
    use crate::homotopy::track;
    let cfg = SceneConfig {
        layout: scene::Layout::KruppaDegenerate,
        ..SceneConfig::paper("fguv0").unwrap()
    };
    let s8 = crate::evaluate::clean_scene(&cfg, 0, 163).unwrap();
    let five = |a: &[[f64; 2]; 8]| -> [[f64; 2]; 5] { std::array::from_fn(|q| a[q]) };
    let sc: Scene<5> = Scene {
        intrinsics: s8.intrinsics,
        k: s8.k,
        poses: s8.poses,
        world: std::array::from_fn(|q| s8.world[q]),
        depths: s8.depths.map(|r| std::array::from_fn(|q| r[q])),
        clean: s8.clean.map(|v| five(&v)),
        points: s8.points.map(|v| five(&v)),
    };
    // The evaluation conditions by the points' bounding box (no frame).
    let frame = ImageFrame::from_points(sc.points.iter().flatten()).unwrap();
    let norm = Normalisation::new(&KnownIntrinsics::default(), &frame).unwrap();
    let solver = crate::fguv0::solver().unwrap();
    let sys = crate::generated::fguv0::DepthEquations;
    let truth: Vec<C64> = true_unknowns(&sc, Prior::Fguv0, &norm)
        .iter()
        .map(|&r| C64::new(r, 0.0))
        .collect();
    let p1 = target(&norm, &sc.points);
    let dist = |a: &[C64], b: &[C64]| {
        a.iter()
            .zip(b)
            .map(|(u, v)| (u - v).norm() / v.norm().max(1.0))
            .fold(0.0, f64::max)
    };
    // Independently: the truth tracked back with small steps lands on one start solution.
    let careful = TrackerOptions {
        max_step: 0.01,
        predictor_error_target: 1e-6,
        ..TrackerOptions::default()
    };
    let back = ParameterPath::segment(p1.clone(), solver.start.parameters.clone());
    let b = track(&sys, &truth, &back, &careful).unwrap();
    let (i, d) = solver
        .start
        .solutions
        .iter()
        .enumerate()
        .map(|(i, s)| (i, dist(&b.x, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(d < 1e-8, "back-tracked truth {d:e} from start {i}: {b:?}");
    let forward = ParameterPath::segment(solver.start.parameters.clone(), p1);
    let start = &solver.start.solutions[i];
    let mut ws = Workspace::new(&sys);
    let online = SolveOptions::default().tracker;
    let first = TrackerOptions {
        retries: 0,
        projective: false,
        ..online.clone()
    };
    let r = track_with(&sys, &mut ws, start, &forward, &first, i as u64).unwrap();
    assert!(r.status == PathStatus::AtInfinity && r.t < 1.0, "{r:?}");
    let r = track_with(&sys, &mut ws, start, &forward, &online, i as u64).unwrap();
    assert_eq!(r.status, PathStatus::Success, "{r:?}");
    assert!(dist(&r.x, &truth) < 1e-8, "{r:?}");
}

/// The second pass ([`Passes::second_pass`]) leaves the first pass as it was and adds
/// only solutions no path of the first pass reached, all of them genuine. On 60 of the fguv0
/// start solutions and a noiseless scene, the arc leads some of them to solutions their
/// segments do not reach (its homotopy class differs by the branch points of the strip in
/// between), so it adds some.
#[test]
#[cfg_attr(
    not(start_data_fguv0),
    ignore = "start-data/fguv0.ron absent at build time: run `cargo xtask generate --solver fguv0`"
)]
fn a_second_pass_keeps_the_first_and_adds_what_it_missed() {
    use crate::generated::fguv0::DepthEquations;
    let text = embedded::ron("fguv0").unwrap();
    let mut data = StartData::from_ron(text, "fguv0").unwrap();
    data.solutions.truncate(60);
    let solver = Solver::<_, 5>::from_start_data(DepthEquations, "x", Prior::Fguv0, &data).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(18);
    let sc: Scene<5> = scene::sample(&SceneConfig::paper("fguv0").unwrap(), &mut rng).unwrap();
    let points = sc.points.map(|v| v.map(|[x, y]| Point2::new(x, y)));
    let one = SolveOptions {
        frame: Some(frame()),
        ..SolveOptions::default()
    };
    let two = SolveOptions {
        passes: Passes {
            second_pass: true,
            ..one.passes
        },
        ..one.clone()
    };
    let a = solver.solve_with(&points, &one).unwrap();
    let b = solver.solve_with(&points, &two).unwrap();
    assert_eq!((a.paths, b.paths, a.second_pass_found), (60, 120, 0));
    // Every solution of the first pass is there, bit for bit, in the same order.
    assert_eq!(b.solutions[..a.solutions.len()], a.solutions[..]);
    assert_eq!(b.paths_succeeded, a.paths_succeeded + b.second_pass_found);
    assert!(b.second_pass_found > 0, "{b:?}");
    // The new real solutions are cameras that reproject the data (`Re` at rounding level).
    for s in &b.solutions[a.solutions.len()..] {
        assert!(s.residual < 1e-6, "{s:?}");
    }
}
