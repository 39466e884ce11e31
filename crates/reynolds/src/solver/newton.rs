//! The nonlinear solves: one linear solve for the legacy models, the
//! semismooth Newton for the complementarity models.
//!
//! * `None` and `HalfSommerfeld` ([`solve_linear`]): `theta = 1`, one solve of
//!   `R~(q) = 0`, then (half-Sommerfeld) clip `q < q_cav`.
//! * `Reynolds`: `q - q_cav >= 0, R~ >= 0, (q - q_cav) R~ = 0`.
//! * `Jfo`: `R~(q, theta) = 0` with `q - q_cav >= 0, 1 - theta >= 0,
//!   (q - q_cav)(1 - theta) = 0`.
//!
//! The complementarity is written with a function `phi(a, b)` that vanishes
//! exactly on the complementarity set ([`Ncp`]): first `min(a, b)` (the
//! primal-dual active-set method, exact once no node changes side), then, if
//! that cycles, the Fischer-Burmeister function
//!
//! ```text
//! phi(a, b) = a + b - sqrt(a^2 + b^2),
//! ```
//!
//! with an Armijo line search on the merit `|R~|^2 + |phi|^2`. For JFO the
//! complementarity row of a node holds only its own `q` and `theta`, so the
//! Newton step eliminates, per node, the unknown with the smaller `phi`
//! derivative (Schur complement, Woloszynski et al. 2015) and solves one
//! unknown per node on the five-point pattern.

use super::assemble::System;
use crate::sparse::SparseLu;
use crate::FilmError;

/// Newton workspace, one entry per unknown.
pub(super) struct Work {
    pub(super) res: Vec<f64>,
    pub(super) fb: Vec<f64>,
    pub(super) res_t: Vec<f64>,
    pub(super) fb_t: Vec<f64>,
    pub(super) q_t: Vec<f64>,
    pub(super) th_t: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) dth: Vec<f64>,
    pub(super) ga: Vec<f64>,
    pub(super) gb: Vec<f64>,
    pub(super) eliminate_theta: Vec<bool>,
}

impl Work {
    pub(super) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            res: v(),
            fb: v(),
            res_t: v(),
            fb_t: v(),
            q_t: v(),
            th_t: v(),
            z: v(),
            dth: v(),
            ga: v(),
            gb: v(),
            eliminate_theta: vec![true; n],
        }
    }
}

#[derive(Clone, Copy)]
pub(super) struct Limits {
    /// Scaled cavitation pressure.
    pub(super) qc: f64,
    pub(super) tol: f64,
    pub(super) max_iterations: usize,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `None` and `half-sommerfeld`: one linear solve with `theta = 1`.
pub(super) fn solve_linear(
    sys: &System,
    lu: &mut SparseLu,
    w: &mut Work,
    q: &mut [f64],
    th: &mut [f64],
    clip: bool,
    lim: Limits,
) -> Result<usize, FilmError> {
    let n = sys.n();
    for c in 0..n {
        for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
            lu.values[e] = sys.scale[sys.row_idx[e]] * sys.p_scale * sys.a[e];
        }
    }
    lu.factorize()?;
    // theta = 1: the film-fraction terms join the constant part (for the
    // legacy models they are already folded into r0).
    w.z.copy_from_slice(&sys.r0);
    if sys.jfo {
        for c in 0..n {
            for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                w.z[sys.row_idx[e]] += sys.b[e];
            }
        }
    }
    for u in 0..n {
        w.z[u] *= -sys.scale[u];
    }
    lu.solve_in_place(&mut w.z)?;
    q.copy_from_slice(&w.z);
    if clip {
        for (u, v) in q.iter_mut().enumerate() {
            if !sys.fixed[u] && *v < lim.qc {
                *v = lim.qc;
            }
        }
    }
    th.iter_mut().for_each(|t| *t = 1.0);
    Ok(1)
}

/// Armijo sufficient-decrease factor of the line search.
const ARMIJO: f64 = 1e-4;
/// Diagonal added to the film-fraction column of a ruptured node, in units
/// of the scaled matrix (whose rows are of order one).
pub(super) const THETA_REGULARISATION: f64 = 1e-10;

/// Smallest line-search step before the step is taken anyway.
const MIN_STEP: f64 = 1e-10;
/// Shortest active-set step tried before the iteration is taken to cycle.
const MIN_STEP_ACTIVE_SET: f64 = 1.0 / 64.0;

/// Nonlinear complementarity function: `phi(a, b) = 0` iff `a, b >= 0, ab = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Ncp {
    /// `min(a, b)`: its Newton method is the primal-dual active-set method.
    Min,
    /// `a + b - sqrt(a^2 + b^2)`: smooth away from the origin, so a line
    /// search on its merit function converges globally.
    FischerBurmeister,
}

