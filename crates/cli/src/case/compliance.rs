//! Readers for condensed-FE skirt compliance files (MODEL.md Section 8).
//!
//! Pure text-to-data functions (the caller opens the files and passes their
//! text and a display name used in every message). Output is SI: node
//! coordinates in m, the force-based compliance in m/N (radial displacement
//! per radial nodal force), row-major, ready for
//! `pfric_dynamics::compliance::ComplianceMatrix::from_fe`.
//!
//! # CSV compliance file (one file)
//!
//! ```text
//! # comment lines start with '#'; blank lines are skipped
//! [nodes]
//! z_mm,s_mm            <- optional header (columns found by name; extra columns ignored)
//! 0.0,-43.1            <- one FE node per line: z from the skirt top, s arc from the thrust line
//! ...
//! [matrix um/N]        <- unit m/N (default), mm/N or um/N
//! 1.2e-3,3.4e-4,...    <- n rows of n values (comma, semicolon or whitespace separated)
//! ...
//! ```
//!
//! Header names: `z_mm`/`s_mm` (millimetres) or `z_m`/`s_m` (metres); without
//! a header the first two columns are z_mm, s_mm. The same two blocks may also
//! come as two files: [`parse_node_table`] (the `[nodes]` line optional) and
//! [`parse_dense_matrix`].
//!
//! # MatrixMarket
//!
//! [`parse_matrix_market`]: `%%MatrixMarket matrix coordinate|array
//! real|integer general|symmetric`, `%` comment lines, a size line, then
//! 1-based `i j value` entries (coordinate; duplicates rejected, symmetric
//! files give one triangle) or column-major values (array; symmetric: the
//! lower triangle column by column). MatrixMarket carries no units or node
//! coordinates: give the unit, and the nodes from a node table.

use anyhow::{anyhow, bail, Result};

/// Unit of a compliance matrix file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComplianceUnit {
    /// m/N.
    MetrePerNewton,
    /// mm/N.
    MillimetrePerNewton,
    /// um/N.
    MicrometrePerNewton,
}

impl ComplianceUnit {
    /// Parses `m/N`, `mm/N`, `um/N` (also `µm/N`).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "m/N" => Some(Self::MetrePerNewton),
            "mm/N" => Some(Self::MillimetrePerNewton),
            "um/N" | "µm/N" => Some(Self::MicrometrePerNewton),
            _ => None,
        }
    }

    /// Factor to m/N.
    pub fn to_si(self) -> f64 {
        match self {
            Self::MetrePerNewton => 1.0,
            Self::MillimetrePerNewton => 1e-3,
            Self::MicrometrePerNewton => 1e-6,
        }
    }
}

/// FE nodes (m) in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct FeNodes {
    /// Axial coordinate from the skirt top, m.
    pub z_m: Vec<f64>,
    /// Arc coordinate from the thrust line, m.
    pub s_m: Vec<f64>,
}

/// A dense square matrix, row-major, in m/N.
#[derive(Clone, Debug, PartialEq)]
pub struct DenseMatrix {
    /// Rows (= columns).
    pub n: usize,
    /// Row-major entries, m/N.
    pub values: Vec<f64>,
}

/// An FE compliance: nodes and their force-based matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct FeCompliance {
    /// The nodes.
    pub nodes: FeNodes,
    /// The matrix (n = number of nodes), m/N.
    pub matrix: DenseMatrix,
}

fn is_skipped(line: &str, comment: char) -> bool {
    let t = line.trim();
    t.is_empty() || t.starts_with(comment)
}

fn fields(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c == ';' || c.is_whitespace()).filter(|f| !f.is_empty()).collect()
}

fn number(name: &str, line_no: usize, field: &str, what: &str) -> Result<f64> {
    let v: f64 = field.parse().map_err(|_| anyhow!("{name}:{line_no}: {what}: '{field}' is not a number"))?;
    if !v.is_finite() {
        bail!("{name}:{line_no}: {what}: '{field}' is not finite");
    }
    Ok(v)
}

