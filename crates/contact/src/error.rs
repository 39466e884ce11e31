//! Typed errors of the contact models.

use thiserror::Error;

/// Everything that can go wrong when a contact model is built or evaluated.
///
/// The models never panic: bad input is reported here, with the offending
/// value, so the caller (case parser, dynamics) can say which input is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ContactError {
    /// A physical parameter is outside its admissible range (negative
    /// roughness, Poisson ratio above 1/2, non-positive modulus, ...).
    #[error("invalid contact parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name, in the words of the documentation.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An evaluation input (gap, pressure, ...) is NaN or infinite.
    #[error("non-finite input `{name}` = {value}")]
    NonFinite {
        /// Input name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A smooth (roughness-free) wavy surface has been pressed beyond complete
    /// contact: the mean gap cannot close further and the load is undefined
    /// (in plane strain the uniform compression is carried by the bulk, see
    /// the skirt compliance). Give the surface a roughness to get a finite,
    /// monotone load for every separation.
    #[error("mean-plane separation {separation} m is at or below complete contact of a smooth wavy surface (needs roughness)")]
    BeyondCompleteContact {
        /// The mean-plane separation asked for.
        separation: f64,
    },
    /// A rough wavy surface has been pressed deeper than its tabulated law
    /// reaches: every crest is flattened and every asperity compressed by more
    /// than 16 sigma. The exact solve there costs seconds per call (thousands of
    /// conjugate-gradient sweeps over the wave), so a cycle that asked for it
    /// at every node would sit still; and a skirt this deep in the liner is an
    /// interference the clearance leaves no room for, not a film problem.
    #[error(
        "mean-plane separation {separation:.4e} m lies below the rough wavy contact's deepest tabulated state \
         ({deepest:.4e} m: every crest flat, every asperity compressed 16 sigma)"
    )]
    BeyondTable {
        /// The mean-plane separation asked for.
        separation: f64,
        /// The deepest separation the law covers.
        deepest: f64,
    },
    /// The numerical rough-wave contact solve did not converge (reported,
    /// never expected: Newton with damping on a monotone problem).
    #[error("rough-wave contact solve did not converge at separation {separation} m (residual {residual} m)")]
    NoConvergence {
        /// The mean-plane separation.
        separation: f64,
        /// The final max-norm residual (m).
        residual: f64,
    },
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, ContactError> {
    if !value.is_finite() {
        return Err(ContactError::NonFinite { name, value });
    }
    if value <= 0.0 {
        return Err(ContactError::InvalidParameter { name, value, reason: "must be positive" });
    }
    Ok(value)
}

pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, ContactError> {
    if !value.is_finite() {
        return Err(ContactError::NonFinite { name, value });
    }
    if value < 0.0 {
        return Err(ContactError::InvalidParameter { name, value, reason: "must not be negative" });
    }
    Ok(value)
}

pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, ContactError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ContactError::NonFinite { name, value })
    }
}
