//! Per-thread scratch memory of the tracker: every buffer a path needs, allocated once.

use super::{Series, System, C64};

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
    pub(crate) piv: Vec<usize>,
    /// Parameters `p(t)` and velocity `dp/dt`.
    pub(crate) p: Vec<C64>,
    pub(crate) dp: Vec<C64>,
    /// Condition-estimate scratch.
    pub(crate) col: Vec<C64>,
    pub(crate) rowsum: Vec<f64>,
}

impl Workspace {
    /// Buffers for `system` (sizes `nvars()` and `nparams()`).
    pub fn new<S: System + ?Sized>(system: &S) -> Self {
        let (n, m) = (system.nvars(), system.nparams());
        let z = C64::new(0.0, 0.0);
        Workspace {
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
            f: vec![z; n],
            jac: vec![z; n * n],
            piv: vec![0; n],
            p: vec![z; m],
            dp: vec![z; m],
            col: vec![z; n],
            rowsum: vec![0.0; n],
        }
    }
}
