//! Cylinder gas pressure over the 720-deg cycle and the gas force on the crown
//! (MODEL.md Section 2, thesis Ch. 3.2 Eq. 3.1: F_g).
//!
//! All pressures handed out are **gauge against the crankcase** (the crankcase
//! pressure acts under the crown), in Pa; crank angle ca in degrees, 0..720,
//! 360 = firing TDC (the [`crate::kinematics`] datum: crank vertical). The gas
//! force F_G = p pi bore^2 / 4 pushes the piston down (positive in the
//! kinematics' downward sense) and is negative when the cylinder is below
//! crankcase pressure.
//!
//! Two sources give one [`CylinderPressure`]:
//!
//! * a table (ca, p) from the caller ([`CylinderPressure::from_table`], the CLI
//!   reads the CSV and converts bar to Pa), validated and interpolated
//!   periodically ([`PressureTable`]);
//! * the built-in single-zone generator ([`SingleZoneParams::generate`]):
//!   first-law closed cycle with polytropic exponents and a Wiebe heat
//!   release, simplified gas exchange, tabulated finely and interpolated.
//!
//! # Table interpolation
//!
//! The table is periodic with period 720 deg: nodes may start anywhere and
//! span at most 720 deg; the gap between the last node and the first plus 720
//! is interpolated like any other interval. If the span is exactly 720 deg
//! the two end points are the same instant and must carry the same pressure
//! (to 1e-6 of the largest |p|); the duplicate is dropped.
//!
//! [`Interpolation::Linear`] (default): piecewise linear, exact at the nodes,
//! never overshoots. [`Interpolation::MonotoneCubic`]: periodic piecewise cubic
//! Hermite with Fritsch-Butland slopes (the weighted harmonic mean of the
//! adjacent secants, zero at local extrema: the scheme of Fritsch and Carlson
//! 1980 / Moler's `pchip`), C1, exact at the nodes, monotone between monotone
//! data, so it neither overshoots a measured peak nor rings after a blowdown
//! step. Both keep the table's largest node as the peak.
//!
//! # IMEP
//!
//! Net indicated mean effective pressure over the 720-deg cycle,
//! IMEP = (closed-integral of p dV) / V_d, V_d the displaced volume; gauge and
//! absolute pressure give the same integral since the closed integral of dV is 0.

use std::f64::consts::PI;

use thiserror::Error;

use crate::kinematics::{KinematicsError, SliderCrank};
use crate::quadrature::GAUSS_LEGENDRE_3;

/// Crank angles per cycle (deg).
pub const CYCLE_DEG: f64 = 720.0;
/// Fewest distinct table points accepted.
pub const MIN_TABLE_POINTS: usize = 4;
/// Specific gas constant of the lean charge, J/(kg K): air's value, used only
/// for the diagnostic trapped mass and mean gas temperature.
pub const GAS_CONSTANT_J_KG_K: f64 = 287.0;

