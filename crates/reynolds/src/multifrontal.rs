//! Nested-dissection multifrontal LU for the film's five-point grid.
//!
//! Why hand-written: faer's general sparse LU orders columns with COLAMD and
//! needed 3.4 ms for a numeric factorisation plus solve at 80 x 48 nodes
//! (benches/film.rs); the film's matrix is a five-point stencil on a known
//! grid, for which geometric nested dissection is the classical optimal
//! ordering (George 1973): O(n^1.5) flops and O(n log n) fill.
//!
//! * **Ordering.** The unknowns are split recursively by straight grid lines
//!   across the longer side of their bounding box (a periodic direction is
//!   first cut by two lines, half a period apart). Each line is a separator:
//!   the five-point stencil couples only neighbours, so the two sides never
//!   meet. Separators are eliminated after everything they separate.
//! * **Fronts.** Every separator (and every leaf patch) is a dense frontal
//!   matrix over its own unknowns and its boundary (the later unknowns it
//!   couples to). Original entries are gathered into the front where their
//!   earlier unknown is eliminated, and the children's Schur complements are
//!   added (extend-add).
//! * **Numerics.** Each front is factorised without pivoting
//!   (`F11 = L11 U11`, `U12 = L11^{-1} F12`, `F22 -= L21 U12`, the last by
//!   faer's GEMM). The film matrices are (scaled) M-matrices, for which
//!   Gaussian elimination without pivoting is stable. A pivot smaller than
//!   `1e-12` of its column is reported as [`SmallPivot`], and the caller then
//!   factorises with faer's partially pivoted LU instead.
//!
//! The ordering, the fronts, their index maps and the assembly lists are
//! built once per pattern. Each front is assembled in one reused dense
//! workspace; its factors are copied out and its Schur complement goes on a
//! preallocated postorder stack until the parent takes it, so the working
//! set stays small and a numeric factorisation allocates nothing.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_unit_lower_triangular_in_place};
use faer::prelude::{Reborrow, ReborrowMut};
use faer::{Accum, MatMut, Par};

/// A pivot too small to eliminate without pivoting (at this unknown).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SmallPivot {
    /// The unknown whose pivot vanished.
    pub unknown: usize,
}

/// Leaf patches of at most this many unknowns are eliminated as one front.
const LEAF_SIZE: usize = 16;

/// Fronts up to this size are factorised by one unblocked sweep.
const SMALL_FRONT: usize = 32;

/// Relative size under which a pivot is refused.
const PIVOT_TOLERANCE: f64 = 1e-12;

struct Front {
    /// Pivots first (`s` of them), then the boundary; original indices.
    vars: Vec<usize>,
    s: usize,
    children: Vec<usize>,
    /// For each child, the local index here of each of its boundary unknowns.
    child_maps: Vec<Vec<usize>>,
    /// The same maps as runs `(child index, local index here, length)` of
    /// consecutive indices (both lists are in elimination order, so the map
    /// is increasing and mostly made of long runs).
    child_runs: Vec<Vec<(usize, usize, usize)>>,
    /// (matrix entry, offset in the dense front) pairs.
    assembly: Vec<(usize, usize)>,
    /// Factors: the `f x s` pivot panel (U11 on and above the diagonal, the
    /// unit-lower L11 and L21 below), then U12 (`s x b`), column-major.
    factor: Vec<f64>,
}

/// The nested-dissection structure and numeric factors of one pattern.
pub struct Multifrontal {
    n: usize,
    fronts: Vec<Front>,
    work: Vec<f64>,
    /// The dense front being factorised (largest `f x f`).
    front_ws: Vec<f64>,
    /// Schur complements waiting for their parent (postorder stack).
    updates: Vec<f64>,
    update_starts: Vec<usize>,
}

/// Grid position of an unknown, and how the grid wraps.
#[derive(Clone, Copy, Debug)]
pub struct GridLayout {
    /// Period in x (`nx - 1`) if x is periodic.
    pub period_x: Option<usize>,
    /// Period in y (`ny - 1`) if y is periodic.
    pub period_y: Option<usize>,
}

