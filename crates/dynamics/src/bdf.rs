//! # Variable-step, variable-order BDF integrator for stiff ODEs (MODEL.md Sec. 9)
//!
//! The piston secondary-motion state `(e_t, e_b, de_t/dt, de_b/dt)` obeys a
//! stiff ODE `y' = f(t, y)` (the squeeze film damps hard). Every evaluation of
//! `f` solves two lubricating films, costs milliseconds and can fail with a
//! typed error, so this integrator
//!
//! * propagates right-hand-side errors ([`BdfError::Rhs`]) instead of hiding
//!   them behind an infallible closure;
//! * spends as few evaluations of `f` as it can: the Jacobian `J = df/dy` is
//!   formed (analytically through [`OdeSystem::jacobian`] or by forward
//!   differences, `n` extra evaluations) only when Newton's iteration stalls,
//!   and is reused across steps; the iteration matrix `I - c J` is
//!   re-factorised only when `c = h / alpha_k` moved by more than 30 %.
//!
//! ## Method
//!
//! Quasi-constant step-size BDF of orders 1..=5 in backward-difference form,
//! as in Shampine & Reichelt, "The MATLAB ODE Suite", SIAM J. Sci. Comput.
//! 18(1), 1997 (the `ode15s` BDF/NDF family, also SciPy's `BDF`), with the
//! Newton-iteration and Jacobian-reuse policy of CVODE (Hindmarsh et al.,
//! ACM TOMS 31(3), 2005) and LSODE (Hindmarsh 1983, after Byrne & Hindmarsh
//! 1975). Hairer & Wanner, "Solving ODEs II", Sec. III.5 and IV.8, give the
//! theory.
//!
//! With the backward differences `D_j = nabla^j y_n` on the equally spaced
//! grid `t_n, t_n - h, ...`, the order-`k` formula for `y_{n+1}` at
//! `t_{n+1} = t_n + h` is
//!
//! ```text
//!   sum_{j=1..k} (1/j) nabla^j y_{n+1} = h f(t_{n+1}, y_{n+1})      (BDF)
//! ```
//!
//! Writing `y_{n+1} = y_pred + d` with the predictor `y_pred = sum_{j=0..k} D_j`
//! (the interpolating polynomial extrapolated one step), and
//! `gamma_k = sum_{j=1..k} 1/j`, it becomes
//!
//! ```text
//!   d + psi - c f(t_{n+1}, y_pred + d) = 0,
//!   psi = (1/alpha_k) sum_{j=1..k} gamma_j D_j,   c = h / alpha_k,
//!   alpha_k = (1 - kappa_k) gamma_k,
//! ```
//!
//! where `kappa_k = 0` gives the BDF (IMSL DIVPAG's Gear mode) and the
//! Klopfenstein-Shampine `kappa_k` give the NDF ([`Formula::Ndf`]).
//! Newton's iteration solves it with the iteration matrix `M = I - c J`:
//! `M dy = c f(y) - psi - d`, `d += dy`. When `M` was factorised for an older
//! `c_M`, the correction is scaled by `2 / (1 + c / c_M)` (CVODE's rule), which
//! keeps the stiff components converging while `c` drifts.
//!
//! **Local error estimate.** The correction `d = nabla^{k+1} y_{n+1}` measures
//! the principal error term:
//!
//! ```text
//!   err = (kappa_k gamma_k + 1/(k+1)) d,
//!   ||err|| = sqrt( (1/n) sum_i (err_i / (atol_i + rtol |y_{n+1,i}|))^2 ) <= 1.
//! ```
//!
//! **Step size and order.** A step that fails the test is retried with
//! `h <- h max(0.2, s ||err||^{-1/(k+1)})`, `s = 0.9 (2 m + 1)/(2 m + i)`
//! (`m` = 4 Newton iterations allowed, `i` used; fewer iterations, bolder
//! steps). After `k + 1` accepted steps of one size the estimates for orders
//! `k - 1` and `k + 1`, from `D_k` and `D_{k+2} = nabla^{k+2} y_{n+1}`,
//! are compared with the one for order `k`; the order with the largest
//! `||err_q||^{-1/(q+1)}` is taken and the step grows by that factor (at most
//! 10x). The step changes only when the order changes or it would grow by at
//! least 20 % (each change costs a re-interpolation of the differences and may
//! cost a factorisation). A step-size change by `r` re-interpolates the
//! differences exactly: `D <- (R(r) U)^T D`, with
//! `R_ij(r) = prod_{m=1..i} (m - 1 - r j) / m` and `U = R(1)`.
//!
//! **Dense output.** Between `t_n - h` and `t_n` the solution is the
//! interpolating polynomial (Newton's backward-difference form)
//!
//! ```text
//!   y(t_n + s h) = D_0 + sum_{j=1..k} D_j prod_{m=0..j-1} (s + m)/(m + 1).
//! ```
//!
//! **Newton's iteration** (at most 4 iterations) is declared converged when
//! `||dy|| min(1, rho) <= tol_N`, `rho` the convergence rate (carried from
//! step to step as CVODE does, so one evaluation of `f` per step is the usual
//! case), `tol_N` = [`BdfOptions::newton_tol`] (0.1 of the error test); it is declared
//! divergent when the rate is at least 1 or the remaining iterations cannot
//! reach `tol_N` at the observed rate. Divergence with a Jacobian from an
//! earlier step refreshes the Jacobian and retries the same step; divergence
//! with a fresh one halves `h`. A converged iteration that was slow (rate
//! above 0.5) with an old Jacobian marks it for refresh at the next step.
//!
//! Integration runs forward in `t` only (the crank-angle driver never needs
//! to go back). No I/O, no panics on bad input: every misuse is a typed error.

// Index loops over state components and difference rows read like the
// formulas they implement.
#![allow(clippy::needless_range_loop)]

use std::convert::Infallible;

/// Largest order of the formulas.
pub const MAX_ORDER: usize = 5;

