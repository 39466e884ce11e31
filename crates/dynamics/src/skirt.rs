//! Skirt geometry: the cold shape of the skirt and the nominal gap to the
//! liner on each skirt side's film grid (MODEL.md Section 3).
//!
//! Coordinates: `z` runs down the skirt from its top edge (0) to its bottom
//! (`L_s`); `theta` is measured from the thrust line, so the thrust side is
//! centred on `theta = 0` and the anti-thrust side on `theta = pi`. Each side
//! is a film grid whose x runs along `z` (the sliding direction) and whose y
//! runs along the arc `s = R (theta - theta_centre)`, from `-R arc / 2` to
//! `+R arc / 2`.
//!
//! The nominal radial gap at a node is
//!
//! ```text
//! h = c + f(z) + g(theta) + d_thermal(z) - e(z) cos(theta)        (+ elastic)
//! ```
//!
//! * `c`: radial cold clearance (negative for an interference fit);
//! * `f(z) = a |z - z_c|^n`: barrel profile, `a` from the profile drop at the
//!   skirt end farther from the crown `z_c`; or a tabulated profile;
//! * `g(theta) = (o / 2)(1 - cos 2 theta) / 2`: ovality `o` (diametral), the
//!   skirt is narrower across the pin axis (`theta = 90 deg`) by `o`;
//! * `e(z) = e_t + (e_b - e_t) z / L_s`: the piston's lateral position.
//!
//! A skirt-size factor scales length and arc together (thesis Section 4.7);
//! the profile keeps its end drop and is redrawn over the scaled length.

use pfric_reynolds::Grid;

use crate::DynamicsError;

/// Which side of the skirt.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// Major-thrust side, centred on theta = 0 (+x).
    Thrust,
    /// Anti-thrust side, centred on theta = pi (-x).
    AntiThrust,
}

impl Side {
    /// Both sides, thrust first.
    pub const BOTH: [Side; 2] = [Side::Thrust, Side::AntiThrust];

    /// Angle of the side's centre line from the thrust line, rad.
    pub fn centre(self) -> f64 {
        match self {
            Side::Thrust => 0.0,
            Side::AntiThrust => std::f64::consts::PI,
        }
    }

    /// Short name (`thrust`, `antithrust`).
    pub fn name(self) -> &'static str {
        match self {
            Side::Thrust => "thrust",
            Side::AntiThrust => "antithrust",
        }
    }
}

/// The barrel profile of the skirt: radial drop below the crown, m.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile {
    /// `f(z) = a |z - z_c|^n`, with `a` such that the drop at the end farther
    /// from the crown is `drop`.
    PowerLaw {
        /// Drop at the far end, m.
        drop: f64,
        /// Exponent n >= 0 (2: parabolic barrel; larger: flatter middle).
        exponent: f64,
        /// Crown position as a fraction of the skirt length from the top (0..1).
        crown_fraction: f64,
    },
    /// Drop tabulated against the fraction of skirt length from the top
    /// (0..1), linearly interpolated.
    Table {
        /// Fractions of skirt length, increasing, covering 0..1.
        fraction: Vec<f64>,
        /// Drop at those fractions, m.
        drop: Vec<f64>,
    },
}

