//! Lubricant viscosity: Vogel temperature law, density, Cross shear thinning.
//!
//! # Vogel (thesis Eq. 4.1 / B.5; Taylor et al. 1994)
//!
//! Low-shear kinematic viscosity nu_0 = k exp(theta_1 / (theta_2 + T)) in cSt
//! (1 cSt = 1e-6 m^2/s), with T the oil temperature in **deg C** and k (cSt),
//! theta_1 (deg C), theta_2 (deg C) constants of the oil (App. B: "the theta_1
//! and theta_2 terms have units of deg C, and k has units of cSt"). The law
//! has a pole at T = -theta_2; temperatures at or below it are rejected.
//! Dynamic viscosity mu_0 = rho nu_0 with a constant density rho (App. B takes
//! the 100 C density; App. E uses 850 kg/m^3 for all of Table 3, because some
//! of its k values were derived with it).
//!
//! # Cross (thesis Eq. E.2)
//!
//! mu = mu_0 (1 + (mu_inf/mu_0)(g/beta)^m) / (1 + (g/beta)^m), with g = |shear
//! rate| (1/s) and critical shear rate beta = 10^(c_1 + c_2 T) (T in deg C).
//! m is not in Table 3: default 1, settable. Single grades have mu_inf/mu_0 = 1
//! (no thinning). Limits: mu -> mu_0 as g -> 0, mu -> mu_inf as g -> inf.

use thiserror::Error;

/// The legacy program's constant skirt viscosity VISLUB (App. B Table 2), Pa s.
pub const LEGACY_VISLUB_PA_S: f64 = 0.005035;
/// Density the thesis pairs with VISLUB and with App. E Table 3 ($OILVISC RHO), kg/m^3.
pub const DEFAULT_DENSITY_KG_M3: f64 = 850.0;

/// Oil temperatures the library's viscosity laws are taken to hold over,
/// deg C. Below: -40 C is the coldest temperature of the SAE J300 engine-oil
/// tests (the pumping viscosity of a 0W oil); the Vogel constants are fitted
/// to 40 and 100 C data and their extrapolation down there is already
/// generous. Above: 250 C is about the flash point of engine oils (ASTM D92,
/// 220-250 C for SAE 20-50 grades), beyond which the oil evaporates and
/// cokes rather than lubricates (the top-ring groove of a piston is kept
/// below it for that reason). A temperature outside is refused, not
/// extrapolated.
pub const VALID_TEMPERATURE_C: (f64, f64) = (-40.0, 250.0);

/// Errors of the lubricant models.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LubricantError {
    /// A constant is outside its admissible range.
    #[error("invalid oil constant `{name}` = {value}: {reason}")]
    InvalidConstant {
        /// Constant name (k_cst, theta1_c, ...).
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// T at or below the Vogel pole T = -theta_2.
    #[error("temperature {temp_c} C is at or below the Vogel pole -theta2 = {pole_c} C")]
    BelowVogelPole {
        /// Temperature asked for (deg C).
        temp_c: f64,
        /// -theta_2 (deg C).
        pole_c: f64,
    },
    /// A temperature outside [`VALID_TEMPERATURE_C`].
    #[error(
        "oil temperature {temp_c} C is outside {} to {} C, the range the viscosity law is taken to hold over \
         (SAE J300's coldest test to about the flash point of engine oils)",
        VALID_TEMPERATURE_C.0,
        VALID_TEMPERATURE_C.1
    )]
    TemperatureOutOfRange {
        /// Temperature asked for (deg C).
        temp_c: f64,
    },
    /// An evaluation input is NaN, infinite or out of range.
    #[error("invalid input `{name}` = {value}: {reason}")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// No oil of that name in the library.
    #[error("unknown oil `{name}`; known oils: {}", known.join(", "))]
    UnknownOil {
        /// The name asked for.
        name: String,
        /// All names in the library.
        known: Vec<String>,
    },
    /// A user oil would shadow an existing name.
    #[error("an oil named `{0}` already exists")]
    DuplicateOil(String),
}

