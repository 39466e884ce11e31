//! What a converged solve yields: nodal fields, surface tractions, dissipation,
//! fluxes and the integrals of [`FilmSummary`].
//!
//! After the Newton iteration the unknowns are expanded to every node
//! (`expand_fields`: edges at the boundary pressure, periodic duplicates
//! copied). From the local film coefficients of [`LocalFilm`] and the nodal
//! pressure gradient (second-order differences, [`line_derivative`]):
//!
//! ```text
//! tau_moving     = -mu U f_b shear_moving     - shear_pressure_height / 2 dp/dx,
//! tau_stationary =  mu U f_b shear_stationary - shear_pressure_height / 2 dp/dx,
//! dissipation    =  mu U^2 f_b d_couette + U dp/dx d_cross + (dp/dx^2 d_x + dp/dy^2 d_y) / mu,
//! ```
//!
//! with `f_b` the bridged share of the gap (`shearing_fraction`: the film
//! fraction of a JFO film, 0 in a starved inlet's layer). The edge flows are
//! the face fluxes of the assembly between edge and first interior nodes, so
//! the summary's oil balance holds to round-off.
//!
//! The summary's dissipation takes the Couette part at the nodes and the
//! pressure-driven part (the `d_cross`, `d_x`, `d_y` terms) on the faces,
//! as the assembly models each face: two half cells in series, each with its
//! own node's film, carrying the face's pressure flow per unit width `q`
//! (`G_ab (p_a - p_b)` over the face's width), so that half `n` has the
//! gradient `-q / g_n` (`g_n = conductance / (12 mu)`). Over the face's dual cell of `dx` by the face length
//! `w`:
//!
//! ```text
//! D_face = sum over n = a, b of (dx / 2) w [ (q / g_n)^2 d_n / mu_n - U (q / g_n) d_cross_n ].
//! ```
//!
//! For a smooth film (`d = h^3 / 12`) this is `G_ab (p_a - p_b)^2`, the
//! scheme's own discrete energy, so the balance `friction + squeeze -
//! dissipation` then measures the friction's quadrature and the solve, not a
//! quadrature of `|grad p|^2` from nodal differences: where the gap changes
//! by a large factor between neighbours (a skirt pressed against the liner at
//! its clamped ring-belt edge while its middle deflects away: 20, 8, 11,
//! 21 um on three cells), nodal differences of the pressure misjudge the
//! dissipation at first order in the grid (docs/grid-study.md) while the
//! face form keeps the flux the scheme conserves.

use super::{Cavitation, Edge, FilmProblem, FilmSolver, SolveStats, NONE};

/// Volumetric flow leaving the film through each edge, m^3/s (negative =
/// entering), measured on the faces between the edge nodes and the first
/// interior nodes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EdgeFlows {
    /// Out through x = 0.
    pub x_start: f64,
    /// Out through x = L.
    pub x_end: f64,
    /// Out through y = 0.
    pub y_start: f64,
    /// Out through y = W.
    pub y_end: f64,
    /// Out through the pressure reference node of a film with no edges.
    pub reference_node: f64,
    /// Sum of the edge faces' flows into the film (the supply of a starved
    /// inlet included), m^3/s, >= 0.
    pub total_in: f64,
    /// Sum of the edge faces' flows out of the film, m^3/s, >= 0.
    pub total_out: f64,
}

impl EdgeFlows {
    /// Net flow out of the film, m^3/s.
    pub fn net_out(&self) -> f64 {
        self.x_start + self.x_end + self.y_start + self.y_end + self.reference_node
    }
}