impl Profile {
    /// Checks the profile's parameters.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        match self {
            Profile::PowerLaw { drop, exponent, crown_fraction } => {
                if !(drop.is_finite() && *drop >= 0.0) {
                    return Err(DynamicsError::invalid("skirt.profile_drop", format!("{drop} m; must be >= 0")));
                }
                if !(exponent.is_finite() && *exponent >= 0.0) {
                    return Err(DynamicsError::invalid("skirt.profile_exponent", format!("{exponent}; must be >= 0")));
                }
                if !(0.0..=1.0).contains(crown_fraction) {
                    return Err(DynamicsError::invalid(
                        "skirt.crown_fraction",
                        format!("{crown_fraction}; must be within 0..1"),
                    ));
                }
            }
            Profile::Table { fraction, drop } => {
                if fraction.len() != drop.len() || fraction.len() < 2 {
                    return Err(DynamicsError::invalid(
                        "skirt.profile_table",
                        "needs at least two (fraction, drop) rows",
                    ));
                }
                if fraction.windows(2).any(|w| !(w[1] > w[0])) || fraction[0] > 0.0 || *fraction.last().unwrap() < 1.0 {
                    return Err(DynamicsError::invalid(
                        "skirt.profile_table",
                        "fractions must increase strictly and cover 0..1",
                    ));
                }
                if drop.iter().any(|d| !d.is_finite()) {
                    return Err(DynamicsError::invalid("skirt.profile_table", "drops must be finite"));
                }
            }
        }
        Ok(())
    }

    /// Drop at fraction `u = z / L_s` of the skirt length, m.
    pub fn drop_at(&self, u: f64) -> f64 {
        match self {
            Profile::PowerLaw { drop, exponent, crown_fraction } => {
                let far = crown_fraction.max(1.0 - crown_fraction);
                if far == 0.0 {
                    return 0.0;
                }
                let d = (u - crown_fraction).abs() / far;
                if *exponent == 0.0 {
                    // a |z - z_c|^0 = a everywhere but the crown itself.
                    if d == 0.0 {
                        0.0
                    } else {
                        *drop
                    }
                } else {
                    drop * d.powf(*exponent)
                }
            }
            Profile::Table { fraction, drop } => {
                let k = fraction.partition_point(|&f| f <= u).clamp(1, fraction.len() - 1);
                let (f0, f1) = (fraction[k - 1], fraction[k]);
                let w = ((u - f0) / (f1 - f0)).clamp(0.0, 1.0);
                drop[k - 1] + w * (drop[k] - drop[k - 1])
            }
        }
    }
}

/// Cold geometry of the skirt.
#[derive(Clone, Debug, PartialEq)]
pub struct SkirtGeometry {
    /// Nominal piston radius (half the bore), m.
    pub radius: f64,
    /// Skirt length at size factor 1, m.
    pub length: f64,
    /// Angular width of each skirt side at size factor 1, rad.
    pub arc: f64,
    /// Skirt-size factor: scales length and arc together (1 = baseline).
    pub size_scale: f64,
    /// Radial cold clearance, m (negative: interference fit).
    pub clearance: f64,
    /// Barrel profile.
    pub profile: Profile,
    /// Diametral ovality, m (the skirt is this much narrower across the pin).
    pub ovality: f64,
}

impl SkirtGeometry {
    /// Checks the geometry.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let pos = DynamicsError::require_positive;
        pos("skirt.radius", self.radius)?;
        pos("skirt.length", self.length)?;
        pos("skirt.size_scale", self.size_scale)?;
        if !(self.arc.is_finite() && self.arc > 0.0 && self.arc * self.size_scale < std::f64::consts::PI) {
            return Err(DynamicsError::invalid(
                "skirt.arc",
                format!("{} rad at size factor {}; each side must span less than 180 deg", self.arc, self.size_scale),
            ));
        }
        if !self.clearance.is_finite() || self.clearance.abs() > 0.1 * self.radius {
            return Err(DynamicsError::invalid(
                "skirt.clearance",
                format!("{} m; must be finite and small", self.clearance),
            ));
        }
        if !(self.ovality.is_finite() && self.ovality >= 0.0) {
            return Err(DynamicsError::invalid("skirt.ovality", format!("{} m; must be >= 0", self.ovality)));
        }
        self.profile.validate()
    }

    /// Skirt length after size scaling, m.
    pub fn scaled_length(&self) -> f64 {
        self.length * self.size_scale
    }

    /// Arc of one side after size scaling, rad.
    pub fn scaled_arc(&self) -> f64 {
        self.arc * self.size_scale
    }

    /// Ovality term g(theta), m.
    pub fn ovality_gap(&self, theta: f64) -> f64 {
        0.5 * self.ovality * 0.5 * (1.0 - (2.0 * theta).cos())
    }

    /// The film mesh of one side with `nz` axial and `ntheta` circumferential nodes.
    pub fn mesh(&self, side: Side, nz: usize, ntheta: usize) -> Result<SideMesh, DynamicsError> {
        self.validate()?;
        let length = self.scaled_length();
        let arc = self.scaled_arc();
        let width = self.radius * arc;
        let grid =
            Grid::new(nz, ntheta, length, width).map_err(|source| DynamicsError::FilmSetup { key: "grid", source })?;
        let mut z = Vec::with_capacity(nz);
        let mut fixed_gap_z = Vec::with_capacity(nz);
        for i in 0..nz {
            let zi = grid.x(i);
            z.push(zi);
            fixed_gap_z.push(self.profile.drop_at(zi / length));
        }
        let mut theta = Vec::with_capacity(ntheta);
        for j in 0..ntheta {
            let s = if ntheta == 1 { 0.0 } else { grid.y(j) - 0.5 * width };
            theta.push(side.centre() + s / self.radius);
        }
        let n = nz * ntheta;
        let mut rigid_gap = vec![0.0; n];
        let mut cos_theta = vec![0.0; n];
        let mut area = vec![0.0; n];
        for j in 0..ntheta {
            for i in 0..nz {
                let k = grid.index(i, j);
                rigid_gap[k] = self.clearance + fixed_gap_z[i] + self.ovality_gap(theta[j]);
                cos_theta[k] = theta[j].cos();
                area[k] = grid.area_weight(i, j);
            }
        }
        Ok(SideMesh { side, grid, z, theta, rigid_gap, cos_theta, area, length, radius: self.radius })
    }
}