fn check(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<f64, LubricantError> {
    if !value.is_finite() {
        return Err(LubricantError::InvalidConstant { name, value, reason: "must be finite" });
    }
    if !ok {
        return Err(LubricantError::InvalidConstant { name, value, reason });
    }
    Ok(value)
}

fn input(name: &'static str, value: f64) -> Result<f64, LubricantError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(LubricantError::InvalidInput { name, value, reason: "must be finite" })
    }
}

/// Checks an oil temperature against [`VALID_TEMPERATURE_C`] (callers
/// validating input; the evaluations themselves only need it finite).
pub fn check_temperature_c(temp_c: f64) -> Result<f64, LubricantError> {
    input("temp_c", temp_c)?;
    if (VALID_TEMPERATURE_C.0..=VALID_TEMPERATURE_C.1).contains(&temp_c) {
        Ok(temp_c)
    } else {
        Err(LubricantError::TemperatureOutOfRange { temp_c })
    }
}

/// Vogel constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vogel {
    k_cst: f64,
    theta1_c: f64,
    theta2_c: f64,
}

impl Vogel {
    /// k > 0 (cSt), theta_1 > 0 (deg C: viscosity must fall with temperature),
    /// theta_2 finite (deg C).
    pub fn new(k_cst: f64, theta1_c: f64, theta2_c: f64) -> Result<Self, LubricantError> {
        check("k_cst", k_cst, k_cst > 0.0, "must be positive")?;
        check("theta1_c", theta1_c, theta1_c > 0.0, "must be positive (viscosity falls with temperature)")?;
        check("theta2_c", theta2_c, true, "")?;
        Ok(Self { k_cst, theta1_c, theta2_c })
    }
    /// k (cSt).
    pub fn k_cst(&self) -> f64 {
        self.k_cst
    }
    /// theta_1 (deg C).
    pub fn theta1_c(&self) -> f64 {
        self.theta1_c
    }
    /// theta_2 (deg C).
    pub fn theta2_c(&self) -> f64 {
        self.theta2_c
    }
    /// nu_0(T) = k exp(theta_1/(theta_2 + T)) in cSt; T in deg C above -theta_2.
    pub fn kinematic_viscosity_cst(&self, temp_c: f64) -> Result<f64, LubricantError> {
        input("temp_c", temp_c)?;
        let denom = self.theta2_c + temp_c;
        if denom <= 0.0 {
            return Err(LubricantError::BelowVogelPole { temp_c, pole_c: -self.theta2_c });
        }
        Ok(self.k_cst * (self.theta1_c / denom).exp())
    }
}

/// Cross shear-thinning constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cross {
    viscosity_ratio: f64,
    c1: f64,
    c2_per_c: f64,
    exponent: f64,
}

impl Cross {
    /// mu_inf/mu_0 in (0, 1] (thinning, not thickening), c_1 (-), c_2 (1/deg C), m > 0.
    pub fn new(viscosity_ratio: f64, c1: f64, c2_per_c: f64, exponent: f64) -> Result<Self, LubricantError> {
        check(
            "mu_inf_over_mu0",
            viscosity_ratio,
            viscosity_ratio > 0.0 && viscosity_ratio <= 1.0,
            "must lie in (0, 1]",
        )?;
        check("c1", c1, true, "")?;
        check("c2_per_c", c2_per_c, true, "")?;
        check("cross_exponent_m", exponent, exponent > 0.0, "must be positive")?;
        Ok(Self { viscosity_ratio, c1, c2_per_c, exponent })
    }
    /// mu_inf / mu_0.
    pub fn viscosity_ratio(&self) -> f64 {
        self.viscosity_ratio
    }
    /// c_1.
    pub fn c1(&self) -> f64 {
        self.c1
    }
    /// c_2 (1/deg C).
    pub fn c2_per_c(&self) -> f64 {
        self.c2_per_c
    }
    /// m.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
    /// Critical shear rate beta = 10^(c_1 + c_2 T) (1/s), T in deg C.
    pub fn critical_shear_rate(&self, temp_c: f64) -> f64 {
        10f64.powf(self.c1 + self.c2_per_c * temp_c)
    }
    /// mu/mu_0 = (1 + r x)/(1 + x), x = (g/beta)^m, at shear rate g (sign ignored).
    pub fn thinning_factor(&self, temp_c: f64, shear_rate: f64) -> f64 {
        if self.viscosity_ratio == 1.0 {
            return 1.0;
        }
        let x = (shear_rate.abs() / self.critical_shear_rate(temp_c)).powf(self.exponent);
        if x.is_infinite() {
            return self.viscosity_ratio;
        }
        (1.0 + self.viscosity_ratio * x) / (1.0 + x)
    }
}

