//! The calibration's runs: each is the base case with its overrides, keyed
//! by the hash of its inputs (the base case, the files it reads, the
//! overrides, the tool's version). Finished runs live in `DIR/runs/<hash>/`
//! (cycle.csv and summary.json, written whole and renamed into place), so a
//! `--resume` re-uses every run a killed calibration finished. The runs an
//! evaluation still needs go through the sweep runner (`pfric_sweep::run`):
//! in parallel across `--jobs`, each batch's rows appended to
//! `DIR/batches/<n>/sweep.csv` as they finish.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde_json::{Map, Value as Json};

use pfric_dynamics::cycle::Silent;
use pfric_sweep::{Design, Figure, Figures, Observer, Options, Plan, RunSpec, Runner, Shard, Status};

use crate::case::engine::{build, KEYS};
use crate::case::keys;
use crate::io::out_dir::Staged;
use crate::output::cycle::{summary_json, write_cycle_csv, write_summary_json};

/// One run: the base case's overrides, sorted by key (later ones of a key win).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey(pub Vec<(String, String)>);

impl RunKey {
    /// `sets` in order, later ones overriding earlier ones of the same key.
    pub fn new(sets: &[(String, String)]) -> RunKey {
        let mut m = BTreeMap::new();
        for (k, v) in sets {
            m.insert(k.clone(), v.clone());
        }
        RunKey(m.into_iter().collect())
    }
}

/// A finished run as the objective reads it.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// summary.json.
    pub summary: Json,
    /// cycle.csv: its header and rows.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
}

/// The run store of one calibration folder.
pub struct Store {
    base: PathBuf,
    fit_file: PathBuf,
    dir: PathBuf,
    /// Hash of what every run shares: the tool, the base case and its files.
    common: String,
    jobs: usize,
    next_batch: usize,
    /// Runs done now (not found in the store).
    pub ran: usize,
    /// Runs found in the store.
    pub reused: usize,
    /// Wall time in the sweep runner, s.
    pub run_wall_s: f64,
}

/// The figure columns of the batches' sweep.csv (the full figures are in
/// each run's summary.json).
const FIGURES: [&str; 4] = ["friction_work_j", "friction_work_contact_j", "min_gap_um", "periodic"];

impl Store {
    /// The store in `dir` for runs of `base` (whose read files are hashed too).
    pub fn open(dir: &Path, fit_file: &Path, base: &Path, jobs: usize) -> Result<Store> {
        let values = keys::read(KEYS, base, &[])?;
        let mut common = format!("{}\n{}\n", crate::cmd::sweep::tool(), pfric_sweep::hash_file(base)?);
        for f in values.files().into_iter().filter(|p| p.is_file()) {
            common.push_str(&pfric_sweep::hash_file(f)?);
            common.push('\n');
        }
        let batches = dir.join("batches");
        let next_batch = match std::fs::read_dir(&batches) {
            Ok(entries) => entries
                .flatten()
                .filter_map(|e| e.file_name().to_str()?.parse::<usize>().ok())
                .max()
                .map_or(0, |m| m + 1),
            Err(_) => 0,
        };
        Ok(Store {
            base: base.to_path_buf(),
            fit_file: fit_file.to_path_buf(),
            dir: dir.to_path_buf(),
            common,
            jobs,
            next_batch,
            ran: 0,
            reused: 0,
            run_wall_s: 0.0,
        })
    }

    /// The hash of a run's inputs: its folder name in `runs/`.
    pub fn hash(&self, run: &RunKey) -> String {
        let mut text = self.common.clone();
        for (k, v) in &run.0 {
            text.push_str(&format!("{k}={v}\n"));
        }
        pfric_sweep::hash_bytes(text.as_bytes())
    }

    fn run_dir(&self, hash: &str) -> PathBuf {
        self.dir.join("runs").join(hash)
    }

