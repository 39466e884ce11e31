//! What defines an engine run ([`EngineCase`]: crank, gas, piston, skirt,
//! film, oil, contact, compliance, thermal growth) and its validated form
//! ([`Engine`]): the side meshes, the contact law and the compliance
//! matrices built once on the film grid, so the run and its finer-grid
//! retry never rebuild or re-check them (and the surface tables shared,
//! [`crate::surfaces`]).

use std::sync::Arc;

use pfric_contact::{GreenwoodTripp, Material, Roughness};
use pfric_reynolds::waviness::WaveProfile;
use pfric_reynolds::Cavitation;

use crate::compliance::{ComplianceMatrix, SkirtGrid, SkirtShell, MAX_DENSE_NODES};
use crate::gas::CylinderPressure;
use crate::kinematics::SliderCrank;
use crate::liner::SkirtOilTemperature;
use crate::lubricant::Oil;
use crate::piston::PistonInertia;
use crate::skirt::{Side, SideMesh, SkirtGeometry};
use crate::surfaces::{check_texture, SurfaceCache, SurfaceTables};
use crate::DynamicsError;

/// Where the oil viscosity comes from.
#[derive(Clone, Debug)]
pub enum Viscosity {
    /// One value for the whole cycle (the legacy model), Pa s.
    Constant(f64),
    /// An oil at the liner temperature: at the skirt mid-point, or at each
    /// node when `per_node` (App. B).
    Oil {
        /// The oil.
        oil: Oil,
        /// The liner temperature seen by the skirt.
        temperature: SkirtOilTemperature,
        /// Evaluate at each node's own liner position.
        per_node: bool,
    },
}

/// Surface texture of the skirt as the film sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Texture {
    /// Composite RMS roughness, m (0: smooth).
    pub roughness: f64,
    /// Peklenik number of the roughness.
    pub gamma: f64,
    /// Machining waviness (none: a surface without grooves).
    pub waviness: Option<MachiningWaviness>,
}

/// Machining waviness of the skirt: parallel grooves across the sliding
/// direction, seen by the film (homogenised) and by the crest contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MachiningWaviness {
    /// Groove shape.
    pub profile: WaveProfile,
    /// Amplitude, crest above the mean line, m.
    pub amplitude: f64,
    /// Wavelength (groove pitch), m.
    pub wavelength: f64,
}

/// Asperity and crest contact: the Greenwood-Tripp law on the skirt's
/// roughness ([`Texture::roughness`]; [`Engine::new`] builds it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSettings {
    /// Asperity density times asperity radius times roughness, `eta beta sigma`.
    pub eta_beta_sigma: f64,
    /// Roughness over asperity radius, `sigma / beta`.
    pub sigma_over_beta: f64,
    /// The skirt's elastic constants.
    pub skirt: Material,
    /// The liner's elastic constants.
    pub liner: Material,
    /// Boundary friction coefficient.
    pub boundary_friction: f64,
}

/// Roughness the contact law takes for a smooth skirt (`Texture::roughness`
/// = 0, where the film model has no flow factors), m: a nanometre keeps the
/// law defined and puts its contact pressure at gaps no film reaches.
const SMOOTH_CONTACT_SIGMA: f64 = 1e-9;

/// How the skirt's deformation is coupled to its film.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coupling {
    /// No deformation.
    Rigid,
    /// The legacy iteration: film, then `dh = C p`, relaxed, until the gap
    /// changes by less than `tolerance`; the relaxation factor starts at
    /// `relaxation` and adapts by Aitken's secant rule.
    FixedPoint {
        /// Initial relaxation factor in (0, 1].
        relaxation: f64,
        /// Largest change of the elastic gap accepted as converged, m.
        tolerance: f64,
        /// Iteration limit per evaluation.
        max_iterations: usize,
    },
    /// Ch. 5's combined system: Newton's method on `dh = C p_total(h0 + dh)`
    /// with the Jacobian `I - C (dp/dh + dp_c/dh)` of the film (from the
    /// converged film's own linearisation, [`FilmSolver::pressure_gap_jacobian`])
    /// and of the contact law; the Jacobian is reused across iterations and
    /// evaluations while the residual falls fast, and rebuilt when it does not.
    Newton {
        /// Largest change of the elastic gap accepted as converged, m.
        tolerance: f64,
        /// Iteration limit per evaluation.
        max_iterations: usize,
        /// Which Newton system.
        system: NewtonSystem,
    },
}