impl Multifrontal {
    /// Builds the ordering and the symbolic structure for the CSC pattern
    /// (structurally symmetric, rows sorted) of unknowns at grid positions
    /// `coords` (column i, row j).
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize], coords: &[(usize, usize)], layout: GridLayout) -> Self {
        // Nested dissection into a postordered tree of pivot sets.
        let mut pivots: Vec<Vec<usize>> = Vec::new();
        let mut children: Vec<Vec<usize>> = Vec::new();
        let all: Vec<usize> = (0..n).collect();
        dissect(all, coords, layout.period_x, layout.period_y, &mut pivots, &mut children);
        let nf = pivots.len();
        let mut pos = vec![0usize; n];
        let mut front_of = vec![0usize; n];
        let mut start = vec![0usize; nf];
        let mut k = 0;
        for (t, piv) in pivots.iter().enumerate() {
            start[t] = k;
            for &v in piv {
                pos[v] = k;
                front_of[v] = t;
                k += 1;
            }
        }
        debug_assert_eq!(k, n);
        // Boundaries, bottom-up.
        let mut boundary: Vec<Vec<usize>> = vec![Vec::new(); nf];
        let mut mark = vec![usize::MAX; n];
        for t in 0..nf {
            let end = start[t] + pivots[t].len();
            let mut b = Vec::new();
            for &v in &pivots[t] {
                mark[v] = t;
            }
            for &v in &pivots[t] {
                for &r in &row_idx[col_ptr[v]..col_ptr[v + 1]] {
                    if pos[r] >= end && mark[r] != t {
                        mark[r] = t;
                        b.push(r);
                    }
                }
            }
            for &c in &children[t] {
                for &r in &boundary[c] {
                    if mark[r] != t {
                        mark[r] = t;
                        b.push(r);
                    }
                }
            }
            b.sort_unstable_by_key(|&r| pos[r]);
            boundary[t] = b;
        }
        // Transpose positions: entry (r, c) -> position of (c, r).
        let mut transpose = vec![0usize; row_idx.len()];
        for c in 0..n {
            for e in col_ptr[c]..col_ptr[c + 1] {
                let r = row_idx[e];
                let lo = col_ptr[r];
                let k = row_idx[lo..col_ptr[r + 1]].binary_search(&c).expect("pattern must be structurally symmetric");
                transpose[e] = lo + k;
            }
        }
        // Fronts with their maps and assembly lists.
        let mut local = vec![usize::MAX; n];
        let mut fronts: Vec<Front> = Vec::with_capacity(nf);
        for t in 0..nf {
            let mut vars = pivots[t].clone();
            vars.extend_from_slice(&boundary[t]);
            let f = vars.len();
            for (l, &v) in vars.iter().enumerate() {
                local[v] = l;
            }
            let child_maps: Vec<Vec<usize>> =
                children[t].iter().map(|&c| boundary[c].iter().map(|&r| local[r]).collect()).collect();
            let mut assembly = Vec::new();
            let s = pivots[t].len();
            for &v in &pivots[t] {
                for e in col_ptr[v]..col_ptr[v + 1] {
                    let r = row_idx[e];
                    if front_of[r] == t || pos[r] >= start[t] + s {
                        // Column v: rows among this front's variables.
                        assembly.push((e, local[r] + local[v] * f));
                        if front_of[r] != t {
                            // Row v, column r (r in the boundary).
                            assembly.push((transpose[e], local[v] + local[r] * f));
                        }
                    }
                }
            }
            let child_runs = child_maps.iter().map(|m: &Vec<usize>| runs(m)).collect();
            fronts.push(Front {
                vars,
                s,
                children: children[t].clone(),
                child_maps,
                child_runs,
                assembly,
                factor: vec![0.0; f * s + s * (f - s)],
            });
        }
        let max_f = fronts.iter().map(|f| f.vars.len()).max().unwrap_or(0);
        // Deepest the update stack gets, to allocate it once.
        let (mut depth, mut max_depth, mut sizes) = (0usize, 0usize, Vec::new());
        for front in &fronts {
            for _ in &front.children {
                depth -= sizes.pop().expect("children pushed before their parent");
            }
            let b = front.vars.len() - front.s;
            sizes.push(b * b);
            depth += b * b;
            max_depth = max_depth.max(depth);
        }
        Self {
            n,
            fronts,
            work: vec![0.0; max_f],
            front_ws: vec![0.0; max_f * max_f],
            updates: Vec::with_capacity(max_depth),
            update_starts: Vec::with_capacity(64),
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Pivot count and size of every front, in elimination order.
    pub fn front_sizes(&self) -> Vec<(usize, usize)> {
        self.fronts.iter().map(|f| (f.s, f.vars.len())).collect()
    }

    /// Number of fronts and the largest front size.
    pub fn shape(&self) -> (usize, usize) {
        (self.fronts.len(), self.fronts.iter().map(|f| f.vars.len()).max().unwrap_or(0))
    }

    /// Factorises the matrix with the given values (in the pattern's order).
    pub fn factorize(&mut self, values: &[f64]) -> Result<(), SmallPivot> {
        let Self { fronts, front_ws, updates, update_starts, .. } = self;
        updates.clear();
        update_starts.clear();
        for front in fronts.iter_mut() {
            let f = front.vars.len();
            let s = front.s;
            let dense = &mut front_ws[..f * f];
            dense.fill(0.0);
            for &(e, d) in &front.assembly {
                dense[d] += values[e];
            }
            // The children's Schur complements are the top of the stack, in order.
            let first = update_starts.len() - front.children.len();
            for ci in 0..front.children.len() {
                let start = update_starts[first + ci];
                let map = &front.child_maps[ci];
                let bc = map.len();
                let block = &updates[start..start + bc * bc];
                let runs = &front.child_runs[ci];
                for (jj, &pj) in map.iter().enumerate() {
                    let src = &block[jj * bc..jj * bc + bc];
                    let dst = &mut dense[pj * f..pj * f + f];
                    for &(c0, p0, len) in runs {
                        for (d, v) in dst[p0..p0 + len].iter_mut().zip(&src[c0..c0 + len]) {
                            *d += v;
                        }
                    }
                }
            }
            if let Some(&start) = update_starts.get(first) {
                updates.truncate(start);
                update_starts.truncate(first);
            }
            let norm = (0..s).fold(0.0f64, |m, j| dense[j * f..j * f + s].iter().fold(m, |m, v| m.max(v.abs())));
            let tiny = PIVOT_TOLERANCE * norm;
            if f <= SMALL_FRONT {
                // Small fronts: one right-looking sweep over the whole front
                // (no library call overhead, the front sits in L1).
                for k in 0..s {
                    let piv = dense[k * f + k];
                    if !(piv.abs() > tiny) || !piv.is_finite() {
                        return Err(SmallPivot { unknown: front.vars[k] });
                    }
                    let inv = 1.0 / piv;
                    for v in &mut dense[k * f + k + 1..k * f + f] {
                        *v *= inv;
                    }
                    let (left, right) = dense.split_at_mut((k + 1) * f);
                    let lk = &left[k * f + k + 1..k * f + f];
                    for cj in right.chunks_exact_mut(f) {
                        let u = cj[k];
                        if u != 0.0 {
                            for (x, l) in cj[k + 1..].iter_mut().zip(lk) {
                                *x -= l * u;
                            }
                        }
                    }
                }
            } else {
                // LU of the pivot block F11 (s x s) only; the boundary rows
                // and columns follow by triangular solves and one GEMM.
                if s > 0 {
                    let m = MatMut::from_column_major_slice_mut(&mut *dense, f, f);
                    let (f11, _, _, _) = m.split_at_mut(s, s);
                    if let Err(k) = lu_no_pivoting(f11, tiny) {
                        return Err(SmallPivot { unknown: front.vars[k] });
                    }
                }
                if f > s && s > 0 {
                    let m = MatMut::from_column_major_slice_mut(&mut *dense, f, f);
                    let (f11, f12, f21, f22) = m.split_at_mut(s, s);
                    let (mut f12, mut f21) = (f12, f21);
                    // U12 = L11^{-1} F12;  L21 = F21 U11^{-1}, i.e. U11^T L21^T = F21^T.
                    solve_unit_lower_triangular_in_place(f11.rb(), f12.rb_mut(), Par::Seq);
                    solve_lower_triangular_in_place(f11.rb().transpose(), f21.rb_mut().transpose_mut(), Par::Seq);
                    matmul(f22, Accum::Add, f21.rb(), f12.rb(), -1.0, Par::Seq);
                }
            }
            // Keep the factors, push the Schur complement for the parent.
            let b = f - s;
            front.factor[..f * s].copy_from_slice(&dense[..f * s]);
            for j in 0..b {
                let src = &dense[(s + j) * f..(s + j) * f + f];
                front.factor[f * s + j * s..f * s + j * s + s].copy_from_slice(&src[..s]);
            }
            update_starts.push(updates.len());
            for j in 0..b {
                updates.extend_from_slice(&dense[(s + j) * f + s..(s + j) * f + f]);
            }
        }
        Ok(())
    }

    /// Solves `A x = rhs` in place with the last factorisation.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let w = &mut self.work;
        // Forward: L y = b.
        for front in &self.fronts {
            let (f, s) = (front.vars.len(), front.s);
            let d = &front.factor;
            for (l, &v) in front.vars[..s].iter().enumerate() {
                w[l] = rhs[v];
            }
            for k in 0..s {
                let wk = w[k];
                if wk != 0.0 {
                    let col = &d[k * f..k * f + f];
                    for i in k + 1..s {
                        w[i] -= col[i] * wk;
                    }
                    for (i, &v) in front.vars.iter().enumerate().skip(s) {
                        rhs[v] -= col[i] * wk;
                    }
                }
            }
            for (l, &v) in front.vars[..s].iter().enumerate() {
                rhs[v] = w[l];
            }
        }
        // Backward: U x = y.
        for front in self.fronts.iter().rev() {
            let (f, s) = (front.vars.len(), front.s);
            let d = &front.factor;
            for (l, &v) in front.vars[..s].iter().enumerate() {
                w[l] = rhs[v];
            }
            for (j, &v) in front.vars[s..].iter().enumerate() {
                let xj = rhs[v];
                if xj != 0.0 {
                    let col = &d[f * s + j * s..f * s + j * s + s];
                    for i in 0..s {
                        w[i] -= col[i] * xj;
                    }
                }
            }
            for k in (0..s).rev() {
                let col = &d[k * f..k * f + f];
                w[k] /= col[k];
                let wk = w[k];
                for i in 0..k {
                    w[i] -= col[i] * wk;
                }
            }
            for (l, &v) in front.vars[..s].iter().enumerate() {
                rhs[v] = w[l];
            }
        }
    }
}

