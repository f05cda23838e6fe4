//! Diagnostic (not a test) of start data: of a generated solver (fguv0, ffuv0 or fguvs, by the
//! file's `name`) or, under any other name, of the relaxation the file records (interpreted): the condition and size of the start
//! solutions, then every start solution tracked to one random complex and one random real
//! target, with how the paths end and the steps they need (docs/homotopy.md §fguv0 at scale).
//!
//! `cargo run --release -p autocal-tests --example path_failures -- start-data/fguv0.ron`
//!
//! Knobs (environment): the tracker knobs of [`autocal_tests::tracker_knobs`] (`MS`, `PT`,
//! `THETA`, `CT`, `MI`, `MAXSTEP`, `RETRIES`, `BEND`, `DETOUR`, `PROJ`, `PRED`; defaults: the
//! online solvers' options), `MOVE=s` = first move the start system to a random complex node of
//! modulus ~s, `MOVE_SCENE=δ` = first move it to the parameters of instance 999 (seed 2024) plus
//! complex Gaussian noise of deviation δ (docs/homotopy.md §Why scenes cost more), `NPATHS=n` =
//! only the first `n` start solutions, `PATH_ONLY=i` = only start solution `i`, `INSTANCE=i` =
//! one target only: instance `i` of seed 2024 (the default of `cargo xtask instances`: a real
//! target with a known real solution, as a consistent scene gives), with the distance of the
//! closest endpoint to its true solution; with `NOISE=σ` its parameters (normalised image
//! coordinates) get Gaussian noise of that deviation first; `SHOW_X=1` prints the last point of
//! every failed path; `ARC=h` tracks along the arc `ParameterPath::arc(h)` through complex `t`
//! instead of the straight segment (the second pass of the online solvers has `h = ARC_HEIGHT`).
use autocal_tests::{knob, tracker_knobs};
use num_complex::Complex64 as C64;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use solver_gen::formulation::Formulation;
use solver_gen::instances;
use solver_gen::monodromy::random_node;
use solvers::generated::{ffuv0, fguv0, fguvs};
use solvers::homotopy::{
    duplicates, repair_detours, track_all, ParameterPath, PathStatus, System, TrackerOptions,
};
use solvers::start_data::StartData;
use std::collections::BTreeMap;