/// Which Newton system the coupling solves at an evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonSystem {
    /// A film converged at each deformation and Newton's step on the
    /// deformation alone (cheap: the film's Jacobian is reused across
    /// iterations and evaluations), handing over to the combined system
    /// where it does not converge within its budget.
    NestedThenCombined,
    /// Film, deformation and contact as one system at every evaluation
    /// (pfric_reynolds' `solve_with_foundation`): the film's rupture moves
    /// with the deformation inside each iteration, and a merit function
    /// decreases at every step.
    Combined,
}

/// Film grid and solver settings of each skirt side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmSettings {
    /// Nodes along the skirt (axial).
    pub axial_nodes: usize,
    /// Nodes across each side (circumferential).
    pub circumferential_nodes: usize,
    /// Cavitation model.
    pub cavitation: Cavitation,
    /// Oil layer on the liner, m (`None`: fully flooded).
    pub oil_film: Option<f64>,
    /// Cavitation pressure, gauge, Pa.
    pub cavitation_pressure: f64,
    /// How the film stores oil in time ([`FilmStorage`]).
    pub storage: FilmStorage,
}

/// How the skirt's film stores oil in time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FilmStorage {
    /// The legacy quasi-steady squeeze ([`Storage::Squeeze`]): `theta (dh_T/dh)
    /// dh/dt` where the gap opens, `(dh_T/dh) dh/dt` where it closes, the
    /// film fraction's own rate `h_T dtheta/dt` left out. A closing,
    /// ruptured zone expels oil at the full-film rate and so creates oil
    /// (about 0.4 % of the shipped case's supply; most of a thin or dry
    /// film's load), which the oil balance of each run measures. The
    /// right-hand side of the piston's equations is a function of the state
    /// alone, as the integrator's error control assumes, so it is several
    /// times cheaper.
    QuasiSteady,
    /// The transient JFO film, `d(theta h_T)/dt` with the film fraction
    /// carried from the integrator's last accepted step (one implicit step of
    /// the film per integrator step), and the elastic squeeze where asked
    /// for. Exact in its oil; its right-hand side depends on the step, so the
    /// integrator takes several times the steps.
    #[default]
    Transient,
}

/// Thermal growth of skirt and liner (MODEL.md Section 3, off in the
/// thesis baseline): the liner bore grows by `alpha_l R (T_liner - T_ref)`,
/// opening the gap, with the liner temperature at the node's own liner
/// position; the skirt grows by `alpha_p R (T_skirt(z) - T_ref)`, closing
/// it, with the skirt temperature linear from its top to its bottom.
#[derive(Clone, Debug)]
pub struct Thermal {
    /// Skirt expansion coefficient, 1/K.
    pub alpha_skirt: f64,
    /// Liner expansion coefficient, 1/K.
    pub alpha_liner: f64,
    /// Temperature of the cold (as-machined) geometry, deg C.
    pub reference_c: f64,
    /// Skirt temperature at its top, deg C.
    pub skirt_top_c: f64,
    /// Skirt temperature at its bottom, deg C.
    pub skirt_bottom_c: f64,
    /// The liner temperature along the skirt.
    pub liner: SkirtOilTemperature,
}

impl Thermal {
    /// Change of the radial gap at depth `z` on a skirt of length `length`
    /// and radius `radius`, with the liner at temperature `liner_c` there, m.
    pub fn gap_change(&self, radius: f64, z: f64, length: f64, liner_c: f64) -> f64 {
        let skirt_c = self.skirt_top_c + (self.skirt_bottom_c - self.skirt_top_c) * z / length;
        radius * (self.alpha_liner * (liner_c - self.reference_c) - self.alpha_skirt * (skirt_c - self.reference_c))
    }
}

