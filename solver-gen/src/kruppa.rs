//! Start data of the Kruppa relaxation ([`solvers::kruppa::system::KruppaSystem`], docs/kruppa.md)
//! by monodromy, certified by the trace test.
//!
//! The seed pair comes from a random complex scene ([`synthetic_pair`]), so its DIAC lies on
//! the *genuine* component of the incidence variety `{(x, p) : F(x; p) = 0}`. Random nodes are
//! further synthetic parameters plus a generic complex offset of relative size
//! [`NODE_OFFSET`], as for the depth formulations ([`crate::trace_test::solve_formulation`]):
//! compatible triples alone form a proper subvariety of parameter space (they satisfy the
//! dropped equation), and loops confined to it would be too special.
//!
//! Monodromy only permutes solutions within one irreducible component, so from a genuine seed
//! it finds the genuine solutions only, never those on the spurious components
//! `u₁ᵀω*u₁ = v₂ᵀω*v₂ = 0` (docs/kruppa.md §Solution count). Those components are
//! themselves components of the incidence variety (closed, of the dimension of parameter space,
//! finite over it), so a parameter homotopy started on the genuine ones stays on them, and the
//! true DIAC of a real instance is genuine: the genuine solutions are all the online solver needs.

use crate::error::Error;
use crate::monodromy::{random_node, Monodromy, MonodromyOptions, MonodromyResult};
use crate::trace_test::{solve_certified, Slice, TraceReport, NODE_OFFSET};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use solvers::homotopy::C64;
use solvers::kruppa::equations::NEQUATIONS;
use solvers::kruppa::system::{synthetic_pair, KruppaSystem};
use solvers::start_data::{StartData, SCHEMA_VERSION};

/// Name of the start data (and of its file `start-data/kruppa.ron`).
pub const NAME: &str = "kruppa";

/// Names of the six Kruppa equations in the order of [`solvers::kruppa::equations::residuals`].
pub const EQUATION_NAMES: [&str; NEQUATIONS] =
    ["Ea_F12", "Eb_F12", "Ea_F13", "Eb_F13", "Ea_F23", "Eb_F23"];

/// Monodromy (and, with `certify`, the trace test) for the default relaxation
/// ([`KruppaSystem::default`]) from the synthetic seed pair drawn with `opts.seed`.
pub fn solve(
    opts: &MonodromyOptions,
    certify: bool,
) -> Result<(MonodromyResult, Option<TraceReport>), Error> {
    let sys = KruppaSystem::default();
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let pair = synthetic_pair(&mut rng);
    let opts = &MonodromyOptions {
        node_sampler: Some(std::sync::Arc::new(|rng: &mut ChaCha8Rng| {
            let p = synthetic_pair(rng).p;
            let offset = random_node(&p, rng);
            p.iter()
                .zip(offset)
                .map(|(a, o)| a + o * NODE_OFFSET)
                .collect::<Vec<C64>>()
        })),
        ..opts.clone()
    };
    if certify {
        let all = Slice::all(solvers::homotopy::System::nvars(&sys));
        let c = solve_certified(&sys, &pair.p, &pair.x, &all, opts)?;
        Ok((c.monodromy, Some(c.trace)))
    } else {
        let mut m = Monodromy::new(&sys, &pair.p, &pair.x, opts)?;
        m.run()?;
        Ok((m.result(), None))
    }
}

/// The start data of a monodromy result of [`solve`]. Schema fields that describe depth
/// formulations are filled as follows: `prior` `fguvs` (all five DIAC entries free, `ω*₃₃ = 1`),
/// `views` 3, `points` 0 (the parameters are fundamental-matrix factors, not points),
/// `parametrization` `kruppa`, `kept` the indices of the five kept Kruppa equations, `dropped`
/// the name of the dropped one ([`EQUATION_NAMES`]).
pub fn start_data(seed: u64, result: &MonodromyResult, trace: Option<&TraceReport>) -> StartData {
    let sys = KruppaSystem::default();
    let pairs = |v: &[C64]| v.iter().map(|z| (z.re, z.im)).collect::<Vec<_>>();
    StartData {
        schema_version: SCHEMA_VERSION,
        generator_version: env!("CARGO_PKG_VERSION").to_string(),
        name: NAME.to_string(),
        prior: "fguvs".to_string(),
        views: 3,
        points: 0,
        parametrization: NAME.to_string(),
        kept: (0..NEQUATIONS).filter(|&e| e != sys.dropped()).collect(),
        dropped: vec![EQUATION_NAMES[sys.dropped()].to_string()],
        seed,
        start_parameters: pairs(&result.parameters),
        solutions: result.solutions.iter().map(|s| pairs(s)).collect(),
        solution_count: result.solutions.len(),
        trace_residual: trace.map_or(f64::NAN, |t| t.residual),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two seeds find the same certified count, and the committed start data are a run of
    /// this function (same count, same start parameters for its seed).
    #[test]
    fn two_seeds_give_the_same_certified_count() {
        let committed = StartData::from_ron(
            include_str!("../../start-data/kruppa.ron"),
            "start-data/kruppa.ron",
        )
        .unwrap();
        for seed in [1, 2] {
            let opts = MonodromyOptions {
                seed,
                ..Default::default()
            };
            let (result, trace) = solve(&opts, true).unwrap();
            let trace = trace.unwrap();
            assert!(trace.certifies(), "seed {seed}: {trace:?}");
            assert_eq!(result.solutions.len(), committed.solution_count);
            if seed == committed.seed {
                let data = start_data(seed, &result, Some(&trace));
                assert_eq!(data.start_parameters, committed.start_parameters);
            }
        }
        assert_eq!(committed.solution_count, 18);
    }
}