    /// The outcome of a stored run: its results, or its error; `None` when
    /// the store does not have it.
    fn load(&self, hash: &str) -> Result<Option<std::result::Result<RunResult, String>>> {
        let dir = self.run_dir(hash);
        let summary_path = dir.join("summary.json");
        if !summary_path.is_file() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&summary_path)
            .with_context(|| format!("cannot read {}", summary_path.display()))?;
        let summary: Json =
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", summary_path.display()))?;
        if summary["status"] == "failed" {
            return Ok(Some(Err(summary["error"].as_str().unwrap_or("failed").to_string())));
        }
        let csv_path = dir.join("cycle.csv");
        let mut rdr =
            csv::Reader::from_path(&csv_path).with_context(|| format!("cannot read {}", csv_path.display()))?;
        let header: Vec<String> = rdr.headers()?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for rec in rdr.records() {
            let rec = rec.with_context(|| format!("reading {}", csv_path.display()))?;
            rows.push(rec.iter().map(|c| c.parse::<f64>().unwrap_or(f64::NAN)).collect());
        }
        Ok(Some(Ok(RunResult { summary, header, rows })))
    }

    /// The outcomes of `runs`: those in the store as they are, the others
    /// run now through the sweep runner (one batch), then read back from
    /// the store, so a fresh and a resumed calibration see the same numbers.
    pub fn evaluate(
        &mut self,
        runs: &[RunKey],
        observer: &mut dyn Observer,
    ) -> Result<Vec<std::result::Result<RunResult, String>>> {
        let mut unique: Vec<&RunKey> = runs.iter().collect();
        unique.sort();
        unique.dedup();
        let mut missing = Vec::new();
        for r in &unique {
            let h = self.hash(r);
            if self.load(&h)?.is_none() {
                missing.push(((*r).clone(), h));
            } else {
                self.reused += 1;
            }
        }
        if !missing.is_empty() {
            self.run_batch(&missing, observer)?;
        }
        runs.iter()
            .map(|r| {
                let h = self.hash(r);
                self.load(&h)?.with_context(|| format!("run {h} finished but is not in {}", self.dir.display()))
            })
            .collect()
    }

    fn run_batch(&mut self, missing: &[(RunKey, String)], observer: &mut dyn Observer) -> Result<()> {
        let batch = self.dir.join("batches").join(format!("{:06}", self.next_batch));
        self.next_batch += 1;
        let runs: Vec<RunSpec> = missing
            .iter()
            .enumerate()
            .map(|(id, (key, hash))| RunSpec {
                id,
                label: hash.clone(),
                axis: None,
                step: None,
                values: Vec::new(),
                overrides: key.0.iter().map(|(k, v)| (k.clone(), keys::parse_set_value(v))).collect(),
            })
            .collect();
        let plan =
            Plan { name: "calibrate".into(), design: Design::Points, axes: Vec::new(), runs, inputs: Vec::new() };
        let runner = StoreRunner { base: self.base.clone(), runs_dir: self.dir.join("runs"), keys: missing.to_vec() };
        let figures: Vec<String> = FIGURES.iter().map(|s| s.to_string()).collect();
        let options = Options {
            out_dir: batch.clone(),
            jobs: self.jobs,
            shard: Shard::ALL,
            resume: false,
            tool: crate::cmd::sweep::tool(),
            files: (self.fit_file.clone(), self.base.clone()),
        };
        let report = pfric_sweep::run(&plan, &figures, &runner, observer, &options)?;
        self.ran += report.ran;
        self.run_wall_s += report.wall_s;
        for (key, hash) in missing {
            if !self.run_dir(hash).join("summary.json").is_file() {
                let row = (0..report.table.rows.len()).find(|&r| report.table.get(r, "label") == hash);
                let why = row.map(|r| report.table.get(r, "error").to_string()).unwrap_or_default();
                bail!("run {hash} ({:?}) left no record in the store: {why}", key.0);
            }
        }
        Ok(())
    }
}

/// Runs a batch's runs and stores each in `runs/<hash>/`.
struct StoreRunner {
    base: PathBuf,
    runs_dir: PathBuf,
    keys: Vec<(RunKey, String)>,
}

impl Runner for StoreRunner {
    fn run(&self, run: &RunSpec) -> std::result::Result<Figures, String> {
        let (key, hash) = &self.keys[run.id];
        let target = self.runs_dir.join(hash);
        let io = |e: anyhow::Error| format!("storing run {hash} in {}: {e:#}", target.display());
        let values = keys::read(KEYS, &self.base, &key.0).map_err(|e| format!("{e:#}"));
        let outcome = values.and_then(|values| {
            let case = build(&values).map_err(|e| format!("{e:#}"))?;
            let attempt = crate::cmd::cycle::run_case(values, case, &mut Silent);
            let first = attempt.first_attempt_json();
            attempt.result.map(|r| (r, first)).map_err(|e| crate::cmd::cycle::error_chain(&e))
        });
        std::fs::create_dir_all(&self.runs_dir).map_err(|e| io(e.into()))?;
        // The hash tells concurrent runs apart; the pid tag lets a later
        // calibration remove the stage of a killed one.
        let staged = Staged::begin(&target, &crate::io::out_dir::pid_tag()).map_err(io)?;
        let dir = staged.path().to_path_buf();
        let mut extra = Map::new();
        extra.insert("overrides".into(), key.0.iter().map(|(k, v)| (k.clone(), Json::from(v.clone()))).collect());
        // A failed run is stored too: the same inputs fail the same way, so
        // --resume does not run it again.
        let figures = match &outcome {
            Ok((r, first)) => {
                if let Some(f) = first {
                    extra.insert("first_attempt".into(), f.clone());
                }
                extra.insert("status".into(), if r.summary.periodic { "ok" } else { "not-periodic" }.into());
                write_cycle_csv(&dir.join("cycle.csv"), r).map_err(io)?;
                let s = summary_json(r, Map::new());
                write_summary_json(&dir.join("summary.json"), r, extra).map_err(io)?;
                let mut f = Figures::new();
                for name in FIGURES {
                    match &s[name] {
                        Json::Bool(b) => f.insert(name.into(), Figure::Bool(*b)),
                        x => f.insert(name.into(), Figure::Real(x.as_f64().unwrap_or(f64::NAN))),
                    };
                }
                Ok(f)
            }
            Err(msg) => {
                extra.insert("status".into(), "failed".into());
                extra.insert("error".into(), msg.clone().into());
                let text = serde_json::to_string_pretty(&Json::Object(extra)).expect("json") + "\n";
                pfric_sweep::write_file(&dir.join("summary.json"), text.as_bytes()).map_err(|e| io(e.into()))?;
                Err(msg.clone())
            }
        };
        staged.commit().map_err(io)?;
        figures
    }
}

/// Passes the sweep runner's progress to a callback (the calibration's bar).
pub struct RunProgress<'a>(pub &'a mut dyn FnMut(&Status));

impl Observer for RunProgress<'_> {
    fn finished(&mut self, _: &RunSpec, _: &std::result::Result<Figures, String>, _: f64, s: &Status) {
        (self.0)(s);
    }
    fn tick(&mut self, s: &Status) {
        (self.0)(s);
    }
}