/// Everything that defines an engine run.
#[derive(Clone, Debug)]
pub struct EngineCase {
    /// Slider crank.
    pub crank: SliderCrank,
    /// Crank speed, rad/s.
    pub omega: f64,
    /// Bore, m.
    pub bore: f64,
    /// Cylinder pressure over the cycle.
    pub pressure: CylinderPressure,
    /// Masses and geometry of piston and pin.
    pub inertia: PistonInertia,
    /// Skirt shape.
    pub skirt: SkirtGeometry,
    /// Film settings.
    pub film: FilmSettings,
    /// Skirt texture.
    pub texture: Texture,
    /// Oil viscosity.
    pub viscosity: Viscosity,
    /// Contact (None: no contact model; a touching skirt then fails).
    pub contact: Option<ContactSettings>,
    /// Where the skirt's compliance comes from ([`Engine::new`] builds it on
    /// the film grid).
    pub compliance: ComplianceSource,
    /// Deformation coupling.
    pub coupling: Coupling,
    /// Whether the film feels the rate of the elastic deformation as well as
    /// the rigid motion's (MODEL.md Section 4). Only the Newton coupling can
    /// carry it: the squeeze film resists the deformation's rate with a time
    /// constant `tau = C Z` far above the integrator's step, and the relaxed
    /// fixed-point iteration on `dh = C p` has the gain `tau / dt > 1`.
    pub elastic_squeeze: bool,
    /// Thermal growth (None: cold geometry).
    pub thermal: Option<Thermal>,
}

/// Where the skirt's compliance comes from.
#[derive(Clone, Debug)]
pub enum ComplianceSource {
    /// No deformation.
    Rigid,
    /// The built-in shell model ([`SkirtShell`]), the same on both sides.
    Shell(SkirtShell),
    /// Condensed FE compliances of the thrust and anti-thrust sides,
    /// interpolated onto the film grid ([`ComplianceMatrix::from_fe`]).
    Fe(Box<[CondensedCompliance; 2]>),
}

/// A condensed FE compliance of one skirt side: its nodes in the film's
/// frame and its force-based matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct CondensedCompliance {
    /// Axial node positions from the skirt top, m.
    pub z_m: Vec<f64>,
    /// Arc positions from the thrust line, m.
    pub s_m: Vec<f64>,
    /// Force-based compliance, row-major, one row and column per node, m/N.
    pub g_m_per_n: Vec<f64>,
}

/// How far a film node may lie outside the FE nodes' bounding box, in axial
/// film spacings: a tenth of a spacing forgives an FE mesh whose edge nodes
/// are rounded to the film's edges, while a mesh that misses a part of the
/// skirt is refused.
const FE_MAX_OUTSIDE_SPACINGS: f64 = 0.1;

/// A validated engine case: the side meshes, the contact law and the
/// compliance on the film grid, built once, and the cache its runs take
/// their surface tables from.
#[derive(Clone, Debug)]
pub struct Engine {
    case: EngineCase,
    meshes: [SideMesh; 2],
    compliance: [Option<ComplianceMatrix>; 2],
    asperities: Option<GreenwoodTripp>,
    /// Where a run of this engine takes its surface tables from (shared
    /// with the finer-grid retry, and with other engines built with it).
    surfaces: Arc<SurfaceCache>,
}

impl Engine {
    /// Builds the side meshes, the contact law and, for a compliant skirt,
    /// the compliance of each side on its film grid, and checks the inputs
    /// of the surface texture's tables (a run builds them when it starts,
    /// [`crate::surfaces`]). A compliant skirt's dense compliance holds at
    /// most [`MAX_DENSE_NODES`] nodes per side
    /// ([`DynamicsError::DenseCompliance`]).
    pub fn new(case: EngineCase) -> Result<Self, DynamicsError> {
        Self::with_cache(case, &Arc::new(SurfaceCache::new()))
    }