/// One skirt side's film grid and the parts of its gap that do not move.
#[derive(Clone, Debug)]
pub struct SideMesh {
    /// Which side.
    pub side: Side,
    /// The film grid (x along z, y along the arc).
    pub grid: Grid,
    /// Axial position of each grid column, m from the skirt top.
    pub z: Vec<f64>,
    /// Angle from the thrust line of each grid row, rad.
    pub theta: Vec<f64>,
    /// `c + f(z) + g(theta)` per node, m.
    pub rigid_gap: Vec<f64>,
    /// `cos(theta)` per node.
    pub cos_theta: Vec<f64>,
    /// Trapezoidal area weight per node, m^2.
    pub area: Vec<f64>,
    /// Skirt length, m.
    pub length: f64,
    /// Piston radius, m.
    pub radius: f64,
}

impl SideMesh {
    /// How far node `k` moves towards the liner when the top and bottom
    /// eccentricities change by `d` (or at what rate, for rates), m: the
    /// change `d_t + (d_b - d_t) z / L_s` along the skirt times `cos(theta)`;
    /// the node's gap falls by as much ([`SideMesh::gap_and_rate`]).
    pub fn normal_move(&self, k: usize, d: [f64; 2]) -> f64 {
        let w = self.z[k % self.grid.nx] / self.length;
        (d[0] + (d[1] - d[0]) * w) * self.cos_theta[k]
    }

