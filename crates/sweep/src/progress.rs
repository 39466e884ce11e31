//! How far a shard of a sweep has come, read from its run store alone: the
//! runs of the shard with an `ok` row, with a `failed` row, and with no row
//! yet. What `pfric sweep status` prints and what decides which shards a
//! resubmission runs again; it reads a store that a running sweep is still
//! appending to (a half-written last line is not counted).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::SweepError;
use crate::grid::Shard;
use crate::store::{Manifest, Table, STATUS_OK};

/// The runs of one shard and where each stands.
#[derive(Debug, Clone, PartialEq)]
pub struct ShardProgress {
    /// The shard.
    pub shard: Shard,
    /// Its output folder.
    pub dir: PathBuf,
    /// `sweep.json` of the folder; `None` before the shard's sweep started.
    pub manifest: Option<Manifest>,
    /// Runs of the grid in this shard.
    pub runs: usize,
    /// Runs with an `ok` row.
    pub done: usize,
    /// Runs whose row says `failed` (the run's own error, in `sweep.csv`).
    pub failed: usize,
    /// Run ids of the shard with no row yet, ascending.
    pub missing: Vec<usize>,
}

impl ShardProgress {
    /// Whether every run of the shard has a row (ok or failed).
    pub fn complete(&self) -> bool {
        self.missing.is_empty()
    }
}

