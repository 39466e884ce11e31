//! The optimiser driver: argmin's Nelder-Mead or particle swarm on the
//! parameters' search coordinates u (0..1 over each parameter's bounds, in
//! its scaling). Every point's runs go through the run store (and so the
//! sweep runner); the objective of a point is computed from the stored
//! runs only, so the path of a resumed calibration is the path of the
//! killed one.

use std::cell::RefCell;
use std::collections::HashMap;

use anyhow::Result;
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;

use super::fit_file::Fit;
use super::objective::{objective, point_residuals, runs_of};
use super::store::{RunKey, RunProgress, Store};

/// One evaluated point.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// Search coordinates.
    pub u: Vec<f64>,
    /// Parameter values, in their keys' units.
    pub values: Vec<f64>,
    /// Per target, its residuals; or why the point has none.
    pub residuals: std::result::Result<Vec<Vec<f64>>, String>,
    /// Sum of squared residuals (infinite for a failed point).
    pub objective: f64,
}

/// Hears of every evaluation (the history so far) and of the runs of a batch.
pub type Progress<'a> = &'a mut dyn FnMut(&[Evaluation], Option<&pfric_sweep::Status>);

/// The evaluator shared by the optimiser's calls.
pub struct Evaluator<'a> {
    fit: &'a Fit,
    store: RefCell<&'a mut Store>,
    progress: RefCell<Progress<'a>>,
    /// Every distinct point the optimiser asked for, in order.
    pub history: RefCell<Vec<Evaluation>>,
    seen: RefCell<HashMap<Vec<u64>, f64>>,
}

fn bits(u: &[f64]) -> Vec<u64> {
    u.iter().map(|x| x.to_bits()).collect()
}

impl<'a> Evaluator<'a> {
    /// An evaluator of `fit`'s points over `store`; `progress` hears of every
    /// finished run and evaluation.
    pub fn new(fit: &'a Fit, store: &'a mut Store, progress: Progress<'a>) -> Self {
        Evaluator {
            fit,
            store: RefCell::new(store),
            progress: RefCell::new(progress),
            history: RefCell::new(Vec::new()),
            seen: RefCell::new(HashMap::new()),
        }
    }

    /// The parameter values of `u` (clamped into the bounds).
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        self.fit.parameters.iter().zip(u).map(|(p, &x)| p.value(x)).collect()
    }

    /// Evaluates `points` (their runs in one batch); `record` puts them
    /// into the optimiser's history.
    pub fn evaluate(&self, points: &[Vec<f64>], record: bool) -> Result<Vec<Evaluation>> {
        let values: Vec<Vec<f64>> = points.iter().map(|u| self.values(u)).collect();
        let runs: Vec<Vec<Vec<RunKey>>> = values.iter().map(|v| runs_of(self.fit, v)).collect();
        let all: Vec<RunKey> = runs.iter().flatten().flatten().cloned().collect();
        let outcomes = {
            let mut store = self.store.borrow_mut();
            let mut progress = self.progress.borrow_mut();
            let history = self.history.borrow();
            let mut tell = |s: &pfric_sweep::Status| (progress)(&history, Some(s));
            store.evaluate(&all, &mut RunProgress(&mut tell))?
        };
        let by_key: HashMap<&RunKey, &std::result::Result<_, String>> = all.iter().zip(&outcomes).collect();
        let mut out = Vec::new();
        for ((u, v), r) in points.iter().zip(values).zip(&runs) {
            let residuals = point_residuals(self.fit, r, &|k| by_key.get(k).map(|o| (*o).clone()));
            let f = residuals.as_ref().map_or(f64::INFINITY, |r| objective(r));
            out.push(Evaluation { u: u.clone(), values: v, residuals, objective: f });
        }
        if record {
            let mut history = self.history.borrow_mut();
            for e in &out {
                self.seen.borrow_mut().insert(bits(&e.u), e.objective);
                history.push(e.clone());
            }
            (self.progress.borrow_mut())(&history, None);
        }
        Ok(out)
    }

    /// The optimiser's cost of `us`: a point outside the bounds costs its
    /// clamped point's objective, raised with the squared distance outside
    /// (Nelder-Mead knows no bounds).
    fn costs(&self, us: &[Vec<f64>]) -> Result<Vec<f64>> {
        let clamped: Vec<Vec<f64>> = us.iter().map(|u| u.iter().map(|x| x.clamp(0.0, 1.0)).collect()).collect();
        let todo: Vec<Vec<f64>> = {
            let seen = self.seen.borrow();
            let mut t: Vec<Vec<f64>> = clamped.iter().filter(|c| !seen.contains_key(&bits(c))).cloned().collect();
            t.sort_by_key(|a| bits(a));
            t.dedup();
            t
        };
        if !todo.is_empty() {
            self.evaluate(&todo, true)?;
        }
        let seen = self.seen.borrow();
        Ok(us
            .iter()
            .zip(&clamped)
            .map(|(u, c)| {
                let f = seen[&bits(c)];
                let d2: f64 = u.iter().zip(c).map(|(a, b)| (a - b) * (a - b)).sum();
                if d2 > 0.0 {
                    f * (1.0 + 10.0 * d2) + 10.0 * d2
                } else {
                    f
                }
            })
            .collect())
    }
}

