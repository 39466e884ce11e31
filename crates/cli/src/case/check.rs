//! Checks of a case file's values against each other (what a key registry,
//! `crate::case::keys`, cannot check key by key), with messages that name the
//! file, the key, the value and the accepted range.

use std::fmt::Display;
use std::path::Path;

use anyhow::{anyhow, Result};

/// A validation context: the file whose keys are being checked.
pub struct Checker<'a> {
    /// The case file.
    pub file: &'a Path,
}

impl Checker<'_> {
    /// An error about `key` = `value`.
    pub fn error(&self, key: &str, value: impl Display, accepted: impl Display) -> anyhow::Error {
        anyhow!("{}: `{key}` = {value} is not accepted; {accepted}", self.file.display())
    }

    /// An error about a key that must be given.
    pub fn missing(&self, key: &str, why: impl Display) -> anyhow::Error {
        anyhow!("{}: `{key}` is missing; {why}", self.file.display())
    }

    /// `lo <= v <= hi` (inclusive), finite.
    pub fn range(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<f64> {
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.error(key, v, format_args!("accepted range {lo} to {hi}")))
        }
    }

    /// Integer `lo <= v <= hi`.
    pub fn count(&self, key: &str, v: usize, lo: usize, hi: usize) -> Result<usize> {
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(self.error(key, v, format_args!("accepted range {lo} to {hi}")))
        }
    }

    /// A key that must be present.
    pub fn required<T>(&self, key: &str, v: Option<T>, why: impl Display) -> Result<T> {
        v.ok_or_else(|| self.missing(key, why))
    }
}