/// The progress of `shard` of a grid of `runs_total` runs whose output
/// folder is `dir`. A folder that does not exist yet, or holds no
/// `sweep.json` and no `sweep.csv`, has every run missing. A folder of
/// another shard, another grid size, or with rows of runs that are not in
/// the shard is an error naming the folder; whether it comes from the same
/// grid file is for the caller to check against [`ShardProgress::manifest`].
pub fn shard_progress(dir: &Path, shard: Shard, runs_total: usize) -> Result<ShardProgress, SweepError> {
    let ids: Vec<usize> = (0..runs_total).filter(|&id| shard.contains(id)).collect();
    let mut p = ShardProgress {
        shard,
        dir: dir.to_path_buf(),
        manifest: None,
        runs: ids.len(),
        done: 0,
        failed: 0,
        missing: Vec::new(),
    };
    let csv = dir.join("sweep.csv");
    if !dir.join("sweep.json").exists() {
        if csv.exists() {
            return Err(SweepError::Store {
                path: csv,
                message: "has no sweep.json beside it, so it cannot be checked against this grid; move it away".into(),
            });
        }
        p.missing = ids;
        return Ok(p);
    }
    let manifest = Manifest::read(dir)?;
    if manifest.shard != shard || manifest.runs_total != runs_total {
        return Err(SweepError::Mismatch {
            message: format!(
                "{} holds shard {} of a grid of {} runs, not shard {shard} of {runs_total} runs",
                dir.display(),
                manifest.shard,
                manifest.runs_total
            ),
        });
    }
    // Between writing sweep.json and sweep.csv a sweep has no rows yet.
    let table =
        if csv.exists() { Table::read(&csv, &manifest.columns)?.0 } else { Table::new(manifest.columns.clone()) };
    let status = manifest.column("status").expect("every manifest has a status column");
    // A run's best row: an ok row counts over a failed one (a resumed run
    // that was redone).
    let mut best: BTreeMap<usize, bool> = BTreeMap::new();
    for (r, row) in table.rows.iter().enumerate() {
        let id = table.id(r).expect("checked on reading");
        if !shard.contains(id) || id >= runs_total {
            return Err(SweepError::Store {
                path: csv,
                message: format!("row {}: run {id} is not one of shard {shard}'s runs", r + 2),
            });
        }
        *best.entry(id).or_insert(false) |= row[status] == STATUS_OK;
    }
    p.done = best.values().filter(|&&ok| ok).count();
    p.failed = best.len() - p.done;
    p.missing = ids.into_iter().filter(|id| !best.contains_key(id)).collect();
    p.manifest = Some(manifest);
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::{run, Figure, Figures, Options, Quiet};
    use crate::grid::{CaseKeys, Grid, RunSpec};
    use toml::Value;

    struct AnyKey;
    impl CaseKeys for AnyKey {
        fn base_value(&self, _: &str) -> Result<Option<Value>, String> {
            Ok(Some(Value::Float(1.0)))
        }
        fn check(&self, _: &[(String, Value)]) -> Result<Vec<std::path::PathBuf>, String> {
            Ok(Vec::new())
        }
    }

    /// Run 4 fails; the others give their id.
    fn runner(run: &RunSpec) -> Result<Figures, String> {
        if run.id == 4 {
            return Err("the solver gave up".into());
        }
        Ok(Figures::from([("w".to_string(), Figure::Int(run.id as i64))]))
    }

    #[test]
    fn progress_counts_done_failed_and_missing_runs_of_a_shard() {
        let dir = tempfile::tempdir().unwrap();
        let g = dir.path().join("g.toml");
        std::fs::write(
            &g,
            "[grid]\nbase = \"base.toml\"\ndesign = \"full-factorial\"\n[[axis]]\nkey = \"m.a\"\nfrom = 1.0\nto = 7.0\nsteps = 7\n",
        )
        .unwrap();
        std::fs::write(dir.path().join("base.toml"), "x = 1\n").unwrap();
        let plan = Grid::read(&g).unwrap().plan(&AnyKey).unwrap();
        let shard = Shard { index: 2, count: 3 };
        let out = dir.path().join("shard2");
        // Not started: every run of the shard (ids 1, 4) is missing.
        let p = shard_progress(&out, shard, 7).unwrap();
        assert_eq!((p.runs, p.done, p.failed, p.missing.clone(), p.manifest.is_some()), (2, 0, 0, vec![1, 4], false));
        let options = Options {
            out_dir: out.clone(),
            jobs: 1,
            shard,
            resume: false,
            tool: "test".into(),
            files: (g.clone(), dir.path().join("base.toml")),
        };
        run(&plan, &["w".to_string()], &runner, &mut Quiet, &options).unwrap();
        let p = shard_progress(&out, shard, 7).unwrap();
        assert_eq!((p.done, p.failed, p.missing.len()), (1, 1, 0));
        assert!(p.complete() && p.manifest.is_some());
        // A half-written last row (a kill mid-append) is not counted; a
        // dropped row is missing again.
        let csv = out.join("sweep.csv");
        let text = std::fs::read_to_string(&csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        std::fs::write(&csv, format!("{}\n{}", lines[..2].join("\n"), &lines[2][..3])).unwrap();
        let p = shard_progress(&out, shard, 7).unwrap();
        assert_eq!((p.done, p.failed, p.missing.clone()), (1, 0, vec![4]));
        // Another shard's folder, another grid size, a row of another shard.
        let e = shard_progress(&out, Shard { index: 1, count: 3 }, 7).unwrap_err().to_string();
        assert!(e.contains("shard2") && e.contains("holds shard 2/3"), "{e}");
        let e = shard_progress(&out, shard, 8).unwrap_err().to_string();
        assert!(e.contains("of a grid of 7 runs"), "{e}");
        std::fs::write(&csv, format!("{}\n{}\n", lines[..2].join("\n"), lines[2].replacen('4', "3", 1))).unwrap();
        let e = shard_progress(&out, shard, 7).unwrap_err().to_string();
        assert!(e.contains("row 3: run 3 is not one of shard 2/3's runs"), "{e}");
        // A sweep.csv without its manifest is not guessed at.
        std::fs::remove_file(out.join("sweep.json")).unwrap();
        let e = shard_progress(&out, shard, 7).unwrap_err().to_string();
        assert!(e.contains("no sweep.json"), "{e}");
    }
}