/// Newton iterations allowed per attempt (SciPy's and ode15s' choice).
const NEWTON_MAXITER: usize = 4;
/// Smallest step-size factor after a failed error test.
const MIN_FACTOR: f64 = 0.2;
/// Largest step-size growth after an accepted step.
const MAX_FACTOR: f64 = 10.0;
/// An accepted step at unchanged order changes `h` only if it can grow this
/// much (CVODE uses 1.5; 1.2 as ode15s keeps the steps closer to optimal).
const MIN_GROWTH: f64 = 1.2;
/// Re-factorise `I - c J` when `c` moved by more than this fraction.
const REFACTOR_DC: f64 = 0.3;
/// A converged Newton iteration slower than this rate, with a Jacobian from
/// an earlier step, asks for a fresh Jacobian at the next step.
const SLOW_RATE: f64 = 0.5;
/// CVODE's CRDOWN: the carried convergence rate decays by at most this
/// factor per iteration.
const RATE_DECAY: f64 = 0.3;
/// Consecutive failed error tests after which the order is lowered by one.
const ERROR_FAILS_LOWER_ORDER: usize = 3;
/// Attempts (rejected tries) allowed on one step before giving up.
const MAX_ATTEMPTS: usize = 60;

/// Klopfenstein-Shampine NDF coefficients `kappa_k` (Shampine & Reichelt 1997,
/// Table 1); order 5 is the plain BDF.
const NDF_KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// A first-order system `y' = f(t, y)` of fixed dimension.
pub trait OdeSystem {
    /// What an evaluation of the right-hand side can fail with (for the
    /// piston: a film solve that did not converge).
    type Error: std::error::Error + Send + Sync + 'static;

    /// Number of state components `n`.
    fn dim(&self) -> usize;

    /// Evaluates `dydt = f(t, y)`.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Self::Error>;

    /// May fill `jac` with the dense column-major `n x n` Jacobian
    /// `jac[i + j n] = d f_i / d y_j` at `(t, y)` (where `f_y = f(t, y)` is
    /// given so it need not be re-evaluated) and return `true`. The default
    /// returns `false` and the solver forms the Jacobian by forward
    /// differences from `f_y` (`n` more evaluations of `f`).
    fn jacobian(&mut self, t: f64, y: &[f64], f_y: &[f64], jac: &mut [f64]) -> Result<bool, Self::Error> {
        let _ = (t, y, f_y, jac);
        Ok(false)
    }

    /// A step-size limit of the system's own, checked on every step that has
    /// passed the error test: the size of the step from `y_old` to `y_new`
    /// against the largest the system accepts, as a ratio (at most 1:
    /// accept). A step with a ratio above 1 is rejected and retried shorter,
    /// by the factor `0.9 / ratio` (right for a ratio proportional to the
    /// step, as a change of state is; short of the limit for one growing
    /// faster). After an accepted step the next step grows by at most
    /// `sqrt(0.9 / ratio)`: right for a ratio growing with the square of the
    /// step (a second-order defect per unit of a fixed scale, as the
    /// transient film's oil count is where little oil goes through), and a
    /// geometric approach to the limit for a linear one, where growing by
    /// the linear factor would overshoot a faster-growing ratio and throw
    /// the next step away. The piston's films use it for the thesis's
    /// `dh/h` control (Eq. 5.31) and the transient film's oil count. The
    /// default accepts every step.
    fn step_ratio(&mut self, y_old: &[f64], y_new: &[f64]) -> f64 {
        let _ = (y_old, y_new);
        0.0
    }
}

/// Absolute error tolerance: one for all components or one per component
/// (the eccentricities and their rates have very different scales).
#[derive(Debug, Clone, PartialEq)]
pub enum AbsTol {
    Scalar(f64),
    PerComponent(Vec<f64>),
}

/// Which multistep family to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Formula {
    /// Backward differentiation formulas (Gear), as IMSL DIVPAG's Gear mode.
    #[default]
    Bdf,
    /// Klopfenstein-Shampine numerical differentiation formulas (ode15s'
    /// default): about 26 % larger steps at orders 1-4 for slightly smaller
    /// stability regions.
    Ndf,
}

/// Settings of the integrator. Build with struct-update syntax from
/// [`BdfOptions::default`]; [`Bdf::new`] validates them.
#[derive(Debug, Clone, PartialEq)]
pub struct BdfOptions {
    /// Relative tolerance of the local error test (100 eps < rtol < 1).
    pub rtol: f64,
    /// Absolute tolerance(s), positive: choose each to the size below which a
    /// component's value no longer matters.
    pub atol: AbsTol,
    /// First step; `None` chooses it from `f` at the start (one extra
    /// evaluation of `f`).
    pub h_init: Option<f64>,
    /// Smallest step allowed before [`BdfError::StepTooSmall`] (0: only the
    /// round-off limit `16 eps |t|`). Steps clipped to the stop time are exempt.
    pub h_min: f64,
    /// Largest step allowed (may be infinite).
    pub h_max: f64,
    /// Highest order used, 1..=5.
    pub max_order: usize,
    /// Steps allowed in one call of [`Bdf::step_to`].
    pub max_steps: usize,
    /// BDF (default) or NDF.
    pub formula: Formula,
    /// Refresh the Jacobian after this many accepted steps even when Newton's
    /// iteration converges well (`None`: only when it slows or fails).
    pub max_jacobian_age: Option<usize>,
    /// Newton convergence failures allowed on one step before
    /// [`BdfError::NewtonFailed`] (CVODE's default is 10).
    pub max_newton_failures: usize,
    /// Newton's iteration stops when the estimated remaining iteration error
    /// is below this fraction of the local error tolerance, in (0, 1).
    /// 0.1 (CVODE's choice) mostly needs one or two evaluations of `f` per
    /// step; on this crate's test problems 0.01 cost 10-60 % more evaluations
    /// for the same accuracy, 0.3 caused more rejected steps.
    pub newton_tol: f64,
}

impl Default for BdfOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: AbsTol::Scalar(1e-9),
            h_init: None,
            h_min: 0.0,
            h_max: f64::INFINITY,
            max_order: MAX_ORDER,
            max_steps: 50_000,
            formula: Formula::Bdf,
            max_jacobian_age: None,
            max_newton_failures: 10,
            newton_tol: 0.1,
        }
    }
}

