use super::plot::{box_stats, BoxStats};
use super::*;
use crate::cameras::Prior;
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

fn key(t: &Track) -> [u64; 6] {
    std::array::from_fn(|k| t[k / 2][k % 2].to_bits())
}

/// The ground-truth cameras of a scene, in its world frame.
fn truth(scene: &Scene<SCENE_POINTS>) -> Candidate {
    Candidate {
        k: scene.k,
        r: scene.poses.map(|p| p.r),
        c: scene.poses.map(|p| p.c),
    }
}

/// A stand-in for a real solver: it looks the sample up among the scenes of the run (by its
/// first track) and returns, in this order, an implausible camera (negative focal length), a
/// wrong but plausible one (`K` scaled by `1 + wrong`), and the truth with `K` scaled by
/// `1 + error`. It records every sample it sees.
struct Mock {
    name: &'static str,
    n: usize,
    prior: Prior,
    error: f64,
    wrong: f64,
    truth: HashMap<[u64; 6], Candidate>,
    seen: Mutex<Vec<Vec<Track>>>,
}

impl Mock {
    fn new(name: &'static str, n: usize, prior: Prior, opts: &Options) -> Mock {
        let mut mock = Mock {
            name,
            n,
            prior,
            error: 0.0,
            wrong: 0.3,
            truth: HashMap::new(),
            seen: Mutex::new(Vec::new()),
        };
        let cfg = config(&mock, opts).unwrap();
        for j in 0..opts.scenes {
            let clean = clean_scene(&cfg, opts.seed, j).unwrap();
            let z = unit_noise(opts.seed, j);
            for &sigma in &opts.sigmas {
                let scene = noisy(&clean, &z, sigma);
                mock.truth.insert(key(&tracks(&scene)[0]), truth(&scene));
            }
        }
        mock
    }
}

fn scaled(c: &Candidate, factor: f64) -> Candidate {
    let mut out = c.clone();
    out.k *= factor;
    out.k[(2, 2)] = 1.0;
    out
}

impl MinimalSolver for Mock {
    fn name(&self) -> &str {
        self.name
    }
    fn sample_size(&self) -> usize {
        self.n
    }
    fn prior(&self) -> Prior {
        self.prior
    }
    fn solve(&self, sample: &[Track]) -> Vec<Candidate> {
        assert_eq!(sample.len(), self.n);
        self.seen.lock().unwrap().push(sample.to_vec());
        let Some(t) = self.truth.get(&key(&sample[0])) else {
            return Vec::new();
        };
        let mut implausible = t.clone();
        implausible.k[(0, 0)] = -implausible.k[(0, 0)];
        vec![
            implausible,
            scaled(t, 1.0 + self.wrong),
            scaled(t, 1.0 + self.error),
        ]
    }
}

fn opts(scenes: usize, sigmas: &[f64], layout: Layout) -> Options {
    Options {
        scenes,
        sigmas: sigmas.to_vec(),
        layout,
        intrinsics: Intrinsics::Matched,
        seed: 11,
    }
}

/// The CSV without its `seconds` column, the only non-deterministic one.
fn without_seconds(csv: &str) -> Vec<String> {
    let seconds = CSV_HEADER.split(',').position(|c| c == "seconds").unwrap();
    csv.lines()
        .map(|l| {
            let mut fields: Vec<&str> = l.split(',').collect();
            fields.remove(seconds);
            fields.join(",")
        })
        .collect()
}

#[test]
fn exact_candidates_give_zero_error_without_noise_in_both_layouts() {
    for layout in [Layout::General, Layout::KruppaDegenerate] {
        let o = opts(20, &[0.0], layout);
        let mocks = [
            Mock::new("a", 5, Prior::Fguv0, &o),
            Mock::new("b", 6, Prior::Fguvs, &o),
            Mock::new("c", 5, Prior::Ffuv0, &o),
        ];
        let solvers: Vec<&dyn MinimalSolver> = mocks.iter().map(|m| m as _).collect();
        let rows = evaluate(&solvers, &o).unwrap();
        assert_eq!(rows.len(), 3 * 20);
        for r in &rows {
            let m = r.metrics.expect("a candidate");
            assert!(!r.failed && r.candidates == 3, "{r:?}");
            // Rounding only: K, R, C are exact and triangulation is a 4 × 4 eigenproblem.
            for v in [m.delta_fg, m.delta_uv, m.delta_s] {
                assert!(v < 1e-12, "{r:?}");
            }
            for v in [m.re, m.re_gt] {
                assert!(v < 1e-8, "{r:?}");
            }
            assert!(r.closest_k.unwrap() < 1e-15, "{r:?}");
            for v in [m.eps_r, m.eps_c] {
                assert!(v < 1e-5, "{r:?}");
            }
        }
    }
}

