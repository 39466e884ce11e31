//! The tables a skirt's surface texture needs, built once and shared: the
//! film model's coefficients against the gap ([`Tabulated`], for a wavy
//! skirt) and the wavy crests' rough contact ([`WavyContact`]).
//!
//! Both are pure functions of the texture and of the contact law, and they
//! are the costly part of setting a run up: on the shipped case (a rough,
//! sawtooth-wavy skirt) the film model's 8 192-point table takes 0.07 s and
//! the rough crests' contact 0.29 s, against 4 to 5 s a cycle (measured on
//! the 2-core machine beside another run). The film table was built once
//! per skirt side, and both again for every run of a sweep. An [`Engine`](crate::case::Engine) now holds them behind an
//! [`Arc`], so both sides and the finer-grid retry share them, and a
//! [`SurfaceCache`] hands the same tables to every engine with the same
//! texture and contact law (a sweep's or a calibration's runs that do not
//! vary them).

use std::sync::{Arc, Mutex};

use pfric_contact::{GreenwoodTripp, WaveShape, WavyContact};
use pfric_reynolds::film_model::Tabulated;
use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
use pfric_reynolds::{FilmModel, Smooth};

use crate::case::{ContactSettings, MachiningWaviness, Texture};
use crate::DynamicsError;

/// Finest spacing scale of the film-model table, m.
pub(crate) const TABLE_H_REF: f64 = 0.02e-6;
/// Half range of the film-model table around its centre, m.
pub(crate) const TABLE_H_MAX: f64 = 5e-3;
/// Points of the film-model table.
pub(crate) const TABLE_POINTS: usize = 8192;

/// Most sets of tables a [`SurfaceCache`] keeps: a sweep's runs share a few
/// textures at most (a waviness study has one per level), and each set is
/// about 2 MB.
pub const MAX_CACHED_SURFACES: usize = 8;

/// What a texture gives the film and the contact, built once.
pub struct SurfaceTables {
    /// The film model (flow factors, mean gap, shear and dissipation
    /// coefficients against the nominal gap).
    pub(crate) film: Arc<dyn FilmModel>,
    /// The wavy crests' contact (None: no waviness, or no contact model).
    pub(crate) wavy: Option<Arc<WavyContact>>,
}

impl std::fmt::Debug for SurfaceTables {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SurfaceTables").field("wavy", &self.wavy.is_some()).finish_non_exhaustive()
    }
}

impl SurfaceTables {
    /// The film model of `texture` and, with an asperity law and a wavy
    /// skirt, the rough crests' contact.
    pub(crate) fn of(texture: &Texture, asperities: Option<&GreenwoodTripp>) -> Result<Self, DynamicsError> {
        let wavy = match (asperities, texture.waviness) {
            (Some(c), Some(MachiningWaviness { profile, amplitude, wavelength })) if amplitude > 0.0 => {
                let shape = match profile {
                    WaveProfile::Sawtooth => WaveShape::Sawtooth,
                    WaveProfile::Sinusoid => WaveShape::Sinusoid,
                };
                let w = pfric_contact::Waviness::new(shape, amplitude, wavelength)
                    .map_err(|source| DynamicsError::ContactSetup { key: "skirt.waviness", source })?;
                let contact = WavyContact::rough(w, c.clone())
                    .map_err(|source| DynamicsError::ContactSetup { key: "contact", source })?;
                Some(Arc::new(contact))
            }
            _ => None,
        };
        Ok(Self { film: film_model(texture)?, wavy })
    }
}

