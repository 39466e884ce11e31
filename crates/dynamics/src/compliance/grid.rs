//! The film grid of one skirt side as the structure sees it: node coordinates
//! `z_i` (axial, from the skirt top) and `s_j` (arc, centred on the thrust
//! line), the flat index `j * nx + i` and the trapezoidal nodal areas `A_i`
//! with which the film integrates its forces (module docs of `compliance`).

use super::{invalid, positive, ComplianceError};

/// The film grid of one skirt side, as the structure sees it (see the module
/// doc for the coordinates and the flat index).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkirtGrid {
    /// Nodes along the skirt axis z, at least 2.
    pub nx: usize,
    /// Nodes across the side (arc s), 1 (infinitely wide) or at least 2.
    pub ny: usize,
    /// Skirt length L_s, m.
    pub skirt_length_m: f64,
    /// Arc width b = R * (arc angle) of the side, m (the strip width if `ny == 1`).
    pub arc_width_m: f64,
}

/// Most nodes a skirt side's compliance grid may have: the compliance is a
/// dense matrix, `n^2` doubles (20,000 nodes: 3.2 GB per side).
pub const MAX_DENSE_NODES: usize = 20_000;

impl SkirtGrid {
    /// A validated grid.
    pub fn new(nx: usize, ny: usize, skirt_length_m: f64, arc_width_m: f64) -> Result<Self, ComplianceError> {
        if nx < 2 {
            return Err(invalid("grid.nx", format!("{nx} nodes; need at least 2")));
        }
        if ny == 0 {
            return Err(invalid("grid.ny", "0 nodes; need 1 (infinitely wide) or at least 2"));
        }
        if nx.checked_mul(ny).is_none_or(|n| n > MAX_DENSE_NODES) {
            return Err(invalid(
                "grid",
                format!("more than {MAX_DENSE_NODES} nodes: a dense compliance would not fit"),
            ));
        }
        positive("grid.skirt_length_m", skirt_length_m)?;
        positive("grid.arc_width_m", arc_width_m)?;
        Ok(Self { nx, ny, skirt_length_m, arc_width_m })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Always false for a valid grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Axial spacing, m.
    pub fn dz(&self) -> f64 {
        self.skirt_length_m / (self.nx - 1) as f64
    }

    /// Arc spacing, m (the width when `ny == 1`).
    pub fn ds(&self) -> f64 {
        if self.ny == 1 {
            self.arc_width_m
        } else {
            self.arc_width_m / (self.ny - 1) as f64
        }
    }

    /// Axial coordinate of column i (0 at the skirt top), m.
    pub fn z(&self, i: usize) -> f64 {
        i as f64 * self.dz()
    }

    /// Arc coordinate of row j (0 on the thrust line), m.
    pub fn s(&self, j: usize) -> f64 {
        if self.ny == 1 {
            0.0
        } else {
            -0.5 * self.arc_width_m + j as f64 * self.ds()
        }
    }

    /// Flat index of node (i, j).
    pub fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// Trapezoidal area of node (i, j), m^2.
    pub fn area(&self, i: usize, j: usize) -> f64 {
        let wx = if i == 0 || i == self.nx - 1 { 0.5 * self.dz() } else { self.dz() };
        let wy = if self.ny == 1 {
            self.arc_width_m
        } else if j == 0 || j == self.ny - 1 {
            0.5 * self.ds()
        } else {
            self.ds()
        };
        wx * wy
    }

    /// Node coordinates (z, s) in flat order, m.
    pub fn node_coordinates(&self) -> (Vec<f64>, Vec<f64>) {
        let mut z = Vec::with_capacity(self.len());
        let mut s = Vec::with_capacity(self.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                z.push(self.z(i));
                s.push(self.s(j));
            }
        }
        (z, s)
    }

    /// Nodal areas in flat order, m^2 (they sum to L_s b).
    pub fn nodal_areas(&self) -> Vec<f64> {
        let mut a = Vec::with_capacity(self.len());
        for j in 0..self.ny {
            for i in 0..self.nx {
                a.push(self.area(i, j));
            }
        }
        a
    }
}