#[test]
fn the_candidate_of_least_reprojection_error_is_chosen() {
    let o = opts(5, &[0.0, 1.0], Layout::General);
    let cfg = SceneConfig::paper("fguvs").unwrap();
    for j in 0..o.scenes {
        let scene = noisy(
            &clean_scene(&cfg, o.seed, j).unwrap(),
            &unit_noise(o.seed, j),
            1.0,
        );
        let t = truth(&scene);
        let wrong = scaled(&t, 1.3);
        let (mt, mw) = (assess(&t, &scene).unwrap(), assess(&wrong, &scene).unwrap());
        // K scaled by 1.3 errs by exactly 0.3 in f and g (eq. (21)), and reprojects worse.
        assert!((mw.delta_fg - 0.3).abs() < 1e-12);
        assert!(mt.delta_fg < 1e-12 && mw.re > mt.re);
        // Order does not matter; an implausible camera is never chosen.
        let mut bad = t.clone();
        bad.k[(1, 1)] = -bad.k[(1, 1)];
        assert_eq!(choose(&[wrong.clone(), t.clone()], &scene), Some(mt));
        assert_eq!(choose(&[t.clone(), wrong.clone()], &scene), Some(mt));
        assert_eq!(choose(&[bad], &scene), None);
        assert_eq!(choose(&[], &scene), None);
    }
}

#[test]
fn same_seed_gives_the_same_csv_whatever_the_thread_count() {
    let o = opts(6, &[0.0, 1.0, 2.0], Layout::General);
    let mut mocks = [
        Mock::new("a", 5, Prior::Fguv0, &o),
        Mock::new("b", 6, Prior::Fguvs, &o),
    ];
    mocks[1].error = 0.01;
    let solvers: Vec<&dyn MinimalSolver> = mocks.iter().map(|m| m as _).collect();
    let first = csv(&evaluate(&solvers, &o).unwrap());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let second = csv(&pool.install(|| evaluate(&solvers, &o)).unwrap());
    assert_eq!(without_seconds(&first), without_seconds(&second));
    assert_eq!(first.lines().next(), Some(CSV_HEADER));
    assert_eq!(first.lines().count(), 1 + 2 * 3 * 6);
    // A different seed draws different scenes.
    let other = Options {
        seed: 12,
        ..o.clone()
    };
    let third = csv(&evaluate(&solvers, &other).unwrap());
    assert_ne!(without_seconds(&first), without_seconds(&third));
}

#[test]
fn every_solver_sees_the_same_scenes_and_noise() {
    let o = Options {
        intrinsics: Intrinsics::Common(SceneConfig::paper("fguvs").unwrap().intrinsics),
        ..opts(4, &[0.0, 0.5], Layout::KruppaDegenerate)
    };
    let mocks = [
        Mock::new("five", 5, Prior::Fguv0, &o),
        Mock::new("eight", 8, Prior::Fguvs, &o),
    ];
    let solvers: Vec<&dyn MinimalSolver> = mocks.iter().map(|m| m as _).collect();
    let rows = evaluate(&solvers, &o).unwrap();
    let (mut five, mut eight) = (
        mocks[0].seen.lock().unwrap().clone(),
        mocks[1].seen.lock().unwrap().clone(),
    );
    let order = |v: &Vec<Track>| key(&v[0]);
    five.sort_by_key(order);
    eight.sort_by_key(order);
    assert_eq!(five.len(), 4 * 2);
    for (a, b) in five.iter().zip(&eight) {
        assert_eq!(a[..], b[..5]);
    }
    // The noise is σ z with one z per scene: the σ = 0.5 points lie 0.5 z from the clean ones.
    let z = unit_noise(o.seed, 0);
    let cfg = config(solvers[0], &o).unwrap();
    let clean = clean_scene(&cfg, o.seed, 0).unwrap();
    let half = noisy(&clean, &z, 0.5);
    assert!((half.points[2][7][1] - clean.clean[2][7][1] - 0.5 * z[2][7][1]).abs() < 1e-12);
    assert!(rows.iter().all(|r| !r.failed));
}

