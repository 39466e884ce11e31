//! The output folder of a sweep: `sweep.json` (the manifest: which grid and
//! base case, by hash, which shard, the columns and the runs) and
//! `sweep.csv` (one row per finished run, appended and flushed at once).

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::SweepError;
pub use crate::files::write_atomic;
use crate::files::OutputFile;
use crate::grid::{value_text, Design, Plan, Shard};

/// Format tag of `sweep.json`.
pub const FORMAT: &str = "pfric-sweep/1";

/// Columns before the axes.
pub const LEAD_COLUMNS: [&str; 2] = ["run_id", "label"];
/// Columns after the figures.
pub const TAIL_COLUMNS: [&str; 3] = ["status", "error", "wall_s"];
/// `status` of a run that returned its figures.
pub const STATUS_OK: &str = "ok";
/// `status` of a run whose runner returned an error (or panicked).
pub const STATUS_FAILED: &str = "failed";

/// 64-bit FNV-1a of `bytes`, as `fnv1a64:<16 hex digits>`.
pub fn hash_bytes(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// [`hash_bytes`] of a file's content.
pub fn hash_file(path: &Path) -> Result<String, SweepError> {
    std::fs::read(path).map(|b| hash_bytes(&b)).map_err(SweepError::io(path))
}

/// An axis as recorded in `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestAxis {
    /// Dotted case key.
    pub key: String,
    /// Name in tables and pictures.
    pub label: String,
    /// The values as written in `sweep.csv`.
    pub values: Vec<String>,
    /// Percent-of-base axes: each value's percentage of the base value.
    pub percents_of_base: Option<Vec<f64>>,
    /// The base case's value, if any.
    pub base: Option<String>,
}

/// A run as recorded in `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestRun {
    /// Run id.
    pub id: usize,
    /// Its label.
    pub label: String,
    /// One-at-a-time: the axis it varies.
    pub axis: Option<usize>,
    /// One-at-a-time: the step along that axis.
    pub step: Option<usize>,
}

/// A file the runs read besides the grid and base case, as recorded in
/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputFile {
    /// The file as the case names it (relative to the current folder, or absolute).
    pub file: String,
    /// [`hash_file`] of its content.
    pub hash: String,
}

/// `sweep.json`: what a folder's `sweep.csv` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: String,
    /// The program that wrote it (name and version).
    pub tool: String,
    /// Grid name.
    pub name: String,
    /// Design.
    pub design: Design,
    /// Grid file as given.
    pub grid_file: String,
    /// [`hash_file`] of the grid file.
    pub grid_hash: String,
    /// Base case file.
    pub base_file: String,
    /// [`hash_file`] of the base case file.
    pub base_hash: String,
    /// Every other file a run reads (gas and profile tables, compliance
    /// files), with its hash. Empty in folders of pfric before 0.1.x that
    /// did not record them, and for cases that read no other file.
    #[serde(default)]
    pub inputs: Vec<InputFile>,
    /// Which slice of the grid this folder runs (`1/1` after a merge).
    pub shard: Shard,
    /// Runs of the whole grid.
    pub runs_total: usize,
    /// `sweep.csv`'s header.
    pub columns: Vec<String>,
    /// The axes.
    pub axes: Vec<ManifestAxis>,
    /// Every run of the grid (not only this shard's).
    pub runs: Vec<ManifestRun>,
}

