//! A square sparse matrix with a fixed pattern and a reusable LU factorisation.
//!
//! The film's stencil (five-point, with periodic wrap) fixes the sparsity
//! pattern once per grid. faer's fill-reducing ordering and symbolic
//! factorisation are computed the first time the matrix is factorised and
//! reused for every later numeric factorisation: across Newton iterations,
//! across solves and across time steps. The numeric factors and the scratch
//! memory are also kept, so a numeric factorisation plus solve allocates
//! nothing. The default kernel is the grid's own nested-dissection
//! multifrontal LU; faer's LU is the general (and pivoting) fallback.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::factor::PartialPivLuParams;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::linalg::{LuError, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Spec};

use crate::multifrontal::{GridLayout, Multifrontal};
use crate::FilmError;

/// Which sparse LU to use.
///
/// Measured on the film stencil (see `benches/film.rs`): at 3-4k unknowns
/// faer's supernodal kernel is 2-3x faster than the simplicial one that its
/// automatic choice would pick, and the grid's own nested-dissection
/// multifrontal LU is faster again, so that is the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LuKernel {
    /// Geometric nested dissection, multifrontal, no pivoting
    /// ([`crate::multifrontal`]); falls back to faer's supernodal LU with
    /// partial pivoting for a factorisation that meets a small pivot.
    #[default]
    NestedDissection,
    /// faer: dense supernodes (BLAS-3 on the separators), COLAMD ordering.
    Supernodal,
    /// Column-by-column left-looking LU.
    Simplicial,
    /// faer's own choice by estimated flop ratio.
    Auto,
}

/// A CSC matrix with fixed pattern and its reusable LU factorisation.
pub struct SparseLu {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// Numeric values, in the order of `row_idx`.
    pub values: Vec<f64>,
    kernel: LuKernel,
    symbolic: Option<SymbolicLu<usize>>,
    numeric: NumericLu<usize, f64>,
    scratch: MemBuffer,
    factorized: bool,
    frontal: Option<Multifrontal>,
    /// Grid positions for the nested dissection, until its analysis is done.
    frontal_grid: Option<(Vec<(usize, usize)>, GridLayout)>,
    frontal_active: bool,
    /// Factorisations that met a small pivot in the multifrontal LU and were
    /// redone by faer's pivoting LU.
    pub fallback_count: usize,
    /// Symbolic factorisations performed.
    pub symbolic_count: usize,
    /// Numeric factorisations performed.
    pub numeric_count: usize,
    /// Triangular solves performed.
    pub solve_count: usize,
}

impl SparseLu {
    /// A matrix with the given CSC pattern (rows sorted within each column,
    /// structurally symmetric). `grid` gives each unknown's grid position and
    /// the periodicity, needed by [`LuKernel::NestedDissection`] (without it
    /// that kernel uses faer's supernodal LU).
    pub fn new(
        n: usize,
        col_ptr: Vec<usize>,
        row_idx: Vec<usize>,
        kernel: LuKernel,
        grid: Option<(&[(usize, usize)], GridLayout)>,
    ) -> Self {
        debug_assert_eq!(col_ptr.len(), n + 1);
        let nnz = row_idx.len();
        let frontal_grid = match (kernel, grid) {
            (LuKernel::NestedDissection, Some((coords, layout))) => Some((coords.to_vec(), layout)),
            _ => None,
        };
        Self {
            frontal: None,
            frontal_grid,
            frontal_active: false,
            fallback_count: 0,
            n,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
            kernel,
            symbolic: None,
            numeric: NumericLu::new(),
            scratch: MemBuffer::new(StackReq::EMPTY),
            factorized: false,
            symbolic_count: 0,
            numeric_count: 0,
            solve_count: 0,
        }
    }