impl Multifrontal {
    /// Solves `A X = B` in place for `m` right-hand sides at once, stored
    /// interleaved: `rhs[v * m + r]` is unknown `v` of right-hand side `r`.
    ///
    /// The same sweeps as [`Self::solve_in_place`], with every scalar update
    /// `w_i -= l_ik w_k` done for all `m` columns as one contiguous row
    /// operation: the factors and index maps are read once for the block
    /// instead of once per column, and the row operations vectorise. The
    /// film's gap sensitivity solves one right-hand side per grid node,
    /// which one column at a time was a fifth of a cycle's time.
    /// `block_work` is the `max(s) * m` workspace (resized here, so it
    /// allocates only when `m` grows).
    pub fn solve_block_in_place(&self, rhs: &mut [f64], m: usize, block_work: &mut Vec<f64>) {
        assert_eq!(rhs.len(), self.n * m, "the block holds n * m values");
        let max_s = self.fronts.iter().map(|f| f.s).max().unwrap_or(0);
        if block_work.len() < max_s * m {
            block_work.resize(max_s * m, 0.0);
        }
        let w = &mut block_work[..];
        // Forward: L Y = B.
        for front in &self.fronts {
            let (f, s) = (front.vars.len(), front.s);
            let d = &front.factor;
            for (l, &v) in front.vars[..s].iter().enumerate() {
                w[l * m..(l + 1) * m].copy_from_slice(&rhs[v * m..(v + 1) * m]);
            }
            for k in 0..s {
                let col = &d[k * f..k * f + f];
                let (done, rest) = w.split_at_mut((k + 1) * m);
                let wk = &done[k * m..];
                for i in k + 1..s {
                    axpy(-col[i], wk, &mut rest[(i - k - 1) * m..(i - k) * m]);
                }
                for (i, &v) in front.vars.iter().enumerate().skip(s) {
                    axpy(-col[i], wk, &mut rhs[v * m..(v + 1) * m]);
                }
            }
            for (l, &v) in front.vars[..s].iter().enumerate() {
                rhs[v * m..(v + 1) * m].copy_from_slice(&w[l * m..(l + 1) * m]);
            }
        }
        // Backward: U X = Y.
        for front in self.fronts.iter().rev() {
            let (f, s) = (front.vars.len(), front.s);
            let d = &front.factor;
            for (l, &v) in front.vars[..s].iter().enumerate() {
                w[l * m..(l + 1) * m].copy_from_slice(&rhs[v * m..(v + 1) * m]);
            }
            for (j, &v) in front.vars[s..].iter().enumerate() {
                let xj = &rhs[v * m..(v + 1) * m];
                let col = &d[f * s + j * s..f * s + j * s + s];
                for i in 0..s {
                    axpy(-col[i], xj, &mut w[i * m..(i + 1) * m]);
                }
            }
            for k in (0..s).rev() {
                let col = &d[k * f..k * f + f];
                let inv = 1.0 / col[k];
                let (before, from_k) = w.split_at_mut(k * m);
                let wk = &mut from_k[..m];
                wk.iter_mut().for_each(|x| *x *= inv);
                for i in 0..k {
                    axpy(-col[i], wk, &mut before[i * m..(i + 1) * m]);
                }
            }
            for (l, &v) in front.vars[..s].iter().enumerate() {
                rhs[v * m..(v + 1) * m].copy_from_slice(&w[l * m..(l + 1) * m]);
            }
        }
    }
}

