//! `sweep.lock`: one writer per sweep folder at a time.
//!
//! Two `pfric sweep --resume` on one folder would both run the remaining
//! runs and append them twice. The writer creates `sweep.lock` (exclusively:
//! the create fails if the file exists) holding its pid, host and start
//! time, and removes it when done. A lock whose process is gone (same host,
//! no such pid: a killed sweep) is stale and taken over; a lock of another
//! host cannot be checked from here and is refused with the way out, except
//! one of this very Slurm job: a job requeued after a preemption or a node
//! failure restarts on any node, and Slurm runs one instance of a job at a
//! time, so the lock its earlier instance left is void.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use crate::error::SweepError;

/// The lock file's name in a sweep folder.
pub const LOCK_FILE: &str = "sweep.lock";

/// How long a lock file may stay empty or unreadable (its writer between
/// the create and the write) before it counts as stale.
const UNREADABLE_GRACE: Duration = Duration::from_secs(10);

/// A held lock on a sweep folder; released (the file removed) on drop.
#[derive(Debug)]
pub struct Lock {
    path: PathBuf,
    /// False when this process already held the folder's lock (a nested
    /// acquire): the outer holder removes the file.
    owner: bool,
}

/// This machine's name (Linux: the kernel's hostname), to tell a lock of
/// this host, whose pid can be checked, from one of another host.
fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .or_else(|| std::env::var("COMPUTERNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` runs on this host: `Some(false)` only where that
/// can be known (Linux's /proc).
fn alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// The Slurm job this process runs in (`SLURM_JOB_ID`: unique per array
/// task too), if any.
fn slurm_job() -> Option<String> {
    std::env::var("SLURM_JOB_ID").ok().map(|j| j.trim().to_string()).filter(|j| !j.is_empty())
}

/// The holder recorded in a lock file.
struct Holder {
    pid: u32,
    host: String,
    since: u64,
    slurm_job: Option<String>,
}

fn parse(text: &str) -> Option<Holder> {
    let field = |k: &str| text.lines().find_map(|l| l.strip_prefix(k)?.strip_prefix('=')).map(str::trim);
    Some(Holder {
        pid: field("pid")?.parse().ok()?,
        host: field("host")?.to_string(),
        since: field("since_unix_s").and_then(|s| s.parse().ok()).unwrap_or(0),
        slurm_job: field("slurm_job").map(str::to_string),
    })
}

impl Lock {
    /// Takes the lock of sweep folder `dir` (which must exist), for
    /// `what` (named in the file, e.g. `pfric sweep`).
    pub fn acquire(dir: &Path, what: &str) -> Result<Lock, SweepError> {
        Self::acquire_in_job(dir, what, slurm_job())
    }

    /// [`Self::acquire`] for a process in Slurm job `job` (None: outside Slurm).
    fn acquire_in_job(dir: &Path, what: &str, job: Option<String>) -> Result<Lock, SweepError> {
        let path = dir.join(LOCK_FILE);
        let me = std::process::id();
        let here = host();
        // Twice at most: once more after removing a stale lock.
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    let since = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs());
                    let mut text = format!("pid={me}\nhost={here}\nsince_unix_s={since}\ncommand={what}\n");
                    if let Some(j) = &job {
                        text.push_str(&format!("slurm_job={j}\n"));
                    }
                    f.write_all(text.as_bytes()).and_then(|_| f.sync_all()).map_err(SweepError::io(&path))?;
                    return Ok(Lock { path, owner: true });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(SweepError::Io { path, source: e }),
            }
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            let stale = match parse(&text) {
                Some(h) if h.pid == me && h.host == here => return Ok(Lock { path, owner: false }),
                Some(h) if h.host == here => match alive(h.pid) {
                    Some(false) => true,
                    _ => {
                        return Err(held(&path, &h, "its process still runs"));
                    }
                },
                // An earlier instance of this requeued Slurm job, elsewhere.
                Some(h) if job.is_some() && h.slurm_job == job => true,
                Some(h) => return Err(held(&path, &h, "on another host, which this one cannot check")),
                None => {
                    let age = std::fs::metadata(&path).and_then(|m| m.modified()).ok().and_then(|t| t.elapsed().ok());
                    if age.is_none_or(|a| a < UNREADABLE_GRACE) {
                        return Err(SweepError::Locked {
                            path,
                            message: "is being taken by another pfric right now".into(),
                        });
                    }
                    true
                }
            };
            if stale {
                // The holder was killed: its lock is void.
                std::fs::remove_file(&path).or_else(ignore_missing).map_err(SweepError::io(&path))?;
            }
        }
        Err(SweepError::Locked { path, message: "is taken by another pfric again and again".into() })
    }
}