/// The 10, 50, 90, 99 and 100 % quantiles of `values`.
fn quantiles(mut values: Vec<f64>) -> String {
    if values.is_empty() {
        return "none".into();
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    [0.1, 0.5, 0.9, 0.99, 1.0]
        .iter()
        .map(|&f| {
            format!(
                "{:.0}%: {:.3e}",
                f * 100.0,
                values[((n - 1) as f64 * f) as usize]
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn max_norm(x: &[C64]) -> f64 {
    x.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: path_failures FILE.ron");
    let data = StartData::load(std::path::Path::new(&path)).unwrap();
    let form = Formulation::new(
        data.prior.parse().unwrap(),
        data.views,
        data.parametrization.parse().unwrap(),
        data.kept.clone(),
    )
    .unwrap();
    // The generated evaluator of the data's relaxation, or the interpreted formulation.
    match data.name.as_str() {
        "ffuv0" => run(&ffuv0::DepthEquations, &form, data),
        "fguvs" => run(&fguvs::DepthEquations, &form, data),
        "fguv0" => run(&fguv0::DepthEquations, &form, data),
        _ => run(&form, &form, data),
    }
}

fn run<S: System>(sys: &S, form: &Formulation, data: StartData) {
    let arc = knob("ARC", 0.0);
    let track = |sols: &[Vec<C64>], p0: &[C64], p1: &[C64], opts: &TrackerOptions| {
        let segment = ParameterPath::segment(p0.to_vec(), p1.to_vec());
        let path = if arc == 0.0 {
            segment
        } else {
            segment.arc(arc)
        };
        let mut res = track_all(sys, sols, &path, opts).unwrap();
        if opts.detour {
            let n = repair_detours(sys, sols, &path, opts, &mut res).unwrap();
            println!("  repaired detours: {n}");
        }
        res
    };
    let (mut p0, mut sols) = (data.start_parameters_c(), data.solutions_c());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    sols.truncate(knob("NPATHS", usize::MAX));
    if let Ok(i) = std::env::var("PATH_ONLY") {
        sols = vec![sols[i.parse::<usize>().unwrap()].clone()];
    }
    // The online solvers' re-runs (`SolveOptions::default().tracker`) with the knobs applied.
    let opts = tracker_knobs(solvers::online::SolveOptions::default().tracker);
    // The node the start data move to first: near a scene (`MOVE_SCENE`) or random (`MOVE`).
    let knob_f64 = |name: &str| std::env::var(name).ok().and_then(|s| s.parse::<f64>().ok());
    let node = match (knob_f64("MOVE_SCENE"), knob_f64("MOVE")) {
        (Some(deviation), _) => {
            let scene = instances::instance(form, 2024, 999).p;
            let p1: Vec<C64> = scene
                .iter()
                .map(|&v| {
                    let z: [f64; 2] = [rng.sample(StandardNormal), rng.sample(StandardNormal)];
                    C64::new(v + deviation * z[0], deviation * z[1])
                })
                .collect();
            Some((
                p1,
                format!("instance 999 plus complex noise of deviation {deviation}"),
            ))
        }
        (None, Some(scale)) => {
            let unit = random_node(&vec![C64::new(0.0, 0.0); p0.len()], &mut rng);
            let p1 = unit.into_iter().map(|z| z * scale).collect();
            Some((p1, format!("a random node of scale {scale}")))
        }
        (None, None) => None,
    };
    if let Some((p1, described)) = node {
        let moved = track(&sols, &p0, &p1, &TrackerOptions::default());
        let ok: Vec<Vec<C64>> = moved
            .into_iter()
            .filter(|r| r.is_success())
            .map(|r| r.x)
            .collect();
        println!("moved {} of {} to {described}", ok.len(), sols.len());
        (p0, sols) = (p1, ok);
    }
    let at_start = track(&sols, &p0, &p0, &TrackerOptions::default());
    println!(
        "start conditions {}",
        quantiles(at_start.iter().map(|r| r.condition).collect())
    );
    println!(
        "start solutions equal to another: {}",
        duplicates(&at_start).iter().filter(|&&d| d).count()
    );
    println!(
        "start norms {}",
        quantiles(sols.iter().map(|x| max_norm(x)).collect())
    );
    let instance = std::env::var("INSTANCE")
        .ok()
        .map(|i| instances::instance(form, 2024, i.parse().unwrap()));
    let kinds: &[&str] = match instance {
        Some(_) => &["instance"],
        None => &["complex", "real"],
    };
    for &kind in kinds {
        let p1: Vec<C64> = match &instance {
            Some(pair) => {
                let noise = knob("NOISE", 0.0);
                pair.p
                    .iter()
                    .map(|&v| C64::new(v + noise * rng.sample::<f64, _>(StandardNormal), 0.0))
                    .collect()
            }
            None => p0
                .iter()
                .map(|_| match kind {
                    "complex" => C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)),
                    _ => C64::new(rng.gen_range(-1.0..1.0), 0.0),
                })
                .collect(),
        };
        let t = std::time::Instant::now();
        let res = track(&sols, &p0, &p1, &opts);
        let mut hist: BTreeMap<String, usize> = BTreeMap::new();
        for r in &res {
            *hist
                .entry(format!("{:?} attempts={}", r.status, r.attempts))
                .or_default() += 1;
        }
        let steps: usize = res.iter().map(|r| r.steps).sum();
        println!(
            "{kind}: {:.2} s, {:.0} steps/path, {hist:?}",
            t.elapsed().as_secs_f64(),
            steps as f64 / res.len() as f64
        );
        let first: Vec<f64> = res
            .iter()
            .filter(|r| r.attempts == 1 && r.is_success())
            .map(|r| r.steps as f64)
            .collect();
        println!("  first-attempt successes, steps: {}", quantiles(first));
        if let Some(pair) = &instance {
            let closest = instances::closest_to(&res, &pair.x);
            println!("  closest successful endpoint to the truth: {closest:.1e} (relative)");
        }
        let repeats = duplicates(&res).iter().filter(|&&d| d).count();
        println!(
            "  successful endpoints an earlier path had reached (re-runs): {repeats}, \
             distinct solutions: {}",
            res.iter().filter(|r| r.is_success()).count() - repeats
        );
        let conds = res.iter().filter(|r| r.is_success()).map(|r| r.condition);
        println!("  end conditions: {}", quantiles(conds.collect()));
        for (i, r) in res
            .iter()
            .enumerate()
            .filter(|(_, r)| r.status.is_failure())
        {
            println!(
                "  failed path {i}: {:?} at t={:.6}, steps={} rej={} attempts={} detour={} \
                 |x|={:.1e}, condition at the start {:.2e}",
                r.status,
                r.t,
                r.steps,
                r.rejected,
                r.attempts,
                r.detour,
                max_norm(&r.x),
                at_start[i].condition
            );
            if std::env::var_os("SHOW_X").is_some() {
                println!(
                    "    x = {:?}",
                    r.x.iter()
                        .map(|z| format!("{:.3e}{:+.3e}i", z.re, z.im))
                        .collect::<Vec<_>>()
                );
            }
        }
        let mut shown: BTreeMap<String, usize> = BTreeMap::new();
        for r in res.iter().filter(|r| {
            let n = shown.entry(format!("{:?}", r.status)).or_default();
            *n += 1;
            r.status != PathStatus::Success && *n <= 3
        }) {
            println!(
                "  {:?} t={:.6} steps={} rej={} cond={:.1e} |x|={:.1e}",
                r.status,
                r.t,
                r.steps,
                r.rejected,
                r.condition,
                max_norm(&r.x)
            );
        }
    }
}
