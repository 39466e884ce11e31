//! What more than one of the crate's test binaries uses.

/// Composite Simpson's rule of `f` over `[a, b]` with `panels` (even)
/// panels: the second method the pressure integrals are checked against.
pub fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    assert!(panels.is_multiple_of(2), "Simpson's rule needs an even panel count");
    let step = (b - a) / panels as f64;
    let mut sum = f(a) + f(b);
    for i in 1..panels {
        sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + i as f64 * step);
    }
    sum * step / 3.0
}