impl BdfOptions {
    /// Checks the options for a system of dimension `dim` and returns the
    /// absolute tolerance per component.
    fn validate(&self, dim: usize) -> Result<Vec<f64>, String> {
        if dim == 0 {
            return Err("system dimension must be at least 1".into());
        }
        if !(self.rtol.is_finite() && self.rtol >= 100.0 * f64::EPSILON && self.rtol < 1.0) {
            return Err(format!(
                "rtol = {:e} must lie in [{:e}, 1); tighter than 100 eps cannot be met in f64",
                self.rtol,
                100.0 * f64::EPSILON
            ));
        }
        let atol = match &self.atol {
            AbsTol::Scalar(a) => vec![*a; dim],
            AbsTol::PerComponent(v) => {
                if v.len() != dim {
                    return Err(format!("atol has {} components but the system has {dim}", v.len()));
                }
                v.clone()
            }
        };
        if let Some((i, a)) = atol.iter().enumerate().find(|(_, a)| !(a.is_finite() && **a > 0.0)) {
            return Err(format!(
                "atol[{i}] = {a:e} must be positive and finite (a zero atol leaves the error \
                 test undefined where a component passes through zero)"
            ));
        }
        if !(self.h_min.is_finite() && self.h_min >= 0.0) {
            return Err(format!("h_min = {:e} must be finite and >= 0", self.h_min));
        }
        if self.h_max.is_nan() || self.h_max <= 0.0 {
            return Err(format!("h_max = {:e} must be positive", self.h_max));
        }
        if self.h_min > self.h_max {
            return Err(format!("h_min = {:e} exceeds h_max = {:e}", self.h_min, self.h_max));
        }
        if let Some(h) = self.h_init {
            if !(h.is_finite() && h > 0.0) {
                return Err(format!("h_init = {h:e} must be positive and finite"));
            }
        }
        if !(1..=MAX_ORDER).contains(&self.max_order) {
            return Err(format!("max_order = {} must lie in 1..={MAX_ORDER}", self.max_order));
        }
        if self.max_steps == 0 {
            return Err("max_steps must be at least 1".into());
        }
        if self.max_newton_failures == 0 {
            return Err("max_newton_failures must be at least 1".into());
        }
        if !(self.newton_tol > 0.0 && self.newton_tol < 1.0) {
            return Err(format!("newton_tol = {:e} must lie in (0, 1)", self.newton_tol));
        }
        if self.max_jacobian_age == Some(0) {
            return Err("max_jacobian_age must be at least 1 (or None)".into());
        }
        Ok(atol)
    }
}

/// Failures of the integrator; `E` is the right-hand side's error type.
/// Errors that cannot involve the right-hand side use the default
/// `E = Infallible`; [`BdfError::cast`] widens them.
#[derive(Debug, thiserror::Error)]
pub enum BdfError<E = Infallible> {
    #[error("invalid BDF options: {reason}")]
    InvalidOptions { reason: String },

    #[error("invalid use of the BDF solver: {reason}")]
    InvalidInput { reason: String },

    #[error(
        "BDF step size h = {h:e} at t = {t} fell below h_min = {h_min:e}: the solution may be \
         singular or discontinuous there; loosen rtol/atol, lower h_min, or check the \
         right-hand side for a jump"
    )]
    StepTooSmall { t: f64, h: f64, h_min: f64 },

    #[error(
        "BDF took {max_steps} steps without reaching the output time (now at t = {t}): raise \
         max_steps, loosen rtol/atol, or request outputs closer together"
    )]
    TooManySteps { t: f64, max_steps: usize },

    #[error(
        "BDF Newton iteration failed to converge repeatedly at t = {t} (h = {h:e}, last scaled \
         correction {residual:e}): provide an analytic Jacobian, loosen rtol/atol, or check \
         the right-hand side for discontinuities or non-finite values"
    )]
    NewtonFailed { t: f64, h: f64, residual: f64 },

    #[error("right-hand side failed at t = {t}")]
    Rhs {
        t: f64,
        #[source]
        source: E,
    },
}

impl BdfError<Infallible> {
    /// The same error as a `BdfError<E>` for any right-hand-side error type.
    pub fn cast<E>(self) -> BdfError<E> {
        match self {
            Self::InvalidOptions { reason } => BdfError::InvalidOptions { reason },
            Self::InvalidInput { reason } => BdfError::InvalidInput { reason },
            Self::StepTooSmall { t, h, h_min } => BdfError::StepTooSmall { t, h, h_min },
            Self::TooManySteps { t, max_steps } => BdfError::TooManySteps { t, max_steps },
            Self::NewtonFailed { t, h, residual } => BdfError::NewtonFailed { t, h, residual },
            Self::Rhs { source, .. } => match source {},
        }
    }
}

/// Work counters (cumulative over the solver's life; see [`Bdf::reset_stats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct BdfStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the local error test.
    pub rejected_steps: usize,
    /// Evaluations of `f`, all purposes (start, Newton, difference Jacobians).
    pub rhs_evals: usize,
    /// The part of `rhs_evals` spent on finite-difference Jacobians.
    pub rhs_evals_jacobian: usize,
    /// Jacobians formed (analytic or by differences).
    pub jacobian_evals: usize,
    /// LU factorisations of `I - c J`.
    pub lu_factorizations: usize,
    /// Newton iterations (one linear solve each).
    pub newton_iterations: usize,
    /// Newton convergence failures (each causes a retry).
    pub newton_failures: usize,
    /// Steps rejected by the system's own limit ([`OdeSystem::step_ratio`]).
    pub limited_steps: usize,
}

/// One accepted step, for drivers that watch the step-size history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    /// Time at the end of the step.
    pub t: f64,
    /// Size of the step just taken.
    pub h: f64,
    /// Order of the formula used for it.
    pub order: usize,
    /// Size proposed for the next step.
    pub h_next: f64,
    /// Order proposed for the next step.
    pub order_next: usize,
}

enum NewtonOutcome {
    Converged { iterations: usize, rate: f64, max_ratio: f64 },
    Diverged { residual: f64 },
}

/// Variable-step, variable-order BDF solver (see the module documentation).
#[derive(Debug, Clone)]
pub struct Bdf {
    n: usize,
    opts: BdfOptions,
    atol: Vec<f64>,
    /// `gamma_k = sum 1/j`, `alpha_k = (1 - kappa_k) gamma_k`, error constants.
    gamma: [f64; MAX_ORDER + 2],
    alpha: [f64; MAX_ORDER + 2],
    error_const: [f64; MAX_ORDER + 2],
    newton_tol: f64,

