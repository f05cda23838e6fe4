//! `autocal`: self-calibration of one camera from point tracks in three views.
//!
//! - `autocal solve --solver NAME --input FILE [--json]`: one minimal solve on exactly N tracks.
//! - `autocal calibrate --solver NAME --input FILE [--json] …`: the robust pipeline.
//! - `autocal demo`: the pipeline on an embedded synthetic scene, with the truth beside it.
//!
//! Formats: `docs/formats.md`. Every failure is one line on stderr and exit code 1.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{Matrix3, Point2};
use serde_json::json;
use solvers::calibrate::frame_of;
use solvers::cameras::{Candidate, Prior, Track};
use solvers::homotopy::System;
use solvers::online::{minimal_solver, sample_size, Passes, Solution, SolveOptions, Solver};
use solvers::{
    calibrate_with, cli, colmap, demo, Calibration, Error, MinimalSolver, Options, Tracks,
};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "autocal",
    version,
    about = "Minimal perspective autocalibration from three views"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// All candidate cameras of one minimal problem (exactly N tracks).
    Solve(SolveArgs),
    /// Robust calibration from many tracks, some of them wrong.
    Calibrate(CalibrateArgs),
    /// Calibrate an embedded synthetic scene and compare with its true K.
    Demo(DemoArgs),
}

#[derive(Args, Debug)]
struct SolveArgs {
    /// ffuv0 (5 tracks), fguv0 (5) or fguvs (6).
    #[arg(long)]
    solver: String,
    /// Tracks JSON (docs/formats.md).
    #[arg(long)]
    input: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Height of the first pass's arc through complex `t` (`0`, the default: the straight
    /// segment; `0.3` is about a fifth faster on SM scenes but misses the true solution more
    /// often, docs/homotopy.md §The arc as the first pass).
    #[arg(long, default_value_t = 0.0)]
    arc_height: f64,
    /// Track every path a second time along the other path (the segment after an arc, an arc
    /// after the segment) and keep the solutions the first pass missed (twice the time;
    /// docs/homotopy.md §Second pass).
    #[arg(long)]
    second_pass: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args, Debug)]
struct CalibrateArgs {
    /// ffuv0, fguv0 or fguvs.
    #[arg(long)]
    solver: String,
    /// Tracks JSON (docs/formats.md); or use --colmap.
    #[arg(long, required_unless_present = "colmap", conflicts_with = "colmap")]
    input: Option<PathBuf>,
    /// Print one JSON object (docs/formats.md, "Calibration").
    #[arg(long)]
    json: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// RANSAC seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Expected pixel noise σ (sets the inlier threshold).
    #[arg(long, default_value_t = 1.0)]
    noise: f64,
    /// At most this many minimal samples (RANSAC's adaptive stop usually comes first; a
    /// homotopy solver costs seconds per sample, docs/calibrate.md).
    #[arg(long, default_value_t = solvers::RansacOptions::default().max_samples)]
    max_samples: usize,
    /// The solver of the first model, after which the depth solver's samples are anchored
    /// (one path each, docs/calibrate.md §Anchored samples); `none`: the depth solver's own
    /// full solves until the first model.
    #[arg(long, default_value = solvers::calibrate::DEFAULT_BOOTSTRAP)]
    bootstrap: String,
    /// A COLMAP text model directory (cameras.txt, images.txt, points3D.txt).
    #[arg(long)]
    colmap: Option<PathBuf>,
    /// With --colmap: three images `A,B,C` (names or ids); default: the best triplet.
    #[arg(long, requires = "colmap")]
    images: Option<String>,
    /// With --colmap: write the updated cameras.txt here.
    #[arg(long, requires = "colmap")]
    write_cameras: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct DemoArgs {
    /// Print the calibration as JSON, with the truth under `truth`.
    #[arg(long)]
    json: bool,
    /// The minimal solver of the robust estimation (any registered name).
    #[arg(long, default_value = demo::DEFAULT_SOLVER)]
    solver: String,
    /// As for `calibrate`.
    #[arg(long, default_value = solvers::calibrate::DEFAULT_BOOTSTRAP)]
    bootstrap: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Solve(a) => threads(a.threads).and_then(|()| solve(&a)),
        Command::Calibrate(a) => threads(a.threads).and_then(|()| calibrate(&a)),
        Command::Demo(a) => threads(a.threads).and_then(|()| run_demo(&a)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("autocal: {e}");
            ExitCode::FAILURE
        }
    }
}

