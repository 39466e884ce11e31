//! A reference engine for tests and benchmarks: the thesis's Waukesha F18GL
//! on a coarse film grid (14 x 7 per side), rigid skirt, JFO
//! cavitation, SAE-40 at the App. B liner temperatures. Shared so that tests
//! and benches run the same problem (values the thesis does not give are the
//! estimates of `cases/waukesha-f18gl.toml`).

use pfric_contact::Material;
use pfric_reynolds::Cavitation;

use crate::case::{
    ComplianceSource, ContactSettings, Coupling, EngineCase, FilmSettings, FilmStorage, Texture, Viscosity,
};
use crate::gas::SingleZoneParams;
use crate::kinematics::{omega_from_rpm, SliderCrank};
use crate::liner::{LinerTemperature, SkirtOilTemperature};
use crate::lubricant::OilLibrary;
use crate::piston::PistonInertia;
use crate::skirt::{Profile, SkirtGeometry};

/// The reference engine (see the module documentation).
pub fn waukesha_like() -> EngineCase {
    let gas = SingleZoneParams::default().generate().expect("reference engine parameters are valid");
    let skirt = SkirtGeometry {
        radius: 0.076,
        length: 0.09,
        arc: 60f64.to_radians(),
        size_scale: 1.0,
        clearance: 40e-6,
        profile: Profile::PowerLaw { drop: 30e-6, exponent: 2.0, crown_fraction: 0.55 },
        ovality: 150e-6,
    };
    let material = |e: f64, nu: f64| Material::new(e, nu).expect("reference engine parameters are valid");
    EngineCase {
        crank: SliderCrank::from_stroke(0.165, 0.30, 0.0).expect("reference engine parameters are valid"),
        omega: omega_from_rpm(1800.0),
        bore: 0.152,
        pressure: gas.cylinder_pressure().clone(),
        inertia: PistonInertia {
            piston_mass: 6.0,
            pin_mass: 1.5,
            inertia: 0.02,
            pin_depth: 0.035,
            cg_depth: 0.03,
            pin_offset: 0.0,
            cg_offset: 0.0,
            skirt_length: 0.09,
        },
        skirt,
        film: FilmSettings {
            axial_nodes: 14,
            circumferential_nodes: 7,
            cavitation: Cavitation::Jfo,
            oil_film: Some(50e-6),
            cavitation_pressure: 0.0,
            storage: FilmStorage::QuasiSteady,
        },
        texture: Texture { roughness: 0.2e-6, gamma: 1.0, waviness: None },
        elastic_squeeze: false,
        viscosity: Viscosity::Oil {
            oil: OilLibrary::builtin().get("SAE-40").expect("reference engine parameters are valid").clone(),
            temperature: SkirtOilTemperature::new(
                LinerTemperature::new(175.67, 104.54, 0.188).expect("reference engine parameters are valid"),
                0.0187,
                0.09,
            )
            .expect("reference engine parameters are valid"),
            per_node: false,
        },
        contact: Some(ContactSettings {
            eta_beta_sigma: 0.04,
            sigma_over_beta: 0.001,
            skirt: material(72e9, 0.33),
            liner: material(110e9, 0.28),
            boundary_friction: 0.1,
        }),
        compliance: ComplianceSource::Rigid,
        coupling: Coupling::Rigid,
        thermal: None,
    }
}