    /// As [`Engine::new`], its runs taking the surface tables from `cache`
    /// where a run of an engine with the same texture and asperity law built
    /// them before (a sweep's runs), and leaving theirs there otherwise.
    pub fn with_cache(case: EngineCase, cache: &Arc<SurfaceCache>) -> Result<Self, DynamicsError> {
        Self::check_elastic_squeeze(&case)?;
        let f = &case.film;
        let meshes = [
            case.skirt.mesh(Side::Thrust, f.axial_nodes, f.circumferential_nodes)?,
            case.skirt.mesh(Side::AntiThrust, f.axial_nodes, f.circumferential_nodes)?,
        ];
        let compliance = match &case.compliance {
            ComplianceSource::Rigid => [None, None],
            source => {
                let nodes = f.axial_nodes.checked_mul(f.circumferential_nodes);
                if nodes.is_none_or(|n| n > MAX_DENSE_NODES) {
                    return Err(DynamicsError::DenseCompliance {
                        axial_nodes: f.axial_nodes,
                        circumferential_nodes: f.circumferential_nodes,
                    });
                }
                let skirt = &case.skirt;
                let grid = SkirtGrid::new(
                    f.axial_nodes,
                    f.circumferential_nodes,
                    skirt.scaled_length(),
                    skirt.radius * skirt.scaled_arc(),
                )
                .map_err(|source| DynamicsError::Compliance { side: None, source })?;
                match source {
                    ComplianceSource::Rigid => unreachable!("matched above"),
                    ComplianceSource::Shell(shell) => {
                        let c = shell
                            .compliance(&grid)
                            .map_err(|source| DynamicsError::Compliance { side: None, source })?;
                        [Some(c.clone()), Some(c)]
                    }
                    ComplianceSource::Fe(sides) => {
                        let side = |fe: &CondensedCompliance, side: Side| {
                            ComplianceMatrix::from_fe(
                                &grid,
                                &fe.z_m,
                                &fe.s_m,
                                &fe.g_m_per_n,
                                FE_MAX_OUTSIDE_SPACINGS * grid.dz(),
                            )
                            .map(|(c, _)| Some(c))
                            .map_err(|source| DynamicsError::Compliance { side: Some(side), source })
                        };
                        [side(&sides[0], Side::Thrust)?, side(&sides[1], Side::AntiThrust)?]
                    }
                }
            }
        };
        let asperities = match &case.contact {
            Some(c) => {
                let sigma = case.texture.roughness.max(SMOOTH_CONTACT_SIGMA);
                let roughness =
                    Roughness::new(sigma, c.eta_beta_sigma, c.sigma_over_beta).map_err(DynamicsError::ContactLaw)?;
                Some(GreenwoodTripp::new(roughness, &c.skirt, &c.liner).map_err(DynamicsError::ContactLaw)?)
            }
            None => None,
        };
        check_texture(&case.texture, asperities.as_ref())?;
        case.inertia.validate()?;
        Ok(Self { case, meshes, compliance, asperities, surfaces: cache.clone() })
    }

    /// The settings the elastic squeeze cannot run with on a compliant
    /// skirt: a quasi-steady film (the deformation's rate is measured over
    /// the transient film's steps) and the fixed-point coupling (which
    /// diverges once the film resists the deformation's rate). Checked
    /// before the compliance is built (an FE compliance can take seconds).
    fn check_elastic_squeeze(case: &EngineCase) -> Result<(), DynamicsError> {
        let compliant = !matches!(case.compliance, ComplianceSource::Rigid);
        if case.elastic_squeeze && compliant && case.film.storage != FilmStorage::Transient {
            return Err(DynamicsError::invalid(
                "compliance.elastic_squeeze",
                "true with film.storage = \"quasi-steady\": the elastic deformation's rate is measured over the \
                 transient film's steps; set film.storage = \"transient\" (with compliance.coupling = \"newton\"), \
                 or compliance.elastic_squeeze = false",
            ));
        }
        if case.elastic_squeeze && compliant && matches!(case.coupling, Coupling::FixedPoint { .. }) {
            return Err(DynamicsError::invalid(
                "compliance.elastic_squeeze",
                "true with compliance.coupling = \"fixed-point\": the relaxed iteration on dh = C p diverges once \
                 the film resists the deformation's rate (its gain is the squeeze time constant over the step); \
                 use compliance.coupling = \"newton\", or compliance.elastic_squeeze = false for the legacy, \
                 quasi-static deformation",
            ));
        }
        Ok(())
    }