/// Errors of the gas-pressure models.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GasError {
    /// ca and p arrays differ in length.
    #[error("pressure table: {ca_len} crank angles but {p_len} pressures")]
    LengthMismatch {
        /// Number of crank angles.
        ca_len: usize,
        /// Number of pressures.
        p_len: usize,
    },
    /// Fewer than [`MIN_TABLE_POINTS`] distinct points.
    #[error("pressure table: {count} distinct points, at least {min} needed")]
    TooFewPoints {
        /// Points given (after dropping a duplicate 720-deg end point).
        count: usize,
        /// The minimum.
        min: usize,
    },
    /// A NaN or infinite entry.
    #[error("pressure table row {row}: {column} = {value} is not finite")]
    NonFinite {
        /// Row (0-based).
        row: usize,
        /// "ca_deg" or "p_pa".
        column: &'static str,
        /// The value.
        value: f64,
    },
    /// Crank angles not strictly increasing.
    #[error("pressure table row {row}: ca = {ca_deg} deg does not exceed the previous {previous_deg} deg")]
    NotIncreasing {
        /// Row (0-based).
        row: usize,
        /// Its crank angle.
        ca_deg: f64,
        /// The previous row's crank angle.
        previous_deg: f64,
    },
    /// Crank angles span more than one cycle.
    #[error("pressure table spans {first_deg}..{last_deg} deg, more than one 720-deg cycle")]
    SpanTooLong {
        /// First crank angle.
        first_deg: f64,
        /// Last crank angle.
        last_deg: f64,
    },
    /// The table spans exactly 720 deg but the end pressures differ.
    #[error(
        "pressure table spans exactly 720 deg but p({first_deg}) = {first_pa} Pa differs from \
         p({last_deg}) = {last_pa} Pa; they are the same instant of the periodic cycle"
    )]
    EndsDisagree {
        /// First crank angle.
        first_deg: f64,
        /// Its pressure.
        first_pa: f64,
        /// Last crank angle (first + 720).
        last_deg: f64,
        /// Its pressure.
        last_pa: f64,
    },
    /// A generator or geometry parameter is out of range.
    #[error("invalid gas-model parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An evaluation input is NaN or infinite.
    #[error("invalid gas-model input `{name}` = {value}: {reason}")]
    InvalidInput {
        /// Input name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// The slider crank rejected the geometry.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

fn param(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<f64, GasError> {
    if !value.is_finite() {
        return Err(GasError::InvalidParameter { name, value, reason: "must be finite" });
    }
    if !ok {
        return Err(GasError::InvalidParameter { name, value, reason });
    }
    Ok(value)
}

/// Gas force on the crown, F_G = p pi bore^2 / 4 (N, positive pushing the
/// piston down), for a gauge pressure p (Pa) and bore (m).
pub fn gas_force_n(p_gauge_pa: f64, bore_m: f64) -> f64 {
    p_gauge_pa * 0.25 * PI * bore_m * bore_m
}

/// Reduces a crank angle to [0, 720).
fn wrap_cycle(ca_deg: f64) -> f64 {
    let c = ca_deg.rem_euclid(CYCLE_DEG);
    // rem_euclid of a tiny negative rounds to 720 itself.
    if c >= CYCLE_DEG {
        c - CYCLE_DEG
    } else {
        c
    }
}

// ---------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------

/// The cylinder: slider crank, bore and compression ratio.
///
/// V(ca) = V_c + A s(ca), A = pi bore^2/4, s the pin position below its
/// highest point ([`SliderCrank`]), V_d = A x stroke (the true stroke, which
/// exceeds 2 r with a pin offset), V_c = V_d / (CR - 1), so V_min = V_c at the
/// true TDC and CR = V_max / V_min exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderGeometry {
    crank: SliderCrank,
    bore_m: f64,
    compression_ratio: f64,
}

impl CylinderGeometry {
    /// Bore > 0 (m), compression ratio > 1.
    pub fn new(crank: SliderCrank, bore_m: f64, compression_ratio: f64) -> Result<Self, GasError> {
        param("bore_m", bore_m, bore_m > 0.0, "must be positive")?;
        param("compression_ratio", compression_ratio, compression_ratio > 1.0, "must exceed 1")?;
        Ok(Self { crank, bore_m, compression_ratio })
    }
    /// The slider crank.
    pub fn crank(&self) -> &SliderCrank {
        &self.crank
    }
    /// Bore (m).
    pub fn bore_m(&self) -> f64 {
        self.bore_m
    }
    /// Compression ratio V_max / V_min.
    pub fn compression_ratio(&self) -> f64 {
        self.compression_ratio
    }
    /// Piston (crown) area pi bore^2 / 4 (m^2).
    pub fn piston_area_m2(&self) -> f64 {
        0.25 * PI * self.bore_m * self.bore_m
    }
    /// Displaced volume V_d = A x stroke (m^3).
    pub fn displaced_volume_m3(&self) -> f64 {
        self.piston_area_m2() * self.crank.stroke_m()
    }
    /// Clearance volume V_c = V_d / (CR - 1) (m^3).
    pub fn clearance_volume_m3(&self) -> f64 {
        self.displaced_volume_m3() / (self.compression_ratio - 1.0)
    }
    /// Geometric volume V(ca) and dV/dca (m^3, m^3/deg) at a crank angle (deg).
    pub fn volume_and_rate(&self, ca_deg: f64) -> Result<(f64, f64), GasError> {
        let k = self.crank.state_deg(ca_deg, 0.0)?;
        let a = self.piston_area_m2();
        Ok((self.clearance_volume_m3() + a * k.position_m, a * k.ds_dtheta_m * PI / 180.0))
    }
    /// Geometric volume V(ca) (m^3).
    pub fn volume_m3(&self, ca_deg: f64) -> Result<f64, GasError> {
        Ok(self.volume_and_rate(ca_deg)?.0)
    }
}

// ---------------------------------------------------------------------------
// Periodic table
// ---------------------------------------------------------------------------

/// How a [`PressureTable`] interpolates between nodes (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Piecewise linear.
    #[default]
    Linear,
    /// Periodic monotone piecewise-cubic Hermite (Fritsch-Butland slopes).
    MonotoneCubic,
}