/// How the oil's viscosity is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViscosityModel {
    /// Vogel, optionally with Cross thinning (multigrades).
    Vogel {
        /// Temperature law.
        vogel: Vogel,
        /// Shear thinning, None for straight grades.
        cross: Option<Cross>,
    },
    /// Temperature- and shear-independent dynamic viscosity (Pa s).
    Constant {
        /// mu (Pa s).
        mu_pa_s: f64,
    },
}

/// Where an oil's constants come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OilSource {
    /// Thesis App. B table (from *Basic Lubrication Theory*).
    AppendixB,
    /// Thesis App. E Table 3 (Taylor, Shell).
    AppendixETable3,
    /// The legacy program's constant VISLUB (App. B Table 2).
    Legacy,
    /// Given by the user.
    User,
}

impl OilSource {
    /// Short label.
    pub fn label(&self) -> &'static str {
        match self {
            OilSource::AppendixB => "thesis App. B",
            OilSource::AppendixETable3 => "thesis App. E Table 3",
            OilSource::Legacy => "legacy VISLUB",
            OilSource::User => "user",
        }
    }
}

/// A lubricant.
#[derive(Debug, Clone, PartialEq)]
pub struct Oil {
    name: String,
    source: OilSource,
    density_kg_m3: f64,
    model: ViscosityModel,
}

fn density(rho: f64) -> Result<f64, LubricantError> {
    check("density_kg_m3", rho, rho > 0.0, "must be positive")
}

impl Oil {
    /// A straight-grade Vogel oil.
    pub fn vogel(name: &str, density_kg_m3: f64, vogel: Vogel) -> Result<Self, LubricantError> {
        Ok(Self {
            name: name.to_string(),
            source: OilSource::User,
            density_kg_m3: density(density_kg_m3)?,
            model: ViscosityModel::Vogel { vogel, cross: None },
        })
    }

    /// A multigrade: Vogel plus Cross.
    pub fn multigrade(name: &str, density_kg_m3: f64, vogel: Vogel, cross: Cross) -> Result<Self, LubricantError> {
        Ok(Self {
            name: name.to_string(),
            source: OilSource::User,
            density_kg_m3: density(density_kg_m3)?,
            model: ViscosityModel::Vogel { vogel, cross: Some(cross) },
        })
    }

    /// Constant dynamic viscosity mu > 0 (Pa s) and density (kg/m^3).
    pub fn constant(name: &str, mu_pa_s: f64, density_kg_m3: f64) -> Result<Self, LubricantError> {
        check("mu_pa_s", mu_pa_s, mu_pa_s > 0.0, "must be positive")?;
        Ok(Self {
            name: name.to_string(),
            source: OilSource::User,
            density_kg_m3: density(density_kg_m3)?,
            model: ViscosityModel::Constant { mu_pa_s },
        })
    }

    /// The legacy constant oil: VISLUB = 0.005035 Pa s, rho = 850 kg/m^3.
    pub fn legacy_vislub() -> Self {
        Self {
            name: "VISLUB".to_string(),
            source: OilSource::Legacy,
            density_kg_m3: DEFAULT_DENSITY_KG_M3,
            model: ViscosityModel::Constant { mu_pa_s: LEGACY_VISLUB_PA_S },
        }
    }

