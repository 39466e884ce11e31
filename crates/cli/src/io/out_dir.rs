//! The output folder of one run (`pfric cycle --out DIR`, a sweep's kept
//! `runs/<id>/`): written whole into a hidden folder beside it and renamed
//! into place when every file is written, so `DIR` holds either the
//! previous run's complete outputs or the new run's, never a mixture of two
//! runs nor a half-written run. A write that fails (a full disk) leaves the
//! previous outputs untouched and removes the unfinished ones.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// Whether `name` is a file `pfric cycle` writes into its folder: the ones a
/// new run may replace. Anything else in an existing `--out` (a case file,
/// a sub-folder) makes pfric refuse the folder rather than delete it.
pub fn is_run_output(name: &str) -> bool {
    name == "cycle.csv"
        || name == "summary.json"
        || (name.starts_with("snapshot_") && name.ends_with(".csv"))
        || name.ends_with(".svg")
        || name.ends_with(".png")
}

/// A run's folder being written.
pub struct Staged {
    target: PathBuf,
    stage: PathBuf,
    done: bool,
}

/// `dir`'s sibling named `.<name>.<tag>` (hidden, on the same file system
/// so that the rename is atomic).
fn sibling(dir: &Path, tag: &str) -> Result<PathBuf> {
    let name = dir.file_name().with_context(|| format!("{}: not a folder name", dir.display()))?;
    let parent = dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    Ok(parent.join(format!(".{}.{tag}", name.to_string_lossy())))
}

/// Refuses `dir` when it holds anything pfric did not write there.
fn check_replaceable(dir: &Path) -> Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e).with_context(|| format!("cannot list the output folder {}", dir.display())),
    };
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot list the output folder {}", dir.display()))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().map(|t| t.is_dir()).unwrap_or(true);
        if is_dir || !is_run_output(&name) {
            bail!(
                "the output folder {} holds `{name}`, which pfric did not write; a run replaces the whole folder, so \
                 choose another --out (or an empty or new folder)",
                dir.display()
            );
        }
    }
    Ok(())
}

/// Removes hidden folders of `dir` left by killed `pfric cycle` runs (tag
/// `pid<N>` of a process that no longer runs; Linux only, where /proc says).
fn remove_dead_stages(dir: &Path) {
    let (Ok(probe), Some(name)) = (sibling(dir, "partial-pid"), dir.file_name()) else { return };
    let prefix = format!(".{}.partial-pid", name.to_string_lossy());
    let Some(parent) = probe.parent() else { return };
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(parent) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if let Some(pid) = file.strip_prefix(&prefix).and_then(|p| p.parse::<u32>().ok()) {
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
    }
}

/// The tag of this process's stage for [`Staged::begin`].
pub fn pid_tag() -> String {
    format!("pid{}", std::process::id())
}

impl Staged {
    /// Starts writing the run folder `dir`: refuses it if it holds foreign
    /// files, and creates the hidden folder the run writes into (`tag` tells
    /// concurrent writers apart: a pid, a run id).
    pub fn begin(dir: &Path, tag: &str) -> Result<Staged> {
        if dir.exists() && !dir.is_dir() {
            bail!("the output folder {} is a file", dir.display());
        }
        check_replaceable(dir)?;
        let stage = sibling(dir, &format!("partial-{tag}"))?;
        remove_dead_stages(dir);
        if stage.exists() {
            // Left by a killed run of the same tag.
            std::fs::remove_dir_all(&stage).with_context(|| format!("cannot remove {}", stage.display()))?;
        }
        std::fs::create_dir_all(&stage).with_context(|| format!("cannot create {}", stage.display()))?;
        Ok(Staged { target: dir.to_path_buf(), stage, done: false })
    }

    /// Where the run writes its files.
    pub fn path(&self) -> &Path {
        &self.stage
    }

    /// Every file is written: replaces `dir` by the new folder. When that
    /// fails (a file pfric did not write appeared meanwhile, permissions),
    /// the finished outputs stay in the hidden folder, which the error names.
    pub fn commit(mut self) -> Result<()> {
        let result = self.swap();
        // Finished outputs are never deleted: on success they are in
        // place, on failure the error says where they are.
        self.done = true;
        result.with_context(|| {
            format!(
                "the run's outputs are complete in {} but could not replace {}",
                self.stage.display(),
                self.target.display()
            )
        })
    }

    fn swap(&self) -> Result<()> {
        let target = &self.target;
        check_replaceable(target)?;
        if !target.exists() {
            if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
            }
            return std::fs::rename(&self.stage, target)
                .with_context(|| format!("cannot rename {} to {}", self.stage.display(), target.display()));
        }
        let old = sibling(target, &format!("old-{}", std::process::id()))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).with_context(|| format!("cannot remove {}", old.display()))?;
        }
        std::fs::rename(target, &old)
            .with_context(|| format!("cannot move the previous outputs {} aside", target.display()))?;
        if let Err(e) = std::fs::rename(&self.stage, target) {
            // Put the previous outputs back rather than leave none.
            let _ = std::fs::rename(&old, target);
            return Err(e).with_context(|| format!("cannot rename {} to {}", self.stage.display(), target.display()));
        }
        // The new outputs are in place; the old ones are only garbage now.
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    }
}

impl Drop for Staged {
    /// An unfinished run (an error before `commit`) leaves no files.
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.stage);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_folder_is_replaced_whole_or_not_at_all() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        let s = Staged::begin(&dir, "1").unwrap();
        std::fs::write(s.path().join("cycle.csv"), "a").unwrap();
        std::fs::write(s.path().join("old.svg"), "x").unwrap();
        assert!(!dir.exists(), "nothing at the target before the commit");
        s.commit().unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("cycle.csv")).unwrap(), "a");
        // A second run without pictures: the old picture goes with the old run.
        let s = Staged::begin(&dir, "1").unwrap();
        std::fs::write(s.path().join("cycle.csv"), "b").unwrap();
        s.commit().unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("cycle.csv")).unwrap(), "b");
        assert!(!dir.join("old.svg").exists());
        // A run dropped before its commit (an error) leaves the previous outputs.
        let s = Staged::begin(&dir, "1").unwrap();
        std::fs::write(s.path().join("cycle.csv"), "half").unwrap();
        drop(s);
        assert_eq!(std::fs::read_to_string(dir.join("cycle.csv")).unwrap(), "b");
        let names: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out")], "no hidden folder left");
        // A file pfric did not write appears during the run: the finished
        // outputs stay in the hidden folder, which the error names.
        let s = Staged::begin(&dir, "1").unwrap();
        let stage = s.path().to_path_buf();
        std::fs::write(stage.join("cycle.csv"), "c").unwrap();
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let e = format!("{:#}", s.commit().unwrap_err());
        assert!(e.contains(&stage.display().to_string()) && e.contains("notes.txt"), "{e}");
        assert_eq!(std::fs::read_to_string(stage.join("cycle.csv")).unwrap(), "c");
        std::fs::remove_dir_all(&stage).unwrap();
        // A folder with a file pfric did not write is refused, untouched.
        let e = Staged::begin(&dir, "1").err().unwrap().to_string();
        assert!(e.contains("notes.txt") && e.contains("--out"), "{e}");
        assert!(dir.join("notes.txt").exists());
    }
}