#[test]
fn failures_are_counted_and_summarised() {
    let o = opts(4, &[0.0, 1.0], Layout::General);
    let mut far = Mock::new("far", 5, Prior::Fguv0, &o);
    far.error = 0.6;
    far.wrong = 0.7;
    let mut none = Mock::new("none", 5, Prior::Fguv0, &o);
    none.truth.clear();
    let good = Mock::new("good", 5, Prior::Fguv0, &o);
    let solvers: Vec<&dyn MinimalSolver> = vec![&far, &none, &good];
    let rows = evaluate(&solvers, &o).unwrap();
    for r in &rows {
        match r.solver.as_str() {
            "far" => assert!(r.failed && (r.metrics.unwrap().delta_fg - 0.6).abs() < 1e-9),
            "none" => assert!(r.failed && r.metrics.is_none() && r.candidates == 0),
            _ => assert!(!r.failed),
        }
    }
    // The closest candidate of `far` is its K scaled by 1.6 but for K₃₃: `‖0.6 K₂ₓ₃‖ / ‖K‖`.
    let k = |r: &Row| {
        clean_scene(&config(&far, &o).unwrap(), o.seed, r.scene)
            .unwrap()
            .k
    };
    for r in rows.iter().filter(|r| r.sigma == 0.0) {
        let closest = r.closest_k.unwrap();
        match r.solver.as_str() {
            "far" => {
                let top = k(r).fixed_rows::<2>(0).norm();
                let expected = 0.6 * top / k(r).norm();
                assert!((closest - expected).abs() < 1e-12, "{closest} {expected}");
            }
            "none" => assert_eq!(closest, f64::INFINITY),
            _ => assert!(closest < 1e-15, "{closest}"),
        }
    }
    let md = summary(&rows);
    assert!(md.contains("| far | 0 of 4 |"), "{md}");
    assert!(md.contains("| none | 0 of 4 | inf | 0 |"), "{md}");
    assert!(md.contains("| good | 4 of 4 |"), "{md}");
    // Rows of a file written before `closest_k` existed count as not recorded.
    let old: Vec<Row> = rows
        .iter()
        .map(|r| Row {
            closest_k: None,
            ..r.clone()
        })
        .collect();
    assert!(
        summary(&old).contains("| good | 0 of 0 | NaN | 4 |"),
        "{}",
        summary(&old)
    );
    assert!(md.contains("| far | 100.0 % | 100.0 % |"), "{md}");
    assert!(md.contains("| none | 100.0 % | 100.0 % |"), "{md}");
    assert!(md.contains("| good | 0.0 % | 0.0 % |"), "{md}");
    assert!(md.contains("| median Δfg | σ = 1 |"), "{md}");
    assert!(md.contains("| far | 6.000e-1 |"), "{md}");
    assert!(md.contains("| none | NaN |"), "{md}");
    let csv = csv(&rows);
    assert!(csv
        .lines()
        .any(|l| l.starts_with("none,general,1,3,1,,,,,,,,0,")));
}

#[test]
fn bad_options_are_errors() {
    let o = opts(2, &[0.0], Layout::General);
    let m = Mock::new("m", 5, Prior::Fguv0, &o);
    let s: Vec<&dyn MinimalSolver> = vec![&m];
    for bad in [
        Options {
            scenes: 0,
            ..o.clone()
        },
        Options {
            sigmas: vec![],
            ..o.clone()
        },
        Options {
            sigmas: vec![-1.0],
            ..o.clone()
        },
        Options {
            sigmas: vec![f64::NAN],
            ..o.clone()
        },
    ] {
        assert!(matches!(evaluate(&s, &bad), Err(Error::Options(_))));
    }
    assert!(matches!(evaluate(&[], &o), Err(Error::Options(_))));
    let big = Mock::new("big", SCENE_POINTS + 1, Prior::Fguv0, &o);
    assert!(matches!(evaluate(&[&big], &o), Err(Error::Options(_))));
}

#[test]
fn box_statistics_by_hand() {
    let v: Vec<f64> = (1..=9).map(f64::from).collect();
    let b = box_stats(&v).unwrap();
    assert_eq!(
        b,
        BoxStats {
            lower_whisker: 1.0,
            q1: 3.0,
            median: 5.0,
            q3: 7.0,
            upper_whisker: 9.0
        }
    );
    // 100 lies beyond Q3 + 1.5 IQR = 7.5 + 1.5 · 4.5 (Q1 = 3.25, Q3 = 7.75 with it).
    let mut w = v.clone();
    w.push(100.0);
    let b = box_stats(&w).unwrap();
    assert_eq!((b.q1, b.q3, b.upper_whisker), (3.25, 7.75, 9.0));
    assert_eq!(box_stats(&[]), None);
}