    fn with_source(mut self, source: OilSource) -> Self {
        self.source = source;
        self
    }

    /// Replaces the Cross exponent m (multigrades only; no effect otherwise).
    pub fn with_cross_exponent(mut self, m: f64) -> Result<Self, LubricantError> {
        if let ViscosityModel::Vogel { cross: Some(c), .. } = &mut self.model {
            *c = Cross::new(c.viscosity_ratio, c.c1, c.c2_per_c, m)?;
        } else {
            check("cross_exponent_m", m, m > 0.0, "must be positive")?;
        }
        Ok(self)
    }

    /// Name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Source of the constants.
    pub fn source(&self) -> OilSource {
        self.source
    }
    /// Density (kg/m^3).
    pub fn density_kg_m3(&self) -> f64 {
        self.density_kg_m3
    }
    /// The viscosity model.
    pub fn model(&self) -> &ViscosityModel {
        &self.model
    }
    /// True when the viscosity depends on shear rate (Cross with mu_inf < mu_0).
    pub fn is_shear_thinning(&self) -> bool {
        matches!(self.model, ViscosityModel::Vogel { cross: Some(c), .. } if c.viscosity_ratio < 1.0)
    }

    /// Low-shear kinematic viscosity nu_0 (cSt) at T (deg C).
    pub fn kinematic_viscosity_cst(&self, temp_c: f64) -> Result<f64, LubricantError> {
        match &self.model {
            ViscosityModel::Vogel { vogel, .. } => vogel.kinematic_viscosity_cst(temp_c),
            ViscosityModel::Constant { mu_pa_s } => {
                input("temp_c", temp_c)?;
                Ok(mu_pa_s / self.density_kg_m3 * 1e6)
            }
        }
    }

    /// Low-shear dynamic viscosity mu_0 = rho nu_0 (Pa s) at T (deg C).
    pub fn dynamic_viscosity(&self, temp_c: f64) -> Result<f64, LubricantError> {
        match &self.model {
            ViscosityModel::Constant { mu_pa_s } => {
                input("temp_c", temp_c)?;
                Ok(*mu_pa_s)
            }
            ViscosityModel::Vogel { .. } => Ok(self.density_kg_m3 * self.kinematic_viscosity_cst(temp_c)? * 1e-6),
        }
    }

    /// Dynamic viscosity (Pa s) at T (deg C) and shear rate g (1/s, sign
    /// ignored), Cross-thinned for multigrades.
    pub fn dynamic_viscosity_at_shear(&self, temp_c: f64, shear_rate: f64) -> Result<f64, LubricantError> {
        input("shear_rate", shear_rate)?;
        let mu0 = self.dynamic_viscosity(temp_c)?;
        Ok(match &self.model {
            ViscosityModel::Vogel { cross: Some(c), .. } => mu0 * c.thinning_factor(temp_c, shear_rate),
            _ => mu0,
        })
    }

    /// Critical shear rate beta (1/s) at T, for multigrades.
    pub fn critical_shear_rate(&self, temp_c: f64) -> Option<f64> {
        match &self.model {
            ViscosityModel::Vogel { cross: Some(c), .. } => Some(c.critical_shear_rate(temp_c)),
            _ => None,
        }
    }
}

/// The built-in oils plus any user oils.
#[derive(Debug, Clone, PartialEq)]
pub struct OilLibrary {
    oils: Vec<Oil>,
}

/// App. B table: name, rho (kg/m^3), k (cSt), theta_1 (C), theta_2 (C).
/// (The book's 884 kg/m^3 for SAE-40 is the thesis's assumed typo for 848.)
const APPENDIX_B: [(&str, f64, f64, f64, f64); 4] = [
    ("SAE-20", 832.0, 0.0580, 1028.0, 108.0),
    ("SAE-30", 839.0, 0.0274, 1361.0, 123.3),
    ("SAE-40", 848.0, 0.0272, 1396.0, 121.7),
    ("SAE-50", 852.0, 0.0223, 1518.0, 122.6),
];

