//! The tables a skirt's surface texture needs, built once and shared: the
//! film model's coefficients against the gap ([`Tabulated`], for a wavy
//! skirt) and the wavy crests' rough contact ([`WavyContact`]).
//!
//! Both are pure functions of the texture and of the asperity law, and
//! they are the costly part of setting a run up: on the shipped case (a
//! rough, sawtooth-wavy skirt) the film model's 8 192-point table takes
//! 0.07 s and the rough crests' contact 0.29 s, against 4 to 5 s a cycle
//! (measured on the 2-core machine beside another run).
//!
//! A run asks its engine's [`SurfaceCache`] for them when it starts
//! ([`SurfaceCache::tables`]): both sides and the finer-grid retry share
//! one set, and so do all the runs of a process with the same texture and
//! asperity law (a sweep's runs are threads of one process; the cli keeps
//! one cache for it). They are built when a run starts, not when its
//! engine is built, so that a sweep's check of every run's case before the
//! first starts neither builds them one after the other nor holds them;
//! [`check_texture`] finds at that check what the inputs alone tell would
//! make them fail.

use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use pfric_contact::{ContactError, GreenwoodTripp, WaveShape, WavyContact};
use pfric_reynolds::film_model::Tabulated;
use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
use pfric_reynolds::{FilmModel, Smooth};

use crate::case::{MachiningWaviness, Texture};
use crate::DynamicsError;

/// Finest spacing scale of the film-model table, m.
const TABLE_H_REF: f64 = 0.02e-6;
/// Half range of the film-model table around its centre, m.
const TABLE_H_MAX: f64 = 5e-3;
/// Points of the film-model table.
const TABLE_POINTS: usize = 8192;

/// Most sets of tables a [`SurfaceCache`] keeps: the runs of a sweep in
/// progress at once (one per core) and a few textures more; a wavy set's
/// film table alone is 2 MB (8 191 intervals of 240 bytes).
pub const MAX_CACHED_SURFACES: usize = 8;

/// What a texture gives the film and the contact, built once.
pub(crate) struct SurfaceTables {
    /// The film model (flow factors, mean gap, shear and dissipation
    /// coefficients against the nominal gap).
    pub(crate) film: Arc<dyn FilmModel>,
    /// The wavy crests' contact (None: no waviness, or no contact model).
    pub(crate) wavy: Option<Arc<WavyContact>>,
}

/// The film model of `texture` before any tabulation, and the crests' wave
/// of a wavy skirt in contact: what [`check_texture`] validates and
/// [`SurfaceTables::build`] builds from.
struct Parts {
    film: Box<dyn FilmModel>,
    tabulate: bool,
    crests: Option<(pfric_contact::Waviness, GreenwoodTripp)>,
}

impl Parts {
    fn of(texture: &Texture, asperities: Option<&GreenwoodTripp>) -> Result<Self, DynamicsError> {
        let rough =
            if texture.roughness > 0.0 { Some(PatirCheng::new(texture.roughness, texture.gamma, 0.5)?) } else { None };
        let (film, tabulate): (Box<dyn FilmModel>, bool) = match (texture.waviness, rough) {
            (None, None) => (Box::new(Smooth::default()), false),
            // Patir-Cheng alone is cheaper than the table's interpolation.
            (None, Some(r)) => (Box::new(r), false),
            (Some(MachiningWaviness { profile: p, amplitude: a, .. }), None) => {
                (Box::new(WavyFilmModel::new(p, a, Smooth::default())?), true)
            }
            (Some(MachiningWaviness { profile: p, amplitude: a, .. }), Some(r)) => {
                (Box::new(WavyFilmModel::rough(p, a, r)?), true)
            }
        };
        let crests = match (asperities, texture.waviness) {
            (Some(c), Some(MachiningWaviness { profile, amplitude, wavelength })) if amplitude > 0.0 => {
                let shape = match profile {
                    WaveProfile::Sawtooth => WaveShape::Sawtooth,
                    WaveProfile::Sinusoid => WaveShape::Sinusoid,
                };
                let w = pfric_contact::Waviness::new(shape, amplitude, wavelength)
                    .map_err(|source| DynamicsError::ContactSetup { key: "skirt.waviness", source })?;
                Some((w, *c))
            }
            _ => None,
        };
        Ok(Self { film, tabulate, crests })
    }
}

/// Checks that the tables of `texture` with the asperity law `asperities`
/// can be built, as far as the inputs alone tell (the film model's and the
/// crests' parameters), without building them.
pub(crate) fn check_texture(texture: &Texture, asperities: Option<&GreenwoodTripp>) -> Result<(), DynamicsError> {
    Parts::of(texture, asperities).map(|_| ())
}