impl Manifest {
    /// The manifest of `plan` run from `grid_file` on `base_file`, with
    /// `figures` as the figure columns.
    pub fn new(
        plan: &Plan,
        figures: &[String],
        (grid_file, base_file): (&Path, &Path),
        shard: Shard,
        tool: &str,
    ) -> Result<Manifest, SweepError> {
        let mut columns: Vec<String> = LEAD_COLUMNS.iter().map(|s| s.to_string()).collect();
        columns.extend(plan.axes.iter().map(|a| a.key.clone()));
        columns.extend(figures.iter().cloned());
        columns.extend(TAIL_COLUMNS.iter().map(|s| s.to_string()));
        let mut seen = std::collections::HashSet::new();
        if let Some(dup) = columns.iter().find(|c| !seen.insert(c.as_str())) {
            return Err(SweepError::Request(format!("column `{dup}` of sweep.csv would appear twice")));
        }
        Ok(Manifest {
            format: FORMAT.to_string(),
            tool: tool.to_string(),
            name: plan.name.clone(),
            design: plan.design,
            grid_file: grid_file.display().to_string(),
            grid_hash: hash_file(grid_file)?,
            base_file: base_file.display().to_string(),
            base_hash: hash_file(base_file)?,
            inputs: plan
                .inputs
                .iter()
                .map(|f| Ok(InputFile { file: f.display().to_string(), hash: hash_file(f)? }))
                .collect::<Result<_, SweepError>>()?,
            shard,
            runs_total: plan.runs.len(),
            columns,
            axes: plan
                .axes
                .iter()
                .map(|a| ManifestAxis {
                    key: a.key.clone(),
                    label: a.label.clone(),
                    values: a.values.iter().map(value_text).collect(),
                    percents_of_base: a.percents_of_base.clone(),
                    base: a.base.as_ref().map(value_text),
                })
                .collect(),
            runs: plan
                .runs
                .iter()
                .map(|r| ManifestRun { id: r.id, label: r.label.clone(), axis: r.axis, step: r.step })
                .collect(),
        })
    }

    /// Reads `dir/sweep.json`.
    pub fn read(dir: &Path) -> Result<Manifest, SweepError> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(SweepError::io(&path))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| SweepError::Store { path: path.clone(), message: format!("not a sweep manifest: {e}") })?;
        if m.format != FORMAT {
            return Err(SweepError::Store { path, message: format!("format `{}`, expected `{FORMAT}`", m.format) });
        }
        Ok(m)
    }

    /// Writes `dir/sweep.json`.
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serialises");
        text.push('\n');
        write_atomic(&dir.join("sweep.json"), text.as_bytes())
    }

    /// Why `other` (found in `other_dir`) is not from the same grid, base
    /// case and columns as `self`; `None` if it is.
    pub fn mismatch(&self, other: &Manifest, other_dir: &Path) -> Option<String> {
        let d = other_dir.display();
        if self.grid_hash != other.grid_hash {
            return Some(format!(
                "{d} comes from another grid file ({} {}, not {} {})",
                other.grid_file, other.grid_hash, self.grid_file, self.grid_hash
            ));
        }
        if self.base_hash != other.base_hash {
            return Some(format!(
                "{d} was run on another base case ({} {}, not {} {})",
                other.base_file, other.base_hash, self.base_file, self.base_hash
            ));
        }
        if self.inputs != other.inputs {
            let recorded = |m: &Manifest, f: &str| {
                m.inputs.iter().find(|i| i.file == f).map_or("not read".to_string(), |i| i.hash.clone())
            };
            let mut names: Vec<&str> = self.inputs.iter().chain(&other.inputs).map(|i| i.file.as_str()).collect();
            names.sort();
            names.dedup();
            let changed: Vec<String> = names
                .into_iter()
                .filter(|f| recorded(self, f) != recorded(other, f))
                .map(|f| format!("{f}: {} there, expected {}", recorded(other, f), recorded(self, f)))
                .collect();
            return Some(format!(
                "{d} was run on other input files ({}); a changed table or compliance file would mix two sweeps' runs",
                changed.join("; ")
            ));
        }
        if self.columns != other.columns || self.runs != other.runs || self.axes != other.axes {
            return Some(format!("{d} has other columns or runs (written by {}, not {})", other.tool, self.tool));
        }
        None
    }

    /// Index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// The completion marker of a sweep folder, written last: present only
/// when the command that wrote the folder (`pfric sweep`, a shard, `merge`)
/// finished, with the sensitivity table and pictures. Removed first by any
/// command that starts writing the folder, so a folder without it is
/// unfinished (stopped, still running, or cut short by a full disk).
pub const COMPLETE_FILE: &str = "sweep-complete.json";

/// Format tag of [`COMPLETE_FILE`].
pub const COMPLETE_FORMAT: &str = "pfric-sweep-complete/1";

