//! The crate's top-level error: everything a cycle can fail with, each
//! lower-level error kept as its source.
//!
//! One variant per layer that can fail under it (the slider crank, the gas
//! pressure, the oil and liner models, the film and contact crates), so a
//! caller matches on a variant instead of parsing text or downcasting. The
//! layer variants name the case key in their own text and leave the cause to
//! [`std::error::Error::source`]: the CLI prints the chain (`outer: cause`),
//! which reads as the one line it printed when the cause was a string.

use pfric_contact::ContactError;
use pfric_reynolds::flow_factors::FlowFactorError;
use pfric_reynolds::waviness::WavinessError;
use pfric_reynolds::FilmError;

use crate::compliance::{ComplianceError, MAX_DENSE_NODES};
use crate::gas::GasError;
use crate::kinematics::KinematicsError;
use crate::lubricant::LubricantError;
use crate::skirt::Side;

/// An error of the piston dynamics.
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    /// A model input out of its accepted range.
    #[error("invalid input `{key}`: {reason}")]
    InvalidInput {
        /// Dotted name of the input (as in a case file).
        key: &'static str,
        /// What is wrong and what is accepted.
        reason: String,
    },
    /// The slider crank rejected a crank angle or speed (the `engine` keys).
    #[error("invalid input `engine`")]
    Kinematics(#[from] KinematicsError),
    /// The cylinder pressure could not be evaluated (the `gas` keys).
    #[error("invalid input `gas`")]
    Gas(#[from] GasError),
    /// The oil's viscosity or the liner's temperature rejected a value.
    #[error("invalid input `{key}`")]
    Lubricant {
        /// The case section whose model failed (`oil`, `liner`, `thermal`).
        key: &'static str,
        /// The lubricant model's error.
        #[source]
        source: LubricantError,
    },
    /// The film grid or the film solver could not be built.
    #[error("invalid input `{key}`")]
    FilmSetup {
        /// The case section (`grid`: the side mesh, `film`: the solver).
        key: &'static str,
        /// The film crate's error.
        #[source]
        source: FilmError,
    },
    /// The roughness's flow factors could not be built.
    #[error("invalid input `skirt.roughness_um`, `skirt.peklenik`")]
    Roughness(#[from] FlowFactorError),
    /// The homogenised waviness film model could not be built.
    #[error("invalid input `skirt.waviness_um`, `skirt.waviness_profile`")]
    WavyFilm(#[from] WavinessError),
    /// The waviness's contact geometry or the wavy contact law could not be built.
    #[error("invalid input `{key}`")]
    ContactSetup {
        /// The case section (`skirt.waviness`: the geometry, `contact`: the law).
        key: &'static str,
        /// The contact crate's error.
        #[source]
        source: ContactError,
    },
    /// A compliant skirt's film grid has more nodes per side than its dense
    /// compliance can hold ([`MAX_DENSE_NODES`]).
    #[error(
        "{axial_nodes} x {circumferential_nodes} = {} film nodes per side: a compliant skirt holds a dense compliance \
         of at most {MAX_DENSE_NODES} nodes per side ({:.1} GB)",
        axial_nodes.saturating_mul(*circumferential_nodes),
        (MAX_DENSE_NODES * MAX_DENSE_NODES * 8) as f64 / 1e9
    )]
    DenseCompliance {
        /// Nodes along the skirt.
        axial_nodes: usize,
        /// Nodes across each side.
        circumferential_nodes: usize,
    },
    /// The compliance could not be built on the film grid.
    #[error("{}", compliance_of(side))]
    Compliance {
        /// The side whose compliance failed (None: both, the built-in shell or the grid).
        side: Option<Side>,
        /// The compliance's error.
        #[source]
        source: ComplianceError,
    },
    /// The contact law's parameters are out of its range.
    #[error("the contact law")]
    ContactLaw(#[source] ContactError),
    /// A film solve failed.
    #[error("film solve on the {side} side at crank angle {ca_deg:.2} deg failed")]
    Film {
        /// Skirt side.
        side: &'static str,
        /// Crank angle, degrees.
        ca_deg: f64,
        /// The film solver's error.
        #[source]
        source: FilmError,
    },
    /// The contact law cannot answer at a node's gap: the skirt is pressed
    /// into the liner deeper than the rough contact covers (an interference
    /// the clearance and thermal growth leave no room for).
    #[error(
        "asperity contact on the {side} side at crank angle {ca_deg:.2} deg, {depth_mm:.2} mm below the skirt \
         top, {angle_deg:.1} deg from the thrust line: the gap to the crests' mean line is {gap_um:.2} um, the \
         skirt overlaps the liner; raise skirt.clearance_um, or check the thermal growth (thermal.skirt_top_c, \
         thermal.skirt_bottom_c) and the profile"
    )]
    Contact {
        /// Skirt side.
        side: &'static str,
        /// Crank angle, degrees.
        ca_deg: f64,
        /// The node's depth below the skirt top, mm.
        depth_mm: f64,
        /// The node's angle from the thrust line, degrees.
        angle_deg: f64,
        /// The gap at the node, um.
        gap_um: f64,
        /// The contact model's error.
        #[source]
        source: ContactError,
    },
    /// The elastic coupling did not converge.
    #[error(
        "skirt deformation did not converge on the {side} side at crank angle {ca_deg:.2} deg after {iterations} \
         {coupling} iterations (change in gap {residual:.3e} m{}); {advice}",
        combined.map_or(String::new(), |(it, film)| format!(
            "; then {it} iterations of film, deformation and contact as one system, film residual {film:.3e}"
        ))
    )]
    Coupling {
        /// Skirt side.
        side: &'static str,
        /// Crank angle, degrees.
        ca_deg: f64,
        /// Iterations performed.
        iterations: usize,
        /// Last change of the elastic gap, m.
        residual: f64,
        /// The coupling (`newton`, `fixed-point`).
        coupling: &'static str,
        /// The combined system's iterations and its film's last residual
        /// (scaled rows), where it took over and failed too: its deformation
        /// residual is then `residual`.
        combined: Option<(usize, f64)>,
        /// What to try.
        advice: &'static str,
    },
}