/// The film model of a texture: smooth, Patir-Cheng, or a wavy film
/// (smooth or rough crests) tabulated against the gap.
fn film_model(texture: &Texture) -> Result<Arc<dyn FilmModel>, DynamicsError> {
    let rough =
        if texture.roughness > 0.0 { Some(PatirCheng::new(texture.roughness, texture.gamma, 0.5)?) } else { None };
    let model: Box<dyn FilmModel> = match (texture.waviness, rough) {
        (None, None) => return Ok(Arc::new(Smooth::default())),
        // Patir-Cheng alone is cheaper than the table's interpolation.
        (None, Some(r)) => return Ok(Arc::new(r)),
        (Some(MachiningWaviness { profile: p, amplitude: a, .. }), None) => {
            Box::new(WavyFilmModel::new(p, a, Smooth::default())?)
        }
        (Some(MachiningWaviness { profile: p, amplitude: a, .. }), Some(r)) => Box::new(WavyFilmModel::rough(p, a, r)?),
    };
    // Wavy films cost microseconds a call; tabulate them once (within 0.2 %
    // of the model, crates/reynolds/tests/tabulated.rs), densest where the
    // crests touch.
    let centre = texture.waviness.map_or(0.0, |w| w.amplitude);
    Ok(Arc::new(Tabulated::new(model.as_ref(), centre, TABLE_H_REF, TABLE_H_MAX, TABLE_POINTS)))
}

/// What the tables are built from: the texture, and the contact law's
/// inputs (all of them but the boundary friction, which the tables do not
/// see).
#[derive(Clone, Copy, Debug, PartialEq)]
struct SurfaceKey {
    texture: Texture,
    contact: Option<ContactSettings>,
}

impl SurfaceKey {
    fn of(texture: &Texture, contact: Option<&ContactSettings>) -> Self {
        let contact = contact.map(|c| ContactSettings { boundary_friction: 0.0, ..*c });
        Self { texture: *texture, contact }
    }
}

/// Surface tables shared between engines: an engine built through
/// [`Engine::with_cache`](crate::case::Engine::with_cache) takes the tables
/// of an earlier engine with the same texture and contact law instead of
/// building its own. Thread-safe: the runs of a sweep build their engines on
/// several threads at once. Keeps the [`MAX_CACHED_SURFACES`] sets used
/// last.
///
/// The key is the inputs' exact values, so sharing never changes a result:
/// the tables are the same bits either way (the tables are a deterministic
/// function of them).
#[derive(Default)]
pub struct SurfaceCache {
    /// Most recently used last.
    entries: Mutex<Vec<(SurfaceKey, Arc<SurfaceTables>)>>,
}