/// [`COMPLETE_FILE`]'s content: who finished the folder and what it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Completion {
    /// [`COMPLETE_FORMAT`].
    pub format: String,
    /// `sweep` (a sweep or one shard of it) or `merge`.
    pub by: String,
    /// Rows of `sweep.csv`.
    pub rows: usize,
    /// Of those, `ok`.
    pub ok: usize,
    /// Of those, failed.
    pub failed: usize,
    /// Runs of the folder's shard (the whole grid after a merge) that
    /// `sweep.csv` lacks.
    pub missing: usize,
}

impl Completion {
    /// What `table` holds of the runs of `manifest`'s shard.
    pub fn of(by: &str, manifest: &Manifest, table: &Table) -> Completion {
        let status = table.column("status");
        let ok =
            (0..table.rows.len()).filter(|&r| status.map(|c| table.rows[r][c] == STATUS_OK).unwrap_or(false)).count();
        let present: std::collections::HashSet<usize> = (0..table.rows.len()).filter_map(|r| table.id(r)).collect();
        let missing =
            manifest.runs.iter().filter(|r| manifest.shard.contains(r.id) && !present.contains(&r.id)).count();
        Completion {
            format: COMPLETE_FORMAT.into(),
            by: by.into(),
            rows: table.rows.len(),
            ok,
            failed: table.rows.len() - ok,
            missing,
        }
    }

    /// Writes `dir/sweep-complete.json` (the last write of a finished command).
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let text = serde_json::to_string_pretty(self).expect("a completion serialises") + "\n";
        write_atomic(&dir.join(COMPLETE_FILE), text.as_bytes())
    }

    /// Reads `dir/sweep-complete.json`; `None` when the folder has none.
    pub fn read(dir: &Path) -> Result<Option<Completion>, SweepError> {
        let path = dir.join(COMPLETE_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SweepError::Io { path, source: e }),
        };
        let c: Completion = serde_json::from_str(&text)
            .map_err(|e| SweepError::Store { path: path.clone(), message: format!("not a completion marker: {e}") })?;
        if c.format != COMPLETE_FORMAT {
            return Err(SweepError::Store {
                path,
                message: format!("format `{}`, expected `{COMPLETE_FORMAT}`", c.format),
            });
        }
        Ok(Some(c))
    }

    /// Removes `dir/sweep-complete.json`: the folder is being written.
    pub fn clear(dir: &Path) -> Result<(), SweepError> {
        let path = dir.join(COMPLETE_FILE);
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::Io { path, source: e }),
            _ => Ok(()),
        }
    }
}

/// Rows of a `sweep.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Header.
    pub columns: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

/// One CSV line (with its newline) of `cells`; newlines inside a cell
/// become spaces so that every row is one line.
pub fn csv_line(cells: &[String]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new().terminator(csv::Terminator::Any(b'\n')).from_writer(Vec::new());
    let clean: Vec<String> = cells.iter().map(|c| c.replace(['\n', '\r'], " ")).collect();
    w.write_record(&clean).expect("writing to memory");
    w.into_inner().expect("writing to memory")
}

impl Table {
    /// An empty table with `columns`.
    pub fn new(columns: Vec<String>) -> Table {
        Table { columns, rows: Vec::new() }
    }

    /// Index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The run id of row `r`.
    pub fn id(&self, r: usize) -> Option<usize> {
        self.rows[r].first().and_then(|s| s.parse().ok())
    }

    /// Cell `name` of row `r` ("" when the column does not exist).
    pub fn get(&self, r: usize, name: &str) -> &str {
        self.column(name).and_then(|c| self.rows[r].get(c)).map_or("", |s| s.as_str())
    }

    /// Sorts the rows by run id.
    pub fn sort_by_id(&mut self) {
        self.rows.sort_by_key(|r| r.first().and_then(|s| s.parse::<usize>().ok()).unwrap_or(usize::MAX));
    }

    /// The whole file's text.
    pub fn to_csv(&self) -> Vec<u8> {
        let mut out = csv_line(&self.columns);
        for r in &self.rows {
            out.extend(csv_line(r));
        }
        out
    }