impl Ncp {
    #[inline]
    fn value(self, a: f64, b: f64) -> f64 {
        match self {
            Self::Min => a.min(b),
            Self::FischerBurmeister => fischer_burmeister(a, b),
        }
    }

    /// Partial derivatives (in `a`, in `b`).
    #[inline]
    fn derivatives(self, a: f64, b: f64) -> (f64, f64) {
        match self {
            Self::Min => {
                if a < b {
                    (1.0, 0.0)
                } else {
                    (0.0, 1.0)
                }
            }
            Self::FischerBurmeister => fb_derivatives(a, b),
        }
    }
}

/// Active-set iterations after which the iteration is taken to cycle and
/// hands over to the line-searched Fischer-Burmeister phase. Its merit is not
/// monotone (a wrong guess of the ruptured zone gives wild film fractions for
/// one iteration), so only the count is watched; a starved 60 x 30 inlet
/// needed 11.
const ACTIVE_SET_LIMIT: usize = 30;

/// Semismooth Newton for the two complementarity models.
///
/// * `jfo = false` (Reynolds condition): unknown `q = p / P`, complementarity
///   between `q - q_cav` and the scaled mass residual `R~(q)`.
/// * `jfo = true` (JFO): unknowns `q` and `theta`, `R~(q, theta) = 0` and
///   complementarity between `q - q_cav` and `1 - theta`.
///
/// The iteration starts with the `min` function, i.e. the primal-dual
/// active-set method: a full step solves the mass balance exactly with each
/// node either full (`theta = 1`) or ruptured (`p = p_cav`), and the method
/// ends, exactly, as soon as no node changes side; for the M-matrices of a
/// smooth film it converges in a few iterations from the half-Sommerfeld
/// start. Steps that raise the merit `|R|^2 + |min|^2` are shortened
/// (Armijo); when even a 1/64 step does not lower it, or after
/// [`ACTIVE_SET_LIMIT`] iterations, the active-set iteration is cycling
/// (seen with waviness, whose Couette height differs from its volume height,
/// so the matrix is no M-matrix), and it continues with the
/// Fischer-Burmeister function and an Armijo line search.
pub(super) fn newton(
    sys: &System,
    lu: &mut SparseLu,
    w: &mut Work,
    q: &mut [f64],
    th: &mut [f64],
    lim: Limits,
    jfo: bool,
) -> Result<usize, FilmError> {
    let n = sys.n();
    let p = sys.p_scale;
    if !jfo {
        th.iter_mut().for_each(|t| *t = 1.0);
    }
    let evaluate = |ncp: Ncp, q: &[f64], th: &[f64], res: &mut [f64], g: &mut [f64]| -> f64 {
        sys.residual(q, th, res);
        let mut m = 0.0;
        for u in 0..n {
            g[u] = if jfo {
                m += res[u] * res[u];
                ncp.value(q[u] - lim.qc, 1.0 - th[u])
            } else if sys.fixed[u] {
                res[u]
            } else {
                ncp.value(q[u] - lim.qc, res[u])
            };
            m += g[u] * g[u];
        }
        0.5 * m
    };
    let mut ncp = Ncp::Min;
    let mut psi = evaluate(ncp, q, th, &mut w.res, &mut w.fb);
    for iter in 0..=lim.max_iterations {
        let comp = max_abs(&w.fb);
        let mass = if jfo {
            max_abs(&w.res)
        } else {
            // Only where the film is full must the residual vanish.
            (0..n).filter(|&u| q[u] > lim.qc).fold(0.0f64, |m, u| m.max(w.res[u].abs()))
        };
        if (!jfo || mass <= lim.tol) && comp <= lim.tol {
            return Ok(iter);
        }
        if iter == lim.max_iterations {
            return Err(FilmError::NotConverged {
                iterations: iter,
                mass_residual: mass,
                complementarity_residual: comp,
                tolerance: lim.tol,
            });
        }
        if jfo {
            for u in 0..n {
                let (ga, gb) = ncp.derivatives(q[u] - lim.qc, 1.0 - th[u]);
                w.ga[u] = ga;
                w.gb[u] = gb;
                w.eliminate_theta[u] = gb >= ga;
                w.z[u] = -w.res[u];
            }
            // Column c of the reduced matrix is alpha P A(:, c) + beta B(:, c),
            // row-scaled; the eliminated increment's known part goes to the rhs.
            for c in 0..n {
                let (ga, gb, g) = (w.ga[c], w.gb[c], w.fb[c]);
                let (alpha, beta, wa, wb) =
                    if w.eliminate_theta[c] { (1.0, ga / gb, 0.0, -g / gb) } else { (gb / ga, 1.0, g / ga, 0.0) };
                // A ruptured node that neither moves oil nor stores it (no
                // sliding, no squeeze) has an empty film-fraction column; a
                // tiny diagonal keeps the step defined (theta unchanged when
                // nothing acts on it, a jump to a full film when something
                // does) without changing any converged solution.
                let regularise = if w.eliminate_theta[c] { 0.0 } else { THETA_REGULARISATION };
                for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                    let r = sys.row_idx[e];
                    let s = sys.scale[r];
                    let (a, b) = (p * sys.a[e], sys.b[e]);
                    lu.values[e] = s * (alpha * a + beta * b) + if r == c { regularise } else { 0.0 };
                    w.z[r] += s * (wa * a + wb * b);
                }
            }
        } else {
            // Rows: ga e_k + gw s_k P A(k, :).
            for u in 0..n {
                let (ga, gw) = if sys.fixed[u] { (0.0, 1.0) } else { ncp.derivatives(q[u] - lim.qc, w.res[u]) };
                w.ga[u] = ga;
                w.gb[u] = gw;
                w.z[u] = -w.fb[u];
            }
            for c in 0..n {
                for e in sys.col_ptr[c]..sys.col_ptr[c + 1] {
                    let r = sys.row_idx[e];
                    let diag = if r == c { w.ga[r] } else { 0.0 };
                    lu.values[e] = w.gb[r] * sys.scale[r] * p * sys.a[e] + diag;
                }
            }
        }
        lu.factorize()?;
        lu.solve_in_place(&mut w.z)?;
        if jfo {
            for u in 0..n {
                let (ga, gb, g) = (w.ga[u], w.gb[u], w.fb[u]);
                if w.eliminate_theta[u] {
                    w.dth[u] = (g + ga * w.z[u]) / gb;
                } else {
                    w.dth[u] = w.z[u];
                    w.z[u] = (gb * w.dth[u] - g) / ga;
                }
            }
        } else {
            w.dth.iter_mut().for_each(|d| *d = 0.0);
        }
        let mut t = 1.0;
        let mut stalled = false;
        loop {
            for u in 0..n {
                w.q_t[u] = q[u] + t * w.z[u];
                w.th_t[u] = th[u] + t * w.dth[u];
            }
            let psi_t = evaluate(ncp, &w.q_t, &w.th_t, &mut w.res_t, &mut w.fb_t);
            let decreased = psi_t <= (1.0 - ARMIJO * t) * psi;
            if ncp == Ncp::Min && !decreased && t < MIN_STEP_ACTIVE_SET {
                // The active-set step does not lower the merit even when
                // shortened: it is cycling between two guesses of the
                // ruptured zone. Hand over to Fischer-Burmeister.
                stalled = true;
                break;
            }
            let accept = decreased || (ncp == Ncp::FischerBurmeister && t < MIN_STEP);
            if accept {
                psi = psi_t;
                q.copy_from_slice(&w.q_t);
                th.copy_from_slice(&w.th_t);
                std::mem::swap(&mut w.res, &mut w.res_t);
                std::mem::swap(&mut w.fb, &mut w.fb_t);
                break;
            }
            t *= 0.5;
        }
        if ncp == Ncp::Min && (stalled || iter + 1 >= ACTIVE_SET_LIMIT) {
            // Project onto the feasible box before the globalised phase.
            for u in 0..n {
                q[u] = q[u].max(lim.qc);
                th[u] = th[u].clamp(0.0, 1.0);
            }
            ncp = Ncp::FischerBurmeister;
            psi = evaluate(ncp, q, th, &mut w.res, &mut w.fb);
        }
    }
    unreachable!("the loop returns at max_iterations")
}

/// Fischer-Burmeister function: zero iff `a >= 0, b >= 0, a b = 0`.
#[inline]
pub(crate) fn fischer_burmeister(a: f64, b: f64) -> f64 {
    a + b - a.hypot(b)
}

/// Derivatives of [`fischer_burmeister`] in `a` and `b`; at the kink (0, 0)
/// the element of the generalised Jacobian along the diagonal direction.
#[inline]
pub(super) fn fb_derivatives(a: f64, b: f64) -> (f64, f64) {
    let r = a.hypot(b);
    if r < 1e-300 {
        let v = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
        (v, v)
    } else {
        (1.0 - a / r, 1.0 - b / r)
    }
}