/// `y += a x`, elementwise (the compiler vectorises it).
#[inline]
fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    if a != 0.0 {
        for (yi, xi) in y.iter_mut().zip(x) {
            *yi += a * xi;
        }
    }
}

/// Runs of consecutive entries of an increasing map: `(index, value, length)`.
fn runs(map: &[usize]) -> Vec<(usize, usize, usize)> {
    let mut out: Vec<(usize, usize, usize)> = Vec::new();
    for (i, &p) in map.iter().enumerate() {
        match out.last_mut() {
            Some((c0, p0, len)) if *c0 + *len == i && *p0 + *len == p => *len += 1,
            _ => out.push((i, p, 1)),
        }
    }
    out
}

/// Block size under which [`lu_no_pivoting`] eliminates column by column.
const LU_BLOCK: usize = 16;

/// In-place LU without pivoting (unit lower L, upper U), recursive: the
/// bulk of the work goes to faer's triangular solves and GEMM. Returns the
/// index of a pivot not larger than `tiny` in magnitude.
fn lu_no_pivoting(a: MatMut<'_, f64>, tiny: f64) -> Result<(), usize> {
    let n = a.nrows();
    if n <= LU_BLOCK {
        let mut a = a;
        for k in 0..n {
            let piv = a[(k, k)];
            if !(piv.abs() > tiny) || !piv.is_finite() {
                return Err(k);
            }
            let inv = 1.0 / piv;
            for i in k + 1..n {
                a[(i, k)] *= inv;
            }
            for j in k + 1..n {
                let u = a[(k, j)];
                if u != 0.0 {
                    for i in k + 1..n {
                        let l = a[(i, k)];
                        a[(i, j)] -= l * u;
                    }
                }
            }
        }
        return Ok(());
    }
    let h = n / 2;
    let (a11, a12, a21, a22) = a.split_at_mut(h, h);
    let (mut a11, mut a12, mut a21, mut a22) = (a11, a12, a21, a22);
    lu_no_pivoting(a11.rb_mut(), tiny)?;
    solve_unit_lower_triangular_in_place(a11.rb(), a12.rb_mut(), Par::Seq);
    solve_lower_triangular_in_place(a11.rb().transpose(), a21.rb_mut().transpose_mut(), Par::Seq);
    matmul(a22.rb_mut(), Accum::Add, a21.rb(), a12.rb(), -1.0, Par::Seq);
    lu_no_pivoting(a22, tiny).map_err(|k| k + h)
}