#[test]
fn report_writes_the_csv_and_one_box_per_solver_and_sigma() {
    let o = opts(5, &[0.0, 0.5, 1.0], Layout::General);
    let mut mocks = [
        Mock::new("a", 5, Prior::Fguv0, &o),
        Mock::new("b", 6, Prior::Fguvs, &o),
    ];
    mocks[0].error = 0.02;
    let solvers: Vec<&dyn MinimalSolver> = mocks.iter().map(|m| m as _).collect();
    let rows = evaluate(&solvers, &o).unwrap();
    let dir = std::env::temp_dir().join(format!("autocal-evaluate-test-{}", std::process::id()));
    let files = write_report(&rows, &dir).unwrap();
    assert_eq!(files.len(), 1 + Metrics::NAMES.len() + 1);
    assert_eq!(
        std::fs::read_to_string(dir.join("evaluation.csv")).unwrap(),
        csv(&rows)
    );
    for name in Metrics::NAMES {
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        let boxes = svg
            .lines()
            .filter(|l| l.contains("<rect") && l.contains("opacity=\"0.35\""))
            .count();
        assert_eq!(boxes, 2 * 3, "{name}");
        assert!(
            ["a", "b"]
                .iter()
                .all(|n| svg.lines().any(|l| l.trim() == *n)),
            "legend of {name}"
        );
    }
    let rate = std::fs::read_to_string(dir.join("failure_rate.svg")).unwrap();
    assert!(rate.contains("<polyline"));
    assert!(!dir.read_dir().unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .ends_with(".tmp")));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_csv_parses_back_to_the_same_rows() {
    let o = opts(3, &[0.0, 1.0], Layout::KruppaDegenerate);
    let mut mock = Mock::new("a", 5, Prior::Fguv0, &o);
    mock.error = 0.01;
    let mut rows = evaluate(&[&mock], &o).unwrap();
    // A scene without a candidate (empty metrics) and an undefined metric (NaN) round-trip too.
    rows[1].metrics = None;
    rows[2].metrics.as_mut().unwrap().eps_c = f64::NAN;
    rows[0].closest_k = Some(f64::INFINITY);
    let text = csv(&rows);
    assert_eq!(csv(&parse_csv(&text).unwrap()), text);
    // A file of the header before `closest_k` parses, its rows without it.
    let legacy: String = text
        .lines()
        .map(|l| format!("{}\n", l.rsplit_once(',').unwrap().0))
        .collect();
    assert!(legacy.starts_with(&format!("{CSV_HEADER_WITHOUT_CLOSEST_K}\n")));
    let parsed = parse_csv(&legacy).unwrap();
    assert!(parsed.iter().all(|r| r.closest_k.is_none()));
    assert_eq!(parsed[1].metrics, None);
    // A row must have the fields of its file's header.
    let mut lines: Vec<String> = legacy.lines().map(String::from).collect();
    lines[1].push_str(",0");
    let err = parse_csv(&(lines.join("\n") + "\n")).unwrap_err();
    assert!(
        err.contains("line 2") && err.contains("expected 14"),
        "{err}"
    );
    let broken = text.replacen(",degenerate,", ",sideways,", 1);
    let err = parse_csv(&broken).unwrap_err();
    assert!(err.contains("line 2") && err.contains("sideways"), "{err}");
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("autocal-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn shards_and_a_rerun_after_a_lost_unit_give_the_rows_of_one_pass() {
    let o = opts(4, &[0.0, 1.0], Layout::General);
    let mocks = [
        Mock::new("a", 5, Prior::Fguv0, &o),
        Mock::new("b", 6, Prior::Fguvs, &o),
    ];
    let solvers: Vec<&dyn MinimalSolver> = mocks.iter().map(|m| m as _).collect();
    let one_pass = without_seconds(&csv(&evaluate(&solvers, &o).unwrap()));
    let dir = temp_dir("evaluate-store");
    let calls = AtomicUsize::new(0);
    let count = |_: usize, _: usize| {
        calls.fetch_add(1, Ordering::SeqCst);
    };
    let first = store::evaluate_in(&solvers, &o, &dir, (0, 2), &count).unwrap();
    assert_eq!((first.computed, first.reused, first.missing), (4, 0, 4));
    assert!(first.rows.is_none());
    let second = store::evaluate_in(&solvers, &o, &dir, (1, 2), &count).unwrap();
    assert_eq!((second.computed, second.missing), (4, 0));
    assert_eq!(without_seconds(&csv(&second.rows.unwrap())), one_pass);
    assert_eq!(calls.load(Ordering::SeqCst), 8);
    // A unit lost (as if its process died before the rename): only it is recomputed.
    std::fs::remove_file(store::unit_path(&dir, "b", 2)).unwrap();
    let seen_before = mocks[1].seen.lock().unwrap().len();
    let rerun = store::evaluate_in(&solvers, &o, &dir, (0, 1), &count).unwrap();
    assert_eq!((rerun.computed, rerun.reused, rerun.missing), (1, 7, 0));
    assert_eq!(mocks[1].seen.lock().unwrap().len() - seen_before, 2);
    assert_eq!(without_seconds(&csv(&rerun.rows.unwrap())), one_pass);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_directory_refuses_other_options_and_names_a_corrupt_unit() {
    let o = opts(2, &[0.0], Layout::General);
    let mock = Mock::new("a", 5, Prior::Fguv0, &o);
    let dir = temp_dir("evaluate-claim");
    let quiet = |_: usize, _: usize| {};
    store::evaluate_in(&[&mock], &o, &dir, (0, 1), &quiet).unwrap();
    let other = Options {
        seed: 12,
        ..o.clone()
    };
    let err = store::evaluate_in(&[&mock], &other, &dir, (0, 1), &quiet).unwrap_err();
    assert!(matches!(err, Error::Options(_)), "{err}");
    assert!(err.to_string().contains("other options"), "{err}");
    // More scenes extend the run: the first two are kept.
    let more = Options {
        scenes: 3,
        ..o.clone()
    };
    let out = store::evaluate_in(&[&mock], &more, &dir, (0, 1), &quiet).unwrap();
    assert_eq!((out.computed, out.reused), (1, 2));
    let unit = store::unit_path(&dir, "a", 1);
    std::fs::write(&unit, "solver,oops\n").unwrap();
    let err = store::evaluate_in(&[&mock], &o, &dir, (0, 1), &quiet).unwrap_err();
    assert!(err.to_string().contains("scene_00001.csv"), "{err}");
    assert!(store::evaluate_in(&[&mock], &o, &dir, (2, 2), &quiet).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The noiseless scenes (seed 0) whose true K the committed runs with the paths along the
/// straight segment did not find — degenerate scenes 542 (the wrong candidate), 562, 670, 917
/// (failed) of the 1000-scene run, and general scene 106 (the wrong candidate, closest K 0.52)
/// of the general-layout run (docs/evaluation.md) — give it with one pass along the arc
/// through complex `t` (`Passes::arc_height`, docs/homotopy.md §The arc as the first
/// pass), which is the second pass of the default solver: solved here through the registry's
/// variant `fguv0+arc` as an evaluation runs it (docs/evaluation.md §Variants). About two and
/// a half minutes of one core.
#[test]
#[cfg_attr(
    not(start_data_fguv0),
    ignore = "start-data/fguv0.ron absent at build time: run `cargo xtask generate --solver fguv0`"
)]
fn the_arc_finds_the_true_k_of_the_noiseless_scenes_the_segment_misses() {
    let solver = crate::registry::solver("fguv0+arc").unwrap();
    assert_eq!(solver.name(), "fguv0+arc");
    let scenes = [
        (Layout::KruppaDegenerate, 542),
        (Layout::KruppaDegenerate, 562),
        (Layout::KruppaDegenerate, 670),
        (Layout::KruppaDegenerate, 917),
        (Layout::General, 106),
    ];
    for (layout, j) in scenes {
        let cfg = SceneConfig {
            layout,
            ..SceneConfig::paper("fguv0").unwrap()
        };
        let sc = clean_scene(&cfg, 0, j).unwrap();
        let candidates = solver.solve(&tracks(&sc)[..solver.sample_size()]);
        let best = closest_k(&candidates, &sc.k);
        eprintln!(
            "{layout:?} scene {j}: {} candidates, closest K {best:.1e}",
            candidates.len()
        );
        assert!(
            best <= TRUE_K_TOL,
            "{layout:?} scene {j}: closest K {best:e}"
        );
    }
}
