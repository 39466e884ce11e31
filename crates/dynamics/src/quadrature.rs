//! Gauss-Legendre rules on [-1, 1] as (node, weight) pairs, for the crate's
//! fixed-order integrals (the gas table's IMEP, the shell's element
//! matrices). The contact crate computes rules of any order at run time
//! (`pfric_contact`'s private `quadrature`); these two are the tabulated values
//! (Abramowitz & Stegun Table 25.4), exact for polynomials of degree 5 and 7.

/// The 3-point rule.
pub(crate) const GAUSS_LEGENDRE_3: [(f64, f64); 3] =
    [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];

/// The 4-point rule.
pub(crate) const GAUSS_LEGENDRE_4: [(f64, f64); 4] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];
