//! Reading case files, each through its key registry (one definition per
//! key drives the parser, `--set`, the sweep axes and the generated docs):
//! [`keys`] the registry itself, [`engine`] the engine case of `pfric cycle`
//! and the sweep, [`film`] the film file of `pfric film`, [`compliance`] the
//! condensed-FE compliance files an engine case names, [`check`] the checks
//! of values against each other; and what the readers share.

pub(crate) mod check;
pub(crate) mod compliance;
pub mod engine;
pub mod film;
pub mod keys;
#[cfg(test)]
mod reader_props;

use pfric_reynolds::Cavitation;

/// Every cavitation model, in the order the docs list them.
const CAVITATION_MODELS: [Cavitation; 4] =
    [Cavitation::None, Cavitation::HalfSommerfeld, Cavitation::Reynolds, Cavitation::Jfo];

/// The cavitation model a case file names (`jfo`, `reynolds`,
/// `half-sommerfeld`, `none`: [`Cavitation::name`]), so the names are
/// written once, by the solver.
pub fn cavitation(name: &str) -> Option<Cavitation> {
    CAVITATION_MODELS.into_iter().find(|c| c.name() == name)
}

#[cfg(test)]
mod tests {
    /// Each model reads back from its own name, and nothing else reads.
    #[test]
    fn cavitation_names_round_trip() {
        for c in super::CAVITATION_MODELS {
            assert_eq!(super::cavitation(c.name()), Some(c));
        }
        assert_eq!(super::cavitation("elrod"), None);
    }
}