/// A validated periodic table p(ca), nodes reduced to [0, 720) and sorted.
#[derive(Debug, Clone, PartialEq)]
pub struct PressureTable {
    ca_deg: Vec<f64>,
    p_pa: Vec<f64>,
    /// Hermite slopes dp/dca at the nodes (MonotoneCubic only; empty for Linear).
    slopes: Vec<f64>,
    interpolation: Interpolation,
}

impl PressureTable {
    /// Validates and builds the table (module docs: rules and interpolation).
    pub fn new(ca_deg: &[f64], p_pa: &[f64], interpolation: Interpolation) -> Result<Self, GasError> {
        if ca_deg.len() != p_pa.len() {
            return Err(GasError::LengthMismatch { ca_len: ca_deg.len(), p_len: p_pa.len() });
        }
        for (row, (&c, &p)) in ca_deg.iter().zip(p_pa).enumerate() {
            if !c.is_finite() {
                return Err(GasError::NonFinite { row, column: "ca_deg", value: c });
            }
            if !p.is_finite() {
                return Err(GasError::NonFinite { row, column: "p_pa", value: p });
            }
        }
        for row in 1..ca_deg.len() {
            if ca_deg[row] <= ca_deg[row - 1] {
                return Err(GasError::NotIncreasing { row, ca_deg: ca_deg[row], previous_deg: ca_deg[row - 1] });
            }
        }
        let mut n = ca_deg.len();
        if n >= 2 {
            let (first, last) = (ca_deg[0], ca_deg[n - 1]);
            let span = last - first;
            // A span equal to 720 up to rounding of the caller's arithmetic.
            let tol = 1e-9 * CYCLE_DEG;
            if span > CYCLE_DEG + tol {
                return Err(GasError::SpanTooLong { first_deg: first, last_deg: last });
            }
            if span >= CYCLE_DEG - tol {
                let scale = p_pa.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
                if (p_pa[n - 1] - p_pa[0]).abs() > 1e-6 * scale {
                    return Err(GasError::EndsDisagree {
                        first_deg: first,
                        first_pa: p_pa[0],
                        last_deg: last,
                        last_pa: p_pa[n - 1],
                    });
                }
                n -= 1;
            }
        }
        if n < MIN_TABLE_POINTS {
            return Err(GasError::TooFewPoints { count: n, min: MIN_TABLE_POINTS });
        }
        let mut nodes: Vec<(f64, f64)> = (0..n).map(|i| (wrap_cycle(ca_deg[i]), p_pa[i])).collect();
        nodes.sort_by(|a, b| a.0.total_cmp(&b.0));
        for row in 1..n {
            // Only reachable through rounding in the wrap; still a clear error.
            if nodes[row].0 <= nodes[row - 1].0 {
                return Err(GasError::NotIncreasing { row, ca_deg: nodes[row].0, previous_deg: nodes[row - 1].0 });
            }
        }
        let (ca, p): (Vec<f64>, Vec<f64>) = nodes.into_iter().unzip();
        let slopes = match interpolation {
            Interpolation::Linear => Vec::new(),
            Interpolation::MonotoneCubic => periodic_pchip_slopes(&ca, &p),
        };
        Ok(Self { ca_deg: ca, p_pa: p, slopes, interpolation })
    }

    /// Node crank angles, in [0, 720) ascending (deg).
    pub fn ca_deg(&self) -> &[f64] {
        &self.ca_deg
    }
    /// Node pressures (Pa), same order.
    pub fn p_pa(&self) -> &[f64] {
        &self.p_pa
    }
    /// The interpolation scheme.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The interval [x0, x0 + h] holding ca (wrapped), its node indices and h.
    fn interval(&self, ca_deg: f64) -> (usize, usize, f64, f64) {
        let n = self.ca_deg.len();
        let c = wrap_cycle(ca_deg);
        // Index of the first node above c.
        let k = self.ca_deg.partition_point(|&x| x <= c);
        if k == 0 || k == n {
            // Wrap interval from the last node to the first one plus 720.
            let x0 = self.ca_deg[n - 1];
            let h = self.ca_deg[0] + CYCLE_DEG - x0;
            let t = if k == 0 { c + CYCLE_DEG - x0 } else { c - x0 };
            (n - 1, 0, t, h)
        } else {
            let x0 = self.ca_deg[k - 1];
            (k - 1, k, c - x0, self.ca_deg[k] - x0)
        }
    }

