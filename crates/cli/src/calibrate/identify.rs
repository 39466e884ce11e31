//! How well the targets pin each parameter: the Jacobian J of the residuals
//! (each in standard deviations of its target) at the optimum, in each
//! parameter's search coordinate u (0..1 over its bounds, in its scaling),
//! gives the Gauss-Newton Hessian H = J^T J of half the objective and the
//! covariance H^-1 of the parameters. A direction of u along which H's
//! eigenvalue is (near) zero, or so small that one standard deviation along
//! it spans more than the bounds, is one the targets do not pin: the
//! parameters with weight in it are named not identifiable, with the reason.

/// Eigenvalues (ascending) and eigenvectors (columns) of a symmetric
/// matrix (faer's self-adjoint eigendecomposition; n is the number of
/// parameters, a handful).
pub fn symmetric_eigen(a: &[Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = a.len();
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[i][j] + a[j][i]));
    match m.self_adjoint_eigen(faer::Side::Lower) {
        Ok(evd) => {
            let (s, u) = (evd.S().column_vector(), evd.U());
            ((0..n).map(|k| s[k]).collect(), (0..n).map(|r| (0..n).map(|c| u[(r, c)]).collect()).collect())
        }
        // Only a matrix with NaN or infinite entries has no decomposition:
        // then nothing is pinned (zero eigenvalues: every direction weak).
        Err(_) => (vec![0.0; n], (0..n).map(|r| (0..n).map(|c| f64::from(u8::from(r == c))).collect()).collect()),
    }
}

/// Eigenvalues of H below this fraction of the largest are its null space
/// (round-off of J^T J, and finite differences of the cycle solver).
pub const NULL_FRACTION: f64 = 1e-8;

/// What the residuals' Jacobian says about each parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Identifiability {
    /// H = J^T J, in the search coordinates u.
    pub hessian: Vec<Vec<f64>>,
    /// Eigenvalues of H, ascending.
    pub eigenvalues: Vec<f64>,
    /// Standard deviation of each u (None: not identifiable).
    pub sd_u: Vec<Option<f64>>,
    /// Correlations of the identifiable parameters (None where either is not).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Per parameter: why it is not identifiable (None: it is).
    pub not_identifiable: Vec<Option<String>>,
}