fn threads(n: Option<usize>) -> Result<(), Error> {
    let Some(n) = n else { return Ok(()) };
    if n == 0 {
        return Err(Error::Options("--threads must be at least 1".into()));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build_global()
        .map_err(|e| Error::Options(format!("cannot start {n} threads: {e}")))
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

fn solve(a: &SolveArgs) -> Result<(), Error> {
    let n = sample_size(&a.solver)?;
    let tracks = Tracks::load(&a.input)?;
    if tracks.tracks.len() != n {
        return Err(Error::Options(format!(
            "{}: {} tracks, but `solve` with solver {} needs exactly {n} (use `calibrate` for more)",
            tracks.origin,
            tracks.tracks.len(),
            a.solver
        )));
    }
    match a.solver.as_str() {
        "ffuv0" => solve_exact(&solvers::ffuv0::solver()?, &tracks, a),
        "fguv0" => solve_exact(&solvers::fguv0::solver()?, &tracks, a),
        _ => solve_exact(&solvers::fguvs::solver()?, &tracks, a),
    }
}

fn solve_exact<S: System + Clone, const N: usize>(
    solver: &Solver<S, N>,
    tracks: &Tracks,
    a: &SolveArgs,
) -> Result<(), Error> {
    let points: [[Point2<f64>; N]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|p| Point2::new(tracks.tracks[p][i][0], tracks.tracks[p][i][1]))
    });
    let opts = SolveOptions {
        frame: Some(frame_of(tracks)?),
        passes: Passes {
            arc_height: a.arc_height,
            second_pass: a.second_pass,
        },
        ..SolveOptions::default()
    };
    let passes = if a.second_pass { 2 } else { 1 };
    let bar = path_bar(passes * solver.paths(), a.json);
    let start = Instant::now();
    let report = solver.solve_observed(&points, &opts, &|| bar.inc(1));
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let report = report?;
    if a.json {
        let solutions: Vec<_> = report.solutions.iter().map(solution_json).collect();
        let out = json!({
            "solver": a.solver,
            "paths": report.paths,
            "paths_succeeded": report.paths_succeeded,
            "seconds": seconds,
            "statuses": report.statuses,
            "real": report.real,
            "steps": report.steps,
            "second_pass_found": report.second_pass_found,
            "solutions": solutions,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON values serialise")
        );
    } else {
        println!(
            "solver {}: {} paths, {} succeeded, {} real, {} physical solutions, {:.3} s",
            a.solver,
            report.paths,
            report.paths_succeeded,
            report.real,
            report.solutions.len(),
            seconds
        );
        for s in &report.solutions {
            let i = s.intrinsics;
            println!(
                "  f = {:.3}, g = {:.3}, u = {:.3}, v = {:.3}, s = {:.3}, residual {:.3e} px",
                i.f, i.g, i.u, i.v, i.s, s.residual
            );
        }
    }
    Ok(())
}

fn solution_json<const N: usize>(s: &Solution<N>) -> serde_json::Value {
    let i = s.intrinsics;
    json!({
        "f": i.f, "g": i.g, "u": i.u, "v": i.v, "s": i.s,
        "K": rows(&s.k),
        "R": s.poses.map(|p| rows(&p.r)),
        "C": s.poses.map(|p| [p.c.x, p.c.y, p.c.z]),
        "residual": s.residual,
    })
}

/// A bar on stderr counting the paths of a full solve, with the time left (an ffuv0 solve
/// tracks 44 526 paths, minutes of CPU), when stderr is a terminal and the output is not JSON.
fn path_bar(paths: usize, json: bool) -> ProgressBar {
    if json || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    ProgressBar::new(paths as u64).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} paths, {elapsed} elapsed, {eta} left")
            .expect("a valid template"),
    )
}

/// A solver that ticks a progress bar per minimal sample.
struct Progress<'a> {
    inner: &'a dyn MinimalSolver,
    bar: ProgressBar,
}

impl MinimalSolver for Progress<'_> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn sample_size(&self) -> usize {
        self.inner.sample_size()
    }
    fn prior(&self) -> Prior {
        self.inner.prior()
    }
    fn solve(&self, sample: &[Track]) -> Vec<Candidate> {
        let out = self.inner.solve(sample);
        self.bar.inc(1);
        out
    }
    fn solve_near(&self, sample: &[Track], model: &Candidate) -> Option<Vec<Candidate>> {
        let out = self.inner.solve_near(sample, model);
        if out.is_some() {
            self.bar.inc(1);
        }
        out
    }
    fn anchored(&self) -> bool {
        self.inner.anchored()
    }
}

/// The pipeline with a spinner on stderr (counting minimal samples) when stderr is a terminal
/// and the output is not JSON.
fn run_pipeline(tracks: &Tracks, opts: &Options, json: bool) -> Result<Calibration, Error> {
    // Depth solvers are conditioned by the data's frame; the others (Kruppa) by the registry.
    let solver = match minimal_solver(&opts.solver, Some(frame_of(tracks)?), Passes::default()) {
        Err(Error::UnknownSolver { .. }) => solvers::registry::solver(&opts.solver)?,
        other => other?,
    };
    let bar = if !json && std::io::stderr().is_terminal() {
        let bar = ProgressBar::new_spinner().with_style(
            ProgressStyle::with_template("{spinner} {elapsed} {pos} minimal samples solved")
                .expect("a valid template"),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(100));
        bar
    } else {
        ProgressBar::hidden()
    };
    let progress = Progress {
        inner: solver.as_ref(),
        bar,
    };
    let result = calibrate_with(tracks, &progress, opts);
    progress.bar.finish_and_clear();
    result
}