    initialised: bool,
    /// `D_0 = y_n` and `D_1 = h y'_n` set (the first evaluation of `f` done).
    started: bool,
    t: f64,
    h: f64,
    order: usize,
    n_equal_steps: usize,
    /// Backward differences, `D_j` in `diff[j n .. (j + 1) n]`, j = 0..=MAX_ORDER+2.
    diff: Vec<f64>,
    t_stop: Option<f64>,
    last: Option<StepInfo>,

    /// Column-major Jacobian.
    jac: Vec<f64>,
    jac_valid: bool,
    /// Jacobian formed during the current step's attempts.
    jac_current: bool,
    /// Refresh the Jacobian at the start of the next step.
    jac_stale: bool,
    jac_age: usize,
    /// LU factors of `I - lu_c J` (column-major) and row pivots.
    lu: Vec<f64>,
    piv: Vec<usize>,
    lu_c: f64,
    lu_valid: bool,
    /// Carried Newton convergence rate (CVODE's `crate`).
    conv_rate: f64,

    stats: BdfStats,

    // Work vectors.
    y_pred: Vec<f64>,
    psi: Vec<f64>,
    y_new: Vec<f64>,
    corr: Vec<f64>,
    f: Vec<f64>,
    f_pred: Vec<f64>,
    work: Vec<f64>,
    scale: Vec<f64>,
}

impl Bdf {
    /// A solver for systems of dimension `system_dim` with validated options.
    pub fn new(system_dim: usize, options: BdfOptions) -> Result<Self, BdfError> {
        let atol = options.validate(system_dim).map_err(|reason| BdfError::InvalidOptions { reason })?;
        let n = system_dim;
        let mut gamma = [0.0; MAX_ORDER + 2];
        let mut alpha = [0.0; MAX_ORDER + 2];
        let mut error_const = [0.0; MAX_ORDER + 2];
        for k in 1..=MAX_ORDER + 1 {
            gamma[k] = gamma[k - 1] + 1.0 / k as f64;
        }
        for k in 0..=MAX_ORDER + 1 {
            let kappa = match options.formula {
                Formula::Bdf => 0.0,
                Formula::Ndf => NDF_KAPPA.get(k).copied().unwrap_or(0.0),
            };
            alpha[k] = (1.0 - kappa) * gamma[k];
            error_const[k] = kappa * gamma[k] + 1.0 / (k as f64 + 1.0);
        }
        let newton_tol = options.newton_tol;
        Ok(Self {
            n,
            opts: options,
            atol,
            gamma,
            alpha,
            error_const,
            newton_tol,
            initialised: false,
            started: false,
            t: 0.0,
            h: 0.0,
            order: 1,
            n_equal_steps: 0,
            diff: vec![0.0; (MAX_ORDER + 3) * n],
            t_stop: None,
            last: None,
            jac: vec![0.0; n * n],
            jac_valid: false,
            jac_current: false,
            jac_stale: false,
            jac_age: 0,
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            lu_c: 0.0,
            lu_valid: false,
            conv_rate: 1.0,
            stats: BdfStats::default(),
            y_pred: vec![0.0; n],
            psi: vec![0.0; n],
            y_new: vec![0.0; n],
            corr: vec![0.0; n],
            f: vec![0.0; n],
            f_pred: vec![0.0; n],
            work: vec![0.0; n],
            scale: vec![0.0; n],
        })
    }

    /// (Re)starts the integration at `(t0, y0)` with order 1 and a fresh
    /// initial step; the stop time and the counters are kept. The Jacobian
    /// is kept too (the piston driver restarts each cycle from a nearby state).
    pub fn init(&mut self, t0: f64, y0: &[f64]) -> Result<(), BdfError> {
        if y0.len() != self.n {
            return Err(BdfError::InvalidInput {
                reason: format!("y0 has {} components, the solver {}", y0.len(), self.n),
            });
        }
        if !t0.is_finite() || y0.iter().any(|v| !v.is_finite()) {
            return Err(BdfError::InvalidInput { reason: "t0 and y0 must be finite".into() });
        }
        self.diff.iter_mut().for_each(|v| *v = 0.0);
        self.diff[..self.n].copy_from_slice(y0);
        self.t = t0;
        self.h = 0.0;
        self.order = 1;
        self.n_equal_steps = 0;
        self.initialised = true;
        self.started = false;
        self.last = None;
        self.jac_current = false;
        self.lu_valid = false;
        self.conv_rate = 1.0;
        Ok(())
    }

    /// Sets (or clears) a time the integrator must never step past, e.g. the
    /// end of an engine cycle where the load changes. Steps end exactly on it.
    pub fn set_stop_time(&mut self, t_stop: Option<f64>) {
        self.t_stop = t_stop;
    }

    /// The stop time, if set.
    pub fn stop_time(&self) -> Option<f64> {
        self.t_stop
    }

    /// Time reached by the last accepted step.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Solution at [`Bdf::t`].
    pub fn y(&self) -> &[f64] {
        &self.diff[..self.n]
    }

    /// Order proposed for the next step.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Step size proposed for the next step (0 before the first step).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// The last accepted step, if any since [`Bdf::init`].
    pub fn last_step(&self) -> Option<StepInfo> {
        self.last
    }

    /// Work counters.
    pub fn stats(&self) -> BdfStats {
        self.stats
    }

    /// Zeroes the work counters.
    pub fn reset_stats(&mut self) {
        self.stats = BdfStats::default();
    }

