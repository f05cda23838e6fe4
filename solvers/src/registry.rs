//! Solvers by name, for the commands (`cargo xtask evaluate --solver NAME,…`).
//!
//! Each entry maps a name to a constructor of a [`MinimalSolver`]: the depth solvers (`ffuv0`,
//! `fguv0`, `fguvs`; their start data must have been generated, see docs/solvers.md) and the
//! Kruppa baselines (`kruppa6`, `kruppa7`, `kruppa8`). A depth solver's name may carry
//! *variant* modifiers after `+`, which set the passes of its solves ([`Passes`]): `+arc` (the
//! first pass along the arc of height [`ARC_HEIGHT`], `+arc=H` another height) and
//! `+second-pass`, e.g. `fguv0+second-pass`, so one evaluation can run a solver beside its
//! variants (docs/evaluation.md §Variants).

use crate::error::Error;
use crate::homotopy::ARC_HEIGHT;
use crate::online::Passes;
use crate::ransac::MinimalSolver;

type Constructor = fn() -> Result<Box<dyn MinimalSolver>, Error>;

fn depth(name: &str, passes: Passes) -> Result<Box<dyn MinimalSolver>, Error> {
    crate::online::minimal_solver(name, None, passes)
}

fn kruppa(method: crate::kruppa::solver::Method) -> Result<Box<dyn MinimalSolver>, Error> {
    crate::kruppa::solver::KruppaSolver::new(method)
        .map(|s| Box::new(s) as Box<dyn MinimalSolver>)
        .map_err(|e| Error::SolverSetup {
            name: method.name().to_string(),
            message: e.to_string(),
        })
}

/// `(name, constructor)` of every registered solver.
const SOLVERS: &[(&str, Constructor)] = &[
    ("ffuv0", || depth("ffuv0", Passes::default())),
    ("fguv0", || depth("fguv0", Passes::default())),
    ("fguvs", || depth("fguvs", Passes::default())),
    ("kruppa6", || kruppa(crate::kruppa::solver::Method::Six)),
    ("kruppa7", || kruppa(crate::kruppa::solver::Method::Seven)),
    ("kruppa8", || kruppa(crate::kruppa::solver::Method::Eight)),
];

/// The registered names, in registry order.
pub fn names() -> Vec<&'static str> {
    SOLVERS.iter().map(|(n, _)| *n).collect()
}

/// The passes that the modifiers of a variant name set (module doc), `name` only labelling
/// the error of an unknown or malformed modifier.
fn passes<'a>(name: &str, modifiers: impl Iterator<Item = &'a str>) -> Result<Passes, Error> {
    let mut passes = Passes::default();
    for m in modifiers {
        match m.split_once('=') {
            None if m == "arc" => passes.arc_height = ARC_HEIGHT,
            None if m == "second-pass" => passes.second_pass = true,
            Some(("arc", h)) => match h.parse::<f64>() {
                Ok(h) if h.is_finite() => passes.arc_height = h,
                _ => {
                    return Err(Error::Options(format!(
                        "solver `{name}`: `+arc={h}` needs a finite arc height"
                    )))
                }
            },
            _ => {
                return Err(Error::Options(format!(
                    "solver `{name}`: unknown modifier `+{m}` (known: +arc, +arc=H, +second-pass)"
                )))
            }
        }
    }
    Ok(passes)
}

/// The solver called `name`, a registered name or a depth solver's variant (module doc); an
/// unknown name is an error listing the valid ones, and so is a modifier on a Kruppa baseline.
pub fn solver(name: &str) -> Result<Box<dyn MinimalSolver>, Error> {
    if let Some((base, modifiers)) = name.split_once('+') {
        let passes = passes(name, modifiers.split('+'))?;
        if !crate::online::SOLVER_NAMES.contains(&base) {
            return Err(Error::Options(format!(
                "solver `{name}`: only the depth solvers ({}) have variants",
                crate::online::SOLVER_NAMES.join(", ")
            )));
        }
        return depth(base, passes);
    }
    let (_, make) =
        SOLVERS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| Error::UnknownSolver {
                name: name.to_string(),
                known: if SOLVERS.is_empty() {
                    "none registered yet".to_string()
                } else {
                    names().join(", ")
                },
            })?;
    make()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variant_modifiers_set_the_passes_and_name_the_solver() {
        let parse = |m: &str| passes("x", m.split('+'));
        assert_eq!(parse("arc").unwrap().arc_height, ARC_HEIGHT);
        assert_eq!(
            parse("second-pass+arc=0.15").unwrap(),
            Passes {
                arc_height: 0.15,
                second_pass: true
            }
        );
        for (bad, why) in [
            ("arc=NaN", "finite"),
            ("arc=", "finite"),
            ("twice", "unknown modifier `+twice`"),
        ] {
            let err = parse(bad).unwrap_err().to_string();
            assert!(err.contains(why), "{bad}: {err}");
        }
        // The name of a variant is canonical: its modifiers in the order of `Passes::suffix`.
        for (name, canonical) in [
            ("fguv0+second-pass+arc", "fguv0+arc+second-pass"),
            ("ffuv0+second-pass+arc=0.5", "ffuv0+arc=0.5+second-pass"),
            ("fguvs+arc=0", "fguvs"),
        ] {
            match solver(name) {
                Ok(s) => assert_eq!(s.name(), canonical),
                Err(e) => assert!(
                    matches!(e, Error::SolverSetup { .. } | Error::Solve(_)),
                    "{e}"
                ),
            }
        }
        let err = solver("kruppa8+arc")
            .err()
            .expect("no Kruppa variants")
            .to_string();
        assert!(err.contains("only the depth solvers"), "{err}");
    }

    #[test]
    fn unknown_names_list_the_valid_ones() {
        let err = solver("no-such-solver").err().expect("not registered");
        let msg = err.to_string();
        assert!(msg.contains("no-such-solver"), "{msg}");
        for n in names() {
            assert!(msg.contains(n), "{msg}");
            match solver(n) {
                Ok(s) => assert_eq!(s.name(), n),
                // A depth solver whose start data were not generated says so by name.
                Err(e) => assert!(e.to_string().contains(n), "{e}"),
            }
        }
    }
}