/// Parses node lines (1-based line numbers `first_line` on) into nodes.
fn nodes_from_lines<'a>(name: &str, lines: impl Iterator<Item = (usize, &'a str)>) -> Result<FeNodes> {
    let mut cols: Option<(usize, usize, f64)> = None; // (z col, s col, factor to m)
    let mut nodes = FeNodes { z_m: Vec::new(), s_m: Vec::new() };
    for (no, line) in lines {
        let f = fields(line);
        if cols.is_none() && nodes.z_m.is_empty() && f.first().is_some_and(|x| x.parse::<f64>().is_err()) {
            let find = |names: &[&str]| f.iter().position(|c| names.iter().any(|n| c.eq_ignore_ascii_case(n)));
            cols = match (find(&["z_mm"]), find(&["s_mm"]), find(&["z_m"]), find(&["s_m"])) {
                (Some(z), Some(s), _, _) => Some((z, s, 1e-3)),
                (_, _, Some(z), Some(s)) => Some((z, s, 1.0)),
                _ => bail!(
                    "{name}:{no}: node table header needs columns z_mm and s_mm (or z_m and s_m), got '{}'",
                    line.trim()
                ),
            };
            continue;
        }
        let (zc, sc, factor) = *cols.get_or_insert((0, 1, 1e-3));
        let need = zc.max(sc) + 1;
        if f.len() < need {
            bail!("{name}:{no}: node line has {} columns, needs at least {need}", f.len());
        }
        nodes.z_m.push(factor * number(name, no, f[zc], "node z")?);
        nodes.s_m.push(factor * number(name, no, f[sc], "node s")?);
    }
    if nodes.z_m.is_empty() {
        bail!("{name}: no FE nodes");
    }
    Ok(nodes)
}

fn matrix_from_lines<'a>(
    name: &str,
    lines: impl Iterator<Item = (usize, &'a str)>,
    unit: ComplianceUnit,
    expected: Option<usize>,
) -> Result<DenseMatrix> {
    let mut values = Vec::new();
    let mut n: Option<usize> = expected;
    let mut rows = 0;
    let mut last_line = 0;
    for (no, line) in lines {
        last_line = no;
        let f = fields(line);
        let width = *n.get_or_insert(f.len());
        if f.len() != width {
            bail!("{name}:{no}: matrix row {} has {} values, expected {width}", rows + 1, f.len());
        }
        for x in f {
            values.push(unit.to_si() * number(name, no, x, "matrix entry")?);
        }
        rows += 1;
    }
    let Some(n) = n else { bail!("{name}: empty matrix block") };
    if rows != n {
        bail!("{name}:{last_line}: matrix has {rows} rows, expected {n} (square, one row per node)");
    }
    Ok(DenseMatrix { n, values })
}

/// A node table (CSV; optional `[nodes]` line, optional header).
pub fn parse_node_table(text: &str, name: &str) -> Result<FeNodes> {
    let lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !is_skipped(l, '#'))
        .filter(|(_, l)| !l.trim().eq_ignore_ascii_case("[nodes]"));
    nodes_from_lines(name, lines)
}

/// A dense matrix block (CSV; n rows of n values, optional `[matrix unit]`
/// line whose unit overrides `unit`).
pub fn parse_dense_matrix(text: &str, name: &str, unit: ComplianceUnit) -> Result<DenseMatrix> {
    let mut unit = unit;
    let mut body = Vec::new();
    for (i, l) in text.lines().enumerate() {
        if is_skipped(l, '#') {
            continue;
        }
        if let Some(u) = section(l, i + 1, name)? {
            match u {
                Section::Matrix(u) => unit = u,
                Section::Nodes => bail!("{name}:{}: a [nodes] section in a matrix file", i + 1),
            }
            continue;
        }
        body.push((i + 1, l));
    }
    matrix_from_lines(name, body.into_iter(), unit, None)
}