    /// p(ca) (Pa) for any finite ca (deg), periodic with 720 deg.
    pub fn pressure_pa(&self, ca_deg: f64) -> f64 {
        let (i, j, t, h) = self.interval(ca_deg);
        let (p0, p1) = (self.p_pa[i], self.p_pa[j]);
        let u = t / h;
        match self.interpolation {
            Interpolation::Linear => p0 + (p1 - p0) * u,
            Interpolation::MonotoneCubic => {
                let (d0, d1) = (self.slopes[i], self.slopes[j]);
                // Cubic Hermite basis on [0, 1].
                let u2 = u * u;
                let u3 = u2 * u;
                let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
                let h10 = u3 - 2.0 * u2 + u;
                let h01 = -2.0 * u3 + 3.0 * u2;
                let h11 = u3 - u2;
                h00 * p0 + h10 * h * d0 + h01 * p1 + h11 * h * d1
            }
        }
    }

    /// The largest node pressure and its crank angle (deg, in [0, 720)):
    /// the interpolant's maximum for both schemes.
    pub fn peak(&self) -> (f64, f64) {
        let mut best = 0;
        for i in 1..self.p_pa.len() {
            if self.p_pa[i] > self.p_pa[best] {
                best = i;
            }
        }
        (self.ca_deg[best], self.p_pa[best])
    }

    /// Net IMEP (Pa) of this table's interpolant in a cylinder: each table
    /// interval is cut into pieces of at most 0.25 deg and p dV/dca is
    /// integrated by 3-point Gauss-Legendre on each (the interpolant is smooth
    /// inside an interval, so the quadrature error is negligible).
    pub fn imep(&self, geometry: &CylinderGeometry) -> Result<f64, GasError> {
        let n = self.ca_deg.len();
        let mut work = 0.0;
        for i in 0..n {
            let x0 = self.ca_deg[i];
            let x1 = if i + 1 < n { self.ca_deg[i + 1] } else { self.ca_deg[0] + CYCLE_DEG };
            let pieces = ((x1 - x0) / 0.25).ceil().max(1.0) as usize;
            let dx = (x1 - x0) / pieces as f64;
            for k in 0..pieces {
                let mid = x0 + (k as f64 + 0.5) * dx;
                for (g, w) in GAUSS_LEGENDRE_3 {
                    // Stay strictly inside the interval so the wrap picks the right piece.
                    let c = mid + 0.5 * dx * g;
                    let (_, dv) = geometry.volume_and_rate(c)?;
                    work += 0.5 * dx * w * self.pressure_pa(c) * dv;
                }
            }
        }
        Ok(work / geometry.displaced_volume_m3())
    }
}