    /// Advances to `t_out` with as many internal steps as the tolerances need
    /// (never past the stop time) and writes the solution at `t_out`,
    /// interpolated within the last step, to `y_out`.
    pub fn step_to<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_out: f64,
        y_out: &mut [f64],
    ) -> Result<(), BdfError<S::Error>> {
        self.step_to_with(sys, t_out, y_out, |_| {})
    }

    /// As [`Bdf::step_to`], calling `on_step` after every accepted step.
    pub fn step_to_with<S: OdeSystem, F: FnMut(&StepInfo)>(
        &mut self,
        sys: &mut S,
        t_out: f64,
        y_out: &mut [f64],
        mut on_step: F,
    ) -> Result<(), BdfError<S::Error>> {
        self.check_ready(sys).map_err(BdfError::cast)?;
        if y_out.len() != self.n {
            return Err(BdfError::InvalidInput {
                reason: format!("y_out has {} components, the solver {}", y_out.len(), self.n),
            });
        }
        if !t_out.is_finite() {
            return Err(BdfError::InvalidInput { reason: format!("t_out = {t_out} is not finite") });
        }
        if let Some(ts) = self.t_stop {
            if t_out > ts {
                return Err(BdfError::InvalidInput {
                    reason: format!("t_out = {t_out} lies beyond the stop time {ts}"),
                });
            }
        }
        let mut steps = 0;
        while self.t < t_out {
            if steps >= self.opts.max_steps {
                return Err(BdfError::TooManySteps { t: self.t, max_steps: self.opts.max_steps });
            }
            let info = self.step(sys)?;
            on_step(&info);
            steps += 1;
        }
        self.interpolate(t_out, y_out).map_err(BdfError::cast)
    }

    /// Writes the solution at `t` to `y_out`; `t` must lie within the last
    /// accepted step (or equal the current time).
    pub fn interpolate(&self, t: f64, y_out: &mut [f64]) -> Result<(), BdfError> {
        if !self.initialised {
            return Err(BdfError::InvalidInput { reason: "call init before interpolate".into() });
        }
        if y_out.len() != self.n {
            return Err(BdfError::InvalidInput {
                reason: format!("y_out has {} components, the solver {}", y_out.len(), self.n),
            });
        }
        let t_left = self.last.map_or(self.t, |s| self.t - s.h);
        // Round-off in t - h must not reject the step's own start.
        let slop = 8.0 * f64::EPSILON * self.t.abs().max(t_left.abs());
        if !(t >= t_left - slop && t <= self.t + slop) {
            return Err(BdfError::InvalidInput {
                reason: format!(
                    "t = {t} lies outside the last step [{t_left}, {}]: dense output only \
                     interpolates within it",
                    self.t
                ),
            });
        }
        let n = self.n;
        y_out.copy_from_slice(&self.diff[..n]);
        if t == self.t || !self.started {
            return Ok(());
        }
        // y(t_n + s h) = D_0 + sum_j D_j prod_{m<j} (s + m)/(m + 1).
        let s = (t - self.t) / self.h;
        let mut p = 1.0;
        for j in 1..=self.order {
            p *= (s + (j - 1) as f64) / j as f64;
            let dj = &self.diff[j * n..(j + 1) * n];
            for (yo, d) in y_out.iter_mut().zip(dj) {
                *yo += p * d;
            }
        }
        Ok(())
    }

    /// Takes one accepted step (retrying rejected attempts internally) and
    /// returns what it did. The solver's state stays at the last accepted
    /// step when an error is returned.
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S) -> Result<StepInfo, BdfError<S::Error>> {
        self.check_ready(sys).map_err(BdfError::cast)?;
        if let Some(ts) = self.t_stop {
            if self.t >= ts {
                return Err(BdfError::InvalidInput {
                    reason: format!("already at the stop time {ts}: move or clear it before stepping on"),
                });
            }
        }
        if !self.started {
            self.start(sys)?;
        }
        let n = self.n;
        let rtol = self.opts.rtol;
        let mut newton_fails = 0;
        let mut rhs_failure: Option<BdfError<S::Error>> = None;
        let mut error_fails = 0;
        let mut attempts = 0;
        loop {
            attempts += 1;
            let h_floor = self.h_floor();
            if attempts > MAX_ATTEMPTS {
                return Err(BdfError::StepTooSmall { t: self.t, h: self.h, h_min: h_floor });
            }
            // Never step past the stop time: shorten the step onto it.
            let mut clipped = false;
            if let Some(ts) = self.t_stop {
                let remaining = ts - self.t;
                if self.h >= remaining {
                    if self.h != remaining {
                        self.rescale(remaining / self.h);
                        self.n_equal_steps = 0;
                    }
                    clipped = true;
                }
            }
            if !clipped && self.h < h_floor {
                // Shrunk to nothing by a right-hand side that keeps failing:
                // its error says more than the step size does.
                if let Some(e) = rhs_failure.take() {
                    return Err(e);
                }
                return Err(BdfError::StepTooSmall { t: self.t, h: self.h, h_min: h_floor });
            }
            let t_new = match (clipped, self.t_stop) {
                (true, Some(ts)) => ts,
                _ => self.t + self.h,
            };
            let k = self.order;
            let c = self.h / self.alpha[k];

            // Predictor y_pred = sum_{j<=k} D_j, psi = sum gamma_j D_j / alpha_k.
            for i in 0..n {
                let mut yp = 0.0;
                let mut ps = 0.0;
                for j in 0..=k {
                    let d = self.diff[j * n + i];
                    yp += d;
                    if j >= 1 {
                        ps += self.gamma[j] * d;
                    }
                }
                self.y_pred[i] = yp;
                self.psi[i] = ps / self.alpha[k];
                self.scale[i] = self.atol[i] + rtol * yp.abs();
            }

            let mut f_pred_ready = false;
            let age_limit = self.opts.max_jacobian_age.is_some_and(|a| self.jac_age >= a);
            if !self.jac_current && (!self.jac_valid || self.jac_stale || age_limit) {
                self.eval_f_pred(sys, t_new)?;
                f_pred_ready = true;
                if all_finite(&self.f_pred) {
                    self.eval_jacobian(sys, t_new)?;
                }
            }

            let outcome = loop {
                if !all_finite(&self.f_pred) && f_pred_ready {
                    break NewtonOutcome::Diverged { residual: f64::INFINITY };
                }
                let refactor = !self.lu_valid || (c / self.lu_c - 1.0).abs() > REFACTOR_DC;
                if refactor && !self.factorize(c) {
                    break NewtonOutcome::Diverged { residual: f64::INFINITY };
                }
                let result = match self.newton(sys, t_new, c, &mut f_pred_ready) {
                    Ok(r) => r,
                    // A right-hand side that fails at a Newton iterate (for
                    // the piston: a film that does not converge at a state
                    // the corrector overshot to) is treated like a diverged
                    // iteration: the step is retried shorter, and the error
                    // is returned only when retries run out.
                    Err(BdfError::Rhs { t, source }) => {
                        rhs_failure = Some(BdfError::Rhs { t, source });
                        break NewtonOutcome::Diverged { residual: f64::INFINITY };
                    }
                    Err(e) => return Err(e),
                };
                match result {
                    NewtonOutcome::Diverged { .. } if !self.jac_current => {
                        // An old Jacobian may be the culprit: refresh it at
                        // this step's predictor and retry the same step.
                        if !f_pred_ready {
                            self.eval_f_pred(sys, t_new)?;
                            f_pred_ready = true;
                        }
                        if !all_finite(&self.f_pred) {
                            break result;
                        }
                        self.eval_jacobian(sys, t_new)?;
                    }
                    _ => break result,
                }
            };

            let (iterations, rate, max_ratio) = match outcome {
                NewtonOutcome::Diverged { residual } => {
                    newton_fails += 1;
                    self.stats.newton_failures += 1;
                    if newton_fails >= self.opts.max_newton_failures {
                        if let Some(e) = rhs_failure.take() {
                            return Err(e);
                        }
                        return Err(BdfError::NewtonFailed { t: self.t, h: self.h, residual });
                    }
                    self.rescale(0.5);
                    self.n_equal_steps = 0;
                    continue;
                }
                NewtonOutcome::Converged { iterations, rate, max_ratio } => (iterations, rate, max_ratio),
            };

            // Local error test on err = C_k d, weighted by the new solution.
            for i in 0..n {
                self.scale[i] = self.atol[i] + rtol * self.y_new[i].abs();
            }
            let error_norm = self.error_const[k] * rms_scaled(&self.corr, &self.scale);
            let safety = 0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iterations) as f64;
            // NaN fails the test too.
            if error_norm.is_nan() || error_norm > 1.0 {
                error_fails += 1;
                self.stats.rejected_steps += 1;
                let factor = if error_norm.is_finite() {
                    MIN_FACTOR.max(safety * error_norm.powf(-1.0 / (k as f64 + 1.0)))
                } else {
                    MIN_FACTOR
                };
                // Repeated failures: the higher-order differences are
                // unreliable (e.g. after a jump in f); drop an order.
                if error_fails >= ERROR_FAILS_LOWER_ORDER && self.order > 1 {
                    self.order -= 1;
                }
                self.rescale(factor);
                self.n_equal_steps = 0;
                continue;
            }

            // The system's own step limit.
            let ratio = sys.step_ratio(&self.diff[..n], &self.y_new);
            if ratio.is_nan() || ratio > 1.0 {
                self.stats.limited_steps += 1;
                let factor = if ratio.is_finite() { (0.9 / ratio).clamp(MIN_FACTOR, 0.9) } else { MIN_FACTOR };
                self.rescale(factor);
                self.n_equal_steps = 0;
                continue;
            }

            // Accept: update the differences. D_{k+2} = d - D_{k+1},
            // D_{k+1} = d, D_j += D_{j+1} for j = k..0.
            let h_taken = self.h;
            self.t = t_new;
            for i in 0..n {
                let d = self.corr[i];
                self.diff[(k + 2) * n + i] = d - self.diff[(k + 1) * n + i];
                self.diff[(k + 1) * n + i] = d;
            }
            for j in (0..=k).rev() {
                for i in 0..n {
                    self.diff[j * n + i] += self.diff[(j + 1) * n + i];
                }
            }
            self.n_equal_steps += 1;
            self.stats.steps += 1;
            self.conv_rate = rate;
            self.jac_age += 1;
            if max_ratio > SLOW_RATE {
                if self.jac_current {
                    // The Jacobian is fresh; a slow rate then comes from the
                    // stale factorisation or strong nonlinearity.
                    self.lu_valid = false;
                } else {
                    self.jac_stale = true;
                }
            }
            self.jac_current = false;

            // Order and step-size selection after k + 1 equal steps.
            if self.n_equal_steps > k {
                let err_m = if k > 1 {
                    self.error_const[k - 1] * rms_scaled(&self.diff[k * n..(k + 1) * n], &self.scale)
                } else {
                    f64::INFINITY
                };
                let err_p = if k < self.opts.max_order {
                    self.error_const[k + 1] * rms_scaled(&self.diff[(k + 2) * n..(k + 3) * n], &self.scale)
                } else {
                    f64::INFINITY
                };
                let kf = k as f64;
                let factors = [growth(err_m, kf), growth(error_norm, kf + 1.0), growth(err_p, kf + 2.0)];
                let mut best = 1;
                for q in [0, 2] {
                    if factors[q] > factors[best] {
                        best = q;
                    }
                }
                let factor = (safety * factors[best]).min(MAX_FACTOR);
                if best != 1 || factor >= MIN_GROWTH {
                    self.order = k + best - 1;
                    self.rescale(factor);
                    self.n_equal_steps = 0;
                }
            }
            // Keep the next step within the system's limit, assuming the
            // ratio grows with the square of the step (see `step_ratio`).
            if ratio > 0.0 && self.h > h_taken * (0.9 / ratio).sqrt() {
                let target = (h_taken * (0.9 / ratio).sqrt()).max(h_taken * MIN_FACTOR);
                if target < self.h {
                    self.rescale(target / self.h);
                    self.n_equal_steps = 0;
                }
            }
            if self.h > self.opts.h_max {
                self.rescale(self.opts.h_max / self.h);
                self.n_equal_steps = 0;
            }
            let info = StepInfo { t: self.t, h: h_taken, order: k, h_next: self.h, order_next: self.order };
            self.last = Some(info);
            return Ok(info);
        }
    }

    fn check_ready<S: OdeSystem>(&self, sys: &S) -> Result<(), BdfError> {
        if !self.initialised {
            return Err(BdfError::InvalidInput { reason: "call init(t0, y0) before stepping".into() });
        }
        if sys.dim() != self.n {
            return Err(BdfError::InvalidInput {
                reason: format!("system has dimension {}, the solver was built for {}", sys.dim(), self.n),
            });
        }
        Ok(())
    }

    /// Smallest step before StepTooSmall: h_min, and the round-off limit.
    fn h_floor(&self) -> f64 {
        self.opts.h_min.max(16.0 * f64::EPSILON * self.t.abs()).max(f64::MIN_POSITIVE)
    }

    /// First evaluation of f, initial step (Hairer, Norsett & Wanner I,
    /// Sec. II.4, for order 1, as SciPy), D_1 = h f(t0, y0).
    fn start<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), BdfError<S::Error>> {
        let n = self.n;
        let t0 = self.t;
        let y0 = self.diff[..n].to_vec();
        let mut f0 = vec![0.0; n];
        self.call_rhs(sys, t0, &y0, &mut f0)?;
        if !all_finite(&f0) {
            return Err(BdfError::InvalidInput {
                reason: format!("the right-hand side is not finite at the initial point t = {t0}"),
            });
        }
        let mut h = match self.opts.h_init {
            Some(h) => h,
            None => {
                for i in 0..n {
                    self.scale[i] = self.atol[i] + self.opts.rtol * y0[i].abs();
                }
                let d0 = rms_scaled(&y0, &self.scale);
                let d1 = rms_scaled(&f0, &self.scale);
                let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
                let h0 = h0.min(self.opts.h_max);
                let y1: Vec<f64> = y0.iter().zip(&f0).map(|(y, f)| y + h0 * f).collect();
                let mut f1 = vec![0.0; n];
                self.call_rhs(sys, t0 + h0, &y1, &mut f1)?;
                for i in 0..n {
                    self.work[i] = f1[i] - f0[i];
                }
                let d2 = rms_scaled(&self.work, &self.scale) / h0;
                let h1 = if !d2.is_finite() {
                    h0 * 1e-3
                } else if d1 <= 1e-15 && d2 <= 1e-15 {
                    (h0 * 1e-3).max(1e-6)
                } else {
                    (0.01 / d1.max(d2)).sqrt()
                };
                (100.0 * h0).min(h1)
            }
        };
        h = h.min(self.opts.h_max);
        if let Some(ts) = self.t_stop {
            if ts > t0 {
                h = h.min(ts - t0);
            }
        }
        self.h = h;
        for i in 0..n {
            self.diff[n + i] = h * f0[i];
        }
        self.order = 1;
        self.n_equal_steps = 0;
        self.started = true;
        Ok(())
    }

    fn call_rhs<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f: &mut [f64],
    ) -> Result<(), BdfError<S::Error>> {
        self.stats.rhs_evals += 1;
        sys.rhs(t, y, f).map_err(|source| BdfError::Rhs { t, source })
    }

    fn eval_f_pred<S: OdeSystem>(&mut self, sys: &mut S, t: f64) -> Result<(), BdfError<S::Error>> {
        let y = std::mem::take(&mut self.y_pred);
        let mut f = std::mem::take(&mut self.f_pred);
        let r = self.call_rhs(sys, t, &y, &mut f);
        self.y_pred = y;
        self.f_pred = f;
        r
    }

    /// Jacobian at (t, y_pred) with f_pred = f(t, y_pred): analytic if the
    /// system offers it, else forward differences with CVODE's increment
    /// `dy_j = max(sqrt(eps) |y_j|, r0 / w_j)`, `w_j = 1/(atol_j + rtol |y_j|)`,
    /// `r0 = 1000 |h| eps n ||f||_w` (large enough that the difference is
    /// not round-off, small enough to resolve the local slope).
    fn eval_jacobian<S: OdeSystem>(&mut self, sys: &mut S, t: f64) -> Result<(), BdfError<S::Error>> {
        let n = self.n;
        self.stats.jacobian_evals += 1;
        let analytic =
            sys.jacobian(t, &self.y_pred, &self.f_pred, &mut self.jac).map_err(|source| BdfError::Rhs { t, source })?;
        if !analytic {
            let rtol = self.opts.rtol;
            let mut ytmp = self.y_pred.clone();
            let mut ftmp = vec![0.0; n];
            let mut fnorm2 = 0.0;
            for i in 0..n {
                let w = self.f_pred[i] / (self.atol[i] + rtol * self.y_pred[i].abs());
                fnorm2 += w * w;
            }
            let fnorm = (fnorm2 / n as f64).sqrt();
            let r0 = if fnorm > 0.0 { 1000.0 * self.h.abs() * f64::EPSILON * n as f64 * fnorm } else { 1.0 };
            let srur = f64::EPSILON.sqrt();
            for j in 0..n {
                let yj = self.y_pred[j];
                let ewt_inv = self.atol[j] + rtol * yj.abs();
                let inc = (srur * yj.abs()).max(r0 * ewt_inv);
                ytmp[j] = yj + inc;
                // The increment actually represented in f64.
                let inc = ytmp[j] - yj;
                self.stats.rhs_evals_jacobian += 1;
                self.call_rhs(sys, t, &ytmp, &mut ftmp)?;
                for i in 0..n {
                    self.jac[i + j * n] = (ftmp[i] - self.f_pred[i]) / inc;
                }
                ytmp[j] = yj;
            }
        }
        self.jac_valid = true;
        self.jac_current = true;
        self.jac_stale = false;
        self.jac_age = 0;
        self.lu_valid = false;
        Ok(())
    }

    /// LU with partial pivoting of `I - c J`; false if singular.
    fn factorize(&mut self, c: f64) -> bool {
        let n = self.n;
        self.stats.lu_factorizations += 1;
        for (m, j) in self.lu.iter_mut().zip(&self.jac) {
            *m = -c * j;
        }
        for i in 0..n {
            self.lu[i + i * n] += 1.0;
        }
        let ok = lu_factor(&mut self.lu, &mut self.piv, n);
        self.lu_valid = ok;
        self.lu_c = c;
        // CVODE resets its rate estimate after each setup.
        self.conv_rate = 1.0;
        ok
    }

    /// Newton's iteration for d + psi - c f(t, y_pred + d) = 0. Leaves the
    /// solution in `y_new` and the correction d in `corr`.
    fn newton<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        c: f64,
        f_pred_ready: &mut bool,
    ) -> Result<NewtonOutcome, BdfError<S::Error>> {
        let n = self.n;
        let tol = self.newton_tol;
        let gamrat = c / self.lu_c;
        let correction_scale = if gamrat != 1.0 { 2.0 / (1.0 + gamrat) } else { 1.0 };
        self.y_new.copy_from_slice(&self.y_pred);
        self.corr.iter_mut().for_each(|v| *v = 0.0);
        let mut rate = self.conv_rate;
        let mut max_ratio: f64 = 0.0;
        let mut dy_norm_old = 0.0;
        for k in 0..NEWTON_MAXITER {
            if k == 0 && *f_pred_ready {
                self.f.copy_from_slice(&self.f_pred);
            } else {
                let y = std::mem::take(&mut self.y_new);
                let mut f = std::mem::take(&mut self.f);
                let r = self.call_rhs(sys, t, &y, &mut f);
                self.y_new = y;
                self.f = f;
                r?;
                if k == 0 {
                    self.f_pred.copy_from_slice(&self.f);
                    *f_pred_ready = true;
                }
            }
            if !all_finite(&self.f) {
                return Ok(NewtonOutcome::Diverged { residual: f64::INFINITY });
            }
            for i in 0..n {
                self.work[i] = c * self.f[i] - self.psi[i] - self.corr[i];
            }
            lu_solve(&self.lu, &self.piv, n, &mut self.work);
            if correction_scale != 1.0 {
                self.work.iter_mut().for_each(|v| *v *= correction_scale);
            }
            self.stats.newton_iterations += 1;
            let dy_norm = rms_scaled(&self.work, &self.scale);
            if !dy_norm.is_finite() {
                return Ok(NewtonOutcome::Diverged { residual: dy_norm });
            }
            if k > 0 {
                let ratio = dy_norm / dy_norm_old;
                max_ratio = max_ratio.max(ratio);
                if ratio >= 1.0 || ratio.powi((NEWTON_MAXITER - k) as i32) / (1.0 - ratio) * dy_norm > tol {
                    return Ok(NewtonOutcome::Diverged { residual: dy_norm });
                }
                rate = (RATE_DECAY * rate).max(ratio);
            }
            for i in 0..n {
                self.y_new[i] += self.work[i];
                self.corr[i] += self.work[i];
            }
            if dy_norm == 0.0 || dy_norm * rate.min(1.0) <= tol {
                return Ok(NewtonOutcome::Converged { iterations: k + 1, rate, max_ratio });
            }
            dy_norm_old = dy_norm;
        }
        Ok(NewtonOutcome::Diverged { residual: dy_norm_old })
    }

    /// Changes h by `factor`, re-interpolating the differences of the
    /// current order onto the new grid: D <- (R(factor) U)^T D.
    fn rescale(&mut self, factor: f64) {
        let k = self.order;
        let n = self.n;
        let r = compute_r(k, factor);
        let u = compute_r(k, 1.0);
        let mut ru = [[0.0; MAX_ORDER + 2]; MAX_ORDER + 2];
        for i in 0..=k {
            for j in 0..=k {
                ru[i][j] = (0..=k).map(|m| r[i][m] * u[m][j]).sum();
            }
        }
        let mut new = vec![0.0; (k + 1) * n];
        for j in 0..=k {
            for m in 0..=k {
                let w = ru[m][j];
                if w != 0.0 {
                    for i in 0..n {
                        new[j * n + i] += w * self.diff[m * n + i];
                    }
                }
            }
        }
        self.diff[..(k + 1) * n].copy_from_slice(&new);
        self.h *= factor;
    }
}

