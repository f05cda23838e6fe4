//! `cargo xtask instances`: start data tracked to random real instances, one result file per
//! instance, resumable and sharded (docs/homotopy.md §Real instances). The work is
//! `solver_gen::instances`.

use crate::generate::evaluator;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use solver_gen::counts::Shard;
use solver_gen::formulation::Formulation;
use solver_gen::instances::{run_instance, summarize, InstanceOptions, InstanceResult};
use solvers::start_data::StartData;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Arguments of `cargo xtask instances`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Start data (RON), e.g. `start-data/fguv0.ron`.
    #[arg(long)]
    start: PathBuf,
    /// Number of instances (indices `0..count`).
    #[arg(long, default_value_t = 1000)]
    count: usize,
    /// Seed of the instances (instance `i` of a seed is the same in every run).
    #[arg(long, default_value_t = 2024)]
    seed: u64,
    /// Run the instances `i ≡ index (mod count)` only, e.g. `3/8`.
    #[arg(long, default_value = "0/1")]
    shard: Shard,
    /// Run these instances only (comma-separated indices, e.g. `816,853`), instead of
    /// `--count` and `--shard`.
    #[arg(long, value_delimiter = ',')]
    indices: Option<Vec<usize>>,
    /// Height of the first pass's arc through complex `t`, as `autocal solve --arc-height`
    /// (`0`, the default: the straight segment; docs/homotopy.md §The arc as the first pass).
    #[arg(long, default_value_t = 0.0)]
    arc_height: f64,
    /// Track every start solution a second time, along the other path (the segment after an
    /// arc, an arc after the segment), as `autocal solve --second-pass` does (docs/homotopy.md
    /// §Second pass).
    #[arg(long)]
    second_pass: bool,
    /// Directory of the per-instance results (`instance_00042.json`); finished ones are skipped.
    #[arg(long, default_value = "target/instances")]
    out: PathBuf,
    /// Only summarise the results already in `--out`.
    #[arg(long)]
    summary_only: bool,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
}

/// The result file of instance `index`.
fn result_path(out: &Path, index: usize) -> PathBuf {
    out.join(format!("instance_{index:05}.json"))
}

/// The finished result of instance `index`, `None` if there is none yet.
fn read(out: &Path, index: usize) -> Result<Option<InstanceResult>, String> {
    let path = result_path(out, index);
    match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// A finished result must be of this start data, seed and passes: mixing runs would give a
/// wrong sum.
fn check_provenance(r: &InstanceResult, name: &str, args: &Args) -> Result<(), String> {
    let passes = |arc: f64, second: bool| {
        let count = if second { "two passes" } else { "one pass" };
        format!("arc height {arc}, {count}")
    };
    let same_passes = r.arc_height == args.arc_height && r.second_pass == args.second_pass;
    if r.start != name || r.seed != args.seed || !same_passes {
        return Err(format!(
            "{} holds instance {} of `{}` seed {} ({}), not of `{name}` seed {} ({}): use another --out",
            args.out.display(),
            r.index,
            r.start,
            r.seed,
            passes(r.arc_height, r.second_pass),
            args.seed,
            passes(args.arc_height, args.second_pass),
        ));
    }
    Ok(())
}

pub fn run(args: &Args) -> Result<(), String> {
    let data = StartData::load(&args.start).map_err(|e| e.to_string())?;
    let form = Formulation::of_start_data(&data).map_err(|e| e.to_string())?;
    let system = evaluator(&form);
    let (p0, starts) = (data.start_parameters_c(), data.solutions_c());
    let mine: Vec<usize> = match &args.indices {
        Some(list) => list.clone(),
        None => (0..args.count)
            .skip(args.shard.index)
            .step_by(args.shard.count)
            .collect(),
    };
    let bar = if std::io::stderr().is_terminal() && !args.json && !args.summary_only {
        ProgressBar::with_draw_target(Some(mine.len() as u64), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} instances, ETA {eta} {msg}")
            .map_err(|e| e.to_string())?,
    );
    // What a user gets: the online solvers' re-runs through complex `t` and repair.
    if !args.arc_height.is_finite() {
        return Err(format!(
            "--arc-height {} is not a finite number",
            args.arc_height
        ));
    }
    let opts = InstanceOptions {
        arc_height: args.arc_height,
        ..InstanceOptions::online(args.second_pass)
    };
    let mut done = Vec::new();
    for &i in &mine {
        if let Some(r) = read(&args.out, i)? {
            check_provenance(&r, &data.name, args)?;
            done.push(r);
        } else if !args.summary_only {
            let r = run_instance(
                &form,
                system,
                &data.name,
                (&p0, &starts),
                args.seed,
                i,
                &opts,
            )
            .map_err(|e| e.to_string())?;
            let text = serde_json::to_string_pretty(&r).map_err(|e| e.to_string())?;
            std::fs::create_dir_all(&args.out)
                .map_err(|e| format!("{}: {e}", args.out.display()))?;
            solvers::atomic::write(&result_path(&args.out, i), &text).map_err(|e| e.to_string())?;
            bar.set_message(format!(
                "(last: {} failed of {}, truth {})",
                r.failures,
                r.paths,
                if r.found { "found" } else { "MISSED" }
            ));
            done.push(r);
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let s = summarize(&done);
    if args.json {
        println!("{}", serde_json::to_string(&s).map_err(|e| e.to_string())?);
    } else {
        println!(
            "{}: {} of {} instances, {} paths, {} failed ({:.4} %, at most {} in one instance), \
             true solution missed {} times ({} by the first pass), {:.1} steps/path, {:.0} s",
            data.name,
            s.instances,
            mine.len(),
            s.paths,
            s.failures,
            100.0 * s.failure_rate,
            s.worst_instance_failures,
            s.missed,
            s.first_pass_missed,
            s.steps_per_path,
            s.seconds
        );
        println!(
            "statuses: {:?}; {} successful endpoints duplicate another path's",
            s.statuses, s.duplicates
        );
    }
    Ok(())
}
