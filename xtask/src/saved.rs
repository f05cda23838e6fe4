//! Saved states of interrupted jobs: RON files written atomically beside what they will
//! become, and the state of a certified run that `tables --counts --trace`, `generate --trace`
//! and `certify --trace --state` resume from (docs/formats.md, docs/cluster.md).

use solver_gen::counts::{Clock, Spent};
use solver_gen::trace_test::{CertifyCheckpointHook, CertifyStage, CertifyState, TraceOn};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Writes `value` to `path` atomically, creating its directory; a failure is reported, not
/// fatal (the run goes on, and at worst resumes from an older state).
pub fn save(path: &Path, value: &impl serde::Serialize) {
    let dir = path.parent().unwrap_or(Path::new("."));
    let written = std::fs::create_dir_all(dir)
        .map_err(|e| format!("cannot create {}: {e}", dir.display()))
        .and_then(|()| ron::to_string(value).map_err(|e| e.to_string()))
        .and_then(|text| solvers::atomic::write(path, &text).map_err(|e| e.to_string()));
    if let Err(e) = written {
        eprintln!("loop state not saved: {e}");
    }
}

/// A saved state, `None` when there is none.
pub fn load<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Option<T>, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => ron::from_str(&text).map(Some).map_err(|e| {
            format!(
                "{}: {e}; remove it to run the class without it",
                path.display()
            )
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}

/// Removes a state that has served; one that is not there is fine.
pub fn remove(path: &Path) -> Result<(), String> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(format!("cannot remove {}: {e}", path.display()))
        }
        _ => Ok(()),
    }
}

/// A certified run's state ([`CertifyState`], resumed by `resume_certified` as if it had not
/// stopped), the unknowns its trace tests slice, and the time spent on its job up to the save.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct SavedCertify {
    pub on: TraceOn,
    pub state: CertifyState,
    pub spent: Spent,
}

/// [`SavedCertify`] by reference, so that saving does not copy the state.
#[derive(serde::Serialize)]
struct SavedCertifyRef<'a> {
    on: &'a TraceOn,
    state: &'a CertifyState,
    spent: Spent,
}

impl SavedCertify {
    /// Whether this is a state of a run on `on` with `seed`: only such a run may continue it.
    pub fn is_of(&self, on: &TraceOn, seed: u64) -> bool {
        &self.on == on && self.state.monodromy.seed == seed
    }

    /// The saved state at `path`, if any; one of another slice or seed is an error that names
    /// the file, so that no run overwrites another's work.
    pub fn load_for(path: &Path, on: &TraceOn, seed: u64) -> Result<Option<Self>, String> {
        let Some(saved) = load::<SavedCertify>(path)? else {
            return Ok(None);
        };
        if !saved.is_of(on, seed) {
            return Err(format!(
                "{} is the state of a certified run with --trace-on {:?} and seed {}, this one \
                 has {on:?} and seed {seed}: rerun with those, or remove the file to start afresh",
                path.display(),
                saved.on,
                saved.state.monodromy.seed
            ));
        }
        Ok(Some(saved))
    }
}

/// A hook that saves a certified run's state after each loop to `in_flight`, and its last
/// state after failed rounds to `failed` (dropped where that is `None`), with the time spent:
/// `earlier` by the processes before this one, and this one's since `clock`.
pub fn certify_saver(
    in_flight: &Path,
    failed: Option<&Path>,
    on: &TraceOn,
    earlier: Spent,
    clock: Clock,
) -> CertifyCheckpointHook {
    let (in_flight, failed) = (in_flight.to_path_buf(), failed.map(Path::to_path_buf));
    let on = on.clone();
    Arc::new(move |state| {
        let path: Option<&PathBuf> = match state.stage {
            CertifyStage::Failed(_) => failed.as_ref(),
            _ => Some(&in_flight),
        };
        if let Some(path) = path {
            let spent = earlier.plus_since(&clock);
            save(
                path,
                &SavedCertifyRef {
                    on: &on,
                    state,
                    spent,
                },
            );
        }
    })
}