fn calibrate(a: &CalibrateArgs) -> Result<(), Error> {
    sample_size(&a.solver)?;
    let mut opts = Options {
        solver: a.solver.clone(),
        ..Options::default()
    };
    opts.ransac.seed = a.seed;
    opts.ransac.noise_px = a.noise;
    opts.ransac.max_samples = a.max_samples;
    opts.bootstrap = bootstrap_name(&a.bootstrap)?;
    let (tracks, camera) = match (&a.input, &a.colmap) {
        (Some(path), _) => (Tracks::load(path)?, None),
        (None, Some(dir)) => {
            let model = colmap::Model::load(dir)?;
            let needed = sample_size(&a.solver)?;
            let images = match &a.images {
                Some(spec) => model.resolve_images(spec)?,
                None => model.best_triplet(needed)?.images,
            };
            let t = model.tracks(images)?;
            for w in &t.warnings {
                eprintln!("autocal: warning: {w}");
            }
            (t.tracks, Some((dir.join("cameras.txt"), t.camera_id)))
        }
        (None, None) => return Err(Error::Options("give --input or --colmap".into())),
    };
    tracks.require(sample_size(&a.solver)?, &a.solver)?;
    let cal = run_pipeline(&tracks, &opts, a.json)?;
    if a.json {
        println!("{}", cal.to_json());
    } else {
        println!("{}", cli::summary(&cal));
    }
    if let (Some(out), Some((cameras_txt, id))) = (&a.write_cameras, camera) {
        let original = std::fs::read_to_string(&cameras_txt).map_err(|source| Error::Io {
            path: cameras_txt.display().to_string(),
            source,
        })?;
        let (text, remark) =
            colmap::updated_cameras_txt(&original, &cameras_txt.display().to_string(), id, &cal)?;
        solvers::atomic::write(out, &text)?;
        if let Some(r) = remark {
            eprintln!("autocal: {r}");
        }
    }
    Ok(())
}

/// `--bootstrap`: `none`, or a registered solver name (checked before any work).
fn bootstrap_name(name: &str) -> Result<Option<String>, Error> {
    if name == "none" {
        return Ok(None);
    }
    solvers::registry::solver(name)?;
    Ok(Some(name.to_string()))
}

fn run_demo(a: &DemoArgs) -> Result<(), Error> {
    let d = demo::demo()?;
    let opts = Options {
        solver: a.solver.clone(),
        bootstrap: bootstrap_name(&a.bootstrap)?,
        ..Options::default()
    };
    let start = Instant::now();
    let cal = run_pipeline(&d.tracks, &opts, a.json)?;
    let seconds = start.elapsed().as_secs_f64();
    let t = d.truth;
    if a.json {
        let mut v = serde_json::to_value(&cal).expect("a calibration serialises");
        v["truth"] = json!({"f": t.f, "g": t.g, "u": t.u, "v": t.v, "s": t.s, "K": rows(&t.k())});
        v["outlier_indices"] = json!(d.outliers);
        v["seconds"] = json!(seconds);
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("JSON values serialise")
        );
        return Ok(());
    }
    println!(
        "demo: {} tracks (σ = {} px, {} outliers), 640 × 480, solver {} (first model: {}, {} of {} samples anchored); {:.2} s",
        demo::TRACKS,
        demo::NOISE_PX,
        demo::OUTLIERS,
        a.solver,
        cal.bootstrap.as_deref().unwrap_or("its own full solves"),
        cal.anchored_samples,
        cal.samples,
        seconds
    );
    println!("{}", cli::summary(&cal));
    println!("true K =");
    for row in rows(&t.k()) {
        println!("  [{:10.3} {:10.3} {:10.3}]", row[0], row[1], row[2]);
    }
    let found: std::collections::HashSet<usize> = cal.inlier_indices.iter().copied().collect();
    let wrong = d.outliers.iter().filter(|o| found.contains(o)).count();
    println!(
        "relative errors: f {:.2e}, g {:.2e}, u {:.2e}, v {:.2e}; {wrong} of {} outliers accepted as inliers",
        (cal.f - t.f).abs() / t.f,
        (cal.g - t.g).abs() / t.g,
        (cal.u - t.u).abs() / t.u,
        (cal.v - t.v).abs() / t.v,
        d.outliers.len()
    );
    Ok(())
}