fn ignore_missing(e: std::io::Error) -> std::io::Result<()> {
    if e.kind() == std::io::ErrorKind::NotFound {
        Ok(())
    } else {
        Err(e)
    }
}

fn held(path: &Path, h: &Holder, why: &str) -> SweepError {
    let age = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()).saturating_sub(h.since);
    SweepError::Locked {
        path: path.to_path_buf(),
        message: format!(
            "is held by pid {} on host {} since {age} s ago ({why}): another pfric writes this folder; wait for it, or, \
             if it is dead, remove the lock file",
            h.pid, h.host
        ),
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        if self.owner {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_live_lock_is_refused_a_stale_one_taken_over_and_a_nested_one_shared() {
        let dir = tempfile::tempdir().unwrap();
        let lock = Lock::acquire(dir.path(), "test").unwrap();
        let text = std::fs::read_to_string(dir.path().join(LOCK_FILE)).unwrap();
        assert!(text.contains(&format!("pid={}\n", std::process::id())), "{text}");
        // The same process again: shared, and the inner drop keeps the file.
        drop(Lock::acquire(dir.path(), "inner").unwrap());
        assert!(dir.path().join(LOCK_FILE).exists());
        drop(lock);
        assert!(!dir.path().join(LOCK_FILE).exists());
        // pid 1 runs on every Linux machine: a live holder.
        let path = dir.path().join(LOCK_FILE);
        std::fs::write(&path, format!("pid=1\nhost={}\nsince_unix_s=0\n", host())).unwrap();
        let e = Lock::acquire(dir.path(), "test").unwrap_err().to_string();
        assert!(e.contains("sweep.lock") && e.contains("pid 1 ") && e.contains("still runs"), "{e}");
        // Another host: refused, naming it.
        std::fs::write(&path, "pid=1\nhost=elsewhere-node-7\nsince_unix_s=0\n").unwrap();
        let e = Lock::acquire(dir.path(), "test").unwrap_err().to_string();
        assert!(e.contains("elsewhere-node-7") && e.contains("another host"), "{e}");
        // Another host, but this very Slurm job (requeued onto another
        // node): the earlier instance is gone, its lock taken over.
        let job = || Some("4242".to_string());
        std::fs::write(&path, "pid=1\nhost=elsewhere-node-7\nsince_unix_s=0\nslurm_job=4242\n").unwrap();
        let taken = Lock::acquire_in_job(dir.path(), "test", job());
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("slurm_job=4242") && text.contains(&format!("pid={}\n", std::process::id())), "{text}");
        drop(taken.unwrap());
        // Another job's lock on another host stays refused.
        std::fs::write(&path, "pid=1\nhost=elsewhere-node-7\nsince_unix_s=0\nslurm_job=17\n").unwrap();
        let refused = Lock::acquire_in_job(dir.path(), "test", job());
        assert!(refused.unwrap_err().to_string().contains("another host"));
        // A dead pid on this host: stale, taken over. A child that has
        // exited and been waited for has a pid that no process holds.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        std::fs::write(&path, format!("pid={dead}\nhost={}\nsince_unix_s=0\n", host())).unwrap();
        let lock = Lock::acquire(dir.path(), "test").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(&format!("pid={}\n", std::process::id())), "{text}");
        drop(lock);
    }
}