/// R_ij(r) = prod_{m=1..i} (m - 1 - r j)/m, R_0j = 1, R_i0 = 0 (i >= 1).
fn compute_r(k: usize, r: f64) -> [[f64; MAX_ORDER + 2]; MAX_ORDER + 2] {
    let mut m = [[0.0; MAX_ORDER + 2]; MAX_ORDER + 2];
    for j in 0..=k {
        m[0][j] = 1.0;
    }
    for i in 1..=k {
        for j in 1..=k {
            m[i][j] = m[i - 1][j] * ((i as f64 - 1.0 - r * j as f64) / i as f64);
        }
    }
    m
}

/// Step growth `err^{-1/p}` allowed by an error estimate (0 when unknown).
fn growth(err: f64, p: f64) -> f64 {
    if err.is_nan() || err == f64::INFINITY {
        0.0
    } else if err == 0.0 {
        f64::INFINITY
    } else {
        err.powf(-1.0 / p)
    }
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Weighted RMS norm sqrt(mean((v_i / scale_i)^2)).
fn rms_scaled(v: &[f64], scale: &[f64]) -> f64 {
    let s: f64 = v.iter().zip(scale).map(|(a, w)| (a / w) * (a / w)).sum();
    (s / v.len() as f64).sqrt()
}

/// In-place LU factorisation with partial pivoting of a column-major n x n
/// matrix; false if a pivot is zero or not finite.
fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut big = a[k + k * n].abs();
        for i in k + 1..n {
            let v = a[i + k * n].abs();
            if v > big {
                big = v;
                p = i;
            }
        }
        if !(big > 0.0 && big.is_finite()) {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let inv = 1.0 / a[k + k * n];
        for i in k + 1..n {
            a[i + k * n] *= inv;
        }
        for j in k + 1..n {
            let akj = a[k + j * n];
            if akj != 0.0 {
                for i in k + 1..n {
                    a[i + j * n] -= a[i + k * n] * akj;
                }
            }
        }
    }
    true
}