/// Analyses the Jacobian `j` (rows: residuals, columns: parameters, in u);
/// `names` name the parameters in the reasons.
pub fn analyse(j: &[Vec<f64>], names: &[String]) -> Identifiability {
    let n = names.len();
    let h: Vec<Vec<f64>> =
        (0..n).map(|a| (0..n).map(|b| j.iter().map(|row| row[a] * row[b]).sum()).collect()).collect();
    let (values, vectors) = symmetric_eigen(&h);
    let largest = values.iter().cloned().fold(0.0, f64::max);
    let column_norm: Vec<f64> = (0..n).map(|a| h[a][a].sqrt()).collect();
    let max_norm = column_norm.iter().cloned().fold(0.0, f64::max);
    // A direction is unpinned when H's eigenvalue is in its null space, or
    // one standard deviation along it (1/sqrt(lambda)) exceeds the bounds (u: 1).
    let weak: Vec<bool> = values.iter().map(|&l| l <= NULL_FRACTION * largest || l < 1.0).collect();
    let mut reasons: Vec<Option<String>> = vec![None; n];
    for (k, &l) in values.iter().enumerate() {
        if !weak[k] {
            continue;
        }
        let members: Vec<usize> = (0..n).filter(|&a| vectors[a][k] * vectors[a][k] > 0.1).collect();
        for &a in &members {
            if reasons[a].is_some() {
                continue;
            }
            let why = if column_norm[a] <= 1e-6 * max_norm.max(f64::MIN_POSITIVE) || column_norm[a] == 0.0 {
                "no target responds to it: the residuals do not change when it moves".to_string()
            } else if members.len() > 1 {
                let others: Vec<String> = members.iter().filter(|&&b| b != a).map(|&b| names[b].clone()).collect();
                let combo: Vec<String> =
                    members.iter().map(|&b| format!("{:+.3} {}", vectors[b][k], names[b])).collect();
                format!(
                    "it trades off against {}: along {} (search coordinates) the objective changes by {}, so the \
                     targets pin only a combination",
                    others.join(", "),
                    combo.join(" "),
                    if l <= NULL_FRACTION * largest {
                        "nothing measurable".to_string()
                    } else {
                        format!("less than 1 (one standard deviation) over the whole bounds (eigenvalue {l:.3e})")
                    }
                )
            } else {
                format!(
                    "the targets hardly respond to it: one standard deviation spans more than its bounds \
                     (eigenvalue of J^T J {l:.3e} < 1)"
                )
            };
            reasons[a] = Some(why);
        }
    }
    // Covariance on the pinned directions (the pseudo-inverse).
    let mut cov = vec![vec![0.0; n]; n];
    for (k, &l) in values.iter().enumerate() {
        if weak[k] {
            continue;
        }
        for a in 0..n {
            for b in 0..n {
                cov[a][b] += vectors[a][k] * vectors[b][k] / l;
            }
        }
    }
    let sd_u: Vec<Option<f64>> = (0..n).map(|a| reasons[a].is_none().then(|| cov[a][a].sqrt())).collect();
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| match (sd_u[a], sd_u[b]) {
                    (Some(sa), Some(sb)) if sa > 0.0 && sb > 0.0 => Some(cov[a][b] / (sa * sb)),
                    _ => None,
                })
                .collect()
        })
        .collect();
    Identifiability { hessian: h, eigenvalues: values, sd_u, correlation, not_identifiable: reasons }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|i| format!("p{i}")).collect()
    }

    /// Linear least squares r = (A u - b) / sigma: J = A / sigma exactly,
    /// and the covariance of the estimate is (A^T A)^-1 sigma^2 in closed
    /// form. For A = [[1, 0], [1, 1], [1, 2]] (a line through three points,
    /// sigma 0.1): A^T A = [[3, 3], [3, 5]], its inverse [[5, -3], [-3, 3]] / 6,
    /// so sd = 0.1 sqrt(5/6), 0.1 sqrt(1/2) and the correlation -3/sqrt(15).
    #[test]
    fn line_fit_covariance_matches_the_closed_form() {
        let sigma = 0.1;
        let j: Vec<Vec<f64>> =
            [[1.0, 0.0], [1.0, 1.0], [1.0, 2.0]].iter().map(|r| r.iter().map(|x| x / sigma).collect()).collect();
        let id = analyse(&j, &names(2));
        assert!(id.not_identifiable.iter().all(Option::is_none), "{id:?}");
        let sd: Vec<f64> = id.sd_u.iter().map(|s| s.unwrap()).collect();
        // The eigendecomposition is exact to round-off: 1e-12 relative.
        assert!((sd[0] - sigma * (5.0f64 / 6.0).sqrt()).abs() < 1e-12 * sd[0], "{sd:?}");
        assert!((sd[1] - sigma * 0.5f64.sqrt()).abs() < 1e-12 * sd[1], "{sd:?}");
        let rho = id.correlation[0][1].unwrap();
        assert!((rho + 3.0 / 15.0f64.sqrt()).abs() < 1e-12, "{rho}");
        // Eigenvalues of [[3, 3], [3, 5]] / sigma^2: 4 -+ sqrt(10).
        let s2 = sigma * sigma;
        assert!((id.eigenvalues[0] * s2 - (4.0 - 10.0f64.sqrt())).abs() < 1e-10);
        assert!((id.eigenvalues[1] * s2 - (4.0 + 10.0f64.sqrt())).abs() < 1e-10);
    }

    /// A parameter no residual depends on (a zero column) is named, with
    /// the reason; the others keep their closed-form deviations.
    #[test]
    fn a_parameter_no_target_depends_on_is_not_identifiable() {
        let j = vec![vec![10.0, 0.0], vec![0.0, 0.0], vec![20.0, 0.0]];
        let id = analyse(&j, &names(2));
        assert!(id.not_identifiable[0].is_none());
        assert!(id.not_identifiable[1].as_ref().unwrap().contains("no target responds"), "{id:?}");
        // H = [[500]]: sd = 1/sqrt(500).
        assert!((id.sd_u[0].unwrap() - 500.0f64.powf(-0.5)).abs() < 1e-14);
        assert_eq!(id.sd_u[1], None);
    }

    /// Two parameters that enter only as a sum (proportional columns): the
    /// pair is named, each with the other, and the combination's direction.
    #[test]
    fn parameters_that_enter_as_a_combination_are_not_identifiable() {
        let j = vec![vec![3.0, 6.0, 0.0], vec![1.0, 2.0, 0.0], vec![0.0, 0.0, 5.0]];
        let id = analyse(&j, &names(3));
        let a = id.not_identifiable[0].as_ref().expect("p0");
        let b = id.not_identifiable[1].as_ref().expect("p1");
        assert!(a.contains("trades off against p1") && b.contains("trades off against p0"), "{a} / {b}");
        assert!(id.not_identifiable[2].is_none());
        assert!((id.sd_u[2].unwrap() - 0.2).abs() < 1e-14);
        // The null direction is (2, -1)/sqrt(5) up to sign.
        assert!(id.eigenvalues[0].abs() < 1e-12 * id.eigenvalues[2]);
    }

    /// A parameter the targets pin only loosely (sd beyond its bounds) is
    /// named too.
    #[test]
    fn a_weakly_pinned_parameter_is_not_identifiable() {
        let j = vec![vec![0.5, 0.0], vec![0.0, 40.0]];
        let id = analyse(&j, &names(2));
        assert!(id.not_identifiable[0].as_ref().unwrap().contains("spans more than its bounds"), "{id:?}");
        assert!((id.sd_u[1].unwrap() - 1.0 / 40.0).abs() < 1e-15);
    }
}
