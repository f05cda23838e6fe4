//! Per-thread scratch memory of the tracker: every buffer a path needs, allocated once.

use super::linear::Lu;
use super::{Series, System, C64};
use rand::{Rng, SeedableRng};

/// Reusable buffers for tracking paths of one system (one per thread; see
/// [`track_all`](super::track_all), which keeps one per rayon worker).
#[derive(Clone, Debug)]
pub struct Workspace {
    pub(crate) n: usize,
    pub(crate) m: usize,
    /// Current point on the path.
    pub(crate) x: Vec<C64>,
    /// Trial point (predictor stages, corrector iterate).
    pub(crate) xs: Vec<C64>,
    /// Runge–Kutta stage derivatives `k₁..k₄`, or the Taylor coefficients `x₁, x₂, x₃` of the
    /// path at `x` (Padé predictor).
    pub(crate) k: [Vec<C64>; 4],
    /// Series of the unknowns, the parameters and the values (Padé predictor).
    pub(crate) xser: Vec<Series>,
    pub(crate) pser: Vec<Series>,
    pub(crate) fser: Vec<Series>,
    /// The same truncated after `s²`, for the order-2 pass ([`System::evaluate_series2`]).
    pub(crate) xser2: Vec<Series<3>>,
    pub(crate) pser2: Vec<Series<3>>,
    pub(crate) fser2: Vec<Series<3>>,
    /// Residual `F(x; p)`, then the Newton update.
    pub(crate) f: Vec<C64>,
    /// Jacobian `∂F/∂x`, overwritten by its LU factors.
    pub(crate) jac: Vec<C64>,
    /// Pivots and column order of those factors.
    pub(crate) lu: Lu,
    /// Parameters `p(t)` and velocity `dp/dt`.
    pub(crate) p: Vec<C64>,
    pub(crate) dp: Vec<C64>,
    /// Condition-estimate scratch.
    pub(crate) col: Vec<C64>,
    pub(crate) rowsum: Vec<f64>,
}

impl Workspace {
    /// Buffers for `system` (sizes `nvars()` and `nparams()`), and the column order of its LU
    /// factorisations from the Jacobian's non-zeros at a random point (`Lu::sparsest_first`).
    pub fn new<S: System + ?Sized>(system: &S) -> Self {
        let (n, m) = (system.nvars(), system.nparams());
        let z = C64::new(0.0, 0.0);
        let (mut f, mut jac) = (vec![z; n], vec![z; n * n]);
        let lu = column_order(system, &mut f, &mut jac);
        Workspace {
            lu,
            n,
            m,
            x: vec![z; n],
            xs: vec![z; n],
            k: std::array::from_fn(|_| vec![z; n]),
            xser: vec![Series::default(); n],
            pser: vec![Series::default(); m],
            fser: vec![Series::default(); n],
            xser2: vec![Series::default(); n],
            pser2: vec![Series::default(); m],
            fser2: vec![Series::default(); n],
            f,
            jac,
            p: vec![z; m],
            dp: vec![z; m],
            col: vec![z; n],
            rowsum: vec![0.0; n],
        }
    }
}

/// The elimination order of `system`'s Jacobian: its non-zero pattern at a fixed random point
/// (fixed, so that every workspace of a system factors alike and tracking stays bit-identical
/// for any thread count), where a structural non-zero is zero with probability zero. `f` and
/// `jac` are the workspace's buffers, evaluated into.
fn column_order<S: System + ?Sized>(system: &S, f: &mut [C64], jac: &mut [C64]) -> Lu {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x1u64);
    let mut random = |k: usize| -> Vec<C64> {
        (0..k)
            .map(|_| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .collect()
    };
    let (x, p) = (random(system.nvars()), random(system.nparams()));
    system.evaluate(&x, &p, f, jac);
    Lu::sparsest_first(jac, system.nvars())
}