    /// Reads a `sweep.csv` whose header must be `columns`. A last line
    /// without its newline (a write cut short by a kill) is dropped; the
    /// second value says whether that happened.
    pub fn read(path: &Path, columns: &[String]) -> Result<(Table, bool), SweepError> {
        let bytes = std::fs::read(path).map_err(SweepError::io(path))?;
        let (complete, repaired) = match bytes.iter().rposition(|&b| b == b'\n') {
            Some(i) => (&bytes[..=i], i + 1 < bytes.len()),
            None => (&bytes[..0], !bytes.is_empty()),
        };
        let store = |message: String| SweepError::Store { path: path.to_path_buf(), message };
        let mut table = Table::new(columns.to_vec());
        if complete.is_empty() {
            return Ok((table, repaired));
        }
        let mut rdr = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(complete);
        let header: Vec<String> =
            rdr.headers().map_err(|e| store(format!("unreadable header: {e}")))?.iter().map(String::from).collect();
        if header != columns {
            return Err(store(format!(
                "its header is not this sweep's: `{}` instead of `{}`",
                header.join(","),
                columns.join(",")
            )));
        }
        for (i, rec) in rdr.records().enumerate() {
            let rec = rec.map_err(|e| store(format!("row {}: {e}", i + 2)))?;
            if rec.len() != columns.len() {
                return Err(store(format!("row {} has {} cells, the header {}", i + 2, rec.len(), columns.len())));
            }
            if rec[0].parse::<usize>().is_err() {
                return Err(store(format!("row {}: run_id `{}` is not a number", i + 2, &rec[0])));
            }
            table.rows.push(rec.iter().map(String::from).collect());
        }
        Ok((table, repaired))
    }
}

/// `sweep.csv` opened for appending: each row is written and flushed to the
/// disk before the next.
pub struct Appender {
    path: PathBuf,
    file: OutputFile,
}

impl Appender {
    /// Opens `path` (which must exist with its header) for appending.
    pub fn open(path: &Path) -> Result<Appender, SweepError> {
        let file = OutputFile::append(path).map_err(SweepError::io(path))?;
        Ok(Appender { path: path.to_path_buf(), file })
    }

    /// Appends one row and flushes it to the disk.
    pub fn append(&mut self, cells: &[String]) -> Result<(), SweepError> {
        let line = csv_line(cells);
        self.file.write_all(&line).and_then(|_| self.file.sync()).map_err(SweepError::io(&self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols() -> Vec<String> {
        ["run_id", "label", "a.x", "w", "status", "error", "wall_s"].iter().map(|s| s.to_string()).collect()
    }

    fn row(id: usize, err: &str) -> Vec<String> {
        [id.to_string().as_str(), "a.x=1", "1", "2.5", if err.is_empty() { "ok" } else { "failed" }, err, "0.1"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    #[test]
    fn a_half_written_last_line_is_dropped_and_reported() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("sweep.csv");
        let mut t = Table::new(cols());
        t.rows.push(row(0, ""));
        t.rows.push(row(1, "solver failed: step size 1e-12,\nat 370 deg"));
        let mut bytes = t.to_csv();
        std::fs::write(&p, &bytes).unwrap();
        let (back, repaired) = Table::read(&p, &cols()).unwrap();
        assert!(!repaired);
        assert_eq!(back.rows.len(), 2);
        assert_eq!(back.rows[1][5], "solver failed: step size 1e-12, at 370 deg");
        bytes.extend_from_slice(b"2,a.x=3,3,2.");
        std::fs::write(&p, &bytes).unwrap();
        let (back, repaired) = Table::read(&p, &cols()).unwrap();
        assert!(repaired);
        assert_eq!(back.rows.len(), 2);
        // Another grid's file is refused.
        let mut other = cols();
        other[2] = "a.y".into();
        let e = Table::read(&p, &other).unwrap_err().to_string();
        assert!(e.contains("sweep.csv") && e.contains("header"), "{e}");
    }

    #[test]
    fn the_hash_is_fnv1a() {
        // Reference values of 64-bit FNV-1a.
        assert_eq!(hash_bytes(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(hash_bytes(b"a"), "fnv1a64:af63dc4c8601ec8c");
    }
}