/// The 1-based line of a `[matrix <unit>]` line that names a unit, if any.
pub fn matrix_unit_line(text: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let t = l.trim();
            t.strip_prefix('[').and_then(|r| r.strip_suffix(']')).is_some_and(|inner| {
                let mut parts = inner.split_whitespace();
                parts.next().is_some_and(|w| w.eq_ignore_ascii_case("matrix")) && parts.next().is_some()
            })
        })
        .map(|i| i + 1)
}

enum Section {
    Nodes,
    Matrix(ComplianceUnit),
}

fn section(line: &str, no: usize, name: &str) -> Result<Option<Section>> {
    let t = line.trim();
    let Some(inner) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) else { return Ok(None) };
    let mut parts = inner.split_whitespace();
    match parts.next().map(str::to_ascii_lowercase).as_deref() {
        Some("nodes") => Ok(Some(Section::Nodes)),
        Some("matrix") => {
            let unit = match parts.next() {
                None => ComplianceUnit::MetrePerNewton,
                Some(u) => ComplianceUnit::parse(u)
                    .ok_or_else(|| anyhow!("{name}:{no}: unknown matrix unit '{u}' (use m/N, mm/N or um/N)"))?,
            };
            Ok(Some(Section::Matrix(unit)))
        }
        _ => bail!("{name}:{no}: unknown section '{t}' (expected [nodes] or [matrix <unit>])"),
    }
}

/// The one-file CSV format (module doc): `[nodes]` then `[matrix unit]`.
pub fn parse_compliance_csv(text: &str, name: &str) -> Result<FeCompliance> {
    let mut node_lines = Vec::new();
    let mut matrix_lines = Vec::new();
    let mut unit = ComplianceUnit::MetrePerNewton;
    let mut current: Option<bool> = None; // Some(true) nodes, Some(false) matrix
    let (mut seen_nodes, mut seen_matrix) = (false, false);
    for (i, l) in text.lines().enumerate() {
        let no = i + 1;
        if is_skipped(l, '#') {
            continue;
        }
        match section(l, no, name)? {
            Some(Section::Nodes) => {
                if seen_nodes {
                    bail!("{name}:{no}: a second [nodes] section");
                }
                seen_nodes = true;
                current = Some(true);
            }
            Some(Section::Matrix(u)) => {
                if seen_matrix {
                    bail!("{name}:{no}: a second [matrix] section");
                }
                seen_matrix = true;
                unit = u;
                current = Some(false);
            }
            None => match current {
                Some(true) => node_lines.push((no, l)),
                Some(false) => matrix_lines.push((no, l)),
                None => bail!("{name}:{no}: data before the [nodes] section"),
            },
        }
    }
    if !seen_nodes {
        bail!("{name}: no [nodes] section");
    }
    if !seen_matrix {
        bail!("{name}: no [matrix] section");
    }
    let nodes = nodes_from_lines(name, node_lines.into_iter())?;
    let matrix = matrix_from_lines(name, matrix_lines.into_iter(), unit, Some(nodes.z_m.len()))?;
    Ok(FeCompliance { nodes, matrix })
}