impl SurfaceTables {
    /// The film model of `parts` (a wavy film tabulated against the gap,
    /// centred on the crests of `texture`) and, with crests in contact,
    /// their rough contact: the part that can still fail (the contact's
    /// table is solved for, [`WavyContact::rough`]).
    fn build(parts: Parts, texture: &Texture) -> Result<Self, ContactError> {
        let film: Arc<dyn FilmModel> = if parts.tabulate {
            // Wavy films cost microseconds a call; tabulate them once
            // (within 0.2 % of the model, crates/reynolds/tests/tabulated.rs),
            // densest where the crests touch.
            let centre = texture.waviness.map_or(0.0, |w| w.amplitude);
            Arc::new(Tabulated::new(parts.film.as_ref(), centre, TABLE_H_REF, TABLE_H_MAX, TABLE_POINTS))
        } else {
            Arc::from(parts.film)
        };
        let wavy = match parts.crests {
            Some((w, c)) => Some(Arc::new(WavyContact::rough(w, c)?)),
            None => None,
        };
        Ok(Self { film, wavy })
    }
}

/// What the tables are built from: the texture and the asperity law.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SurfaceKey {
    texture: Texture,
    asperities: Option<GreenwoodTripp>,
}

/// One key's tables: built once by the first run that asks, the others
/// waiting for it; a failure is kept too, so that the runs of a texture
/// whose contact table cannot be solved do not each try again.
type Slot = Arc<OnceLock<Result<Arc<SurfaceTables>, ContactError>>>;

/// Surface tables shared between runs: a run whose engine shares this
/// cache ([`Engine::with_cache`](crate::case::Engine::with_cache)) takes
/// the tables of an earlier run with the same texture and asperity law
/// instead of building its own. Thread-safe: the runs of a sweep start on
/// several threads at once, and one builds while the others with the same
/// key wait. Keeps the [`MAX_CACHED_SURFACES`] sets used last.
///
/// The key is the inputs' exact values and the tables are a deterministic
/// function of them, so sharing never changes a result.
#[derive(Default)]
pub struct SurfaceCache {
    /// Most recently used last.
    entries: Mutex<Vec<(SurfaceKey, Slot)>>,
}

impl std::fmt::Debug for SurfaceCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SurfaceCache").finish_non_exhaustive()
    }
}

