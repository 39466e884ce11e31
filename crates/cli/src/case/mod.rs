//! Reading case files: the film file of `pfric film` ([`film`], its keys in
//! one registry like the engine case's, `crate::cycle_case`), and what both
//! readers share.

pub mod film;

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