/// Recursive geometric nested dissection; pushes fronts in postorder and
/// returns the index of the front made for `set`.
fn dissect(
    set: Vec<usize>,
    coords: &[(usize, usize)],
    period_x: Option<usize>,
    period_y: Option<usize>,
    pivots: &mut Vec<Vec<usize>>,
    children: &mut Vec<Vec<usize>>,
) -> usize {
    let leaf = |set: Vec<usize>, pivots: &mut Vec<Vec<usize>>, children: &mut Vec<Vec<usize>>| {
        pivots.push(set);
        children.push(Vec::new());
        pivots.len() - 1
    };
    if set.len() <= LEAF_SIZE {
        return leaf(set, pivots, children);
    }
    // Cut a periodic direction by two lines half a period apart, else the
    // longer side of the bounding box through its middle.
    let (sep, parts, next_px, next_py): (Vec<usize>, [Vec<usize>; 2], Option<usize>, Option<usize>) =
        if let Some(m) = period_x {
            let (a, b) = (0, m / 2);
            let mut sep = Vec::new();
            let mut parts = [Vec::new(), Vec::new()];
            for &v in &set {
                let i = coords[v].0;
                if i == a || i == b {
                    sep.push(v);
                } else {
                    parts[usize::from(i > b)].push(v);
                }
            }
            (sep, parts, None, period_y)
        } else if let Some(m) = period_y {
            let (a, b) = (0, m / 2);
            let mut sep = Vec::new();
            let mut parts = [Vec::new(), Vec::new()];
            for &v in &set {
                let j = coords[v].1;
                if j == a || j == b {
                    sep.push(v);
                } else {
                    parts[usize::from(j > b)].push(v);
                }
            }
            (sep, parts, None, None)
        } else {
            let (mut i0, mut i1, mut j0, mut j1) = (usize::MAX, 0, usize::MAX, 0);
            for &v in &set {
                let (i, j) = coords[v];
                i0 = i0.min(i);
                i1 = i1.max(i);
                j0 = j0.min(j);
                j1 = j1.max(j);
            }
            let along_x = i1 - i0 >= j1 - j0;
            let (lo, hi) = if along_x { (i0, i1) } else { (j0, j1) };
            if hi - lo < 2 {
                return leaf(set, pivots, children);
            }
            let mid = (lo + hi) / 2;
            let mut sep = Vec::new();
            let mut parts = [Vec::new(), Vec::new()];
            for &v in &set {
                let c = if along_x { coords[v].0 } else { coords[v].1 };
                match c.cmp(&mid) {
                    std::cmp::Ordering::Equal => sep.push(v),
                    std::cmp::Ordering::Less => parts[0].push(v),
                    std::cmp::Ordering::Greater => parts[1].push(v),
                }
            }
            (sep, parts, None, None)
        };
    let mut kids = Vec::new();
    for part in parts {
        if !part.is_empty() {
            kids.push(dissect(part, coords, next_px, next_py, pivots, children));
        }
    }
    if sep.is_empty() {
        // Nothing separated (cannot happen on a grid); keep the parts as they are.
        let t = leaf(Vec::new(), pivots, children);
        children[t] = kids;
        return t;
    }
    pivots.push(sep);
    children.push(kids);
    pivots.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nonsymmetric five-point M-matrix on an nx x ny grid (optionally
    /// periodic in x), its CSC pattern, and its dense copy.
    fn grid_matrix(
        nx: usize,
        ny: usize,
        periodic_x: bool,
    ) -> (Vec<usize>, Vec<usize>, Vec<f64>, Vec<(usize, usize)>, Vec<f64>) {
        let n = nx * ny;
        let id = |i: usize, j: usize| j * nx + i;
        let mut dense = vec![0.0; n * n];
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for j in 0..ny {
            for i in 0..nx {
                let k = id(i, j);
                let mut nb = vec![];
                if i + 1 < nx || periodic_x {
                    nb.push(id((i + 1) % nx, j));
                }
                if i > 0 || periodic_x {
                    nb.push(id((i + nx - 1) % nx, j));
                }
                if j + 1 < ny {
                    nb.push(id(i, j + 1));
                }
                if j > 0 {
                    nb.push(id(i, j - 1));
                }
                let mut diag = 0.1 + rnd();
                for &m in &nb {
                    let v = 0.2 + rnd();
                    dense[m + k * n] -= v; // column k, row m
                    diag += v;
                }
                dense[k + k * n] += diag;
            }
        }
        let mut col_ptr = vec![0];
        let mut row_idx = vec![];
        let mut values = vec![];
        for c in 0..n {
            for r in 0..n {
                if dense[r + c * n] != 0.0 {
                    row_idx.push(r);
                    values.push(dense[r + c * n]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let coords = (0..n).map(|k| (k % nx, k / nx)).collect();
        (col_ptr, row_idx, values, coords, dense)
    }

    /// The factorisation solves the system: the residual of the computed
    /// solution against the dense matrix is at round-off (1e-12 relative),
    /// on plain, periodic and thin grids.
    #[test]
    fn solves_grid_systems_to_round_off() {
        for (nx, ny, px) in
            [(9, 7, false), (30, 17, false), (24, 10, true), (50, 1, false), (33, 1, true), (5, 40, false)]
        {
            let n = nx * ny;
            let (cp, ri, vals, coords, dense) = grid_matrix(nx, ny, px);
            let layout = GridLayout { period_x: px.then_some(nx), period_y: None };
            let mut mf = Multifrontal::new(n, &cp, &ri, &coords, layout);
            mf.factorize(&vals).unwrap();
            let b: Vec<f64> = (0..n).map(|k| ((k * 7919) % 101) as f64 - 50.0).collect();
            let mut x = b.clone();
            mf.solve_in_place(&mut x);
            let mut worst: f64 = 0.0;
            for r in 0..n {
                let ax: f64 = (0..n).map(|c| dense[r + c * n] * x[c]).sum();
                worst = worst.max((ax - b[r]).abs());
            }
            let bmax = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(worst <= 1e-12 * bmax * 10.0, "{nx}x{ny} periodic {px}: residual {worst:e}");
        }
    }

    /// The block solve solves every one of its right-hand sides: the
    /// residual of each column against the dense matrix is at round-off
    /// (the same bound as one column at a time), on plain, periodic and
    /// thin grids.
    #[test]
    fn block_solve_solves_each_column_to_round_off() {
        for (nx, ny, px) in [(9, 7, false), (24, 10, true), (33, 1, true), (5, 40, false)] {
            let n = nx * ny;
            let (cp, ri, vals, coords, dense) = grid_matrix(nx, ny, px);
            let layout = GridLayout { period_x: px.then_some(nx), period_y: None };
            let mut mf = Multifrontal::new(n, &cp, &ri, &coords, layout);
            mf.factorize(&vals).unwrap();
            let m = 13;
            let b: Vec<f64> = (0..n * m).map(|k| ((k * 7919) % 101) as f64 - 50.0).collect();
            let mut x = b.clone();
            let mut work = Vec::new();
            mf.solve_block_in_place(&mut x, m, &mut work);
            let bmax = b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for r in 0..m {
                let mut worst: f64 = 0.0;
                for row in 0..n {
                    let ax: f64 = (0..n).map(|c| dense[row + c * n] * x[c * m + r]).sum();
                    worst = worst.max((ax - b[row * m + r]).abs());
                }
                assert!(worst <= 1e-12 * bmax * 10.0, "{nx}x{ny} periodic {px}, column {r}: residual {worst:e}");
            }
        }
    }

    /// A zero pivot is reported, not divided by.
    #[test]
    fn reports_small_pivots() {
        let (cp, ri, mut vals, coords, _) = grid_matrix(6, 5, false);
        for c in 0..30 {
            for e in cp[c]..cp[c + 1] {
                if ri[e] == c {
                    vals[e] = 0.0;
                }
            }
        }
        let mut mf = Multifrontal::new(30, &cp, &ri, &coords, GridLayout { period_x: None, period_y: None });
        assert!(mf.factorize(&vals).is_err());
    }
}