impl SurfaceCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The tables of `texture` with `contact` (whose asperity law is
    /// `asperities`): the cached set, or one built now and cached.
    pub(crate) fn tables(
        &self,
        texture: &Texture,
        contact: Option<&ContactSettings>,
        asperities: Option<&GreenwoodTripp>,
    ) -> Result<Arc<SurfaceTables>, DynamicsError> {
        let key = SurfaceKey::of(texture, contact);
        if let Some(found) = self.take(&key) {
            return Ok(found);
        }
        // Built outside the lock, so that other runs' engines are not held
        // up; two threads asking at once may both build (the same bits),
        // and the cache keeps one.
        let built = Arc::new(SurfaceTables::of(texture, asperities)?);
        let mut entries = self.entries.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some(i) = entries.iter().position(|(k, _)| *k == key) {
            return Ok(entries[i].1.clone());
        }
        if entries.len() >= MAX_CACHED_SURFACES {
            entries.remove(0);
        }
        entries.push((key, built.clone()));
        Ok(built)
    }

    /// Holds `tables` as the tables of `texture` with `contact`.
    pub(crate) fn insert(&self, texture: &Texture, contact: Option<&ContactSettings>, tables: Arc<SurfaceTables>) {
        let key = SurfaceKey::of(texture, contact);
        let mut entries = self.entries.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        entries.retain(|(k, _)| *k != key);
        if entries.len() >= MAX_CACHED_SURFACES {
            entries.remove(0);
        }
        entries.push((key, tables));
    }

    /// The cached tables of `key`, moved to the most recently used end.
    fn take(&self, key: &SurfaceKey) -> Option<Arc<SurfaceTables>> {
        let mut entries = self.entries.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let i = entries.iter().position(|(k, _)| k == key)?;
        let entry = entries.remove(i);
        let found = entry.1.clone();
        entries.push(entry);
        Some(found)
    }

    /// Number of sets of tables held.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).len()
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
    use crate::reference::waukesha_like;

    fn wavy(amplitude: f64) -> Option<MachiningWaviness> {
        Some(MachiningWaviness { profile: WaveProfile::Sawtooth, amplitude, wavelength: 0.25e-3 })
    }

    /// Engines built through one cache share one set of tables where the
    /// texture and the contact law's inputs are the same, whatever else
    /// differs (clearance, the boundary friction the tables do not see),
    /// and the finer-grid retry shares its engine's; a different roughness
    /// or waviness builds its own. The shared tables are the ones a fresh
    /// build gives, to the bit, at gaps across the table (so sharing cannot
    /// change a result) and in the crests' contact pressure.
    #[test]
    fn engines_with_one_texture_share_one_set_of_tables() {
        let cache = SurfaceCache::new();
        let mut case = waukesha_like();
        case.texture.waviness = wavy(10e-6);
        let first = Engine::with_cache(case.clone(), &cache).unwrap();
        let mut other = case.clone();
        other.skirt.clearance *= 1.5;
        other.contact.as_mut().unwrap().boundary_friction = 0.05;
        let second = Engine::with_cache(other, &cache).unwrap();
        assert!(Arc::ptr_eq(first.surfaces(), second.surfaces()));
        assert!(Arc::ptr_eq(first.surfaces(), first.refined().unwrap().surfaces()));
        assert_eq!(cache.len(), 1);

        let mut rougher = case.clone();
        rougher.texture.roughness *= 2.0;
        let third = Engine::with_cache(rougher, &cache).unwrap();
        assert!(!Arc::ptr_eq(first.surfaces(), third.surfaces()));
        let mut deeper = case.clone();
        deeper.texture.waviness = wavy(12e-6);
        let fourth = Engine::with_cache(deeper, &cache).unwrap();
        assert!(!Arc::ptr_eq(first.surfaces(), fourth.surfaces()));
        assert_eq!(cache.len(), 3);

        let fresh = Engine::new(case).unwrap();
        let (shared, own) = (first.surfaces(), fresh.surfaces());
        assert!(!Arc::ptr_eq(shared, own));
        let mut touching = 0;
        for h in [0.5e-6, 2e-6, 9.7e-6, 10e-6, 10.3e-6, 25e-6, 1e-4] {
            let (a, b) = (shared.wavy.as_ref().unwrap(), own.wavy.as_ref().unwrap());
            touching += usize::from(a.evaluate(h).is_ok_and(|s| s.pressure > 0.0));
            assert_eq!(shared.film.local(h).to_array(), own.film.local(h).to_array(), "gap {h:e}");
            let pressure = |w: &WavyContact| w.evaluate(h).ok().map(|s| s.pressure.to_bits());
            assert_eq!(pressure(a), pressure(b), "gap {h:e}");
        }
        assert!(touching > 0, "no gap compared is in the crests' contact");
        // The rougher skirt's film differs: the key is not too coarse.
        assert_ne!(shared.film.local(11e-6).to_array(), third.surfaces().film.local(11e-6).to_array());
    }

    /// The cache keeps the sets used last, at most
    /// [`MAX_CACHED_SURFACES`]: a set asked for again stays, the one not
    /// asked for longest goes.
    #[test]
    fn the_cache_keeps_the_sets_used_last() {
        let cache = SurfaceCache::new();
        let texture = |k: usize| Texture { roughness: (0.1 + 0.05 * k as f64) * 1e-6, gamma: 1.0, waviness: None };
        let tables = |k: usize| cache.tables(&texture(k), None, None).unwrap();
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