impl DynamicsError {
    pub(crate) fn invalid(key: &'static str, reason: impl Into<String>) -> Self {
        Self::InvalidInput { key, reason: reason.into() }
    }

    /// `Ok` if `v` is finite and positive, else an error naming `key`.
    pub(crate) fn require_positive(key: &'static str, v: f64) -> Result<(), Self> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Self::invalid(key, format!("{v}; must be positive")))
        }
    }
}

/// "the thrust side's compliance", or "the compliance" for both sides.
fn compliance_of(side: &Option<Side>) -> String {
    match side {
        Some(s) => format!("the {} side's compliance", s.name()),
        None => "the compliance".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::DynamicsError;

    /// A coupling the combined system failed too says so with both of its
    /// residuals: the deformation's alone (1e-15 m, met) would read as a
    /// converged coupling (robustness design 24: the film's rows stalled).
    #[test]
    fn a_failed_combined_system_reports_its_film_residual() {
        let error = |combined| DynamicsError::Coupling {
            side: "antithrust",
            ca_deg: 30.55,
            iterations: 40,
            residual: 8.5e-16,
            coupling: "Newton",
            advice: "try a finer grid",
            combined,
        };
        let text = error(Some((100, 2.4e-7))).to_string();
        assert!(text.contains("change in gap 8.500e-16 m"), "{text}");
        assert!(text.contains("then 100 iterations of film, deformation and contact as one system"), "{text}");
        assert!(text.contains("film residual 2.400e-7"), "{text}");
        let nested = error(None).to_string();
        assert!(!nested.contains("one system") && nested.ends_with("try a finer grid"), "{nested}");
    }
}