/// A MatrixMarket file (module doc), values times `unit` to m/N.
pub fn parse_matrix_market(text: &str, name: &str, unit: ComplianceUnit) -> Result<DenseMatrix> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (no, header) = lines.next().ok_or_else(|| anyhow!("{name}: empty file"))?;
    let h: Vec<String> = header.split_whitespace().map(str::to_ascii_lowercase).collect();
    if h.first().map(String::as_str) != Some("%%matrixmarket") {
        bail!("{name}:{no}: not a MatrixMarket file (first line must start with %%MatrixMarket)");
    }
    if h.len() != 5 || h[1] != "matrix" {
        bail!("{name}:{no}: expected '%%MatrixMarket matrix <format> <field> <symmetry>', got '{}'", header.trim());
    }
    let coordinate = match h[2].as_str() {
        "coordinate" => true,
        "array" => false,
        f => bail!("{name}:{no}: unsupported format '{f}' (coordinate or array)"),
    };
    match h[3].as_str() {
        "real" | "integer" | "double" => {}
        f => bail!("{name}:{no}: unsupported field '{f}' (real or integer)"),
    }
    let symmetric = match h[4].as_str() {
        "general" => false,
        "symmetric" => true,
        s => bail!("{name}:{no}: unsupported symmetry '{s}' (general or symmetric)"),
    };
    let mut body = lines.filter(|(_, l)| !is_skipped(l, '%'));
    let (sno, size) = body.next().ok_or_else(|| anyhow!("{name}:{no}: no size line after the header line"))?;
    let sf = fields(size);
    let int = |s: &str, what: &str| -> Result<usize> {
        s.parse::<usize>().map_err(|_| anyhow!("{name}:{sno}: {what} '{s}' is not a non-negative integer"))
    };
    if sf.len() != if coordinate { 3 } else { 2 } {
        bail!("{name}:{sno}: size line must be '{}'", if coordinate { "rows cols entries" } else { "rows cols" });
    }
    let (rows, cols) = (int(sf[0], "rows")?, int(sf[1], "cols")?);
    if rows != cols || rows == 0 {
        bail!("{name}:{sno}: a compliance matrix must be square and non-empty, got {rows} x {cols}");
    }
    let n = rows;
    let f = unit.to_si();
    let mut values = vec![0.0; n * n];
    if coordinate {
        let nnz = int(sf[2], "entries")?;
        let mut set = vec![false; n * n];
        let mut count = 0;
        for (no, l) in body {
            let e = fields(l);
            if e.len() != 3 {
                bail!("{name}:{no}: coordinate entry must be 'i j value', got '{}'", l.trim());
            }
            let idx = |s: &str, what: &str| -> Result<usize> {
                let k: usize = s.parse().map_err(|_| anyhow!("{name}:{no}: {what} index '{s}' is not an integer"))?;
                if k == 0 || k > n {
                    bail!("{name}:{no}: {what} index {k} outside 1..={n} (MatrixMarket is 1-based)");
                }
                Ok(k - 1)
            };
            let (i, j) = (idx(e[0], "row")?, idx(e[1], "column")?);
            let v = f * number(name, no, e[2], "matrix entry")?;
            let mut put = |i: usize, j: usize| -> Result<()> {
                if set[i * n + j] {
                    bail!("{name}:{no}: entry ({}, {}) given twice", i + 1, j + 1);
                }
                set[i * n + j] = true;
                values[i * n + j] = v;
                Ok(())
            };
            put(i, j)?;
            if symmetric && i != j {
                put(j, i)?;
            }
            count += 1;
        }
        if count != nnz {
            bail!("{name}: {count} entries, the size line announced {nnz}");
        }
    } else {
        let mut vals = Vec::new();
        for (no, l) in body {
            for x in fields(l) {
                vals.push((no, x));
            }
        }
        let expected = if symmetric { n * (n + 1) / 2 } else { n * n };
        if vals.len() != expected {
            bail!("{name}: {} values, expected {expected} for a {n} x {n} {} array", vals.len(), h[4]);
        }
        let mut it = vals.into_iter();
        for j in 0..n {
            let i0 = if symmetric { j } else { 0 };
            for i in i0..n {
                let (no, x) = it.next().expect("counted above");
                let v = f * number(name, no, x, "matrix entry")?;
                values[i * n + j] = v;
                if symmetric {
                    values[j * n + i] = v;
                }
            }
        }
    }
    Ok(DenseMatrix { n, values })
}

/// Largest asymmetry a compliance matrix may have, as a fraction of its
/// largest diagonal entry: `|G_ij - G_ji| <= SYMMETRY_TOLERANCE max_k G_kk`.
/// A condensed FE compliance is symmetric (Maxwell-Betti reciprocity); an FE
/// export rounds each entry to its printed digits (six significant digits
/// round by at most 5e-7 of the entry), so 1e-5 of the largest entry passes
/// any faithful export and stops a transposed block or a wrong row.
pub const SYMMETRY_TOLERANCE: f64 = 1e-5;