/// Solves A x = b with the factors of [`lu_factor`]; b is overwritten by x.
fn lu_solve(a: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            for i in j + 1..n {
                b[i] -= a[i + j * n] * bj;
            }
        }
    }
    for j in (0..n).rev() {
        b[j] /= a[j + j * n];
        let bj = b[j];
        for i in 0..j {
            b[i] -= a[i + j * n] * bj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        // [[0, 2], [3, 1]] x = [4, 5] -> x = [1, 2] (needs a row swap).
        let mut a = vec![0.0, 3.0, 2.0, 1.0];
        let mut piv = vec![0; 2];
        assert!(lu_factor(&mut a, &mut piv, 2));
        let mut b = vec![4.0, 5.0];
        lu_solve(&a, &piv, 2, &mut b);
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn rescaling_preserves_the_interpolating_polynomial() {
        // Differences of y = t^2 on the grid 0, -1, -2 (h = 1): D0 = 0,
        // D1 = 0 - 1 = -1, D2 = 0 - 2(1) + 4 = 2; halving h must give the
        // differences on 0, -0.5, -1: D1 = -0.25, D2 = 0.5.
        let mut s = Bdf::new(1, BdfOptions::default()).unwrap();
        s.init(0.0, &[0.0]).unwrap();
        s.started = true;
        s.order = 2;
        s.h = 1.0;
        s.diff[..3].copy_from_slice(&[0.0, -1.0, 2.0]);
        s.rescale(0.5);
        assert!((s.diff[1] + 0.25).abs() < 1e-15, "{:?}", &s.diff[..3]);
        assert!((s.diff[2] - 0.5).abs() < 1e-15, "{:?}", &s.diff[..3]);
    }
}
