//! Cross-crate tests of the autocal workspace live in `tests/*.rs` beside this file; this
//! library holds what the diagnostic examples (`tests/examples/`) share: their environment
//! knobs.

use solvers::homotopy::{Predictor, TrackerOptions};

/// The environment variable `name` parsed, or `default`.
pub fn knob<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// `base` with the tracker knobs of the environment applied, each defaulting to `base`'s
/// value: `MS` = max steps per attempt, `PT` = predictor error target cap (the max error
/// scales with it), `THETA` = Newton-contraction bound of the target, `CT` = corrector
/// tolerance, `MI` = corrector iterations, `MAXSTEP` = largest step in `t`, `RETRIES` = re-runs
/// of a failed path, `BEND=0|1` = re-runs along a new bend, `DETOUR=0|1` = re-runs through
/// complex `t` and the repair of detours, `PROJ=0|1` = the projective re-run, `PRED=rk4|pade`
/// = the predictor.
pub fn tracker_knobs(base: TrackerOptions) -> TrackerOptions {
    let target = knob("PT", base.predictor_error_target);
    TrackerOptions {
        max_steps: knob("MS", base.max_steps),
        predictor_error_target: target,
        max_predictor_error: base.max_predictor_error / base.predictor_error_target * target,
        newton_theta: knob("THETA", base.newton_theta),
        corrector_tol: knob("CT", base.corrector_tol),
        max_corrector_iters: knob("MI", base.max_corrector_iters),
        max_step: knob("MAXSTEP", base.max_step),
        retries: knob("RETRIES", base.retries),
        rerun_bend: knob("BEND", u8::from(base.rerun_bend)) == 1,
        detour: knob("DETOUR", u8::from(base.detour)) == 1,
        projective: knob("PROJ", u8::from(base.projective)) == 1,
        predictor: match std::env::var("PRED").as_deref() {
            Ok("rk4") => Predictor::RungeKutta,
            Ok("pade") => Predictor::Pade,
            _ => base.predictor,
        },
        ..base
    }
}