/// What the optimiser did.
pub struct Outcome {
    /// Iterations it ran.
    pub iterations: u64,
    /// Why it stopped.
    pub termination: String,
}

/// Runs the optimiser of `fit` from the parameters' starts.
pub fn optimise(fit: &Fit, evaluator: &Evaluator) -> Result<Outcome> {
    let start: Vec<f64> = fit.parameters.iter().map(|p| p.unit_of(p.start)).collect();
    let n = start.len();
    let result_state = match fit.optimiser.as_str() {
        "particle-swarm" => {
            let bounds = (vec![0.0; n], vec![1.0; n]);
            let solver = ParticleSwarm::new(bounds, fit.particles)
                .with_rng_generator(rand::rngs::StdRng::seed_from_u64(fit.seed));
            let r = Executor::new(Evaluator::borrowed(evaluator), solver)
                .configure(|s| s.max_iters(fit.max_iterations))
                .run()?;
            (r.state().get_iter(), r.state().get_termination_status().to_string())
        }
        _ => {
            let step = fit.initial_step_pct / 100.0;
            let mut simplex = vec![start.clone()];
            for i in 0..n {
                let mut v = start.clone();
                // Step inward from a bound.
                v[i] = if v[i] + step <= 1.0 { v[i] + step } else { v[i] - step };
                simplex.push(v);
            }
            // The first simplex in one batch: its runs in parallel.
            evaluator.costs(&simplex)?;
            let solver = NelderMead::new(simplex).with_sd_tolerance(fit.tolerance)?;
            let r = Executor::new(Evaluator::borrowed(evaluator), solver)
                .configure(|s| s.max_iters(fit.max_iterations))
                .run()?;
            (r.state().get_iter(), r.state().get_termination_status().to_string())
        }
    };
    Ok(Outcome { iterations: result_state.0, termination: result_state.1 })
}

/// argmin's executor owns its problem: a view of the shared evaluator.
pub struct Borrowed<'e, 'a>(&'e Evaluator<'a>);

impl<'a> Evaluator<'a> {
    fn borrowed<'e>(&'e self) -> Borrowed<'e, 'a> {
        Borrowed(self)
    }
}

impl CostFunction for Borrowed<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.0.costs(std::slice::from_ref(u))?[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> std::result::Result<Vec<f64>, argmin::core::Error>
    where
        P: std::borrow::Borrow<Vec<f64>> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        let us: Vec<Vec<f64>> = params.iter().map(|p| p.borrow().clone()).collect();
        self.0.costs(&us)
    }
}