/// Periodic Fritsch-Butland slopes: d_i = 0 at a sign change or flat secant,
/// else the weighted harmonic mean (w1 + w2)/(w1/delta_prev + w2/delta_next)
/// with w1 = 2 h_next + h_prev, w2 = h_next + 2 h_prev (Fritsch and Carlson 1980).
fn periodic_pchip_slopes(ca: &[f64], p: &[f64]) -> Vec<f64> {
    let n = ca.len();
    let h: Vec<f64> =
        (0..n).map(|i| if i + 1 < n { ca[i + 1] - ca[i] } else { ca[0] + CYCLE_DEG - ca[n - 1] }).collect();
    let delta: Vec<f64> = (0..n).map(|i| (p[(i + 1) % n] - p[i]) / h[i]).collect();
    (0..n)
        .map(|i| {
            let prev = (i + n - 1) % n;
            let (dp, dn) = (delta[prev], delta[i]);
            if dp * dn <= 0.0 {
                0.0
            } else {
                let w1 = 2.0 * h[i] + h[prev];
                let w2 = h[i] + 2.0 * h[prev];
                (w1 + w2) / (w1 / dp + w2 / dn)
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------
// The cylinder pressure seen by the dynamics
// ---------------------------------------------------------------------------

/// Gauge cylinder pressure over the cycle in a given cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct CylinderPressure {
    table: PressureTable,
    geometry: CylinderGeometry,
    imep_pa: f64,
}

impl CylinderPressure {
    /// From a caller's table: ca (deg) and gauge p (Pa) against the crankcase.
    /// The IMEP is that of the interpolant ([`PressureTable::imep`]).
    pub fn from_table(
        ca_deg: &[f64],
        p_gauge_pa: &[f64],
        interpolation: Interpolation,
        geometry: CylinderGeometry,
    ) -> Result<Self, GasError> {
        let table = PressureTable::new(ca_deg, p_gauge_pa, interpolation)?;
        let imep_pa = table.imep(&geometry)?;
        Ok(Self { table, geometry, imep_pa })
    }

    /// Gauge pressure p(ca) (Pa); ca any finite value (deg), 720-periodic.
    pub fn pressure_pa(&self, ca_deg: f64) -> Result<f64, GasError> {
        if !ca_deg.is_finite() {
            return Err(GasError::InvalidInput { name: "ca_deg", value: ca_deg, reason: "must be finite" });
        }
        Ok(self.table.pressure_pa(ca_deg))
    }

    /// Gas force F_G = p pi bore^2 / 4 (N, positive pushing the piston down).
    pub fn gas_force_n(&self, ca_deg: f64) -> Result<f64, GasError> {
        Ok(gas_force_n(self.pressure_pa(ca_deg)?, self.geometry.bore_m))
    }

    /// Net IMEP over the 720-deg cycle (Pa): closed integral of p dV over V_d.
    pub fn imep(&self) -> f64 {
        self.imep_pa
    }

    /// Peak gauge pressure (Pa).
    pub fn peak_pressure_pa(&self) -> f64 {
        self.table.peak().1
    }

    /// Crank angle of the peak (deg, in [0, 720)).
    pub fn peak_crank_angle_deg(&self) -> f64 {
        self.table.peak().0
    }

    /// The underlying table.
    pub fn table(&self) -> &PressureTable {
        &self.table
    }

    /// The cylinder.
    pub fn geometry(&self) -> &CylinderGeometry {
        &self.geometry
    }
}

// ---------------------------------------------------------------------------
// Single-zone generator
// ---------------------------------------------------------------------------

/// Parameters of the built-in single-zone cycle.
///
/// # Model
///
/// Gas exchange, simplified: from gas-exchange TDC (ca 0) to intake-valve
/// closing (IVC, default 180 = BDC) the cylinder holds the intake-manifold
/// (boost) pressure; from exhaust-valve opening (EVO, default 540 = BDC) to
/// 720 the exhaust back pressure (the blowdown at EVO is instantaneous, at
/// constant volume, so it does no work).
///
/// Closed phase IVC..EVO: single-zone first law with an apparent heat release
/// Q(ca) (net of wall heat loss) and a polytropic exponent in place of the
/// ratio of specific heats,
///
/// ```text
/// dp/dca = ((g - 1)/V) dQ/dca - g (p/V) dV/dca + (p/(g - 1)) dg/dca,   p(IVC) = p_intake
/// g(ca)  = n_c + (n_e - n_c) x_b(ca)                 (1.35 -> 1.30 as the charge burns)
/// x_b    = 1 - exp(-a ((ca - ca_start)/duration)^(m+1))   for ca > ca_start, else 0
/// Q(ca)  = Q_cycle x_b(ca)
/// ```
///
/// This is the energy equation dQ = dU + p dV with the model's internal
/// energy U = pV/(g - 1). For constant g it is the textbook form
/// dp/dca = ((g - 1)/V) dQ/dca - g (p/V) dV/dca; the dg term is kept because
/// without it the switch from 1.35 to 1.30 alone would create work out of
/// nothing (about 1 kJ per cycle here, a fifth of the indicated work), so Q
/// would no longer be the heat that the work accounts for. With it, exactly
/// W_closed = Q x_b(EVO) - [pV/(g - 1)] from IVC to EVO (tested).
/// With Q = 0 and n_c = n_e this is p V^n = const (tested). The Wiebe law is
/// not truncated at ca_start + duration (x_b = 1 - e^-a = 0.9933 there for
/// a = 5); it runs on to EVO, by when it has released essentially all of Q.
/// V(ca) comes from the slider crank ([`CylinderGeometry`]). p and the work
/// integral W = integral of p dV are integrated together with classical RK4
/// in steps of at most `step_deg`, then tabulated at the steps and
/// interpolated linearly; the pressure jumps at EVO and at gas-exchange TDC
/// become one-step ramps in the table. [`SingleZoneCycle::imep`] uses the
/// exact piecewise cycle: W_closed + p_intake (V(IVC) - V(0)) + p_exhaust (V(0) - V(EVO)).
///
/// # Defaults (Waukesha F18GL, thesis Table 1; all but bore, stroke and the
/// Wiebe a, m are estimates)
///
/// bore 152 mm, stroke 165 mm (Table 1); rod 0.30 m and no pin or crank offset
/// (not in the thesis; the rod matches the crate's liner tests); compression
/// ratio 11; intake manifold 2.4 bar abs, 327 K (after the intercooler);
/// exhaust back pressure 2.1 bar abs (turbine inlet, a little below boost as
/// in a well-matched turbocharged engine); crankcase 1.01325 bar; n_c = 1.35,
/// n_e = 1.30; Wiebe a = 5, m = 2, start 340 deg (20 deg before firing TDC),
/// duration 45 deg (CA50 at 363 deg); apparent heat release 9.9 kJ per cycle
/// (the fuel energy is brake work / brake efficiency = 1360 kPa x 2.99 L /
/// 0.37 = 11.0 kJ; the remaining 10 % is wall heat beyond what the exponents
/// carry, and unburned fuel). These give (step 0.1 deg) a net IMEP of
/// 1.599 MPa (1360 kPa BMEP at a mechanical efficiency of 0.85; pumping work
/// +90 J of the 4.79 kJ), a peak of 11.84 MPa gauge at ca 369.5 (9.5 deg after
/// firing TDC), a peak mean gas temperature near 1700 K and, with 8.4 g of
/// trapped charge, an air-fuel equivalence ratio near 2.2 (lean burn);
/// the gas tests hold these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleZoneParams {
    /// Bore (m).
    pub bore_m: f64,
    /// Stroke (m): crank radius = stroke/2.
    pub stroke_m: f64,
    /// Connecting-rod length (m).
    pub rod_length_m: f64,
    /// Pin offset toward thrust (m).
    pub pin_offset_m: f64,
    /// Crank-axis offset toward thrust (m).
    pub crank_offset_m: f64,
    /// Compression ratio V_max / V_min.
    pub compression_ratio: f64,
    /// Intake-manifold (boost) pressure, absolute (Pa).
    pub intake_pressure_pa: f64,
    /// Intake-manifold temperature (K): sets the diagnostic trapped mass only.
    pub intake_temperature_k: f64,
    /// Exhaust back pressure, absolute (Pa).
    pub exhaust_pressure_pa: f64,
    /// Crankcase pressure, absolute (Pa): subtracted to give gauge pressure.
    pub crankcase_pressure_pa: f64,
    /// Polytropic exponent of compression (unburned charge).
    pub compression_exponent: f64,
    /// Polytropic exponent of expansion (burned gas).
    pub expansion_exponent: f64,
    /// Apparent heat released per cycle (J), net of wall heat loss.
    pub heat_release_j: f64,
    /// Start of heat release (deg, within IVC..EVO).
    pub combustion_start_deg: f64,
    /// Wiebe duration (deg).
    pub combustion_duration_deg: f64,
    /// Wiebe efficiency parameter a.
    pub wiebe_a: f64,
    /// Wiebe form factor m.
    pub wiebe_m: f64,
    /// Intake-valve closing (deg, 0 < IVC < combustion start).
    pub intake_valve_closing_deg: f64,
    /// Exhaust-valve opening (deg, 360 < EVO < 720).
    pub exhaust_valve_opening_deg: f64,
    /// Largest crank-angle step of the integration and of the table (deg).
    pub step_deg: f64,
}

impl Default for SingleZoneParams {
    fn default() -> Self {
        Self {
            bore_m: 0.152,
            stroke_m: 0.165,
            rod_length_m: 0.30,
            pin_offset_m: 0.0,
            crank_offset_m: 0.0,
            compression_ratio: 11.0,
            intake_pressure_pa: 2.4e5,
            intake_temperature_k: 327.0,
            exhaust_pressure_pa: 2.1e5,
            crankcase_pressure_pa: 1.01325e5,
            compression_exponent: 1.35,
            expansion_exponent: 1.30,
            heat_release_j: 9900.0,
            combustion_start_deg: 340.0,
            combustion_duration_deg: 45.0,
            wiebe_a: 5.0,
            wiebe_m: 2.0,
            intake_valve_closing_deg: 180.0,
            exhaust_valve_opening_deg: 540.0,
            step_deg: 0.1,
        }
    }
}

/// Wiebe burned fraction and its rate (1/deg).
fn wiebe(params: &SingleZoneParams, ca_deg: f64) -> (f64, f64) {
    let y = (ca_deg - params.combustion_start_deg) / params.combustion_duration_deg;
    if y <= 0.0 {
        return (0.0, 0.0);
    }
    let (a, m) = (params.wiebe_a, params.wiebe_m);
    let e = (-a * y.powf(m + 1.0)).exp();
    (1.0 - e, a * (m + 1.0) * y.powf(m) * e / params.combustion_duration_deg)
}

impl SingleZoneParams {
    /// The cylinder these parameters describe.
    pub fn geometry(&self) -> Result<CylinderGeometry, GasError> {
        let crank = SliderCrank::from_stroke(self.stroke_m, self.rod_length_m, self.pin_offset_m)?
            .with_crank_offset(self.crank_offset_m)?;
        CylinderGeometry::new(crank, self.bore_m, self.compression_ratio)
    }

    fn validate(&self) -> Result<(), GasError> {
        let s = self;
        param("intake_pressure_pa", s.intake_pressure_pa, s.intake_pressure_pa > 0.0, "must be positive")?;
        param("intake_temperature_k", s.intake_temperature_k, s.intake_temperature_k > 0.0, "must be positive")?;
        param("exhaust_pressure_pa", s.exhaust_pressure_pa, s.exhaust_pressure_pa > 0.0, "must be positive")?;
        param("crankcase_pressure_pa", s.crankcase_pressure_pa, s.crankcase_pressure_pa >= 0.0, "must be >= 0")?;
        for (name, n) in
            [("compression_exponent", s.compression_exponent), ("expansion_exponent", s.expansion_exponent)]
        {
            param(name, n, n > 1.0 && n < 2.0, "must lie in (1, 2)")?;
        }
        param("heat_release_j", s.heat_release_j, s.heat_release_j >= 0.0, "must be >= 0")?;
        param("wiebe_a", s.wiebe_a, s.wiebe_a > 0.0, "must be positive")?;
        param("wiebe_m", s.wiebe_m, s.wiebe_m >= 0.0, "must be >= 0")?;
        param(
            "combustion_duration_deg",
            s.combustion_duration_deg,
            s.combustion_duration_deg > 0.0,
            "must be positive",
        )?;
        param("step_deg", s.step_deg, s.step_deg > 0.0 && s.step_deg <= 1.0, "must lie in (0, 1] deg")?;
        let ivc = s.intake_valve_closing_deg;
        let evo = s.exhaust_valve_opening_deg;
        param("intake_valve_closing_deg", ivc, ivc > 0.0 && ivc < 360.0, "must lie in (0, 360)")?;
        param("exhaust_valve_opening_deg", evo, evo > 360.0 && evo < CYCLE_DEG, "must lie in (360, 720)")?;
        param(
            "combustion_start_deg",
            s.combustion_start_deg,
            s.combustion_start_deg > ivc && s.combustion_start_deg < evo,
            "must lie between intake-valve closing and exhaust-valve opening",
        )?;
        Ok(())
    }

    /// Runs the single-zone cycle (see the type's docs).
    pub fn generate(&self) -> Result<SingleZoneCycle, GasError> {
        self.validate()?;
        let geometry = self.geometry()?;
        let ivc = self.intake_valve_closing_deg;
        let evo = self.exhaust_valve_opening_deg;
        let (n_c, n_e, q) = (self.compression_exponent, self.expansion_exponent, self.heat_release_j);

        // State (p, W); both right-hand sides per degree.
        let rhs = |ca: f64, p: f64| -> Result<(f64, f64), GasError> {
            let (v, dv) = geometry.volume_and_rate(ca)?;
            let (xb, dxb) = wiebe(self, ca);
            let g = n_c + (n_e - n_c) * xb;
            let dg = (n_e - n_c) * dxb;
            // The last term is U = pV/(g - 1) changing with g at fixed pV.
            let dp = (g - 1.0) / v * q * dxb - g * p / v * dv + p * dg / (g - 1.0);
            Ok((dp, p * dv))
        };

        let steps = ((evo - ivc) / self.step_deg).ceil() as usize;
        let h = (evo - ivc) / steps as f64;
        let mut closed_ca = Vec::with_capacity(steps + 1);
        let mut closed_p = Vec::with_capacity(steps + 1);
        let (mut p, mut w) = (self.intake_pressure_pa, 0.0);
        closed_ca.push(ivc);
        closed_p.push(p);
        for k in 0..steps {
            let c = ivc + k as f64 * h;
            let (k1p, k1w) = rhs(c, p)?;
            let (k2p, k2w) = rhs(c + 0.5 * h, p + 0.5 * h * k1p)?;
            let (k3p, k3w) = rhs(c + 0.5 * h, p + 0.5 * h * k2p)?;
            let (k4p, k4w) = rhs(c + h, p + h * k3p)?;
            p += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
            w += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
            closed_ca.push(ivc + (k + 1) as f64 * h);
            closed_p.push(p);
        }

        let v0 = geometry.volume_m3(0.0)?;
        let v_ivc = geometry.volume_m3(ivc)?;
        let v_evo = geometry.volume_m3(evo)?;
        let pumping = self.intake_pressure_pa * (v_ivc - v0) + self.exhaust_pressure_pa * (v0 - v_evo);
        let imep_pa = (w + pumping) / geometry.displaced_volume_m3();

        // Table: intake nodes [0, IVC), closed nodes [IVC, EVO], exhaust nodes (EVO, 720).
        let pc = self.crankcase_pressure_pa;
        let mut ca = Vec::new();
        let mut pg = Vec::new();
        let n_in = (ivc / self.step_deg).ceil() as usize;
        for k in 0..n_in {
            ca.push(k as f64 * ivc / n_in as f64);
            pg.push(self.intake_pressure_pa - pc);
        }
        ca.extend_from_slice(&closed_ca);
        pg.extend(closed_p.iter().map(|p| p - pc));
        let n_ex = ((CYCLE_DEG - evo) / self.step_deg).ceil() as usize;
        for k in 1..n_ex {
            ca.push(evo + k as f64 * (CYCLE_DEG - evo) / n_ex as f64);
            pg.push(self.exhaust_pressure_pa - pc);
        }
        let table = PressureTable::new(&ca, &pg, Interpolation::Linear)?;
        let trapped_mass_kg = self.intake_pressure_pa * v_ivc / (GAS_CONSTANT_J_KG_K * self.intake_temperature_k);
        Ok(SingleZoneCycle {
            pressure: CylinderPressure { table, geometry, imep_pa },
            params: *self,
            closed_work_j: w,
            pumping_work_j: pumping,
            trapped_mass_kg,
        })
    }
}

/// A generated single-zone cycle: the pressure trace plus its energy account.
#[derive(Debug, Clone, PartialEq)]
pub struct SingleZoneCycle {
    pressure: CylinderPressure,
    params: SingleZoneParams,
    closed_work_j: f64,
    pumping_work_j: f64,
    trapped_mass_kg: f64,
}

impl SingleZoneCycle {
    /// Net IMEP over 720 deg (Pa), from the exact piecewise cycle.
    pub fn imep(&self) -> f64 {
        self.pressure.imep()
    }
    /// Peak gauge pressure (Pa), at a table node (step_deg resolution).
    pub fn peak_pressure_pa(&self) -> f64 {
        self.pressure.peak_pressure_pa()
    }
    /// Crank angle of the peak (deg).
    pub fn peak_crank_angle_deg(&self) -> f64 {
        self.pressure.peak_crank_angle_deg()
    }
    /// Gauge pressure p(ca) (Pa).
    pub fn pressure_pa(&self, ca_deg: f64) -> Result<f64, GasError> {
        self.pressure.pressure_pa(ca_deg)
    }
    /// Gas force F_G (N, positive down).
    pub fn gas_force_n(&self, ca_deg: f64) -> Result<f64, GasError> {
        self.pressure.gas_force_n(ca_deg)
    }
    /// The trace as a [`CylinderPressure`].
    pub fn cylinder_pressure(&self) -> &CylinderPressure {
        &self.pressure
    }
    /// Consumes the cycle, keeping the trace.
    pub fn into_cylinder_pressure(self) -> CylinderPressure {
        self.pressure
    }
    /// The parameters that made it.
    pub fn params(&self) -> &SingleZoneParams {
        &self.params
    }
    /// Closed-phase work, integral of p dV from IVC to EVO (J).
    pub fn closed_work_j(&self) -> f64 {
        self.closed_work_j
    }
    /// Gas-exchange (pumping) work (J), positive when boost exceeds back pressure.
    pub fn pumping_work_j(&self) -> f64 {
        self.pumping_work_j
    }
    /// Heat released by EVO, Q_cycle x_b(EVO) (J).
    pub fn heat_released_j(&self) -> f64 {
        self.params.heat_release_j * wiebe(&self.params, self.params.exhaust_valve_opening_deg).0
    }
    /// Burned fraction x_b(ca) (ca in IVC..EVO; 0 before the start).
    pub fn burned_fraction(&self, ca_deg: f64) -> f64 {
        wiebe(&self.params, ca_deg).0
    }
    /// Trapped mass p_intake V(IVC) / (R T_intake) (kg), residuals ignored.
    pub fn trapped_mass_kg(&self) -> f64 {
        self.trapped_mass_kg
    }
    /// Mass-averaged gas temperature p_abs V / (m R) (K) at ca in the closed
    /// phase (a diagnostic of plausibility, not used by the pressure).
    pub fn mean_gas_temperature_k(&self, ca_deg: f64) -> Result<f64, GasError> {
        let p_abs = self.pressure_pa(ca_deg)? + self.params.crankcase_pressure_pa;
        let v = self.pressure.geometry.volume_m3(ca_deg)?;
        Ok(p_abs * v / (self.trapped_mass_kg * GAS_CONSTANT_J_KG_K))
    }
}