/// App. E Table 3: name, k (cSt), theta_1 (C), theta_2 (C), mu_inf/mu_0, c_1, c_2 (1/C).
/// Density 850 kg/m^3 for all (App. E).
const TABLE_3: [(&str, f64, f64, f64, f64, f64, f64); 12] = [
    ("0W40", 0.01341, 1986.4, 189.7, 0.67, 2.5, 0.026),
    ("5W20", 0.04576, 1224.0, 134.1, 0.94, 2.5, 0.029),
    ("5W40", 0.15, 1018.74, 125.91, 0.8, 2.3, 0.0225),
    ("10W30", 0.1403, 869.72, 104.4, 0.76, 2.3, 0.0225),
    ("10W50A", 0.0352, 1658.88, 163.54, 0.49, 2.43, 0.0218),
    ("10W50B", 0.0507, 1362.4, 129.8, 0.52, 2.28, 0.0269),
    ("15W40A", 0.1223, 933.46, 103.89, 0.9, 2.3, 0.0225),
    ("15W40B", 0.03435, 1424.3, 137.2, 0.79, 2.5, 0.026),
    ("20W50", 0.0639, 1255.46, 117.7, 0.84, 2.3, 0.0225),
    ("SAE10", 0.0258, 1345.42, 144.58, 1.0, 2.3, 0.0225),
    ("SAE30", 0.0246, 1432.29, 132.94, 1.0, 2.3, 0.0225),
    ("SAE50", 0.0384, 1349.94, 115.16, 1.0, 2.3, 0.0225),
];

impl OilLibrary {
    /// Every row of App. B and App. E Table 3, plus VISLUB. Names are as printed
    /// (App. B's "SAE-30" and Table 3's "SAE30" are different oils).
    pub fn builtin() -> Self {
        let mut oils = Vec::with_capacity(APPENDIX_B.len() + TABLE_3.len() + 1);
        for (name, rho, k, t1, t2) in APPENDIX_B {
            // The constants are literals checked by the tests: construction cannot fail.
            if let Ok(v) = Vogel::new(k, t1, t2) {
                if let Ok(oil) = Oil::vogel(name, rho, v) {
                    oils.push(oil.with_source(OilSource::AppendixB));
                }
            }
        }
        for (name, k, t1, t2, ratio, c1, c2) in TABLE_3 {
            if let (Ok(v), Ok(c)) = (Vogel::new(k, t1, t2), Cross::new(ratio, c1, c2, 1.0)) {
                if let Ok(oil) = Oil::multigrade(name, DEFAULT_DENSITY_KG_M3, v, c) {
                    oils.push(oil.with_source(OilSource::AppendixETable3));
                }
            }
        }
        oils.push(Oil::legacy_vislub());
        Self { oils }
    }

    /// All oils, built-ins first in table order.
    pub fn oils(&self) -> &[Oil] {
        &self.oils
    }

    /// All names.
    pub fn names(&self) -> Vec<String> {
        self.oils.iter().map(|o| o.name.clone()).collect()
    }

    /// The oil of that name (ASCII case-insensitive), or an error listing the known names.
    pub fn get(&self, name: &str) -> Result<&Oil, LubricantError> {
        self.oils
            .iter()
            .find(|o| o.name.eq_ignore_ascii_case(name))
            .ok_or_else(|| LubricantError::UnknownOil { name: name.to_string(), known: self.names() })
    }

    /// Adds a user oil; its name must be new.
    pub fn insert(&mut self, oil: Oil) -> Result<(), LubricantError> {
        if self.oils.iter().any(|o| o.name.eq_ignore_ascii_case(&oil.name)) {
            return Err(LubricantError::DuplicateOil(oil.name));
        }
        self.oils.push(oil);
        Ok(())
    }
}

impl Default for OilLibrary {
    fn default() -> Self {
        Self::builtin()
    }
}