/// Checks that a compliance matrix is one: symmetric to
/// [`SYMMETRY_TOLERANCE`], no negative diagonal entry (a node moves the way
/// its own force pushes it), and positive definite over its free nodes
/// (every load does positive work; an indefinite matrix makes the coupled
/// film-skirt system gain energy). A node held by a support (a clamped edge)
/// has a zero diagonal entry and must then have a zero row and column; it
/// is left out of the definiteness check. Names `name` and the first
/// offending entry, 1-based.
pub fn check_compliance(m: &DenseMatrix, name: &str) -> Result<()> {
    let n = m.n;
    let g = |i: usize, j: usize| m.values[i * n + j];
    if let Some(i) = (0..n).find(|&i| !(g(i, i) >= 0.0)) {
        bail!(
            "{name}: entry ({0}, {0}) = {1:e} m/N: a diagonal entry must not be negative (node {0} moves the way \
             its own force pushes it)",
            i + 1,
            g(i, i)
        );
    }
    let largest = (0..n).map(|i| g(i, i)).fold(0.0, f64::max);
    if !(largest > 0.0) {
        bail!("{name}: entry (1, 1) and every other diagonal entry are 0: the matrix holds every node fixed");
    }
    let tol = SYMMETRY_TOLERANCE * largest;
    for i in 0..n {
        for j in 0..i {
            if (g(i, j) - g(j, i)).abs() > tol {
                bail!(
                    "{name}: entry ({}, {}) = {:e} m/N differs from entry ({}, {}) = {:e} m/N by more than {:e} of \
                     the largest diagonal entry ({largest:e} m/N); a compliance is symmetric (reciprocity)",
                    i + 1,
                    j + 1,
                    g(i, j),
                    j + 1,
                    i + 1,
                    g(j, i),
                    SYMMETRY_TOLERANCE
                );
            }
        }
    }
    // Fixed nodes: a zero diagonal, and so (for a semi-definite matrix) a
    // zero row and column.
    let free: Vec<usize> = (0..n).filter(|&i| g(i, i) > 0.0).collect();
    for i in (0..n).filter(|&i| g(i, i) == 0.0) {
        if let Some(j) = (0..n).find(|&j| g(i, j).abs() > tol || g(j, i).abs() > tol) {
            bail!(
                "{name}: entry ({}, {}) = {:e} m/N, though node {} has a zero diagonal entry (held fixed): its row \
                 and column must be zero, or the matrix is not positive definite",
                i + 1,
                j + 1,
                g(i, j),
                i + 1
            );
        }
    }
    let k = free.len();
    let sym = faer::Mat::<f64>::from_fn(k, k, |a, b| {
        let (i, j) = (free[a], free[b]);
        0.5 * (g(i, j) + g(j, i))
    });
    if let Err(faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index }) = sym.llt(faer::Side::Lower) {
        let row = free[index] + 1;
        bail!(
            "{name}: not positive definite: the Cholesky factorisation fails at row {row} (with the rows before it, \
             node {row} has a load that does no positive work); check the export's rows and units"
        );
    }
    Ok(())
}