    /// The case as given.
    pub fn case(&self) -> &EngineCase {
        &self.case
    }

    /// The thrust and anti-thrust side meshes.
    pub fn meshes(&self) -> &[SideMesh; 2] {
        &self.meshes
    }

    /// The compliance of the thrust and anti-thrust sides on the film grid
    /// (None: rigid).
    pub fn compliance(&self) -> &[Option<ComplianceMatrix>; 2] {
        &self.compliance
    }

    /// The Greenwood-Tripp asperity law (None: no contact model).
    pub fn asperities(&self) -> Option<&GreenwoodTripp> {
        self.asperities.as_ref()
    }

    /// The surface tables (film model, wavy crests' contact), from the
    /// engine's cache or built now.
    pub(crate) fn surfaces(&self) -> Result<Arc<SurfaceTables>, DynamicsError> {
        self.surfaces.tables(&self.case.texture, self.asperities.as_ref())
    }

    /// The same case on a film grid 1.5 times as fine each way (the
    /// finer-grid retry of [`crate::cycle::run_refining`]).
    pub fn refined(&self) -> Result<Self, DynamicsError> {
        let mut case = self.case.clone();
        let [axial, circumferential] = refined_film_nodes([case.film.axial_nodes, case.film.circumferential_nodes]);
        case.film.axial_nodes = axial;
        case.film.circumferential_nodes = circumferential;
        // The texture and contact law are the same: so are the tables.
        Self::with_cache(case, &self.surfaces)
    }
}

/// The retry's film grid (axial, circumferential nodes): 1.5 times as many
/// each way, rounded half up.
pub(crate) fn refined_film_nodes(nodes: [usize; 2]) -> [usize; 2] {
    nodes.map(|n| (n * 3 + 1) / 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::liner::{LinerTemperature, SkirtOilTemperature};

    fn thermal(alpha_skirt: f64, alpha_liner: f64, top: f64, bottom: f64) -> Thermal {
        Thermal {
            alpha_skirt,
            alpha_liner,
            reference_c: 20.0,
            skirt_top_c: top,
            skirt_bottom_c: bottom,
            liner: SkirtOilTemperature::new(LinerTemperature::new(150.0, 100.0, 0.2).unwrap(), 0.02, 0.09).unwrap(),
        }
    }

    /// Growth by hand: equal coefficients and temperatures cancel; a skirt
    /// 180 K above the cold state on a 76 mm radius with 2.1e-5 /K closes
    /// the gap by 287.3 um; the liner at 150 C with 1.1e-5 /K opens it by
    /// 108.7 um.
    #[test]
    fn gap_change_by_hand() {
        let r = 0.076;
        assert!(thermal(1.1e-5, 1.1e-5, 150.0, 150.0).gap_change(r, 0.03, 0.09, 150.0).abs() < 1e-18);
        let skirt = thermal(2.1e-5, 0.0, 200.0, 200.0).gap_change(r, 0.0, 0.09, 150.0);
        assert!((skirt + 0.076 * 2.1e-5 * 180.0).abs() < 1e-15, "{skirt}");
        let liner = thermal(0.0, 1.1e-5, 200.0, 200.0).gap_change(r, 0.0, 0.09, 150.0);
        assert!((liner - 0.076 * 1.1e-5 * 130.0).abs() < 1e-15, "{liner}");
        // Linear in z: mid-skirt takes the mean of top and bottom.
        let mid = thermal(2.1e-5, 0.0, 200.0, 100.0).gap_change(r, 0.045, 0.09, 20.0);
        assert!((mid + 0.076 * 2.1e-5 * 130.0).abs() < 1e-15, "{mid}");
    }
}