impl SurfaceCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The entries, most recently used last. Nothing panics while they are
    /// held (the tables are built outside the lock), so a poisoned lock
    /// still holds a consistent list.
    fn entries(&self) -> MutexGuard<'_, Vec<(SurfaceKey, Slot)>> {
        self.entries.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// The tables of `texture` with the asperity law `asperities`: the
    /// cached set, or one built now (or being built by another run, waited
    /// for) and cached.
    pub(crate) fn tables(
        &self,
        texture: &Texture,
        asperities: Option<&GreenwoodTripp>,
    ) -> Result<Arc<SurfaceTables>, DynamicsError> {
        let parts = Parts::of(texture, asperities)?;
        let key = SurfaceKey { texture: *texture, asperities: asperities.copied() };
        let slot = {
            let mut entries = self.entries();
            match entries.iter().position(|(k, _)| *k == key) {
                Some(i) => {
                    // Moved to the most recently used end.
                    let entry = entries.remove(i);
                    let slot = entry.1.clone();
                    entries.push(entry);
                    slot
                }
                None => {
                    if entries.len() >= MAX_CACHED_SURFACES {
                        entries.remove(0);
                    }
                    let slot = Slot::default();
                    entries.push((key, slot.clone()));
                    slot
                }
            }
        };
        // Built outside the lock: runs of other textures are not held up.
        slot.get_or_init(|| SurfaceTables::build(parts, texture).map(Arc::new)).clone().map_err(|source| {
            DynamicsError::ContactSetup {
                key: "skirt.waviness_um, skirt.waviness_wavelength_mm, skirt.roughness_um and contact",
                source,
            }
        })
    }

    /// Number of sets of tables held.
    pub fn len(&self) -> usize {
        self.entries().len()
    }

    /// Whether no tables are held.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Engine;
    use crate::cycle::{run, CycleOptions, Silent};
    use crate::reference::waukesha_like;

    fn wavy(amplitude: f64) -> Option<MachiningWaviness> {
        Some(MachiningWaviness { profile: WaveProfile::Sawtooth, amplitude, wavelength: 0.25e-3 })
    }

    fn bits(v: [f64; pfric_reynolds::film_model::LOCAL_FILM_FIELDS]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Runs of engines built with one cache share one set of tables where
    /// the texture and the asperity law are the same, whatever else differs
    /// (clearance, the boundary friction the tables do not see), and the
    /// finer-grid retry shares its engine's. Any input of the tables that
    /// differs (roughness, waviness amplitude, wavelength, profile, the
    /// liner's modulus in the asperity law) builds its own set. Building an
    /// engine builds no tables: its runs do.
    #[test]
    fn engines_with_one_texture_share_one_set_of_tables() {
        let cache = Arc::new(SurfaceCache::new());
        let mut case = waukesha_like();
        case.texture.waviness = wavy(10e-6);
        let first = Engine::with_cache(case.clone(), &cache).unwrap();
        assert!(cache.is_empty(), "an engine is built without its tables");
        let mut other = case.clone();
        other.skirt.clearance *= 1.5;
        other.contact.as_mut().unwrap().boundary_friction = 0.05;
        let second = Engine::with_cache(other, &cache).unwrap();
        let shared = first.surfaces().unwrap();
        assert!(Arc::ptr_eq(&shared, &second.surfaces().unwrap()));
        assert!(Arc::ptr_eq(&shared, &first.refined().unwrap().surfaces().unwrap()));
        assert_eq!(cache.len(), 1);

        let mut variants = Vec::new();
        let mut c = case.clone();
        c.texture.roughness *= 2.0;
        variants.push(c);
        let mut c = case.clone();
        c.texture.waviness = wavy(12e-6);
        variants.push(c);
        let mut c = case.clone();
        c.texture.waviness.as_mut().unwrap().wavelength = 0.3e-3;
        variants.push(c);
        let mut c = case.clone();
        c.texture.waviness.as_mut().unwrap().profile = WaveProfile::Sinusoid;
        variants.push(c);
        let mut c = case.clone();
        c.contact.as_mut().unwrap().liner.youngs_modulus = 200e9;
        variants.push(c);
        let mut sets = vec![shared.clone()];
        for v in variants {
            let tables = Engine::with_cache(v, &cache).unwrap().surfaces().unwrap();
            assert!(sets.iter().all(|s| !Arc::ptr_eq(s, &tables)));
            sets.push(tables);
        }
        assert_eq!(cache.len(), 6);
        // The rougher skirt's film differs: the key is not too coarse.
        assert_ne!(bits(shared.film.local(11e-6).to_array()), bits(sets[1].film.local(11e-6).to_array()));
    }

    /// A run whose tables another engine's run built (a run of the same
    /// texture at another clearance, through the cache) gives the result of
    /// the same run with tables of its own, to the bit: every output row's
    /// eccentricities and film figures and the cycle's friction works. One
    /// cycle of the reference engine (rigid, 14 x 7) with a wavy, rough
    /// skirt.
    #[test]
    fn a_run_on_shared_tables_is_the_run_on_its_own() {
        let mut case = waukesha_like();
        case.texture.waviness = wavy(10e-6);
        let options = CycleOptions { max_cycles: 1, ..Default::default() };
        let cache = Arc::new(SurfaceCache::new());
        let mut other = case.clone();
        other.skirt.clearance *= 1.5;
        run(&Engine::with_cache(other, &cache).unwrap(), &options, &mut Silent).unwrap();
        assert_eq!(cache.len(), 1);
        let shared = run(&Engine::with_cache(case.clone(), &cache).unwrap(), &options, &mut Silent).unwrap();
        assert_eq!(cache.len(), 1, "the second run took the first one's tables");
        let own = run(&Engine::new(case).unwrap(), &options, &mut Silent).unwrap();
        assert_eq!(shared.rows.len(), own.rows.len());
        for (a, b) in shared.rows.iter().zip(&own.rows) {
            assert_eq!(a.e_t.to_bits(), b.e_t.to_bits(), "{} deg", a.ca_deg);
            assert_eq!(a.e_b.to_bits(), b.e_b.to_bits(), "{} deg", a.ca_deg);
            for (sa, sb) in a.sides.iter().zip(&b.sides) {
                assert_eq!(format!("{sa:?}"), format!("{sb:?}"), "{} deg", a.ca_deg);
            }
        }
        let works = |r: &crate::cycle::CycleResult| {
            let s = &r.summary;
            [s.friction_work, s.friction_work_hydro, s.friction_work_contact].map(f64::to_bits)
        };
        assert_eq!(works(&shared), works(&own));
    }

    /// The cache keeps the sets used last, at most
    /// [`MAX_CACHED_SURFACES`]: a set asked for again stays, the one not
    /// asked for longest goes.
    #[test]
    fn the_cache_keeps_the_sets_used_last() {
        let cache = SurfaceCache::new();
        let texture = |k: usize| Texture { roughness: (0.1 + 0.05 * k as f64) * 1e-6, gamma: 1.0, waviness: None };
        let tables = |k: usize| cache.tables(&texture(k), None).unwrap();
        let zeroth = tables(0);
        let first = tables(1);
        for k in 2..MAX_CACHED_SURFACES {
            tables(k);
        }
        assert_eq!(cache.len(), MAX_CACHED_SURFACES);
        // Asked again: the same set, now the most recently used.
        assert!(Arc::ptr_eq(&zeroth, &tables(0)));
        tables(MAX_CACHED_SURFACES);
        assert_eq!(cache.len(), MAX_CACHED_SURFACES);
        assert!(Arc::ptr_eq(&zeroth, &tables(0)), "the set used last stays");
        assert!(!Arc::ptr_eq(&first, &tables(1)), "the set not used longest was dropped and is built again");
    }
}