/// Pairs a node table with a matrix, checking their sizes.
pub fn combine(nodes: FeNodes, matrix: DenseMatrix, nodes_name: &str, matrix_name: &str) -> Result<FeCompliance> {
    if nodes.z_m.len() != matrix.n {
        bail!("{matrix_name}: {0} x {0} matrix for the {1} nodes of {nodes_name}", matrix.n, nodes.z_m.len());
    }
    Ok(FeCompliance { nodes, matrix })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_one_file() {
        let text =
            "# FE skirt\n[nodes]\nid,z_mm,s_mm\n1,0,-10\n2,10,-10\n3,0,10\n\n[matrix um/N]\n1,0.5,0\n0.5,2,0\n0,0,1\n";
        let c = parse_compliance_csv(text, "a.csv").unwrap();
        assert_eq!(c.nodes.z_m, vec![0.0, 0.01, 0.0]);
        assert_eq!(c.nodes.s_m, vec![-0.01, -0.01, 0.01]);
        assert_eq!(c.matrix.n, 3);
        assert!((c.matrix.values[1] - 0.5e-6).abs() < 1e-20);
        let bad = "[nodes]\n0,0\n1,1\n[matrix]\n1,2\n3\n";
        let e = parse_compliance_csv(bad, "b.csv").unwrap_err().to_string();
        assert!(e.contains("b.csv:6") && e.contains("expected 2"), "{e}");
        let e = parse_compliance_csv("[nodes]\n0,x\n[matrix]\n1\n", "c.csv").unwrap_err().to_string();
        assert!(e.contains("c.csv:2") && e.contains("'x'"), "{e}");
    }

    /// A supported node's zero row and column are accepted (the built-in
    /// model clamps the skirt top so); asymmetry beyond the tolerance, a
    /// negative diagonal and indefiniteness are refused at their entry.
    #[test]
    fn compliance_checks() {
        let m = |n: usize, values: Vec<f64>| DenseMatrix { n, values };
        check_compliance(&m(3, vec![0.0, 0.0, 0.0, 0.0, 2.0, 1.0, 0.0, 1.0, 2.0]), "ok.csv").unwrap();
        // 1e-6 of the diagonal apart: within 1e-5.
        check_compliance(&m(2, vec![2.0, 1.0, 1.0 + 2e-6, 2.0]), "ok.csv").unwrap();
        let e = check_compliance(&m(2, vec![2.0, 1.0, 1.001, 2.0]), "a.csv").unwrap_err().to_string();
        assert!(e.contains("a.csv") && e.contains("entry (2, 1)"), "{e}");
        let e = check_compliance(&m(2, vec![1.0, 0.0, 0.0, -1.0]), "d.csv").unwrap_err().to_string();
        assert!(e.contains("entry (2, 2)") && e.contains("negative"), "{e}");
        let e = check_compliance(&m(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 2.0, 1.0]), "i.csv").unwrap_err();
        assert!(e.to_string().contains("fails at row 3"), "{e}");
    }

    #[test]
    fn two_files() {
        let nodes = parse_node_table("z_m,s_m\n0,0\n0.1,0\n", "n.csv").unwrap();
        let m = parse_dense_matrix("[matrix mm/N]\n1 2\n2 1\n", "m.csv", ComplianceUnit::MetrePerNewton).unwrap();
        let c = combine(nodes, m, "n.csv", "m.csv").unwrap();
        assert_eq!(c.nodes.z_m, vec![0.0, 0.1]);
        assert_eq!(c.matrix.values, vec![1e-3, 2e-3, 2e-3, 1e-3]);
    }

    #[test]
    fn matrix_market() {
        let coord = "%%MatrixMarket matrix coordinate real symmetric\n% c\n3 3 4\n1 1 2.0\n2 1 -1\n2 2 2\n3 3 1e0\n";
        let m = parse_matrix_market(coord, "k.mtx", ComplianceUnit::MetrePerNewton).unwrap();
        assert_eq!(m.values, vec![2.0, -1.0, 0.0, -1.0, 2.0, 0.0, 0.0, 0.0, 1.0]);
        let arr = "%%MatrixMarket matrix array real general\n2 2\n1\n3\n2\n4\n";
        let m = parse_matrix_market(arr, "a.mtx", ComplianceUnit::MicrometrePerNewton).unwrap();
        assert_eq!(m.values, vec![1e-6, 2e-6, 3e-6, 4e-6]);
        let sym = "%%MatrixMarket matrix array real symmetric\n2 2\n1\n3\n4\n";
        let m = parse_matrix_market(sym, "s.mtx", ComplianceUnit::MetrePerNewton).unwrap();
        assert_eq!(m.values, vec![1.0, 3.0, 3.0, 4.0]);
        let e = parse_matrix_market(
            "%%MatrixMarket matrix coordinate real general\n2 2 1\n3 1 1\n",
            "x.mtx",
            ComplianceUnit::MetrePerNewton,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("x.mtx:3") && e.contains("1-based"), "{e}");
        let e = parse_matrix_market(
            "%%MatrixMarket matrix coordinate complex general\n",
            "y.mtx",
            ComplianceUnit::MetrePerNewton,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("y.mtx:1") && e.contains("complex"), "{e}");
    }
}