    /// Dimension.
    #[inline]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Column pointers.
    #[inline]
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }

    /// Row indices.
    #[inline]
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }

    /// Position of entry `(row, col)` in `values`, if it is in the pattern.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (lo, hi) = (self.col_ptr[col], self.col_ptr[col + 1]);
        self.row_idx[lo..hi].binary_search(&row).ok().map(|k| lo + k)
    }

    fn symbolic_view(&self) -> SymbolicSparseColMatRef<'_, usize> {
        SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx)
    }

    /// Factorises the current `values` (symbolic analysis on first use).
    pub fn factorize(&mut self) -> Result<(), FilmError> {
        self.factorized = false;
        self.frontal_active = false;
        if let Some((coords, layout)) = self.frontal_grid.take() {
            self.frontal = Some(Multifrontal::new(self.n, &self.col_ptr, &self.row_idx, &coords, layout));
            self.symbolic_count += 1;
        }
        if let Some(mf) = self.frontal.as_mut() {
            if mf.factorize(&self.values).is_ok() {
                self.frontal_active = true;
                self.factorized = true;
                self.numeric_count += 1;
                return Ok(());
            }
            self.fallback_count += 1;
        }
        if self.symbolic.is_none() {
            let threshold = match self.kernel {
                LuKernel::Supernodal | LuKernel::NestedDissection => SupernodalThreshold::FORCE_SUPERNODAL,
                LuKernel::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
                LuKernel::Auto => SupernodalThreshold::AUTO,
            };
            let params = LuSymbolicParams { supernodal_flop_ratio_threshold: threshold, ..Default::default() };
            let symbolic = factorize_symbolic_lu(self.symbolic_view(), params)
                .map_err(|e| FilmError::Factorization(format!("{e:?}")))?;
            let req = StackReq::any_of(&[
                symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Spec::<PartialPivLuParams, f64>::default()),
                symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
            ]);
            self.scratch = MemBuffer::try_new(req).map_err(|_| FilmError::Factorization("out of memory".into()))?;
            self.symbolic = Some(symbolic);
            self.symbolic_count += 1;
        }
        let symbolic = self.symbolic.as_ref().expect("symbolic factorisation computed above");
        let sym = SymbolicSparseColMatRef::new_checked(self.n, self.n, &self.col_ptr, None, &self.row_idx);
        let a = SparseColMatRef::new(sym, &self.values);
        let stack = MemStack::new(&mut self.scratch);
        match symbolic.factorize_numeric_lu(&mut self.numeric, a, Par::Seq, stack, Default::default()) {
            Ok(_) => {}
            Err(LuError::SymbolicSingular { index }) => {
                return Err(FilmError::Singular {
                    index,
                    hint: "a region of the film is cut off from every boundary (zero conductance all round)",
                })
            }
            Err(LuError::Generic(e)) => return Err(FilmError::Factorization(format!("{e:?}"))),
        }
        self.numeric_count += 1;
        self.factorized = true;
        Ok(())
    }

    /// Solves `A X = B` in place for `m` right-hand sides stored interleaved
    /// (`rhs[v * m + r]`, unknown `v` of column `r`), with the last
    /// factorisation; counted as `m` solves. `work` is scratch kept by the
    /// caller between calls. Errors as [`Self::solve_in_place`].
    pub fn solve_block_in_place(&mut self, rhs: &mut [f64], m: usize, work: &mut Vec<f64>) -> Result<(), FilmError> {
        assert!(self.factorized, "solve_block_in_place called without a successful factorisation");
        let n = self.n;
        assert_eq!(rhs.len(), n * m, "the block holds n * m values");
        if self.frontal_active {
            self.frontal.as_ref().expect("frontal_active implies frontal").solve_block_in_place(rhs, m, work);
            self.solve_count += m;
        } else {
            // faer's LU (the fallback after a small pivot): one column at a time.
            work.resize(n, 0.0);
            for r in 0..m {
                for v in 0..n {
                    work[v] = rhs[v * m + r];
                }
                let mut column = std::mem::take(work);
                self.solve_in_place(&mut column)?;
                for v in 0..n {
                    rhs[v * m + r] = column[v];
                }
                *work = column;
            }
        }
        if let Some(index) = rhs.iter().position(|v| !v.is_finite()) {
            return Err(FilmError::Singular {
                index: index / m.max(1),
                hint: "a zero pivot: part of the film has no pressure reference or no conductance",
            });
        }
        Ok(())
    }

    /// Solves `A x = rhs` in place with the last factorisation.
    ///
    /// A non-finite solution (faer's partial pivoting does not report a zero
    /// pivot as an error) is reported as [`FilmError::Singular`].
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), FilmError> {
        assert!(self.factorized, "solve_in_place called without a successful factorisation");
        if self.frontal_active {
            self.frontal.as_mut().expect("frontal_active implies frontal").solve_in_place(rhs);
        } else {
            let symbolic = self.symbolic.as_ref().expect("factorized implies symbolic");
            let lu = LuRef::new_unchecked(symbolic, &self.numeric);
            let stack = MemStack::new(&mut self.scratch);
            let n = self.n;
            lu.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(rhs, n, 1), Par::Seq, stack);
        }
        self.solve_count += 1;
        if let Some(index) = rhs.iter().position(|v| !v.is_finite()) {
            return Err(FilmError::Singular {
                index,
                hint: "a zero pivot: part of the film has no pressure reference or no conductance",
            });
        }
        Ok(())
    }
}