/// Integral results of a solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FilmSummary {
    /// Load, integral of `p - p_boundary` over the film, N.
    pub load: f64,
    /// Centre of pressure x, m (NaN if the load is zero).
    pub centre_x: f64,
    /// Centre of pressure y, m.
    pub centre_y: f64,
    /// Largest pressure, Pa.
    pub p_max: f64,
    /// x of the largest pressure, m.
    pub x_p_max: f64,
    /// y of the largest pressure, m.
    pub y_p_max: f64,
    /// Force the film exerts on the (flat) moving surface along +x, its
    /// traction integrated, N (negative: it resists the sliding).
    pub friction_moving: f64,
    /// The whole axial force the film exerts on the stationary surface
    /// along +x, N: its wall shear, the pressure on its groove flanks and on
    /// its slope ([`FilmSolver::stationary_traction`]). By momentum balance
    /// `-friction_moving`, computed independently.
    pub friction_stationary: f64,
    /// The wall shear alone on the stationary surface along +x, N.
    pub wall_shear_stationary: f64,
    /// Power the moving surface puts into the film, `-friction_moving U`, W.
    pub friction_power: f64,
    /// Power the squeeze puts into the film, `-sum (p - p_b) d(theta h_T)/dt`
    /// over the control volumes, W.
    pub squeeze_power: f64,
    /// Viscous dissipation, W: the Couette part of
    /// [`FilmSolver::dissipation_density`] integrated over the nodes, the
    /// pressure-driven part summed over the faces of the scheme (module
    /// docs). Energy balance: `friction_power + squeeze_power`.
    pub dissipation: f64,
    /// Flows out through the edges.
    pub flows: EdgeFlows,
    /// Rate of change of the oil stored in the film, m^3/s.
    pub storage_rate: f64,
    /// Oil held in the control volumes, `sum A theta h_T`, m^3.
    pub oil_volume: f64,
    /// What the control volumes can hold, `sum A h_T`, m^3.
    pub gap_volume: f64,
    /// Area carrying oil, m^2.
    pub wetted_area: f64,
    /// Wetted share of the film's area.
    pub wetted_fraction: f64,
    /// Share of the area that has cavitated (ruptured film).
    pub cavitated_fraction: f64,
    /// Smallest nominal gap, m.
    pub min_gap: f64,
    /// Work done.
    pub stats: SolveStats,
}
impl FilmSolver {
    pub(super) fn expand_fields(&mut self, pb: &FilmProblem<'_>) {
        let g = &self.grid;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let (ci, cj) = g.canonical(i, j);
                let c = g.index(ci, cj);
                let u = self.unknown_of_node[c];
                if u == NONE {
                    self.p_node[k] = pb.boundary_pressure;
                    self.th_node[k] = self.edge_fraction(ci, cj, c, pb);
                } else {
                    self.p_node[k] = self.q[u] * self.sys.p_scale;
                    self.th_node[k] = self.th[u];
                }
            }
        }
        self.mark_bridged(pb);
    }

    /// Film fraction reported at an edge node (`c` canonical, at `(i, j)`):
    /// the supplied one on the upstream edge, elsewhere that of the nearest
    /// interior node, whose oil is what leaves through the edge (an edge
    /// node's own film fraction is no unknown of the problem).
    fn edge_fraction(&self, i: usize, j: usize, c: usize, pb: &FilmProblem<'_>) -> f64 {
        let g = &self.grid;
        let upstream = if pb.speed >= 0.0 { Edge::XStart } else { Edge::XEnd };
        if !g.on_edge(i, j) || self.edge_of(c) == upstream || self.options.cavitation != Cavitation::Jfo {
            return self.boundary_theta[c];
        }
        let ii = if g.periodic_x { i } else { i.clamp(1, g.nx - 2) };
        let jj = if g.ny == 1 || g.periodic_y { j } else { j.clamp(1, g.ny - 2) };
        let (a, b) = g.canonical(ii, jj);
        match self.unknown_of_node[g.index(a, b)] {
            NONE => self.boundary_theta[c],
            u => self.th[u],
        }
    }

    /// Marks the starved inlet's liner-borne layer as not bridging the gap.
    ///
    /// Upstream of the first full-film node of a line along the sliding
    /// direction, a starved JFO film is the oil layer the sliding surface
    /// carries (`theta h / 2 = h_oil`, App. C): it rides on that surface and
    /// does not touch the other, so it transmits no shear and dissipates
    /// nothing. Downstream of a full film, a film fraction below one is a
    /// ruptured film, whose streamers span the gap and shear in proportion to
    /// `theta` (Elrod-Adams). A flooded film has no such layer.
    fn mark_bridged(&mut self, pb: &FilmProblem<'_>) {
        self.bridged.iter_mut().for_each(|b| *b = true);
        let g = self.grid;
        if self.options.cavitation != Cavitation::Jfo || pb.supply.is_none() || pb.speed == 0.0 || g.periodic_x {
            return;
        }
        for j in 0..g.ny {
            for step in 0..g.nx {
                let i = if pb.speed > 0.0 { step } else { g.nx - 1 - step };
                let k = g.index(i, j);
                if self.th_node[k] >= FULL_FILM {
                    break;
                }
                self.bridged[k] = false;
            }
        }
    }

    /// Pressure gradient along x at node (i, j), Pa/m (second order, one-sided
    /// at non-periodic ends).
    fn dpdx(&self, i: usize, j: usize) -> f64 {
        self.nodal_dx(i, j, |k| self.p_node[k])
    }

    /// Derivative along x of a nodal field at node (i, j) ([`line_derivative`]).
    fn nodal_dx(&self, i: usize, j: usize, f: impl Fn(usize) -> f64) -> f64 {
        let g = &self.grid;
        line_derivative(|ii| f(g.index(ii, j)), i, g.nx, g.periodic_x, g.dx())
    }

    /// Pressure gradient along y at node (i, j), Pa/m (0 on a one-row grid).
    fn dpdy(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        if g.ny == 1 {
            return 0.0;
        }
        line_derivative(|jj| self.p_node[g.index(i, jj)], j, g.ny, g.periodic_y, g.dy())
    }

    /// Shear stresses (moving, stationary) at node (i, j) of the last solve, Pa.
    pub fn shear_stress(&self, i: usize, j: usize) -> (f64, f64) {
        let k = self.grid.index(i, j);
        let jfo = self.options.cavitation == Cavitation::Jfo;
        if !jfo && !self.wetted_mask[k] {
            return (0.0, 0.0);
        }
        let f = self.node_film[k];
        let couette = self.mu[k] * self.speed * self.shearing_fraction(k);
        let poiseuille = 0.5 * f.shear_pressure_height * self.dpdx(i, j);
        (-couette * f.shear_moving - poiseuille, couette * f.shear_stationary - poiseuille)
    }

    /// The share of node k's gap that oil bridges: the film fraction of a
    /// JFO film (0 in a starved inlet's layer), 1 for the legacy models.
    #[inline]
    fn shearing_fraction(&self, k: usize) -> f64 {
        match self.options.cavitation {
            Cavitation::Jfo if self.bridged[k] => self.th_node[k],
            Cavitation::Jfo => 0.0,
            _ if self.wetted_mask[k] => 1.0,
            _ => 0.0,
        }
    }

    /// The whole axial traction on the stationary surface at node (i, j) of
    /// the last solve, Pa along +x: its wall shear, the pressure on the groove
    /// flanks and the gauge pressure on its slope, `-(p - p_b) dh_T/dx`
    /// (module docs of [`crate::film_model`]).
    pub fn stationary_traction(&self, i: usize, j: usize) -> f64 {
        let k = self.grid.index(i, j);
        let f = self.node_film[k];
        let wall = self.shear_stress(i, j).1;
        let flank = self.mu[k] * self.speed * self.shearing_fraction(k) * f.flank_couette
            + f.flank_pressure_height * self.dpdx(i, j);
        let slope = self.nodal_dx(i, j, |k| self.node_film[k].volume_height);
        wall + flank - (self.p_node[k] - self.p_boundary) * slope
    }

    /// Viscous dissipation per unit area at node (i, j) of the last solve,
    /// W/m^2: `mu int |du/dz|^2 dz` of the local velocity profile (the
    /// [`LocalFilm`] dissipation coefficients), over the bridged share of
    /// the gap for the Couette part.
    pub fn dissipation_density(&self, i: usize, j: usize) -> f64 {
        let k = self.grid.index(i, j);
        if self.options.cavitation != Cavitation::Jfo && !self.wetted_mask[k] {
            return 0.0;
        }
        let f = self.node_film[k];
        let (mu, u) = (self.mu[k], self.speed);
        let (gx, gy) = (self.dpdx(i, j), self.dpdy(i, j));
        mu * u * u * self.shearing_fraction(k) * f.dissipation_couette
            + u * gx * f.dissipation_cross
            + (gx * gx * f.dissipation_x + gy * gy * f.dissipation_y) / mu
    }

    /// Flux through the x-face between (i, j) and (i+1, j), m^3/s, along +x.
    pub fn flux_x(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let ka = g.index(i, j);
        let (bi, bj) = g.canonical(i + 1, j);
        let kb = g.index(bi, bj);
        let up = if self.speed >= 0.0 { ka } else { kb };
        let (ca, cb) = (g.canonical(i, j), (bi, bj));
        let ka = g.index(ca.0, ca.1);
        let theta_up = if self.unknown_of_node[up] == NONE { self.theta_in_x[ka] } else { self.th_node[up] };
        self.gx[ka] * (self.p_node[ka] - self.p_node[g.index(cb.0, cb.1)]) + self.cx[ka] * theta_up
    }

    /// Flux through the y-face between (i, j) and (i, j+1), m^3/s, along +y.
    pub fn flux_y(&self, i: usize, j: usize) -> f64 {
        let g = &self.grid;
        let (ai, aj) = g.canonical(i, j);
        let ka = g.index(ai, aj);
        let (bi, bj) = g.canonical(i, j + 1);
        self.gy[ka] * (self.p_node[ka] - self.p_node[g.index(bi, bj)])
    }

    /// Rate of change of the oil stored in the control volume of node (i, j)
    /// of the last solve, m^3/s (0 for edge nodes).
    pub fn storage_rate(&self, i: usize, j: usize, pb: &FilmProblem<'_>) -> f64 {
        let (ci, cj) = self.grid.canonical(i, j);
        let k = self.grid.index(ci, cj);
        let u = self.unknown_of_node[k];
        if u == NONE || self.sys.fixed[u] {
            return 0.0;
        }
        let theta = if self.options.cavitation == Cavitation::Jfo { self.th[u] } else { 1.0 };
        let (theta_coef, constant) = pb.storage.coefficients(k, &self.node_film[k], self.gap[k]);
        self.area[u] * (theta_coef * theta + constant)
    }

    /// Integral of `(p - p_boundary) w(x, y)` over the film, for loads with a
    /// weight (a journal bearing's force components, a moment arm).
    pub fn integrate_pressure(&self, w: impl Fn(f64, f64) -> f64) -> f64 {
        let g = &self.grid;
        let mut sum = 0.0;
        for j in 0..g.ny {
            for i in 0..g.nx {
                let a = g.area_weight(i, j);
                if a != 0.0 {
                    sum += a * (self.p_node[g.index(i, j)] - self.p_boundary) * w(g.x(i), g.y(j));
                }
            }
        }
        sum
    }

    /// Moment of the load about the line x = `x_axis` (parallel to y), N m,
    /// positive when the load lies at larger x.
    pub fn moment_about_x(&self, x_axis: f64) -> f64 {
        self.integrate_pressure(|x, _| x - x_axis)
    }

    pub(super) fn summarise(&self, pb: &FilmProblem<'_>, stats: SolveStats) -> FilmSummary {
        let g = &self.grid;
        let jfo = self.options.cavitation == Cavitation::Jfo;
        let tol_p = 1e-9 * self.sys.p_scale;
        let mut s = FilmSummary { stats, p_max: f64::NEG_INFINITY, min_gap: f64::INFINITY, ..Default::default() };
        let (mut mx, mut my, mut area_total) = (0.0, 0.0, 0.0);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let (x, y) = (g.x(i), g.y(j));
                let p = self.p_node[k];
                s.min_gap = s.min_gap.min(self.gap[k]);
                if p > s.p_max {
                    s.p_max = p;
                    s.x_p_max = x;
                    s.y_p_max = y;
                }
                let a = g.area_weight(i, j);
                if a == 0.0 {
                    continue;
                }
                area_total += a;
                let dp = p - pb.boundary_pressure;
                s.load += a * dp;
                mx += a * dp * x;
                my += a * dp * y;
                let (tm, ts) = self.shear_stress(i, j);
                s.friction_moving += a * tm;
                s.wall_shear_stationary += a * ts;
                s.friction_stationary += a * self.stationary_traction(i, j);
                s.dissipation += a * self.couette_dissipation_density(i, j);
                let theta = self.th_node[k];
                let wetted = if jfo { theta > 0.5 || dp > tol_p } else { self.wetted_mask[k] };
                if wetted {
                    s.wetted_area += a;
                }
                let cavitated = match self.options.cavitation {
                    Cavitation::Jfo => theta < 1.0 - 1e-6,
                    Cavitation::None => false,
                    _ => {
                        self.wetted_mask[k]
                            && self.unknown_of_node[g.index(g.canonical(i, j).0, g.canonical(i, j).1)] != NONE
                            && p <= pb.cavitation_pressure + tol_p
                    }
                };
                if cavitated {
                    s.cavitated_fraction += a;
                }
            }
        }
        s.centre_x = mx / s.load;
        s.centre_y = my / s.load;
        s.wetted_fraction = s.wetted_area / area_total;
        s.cavitated_fraction /= area_total;
        // Edge flows on the faces next to edge nodes, storage over the unknowns.
        let rows_y = if g.periodic_y { g.ny - 1 } else { g.ny };
        for j in 0..rows_y {
            for i in 0..g.nx - 1 {
                let ka = g.index(i, j);
                let (bi, bj) = g.canonical(i + 1, j);
                let kb = g.index(bi, bj);
                self.add_edge_flow(&mut s.flows, ka, kb, self.flux_x(i, j));
            }
        }
        if g.ny > 1 {
            let cols_x = if g.periodic_x { g.nx - 1 } else { g.nx };
            for j in 0..g.ny - 1 {
                for i in 0..cols_x {
                    let ka = g.index(i, j);
                    let (bi, bj) = g.canonical(i, j + 1);
                    self.add_edge_flow(&mut s.flows, ka, g.index(bi, bj), self.flux_y(i, j));
                }
            }
        }
        for j in 0..g.ny {
            for i in 0..g.nx {
                if g.canonical(i, j) == (i, j) {
                    let rate = self.storage_rate(i, j, pb);
                    s.storage_rate += rate;
                    let k = g.index(i, j);
                    s.squeeze_power -= (self.p_node[k] - pb.boundary_pressure) * rate;
                }
            }
        }
        s.dissipation += self.pressure_flow_dissipation();
        (s.oil_volume, s.gap_volume) = self.film_volumes();
        s.friction_power = -s.friction_moving * pb.speed;
        s
    }

    /// The Couette part of [`Self::dissipation_density`] at node (i, j),
    /// W/m^2: `mu U^2 f_b d_couette` (0 at an unwetted node of the legacy
    /// models).
    fn couette_dissipation_density(&self, i: usize, j: usize) -> f64 {
        let k = self.grid.index(i, j);
        if self.options.cavitation != Cavitation::Jfo && !self.wetted_mask[k] {
            return 0.0;
        }
        let f = self.node_film[k];
        self.mu[k] * self.speed * self.speed * self.shearing_fraction(k) * f.dissipation_couette
    }

    /// The pressure-driven dissipation of the last solve, W: the `d_cross`,
    /// `d_x`, `d_y` terms of the velocity profile summed over the faces, each
    /// face two half cells in series carrying the assembly's pressure flow
    /// (module docs). A face counts where one of its nodes is wetted (every
    /// face of a JFO film).
    fn pressure_flow_dissipation(&self) -> f64 {
        let g = &self.grid;
        let (dx, dy) = (g.dx(), g.dy());
        let jfo = self.options.cavitation == Cavitation::Jfo;
        // One face between nodes `ka` and `kb`, `length` apart and `width`
        // wide: its conductance per unit width `face_g` (the assembly's
        // harmonic mean) and pressure flow per unit width `q`, and the cross
        // term's speed `u` (0 on the y-faces, across the sliding).
        let face = |ka: usize,
                    kb: usize,
                    conductance: fn(&crate::LocalFilm) -> f64,
                    dissipation: fn(&crate::LocalFilm) -> f64,
                    u: f64,
                    length: f64,
                    width: f64| {
            if !jfo && !self.wetted_mask[ka] && !self.wetted_mask[kb] {
                return 0.0;
            }
            let half = |k: usize| {
                let f = &self.node_film[k];
                (conductance(f) / (12.0 * self.mu[k]), dissipation(f) / self.mu[k], f.dissipation_cross)
            };
            let (a, b) = (half(ka), half(kb));
            if !(a.0 > 0.0 && b.0 > 0.0) {
                return 0.0;
            }
            let face_g = 2.0 * a.0 * b.0 / (a.0 + b.0);
            let q = face_g * (self.p_node[ka] - self.p_node[kb]) / length;
            let part = |(gn, dn, cn): (f64, f64, f64)| {
                let grad = -q / gn;
                grad * grad * dn + u * grad * cn
            };
            0.5 * length * width * (part(a) + part(b))
        };
        let mut sum = 0.0;
        let rows_y = if g.periodic_y { g.ny - 1 } else { g.ny };
        for j in 0..rows_y {
            for i in 0..g.nx - 1 {
                let (bi, bj) = g.canonical(i + 1, j);
                sum +=
                    face(g.index(i, j), g.index(bi, bj), |f| f.conductance_x, |f| f.dissipation_x, self.speed, dx, dy);
            }
        }
        if g.ny > 1 {
            let cols_x = if g.periodic_x { g.nx - 1 } else { g.nx };
            for j in 0..g.ny - 1 {
                for i in 0..cols_x {
                    let (bi, bj) = g.canonical(i, j + 1);
                    sum += face(g.index(i, j), g.index(bi, bj), |f| f.conductance_y, |f| f.dissipation_y, 0.0, dy, dx);
                }
            }
        }
        sum
    }

    /// The oil in the film and the volume its gap holds, m^3, of the last
    /// solve (over the unknowns that are solved for):
    /// [`FilmSummary::oil_volume`] and [`FilmSummary::gap_volume`] without
    /// the rest of the summary.
    pub fn film_volumes(&self) -> (f64, f64) {
        let g = &self.grid;
        let jfo = self.options.cavitation == Cavitation::Jfo;
        let (mut oil, mut gap) = (0.0, 0.0);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let k = g.index(i, j);
                let u = self.unknown_of_node[k];
                if g.canonical(i, j) == (i, j) && u != NONE && !self.sys.fixed[u] {
                    let theta = if jfo { self.th[u] } else { 1.0 };
                    oil += self.area[u] * theta * self.node_film[k].volume_height;
                    gap += self.area[u] * self.node_film[k].volume_height;
                }
            }
        }
        (oil, gap)
    }

    fn add_edge_flow(&self, flows: &mut EdgeFlows, ka: usize, kb: usize, q_ab: f64) {
        let (ua, ub) = (self.active(ka), self.active(kb));
        let (edge_node, out) = match (ua == NONE, ub == NONE) {
            (true, false) if self.unknown_of_node[ka] == NONE => (ka, -q_ab),
            (false, true) if self.unknown_of_node[kb] == NONE => (kb, q_ab),
            _ => return,
        };
        let edge = self.edge_of(edge_node);
        if edge != Edge::Reference {
            if out > 0.0 {
                flows.total_out += out;
            } else {
                flows.total_in -= out;
            }
        }
        match edge {
            Edge::XStart => flows.x_start += out,
            Edge::XEnd => flows.x_end += out,
            Edge::YStart => flows.y_start += out,
            Edge::YEnd => flows.y_end += out,
            Edge::Reference => flows.reference_node += out,
        }
    }
}

/// Film fraction from which a node counts as full film (the complementarity
/// solve meets `theta = 1` to its tolerance, not exactly).
const FULL_FILM: f64 = 1.0 - 1e-6;

/// Derivative of the values `v(0..n)` of a line of nodes at node `i`, with
/// spacing `d`: central, second order; one-sided second order at the ends of
/// a non-periodic line (first order on a two-node line); a periodic line's
/// last node is its first.
fn line_derivative(v: impl Fn(usize) -> f64, i: usize, n: usize, periodic: bool, d: f64) -> f64 {
    if periodic {
        let m = n - 1;
        let ic = i % m;
        (v((ic + 1) % m) - v((ic + m - 1) % m)) / (2.0 * d)
    } else if n == 2 {
        (v(1) - v(0)) / d
    } else if i == 0 {
        (-3.0 * v(0) + 4.0 * v(1) - v(2)) / (2.0 * d)
    } else if i == n - 1 {
        (3.0 * v(i) - 4.0 * v(i - 1) + v(i - 2)) / (2.0 * d)
    } else {
        (v(i + 1) - v(i - 1)) / (2.0 * d)
    }
}