    /// Nominal gap (without elastic deformation) and its rate for a piston
    /// at `(e_t, e_b)` moving at `(de_t, de_b)`, per node, into `gap` and
    /// `rate` (m, m/s). `extra` is added to the gap (thermal growth).
    pub fn gap_and_rate(&self, e: [f64; 2], de: [f64; 2], extra: Option<&[f64]>, gap: &mut [f64], rate: &mut [f64]) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        for j in 0..ny {
            for i in 0..nx {
                let k = j * nx + i;
                let w = self.z[i] / self.length;
                let ez = e[0] + (e[1] - e[0]) * w;
                let dez = de[0] + (de[1] - de[0]) * w;
                let c = self.cos_theta[k];
                gap[k] = self.rigid_gap[k] - ez * c + extra.map_or(0.0, |x| x[k]);
                rate[k] = -dez * c;
            }
        }
    }

    /// Lateral force (+x), moment about the pin (tending to increase the tilt
    /// `(e_b - e_t) / L_s`) of a normal pressure field acting on this side,
    /// with the pin at `pin_depth` below the skirt top: `F_x = -sum p cos(theta) A`
    /// (pressure pushes the skirt away from the liner), `M = sum dF_x (z - a)`.
    pub fn normal_resultant(&self, pressure: &[f64], pin_depth: f64) -> (f64, f64) {
        let nx = self.grid.nx;
        let (mut fx, mut m) = (0.0, 0.0);
        for (k, p) in pressure.iter().enumerate() {
            let dfx = -p * self.cos_theta[k] * self.area[k];
            fx += dfx;
            m += dfx * (self.z[k % nx] - pin_depth);
        }
        (fx, m)
    }

    /// Axial force (+z, down the bore) and its moment about the pin of an
    /// axial shear-stress field on this side: the stress acts on the skirt
    /// surface at lateral position `R cos(theta)`, the pin at `pin_offset`:
    /// `M = -sum dF_z (R cos(theta) - C_p)`.
    pub fn axial_resultant(&self, shear: &[f64], pin_offset: f64) -> (f64, f64) {
        let (mut fz, mut m) = (0.0, 0.0);
        for (k, t) in shear.iter().enumerate() {
            let dfz = t * self.area[k];
            fz += dfz;
            m -= dfz * (self.radius * self.cos_theta[k] - pin_offset);
        }
        (fz, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geometry() -> SkirtGeometry {
        SkirtGeometry {
            radius: 0.076,
            length: 0.09,
            arc: 60f64.to_radians(),
            size_scale: 1.0,
            clearance: 30e-6,
            profile: Profile::PowerLaw { drop: 40e-6, exponent: 2.0, crown_fraction: 0.5 },
            ovality: 100e-6,
        }
    }

    /// The gap formula term by term at a few nodes, computed by hand.
    #[test]
    fn gap_terms_by_hand() {
        let g = geometry();
        let m = g.mesh(Side::Thrust, 11, 5).unwrap();
        let (mut gap, mut rate) = (vec![0.0; 55], vec![0.0; 55]);
        m.gap_and_rate([10e-6, 20e-6], [1e-3, -1e-3], None, &mut gap, &mut rate);
        // Top edge (z = 0), centre row (theta = 0): c + drop - e_t.
        let k = m.grid.index(0, 2);
        assert!((gap[k] - (30e-6 + 40e-6 - 10e-6)).abs() < 1e-15);
        assert!((rate[k] + 1e-3).abs() < 1e-15);
        // Crown (z = L/2), centre: c - (e_t + e_b)/2.
        let k = m.grid.index(5, 2);
        assert!((gap[k] - (30e-6 - 15e-6)).abs() < 1e-15);
        assert!(rate[k].abs() < 1e-15);
        // Corner (z = L, theta = +30 deg): c + drop + g(30) - e_b cos 30.
        let k = m.grid.index(10, 4);
        let th = 30f64.to_radians();
        let g30 = 0.5 * 100e-6 * 0.5 * (1.0 - (2.0 * th).cos());
        assert!((gap[k] - (30e-6 + 40e-6 + g30 - 20e-6 * th.cos())).abs() < 1e-14);
        // The anti-thrust side opens when the piston moves to thrust.
        let a = g.mesh(Side::AntiThrust, 11, 5).unwrap();
        a.gap_and_rate([10e-6, 20e-6], [0.0, 0.0], None, &mut gap, &mut rate);
        let k = a.grid.index(5, 2);
        assert!((gap[k] - (30e-6 + 15e-6)).abs() < 1e-15);
    }

    /// A uniform pressure p on a side of arc alpha, length L gives the
    /// closed-form lateral force -2 p R L sin(alpha/2) (thrust side), to the
    /// trapezoidal rule's O(dtheta^2).
    #[test]
    fn uniform_pressure_resultant() {
        let g = geometry();
        let m = g.mesh(Side::Thrust, 21, 41).unwrap();
        let p = vec![1e6; 21 * 41];
        let (fx, mom) = m.normal_resultant(&p, 0.045);
        let exact = -2.0 * 1e6 * g.radius * g.length * (0.5 * g.arc).sin();
        assert!(((fx - exact) / exact).abs() < 1e-4, "{fx} vs {exact}");
        // Pin at mid-skirt: a uniform load has no moment about it.
        assert!(mom.abs() < 1e-9 * exact.abs() * g.length);
        let a = g.mesh(Side::AntiThrust, 21, 41).unwrap();
        let (fxa, _) = a.normal_resultant(&p, 0.045);
        assert!(((fxa + exact) / exact).abs() < 1e-4);
    }

    #[test]
    fn profiles() {
        let p = Profile::PowerLaw { drop: 10e-6, exponent: 4.0, crown_fraction: 0.25 };
        assert_eq!(p.drop_at(0.25), 0.0);
        assert!((p.drop_at(1.0) - 10e-6).abs() < 1e-18);
        assert!((p.drop_at(0.0) - 10e-6 * (1.0f64 / 3.0).powi(4)).abs() < 1e-18);
        let t = Profile::Table { fraction: vec![0.0, 0.5, 1.0], drop: vec![20e-6, 0.0, 10e-6] };
        assert!((t.drop_at(0.25) - 10e-6).abs() < 1e-18);
        assert!((t.drop_at(0.75) - 5e-6).abs() < 1e-18);
        assert!(Profile::Table { fraction: vec![0.0, 0.4], drop: vec![0.0, 1.0] }.validate().is_err());
        let mut g = geometry();
        g.arc = 4.0;
        assert!(g.validate().is_err());
    }
}
