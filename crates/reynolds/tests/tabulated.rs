//! The tabulated film model against the model it tabulates.

use pfric_reynolds::film_model::Tabulated;
use pfric_reynolds::film_model::LOCAL_FILM_FIELDS;
use pfric_reynolds::flow_factors::PatirCheng;
use pfric_reynolds::waviness::{WaveProfile, WavyFilmModel};
use pfric_reynolds::{FilmModel, LocalFilm};

fn coefficients(f: LocalFilm) -> [f64; LOCAL_FILM_FIELDS] {
    f.to_array()
}

/// Largest relative difference between `table` and `model` over gaps from
/// `lo` to `hi`, sampled between the table's nodes; a coefficient is
/// compared relative to its value, or to a millionth of its largest value
/// where it vanishes (in contact); the stationary surface's shear
/// coefficient, which changes sign steeply at the crests' first contact, on
/// the scale of the moving surface's.
fn worst_error(model: &dyn FilmModel, table: &Tabulated, lo: f64, hi: f64) -> f64 {
    let mut gaps = Vec::new();
    let (mut k, mut h) = (0u64, lo);
    while h < hi {
        k += 1;
        gaps.push(h + 1e-9 * ((k * 2654435761) % 997) as f64 / 997.0);
        h += 0.0137e-6 + 0.003 * h.abs();
    }
    let mut largest = [0.0f64; LOCAL_FILM_FIELDS];
    for &h in &gaps {
        for (m, v) in largest.iter_mut().zip(coefficients(model.local(h))) {
            *m = m.max(v.abs());
        }
    }
    let mut worst: f64 = 0.0;
    for &h in &gaps {
        let (a, b) = (coefficients(model.local(h)), coefficients(table.local(h)));
        for i in 0..LOCAL_FILM_FIELDS {
            // shear_stationary and the flank terms change sign steeply at the
            // crests' first contact, and the dissipation's cross term passes
            // through zero; they are compared on the scale of shear_moving
            // (1/m) or of the mean gap (m) there.
            let scale = match i {
                6 | 8 => a[i].abs().max(a[5].abs()),
                9 | 11 => a[i].abs().max(a[3].abs()),
                _ => a[i].abs(),
            };
            worst = worst.max((a[i] - b[i]).abs() / scale.max(1e-6 * largest[i]));
        }
    }
    worst
}

/// The rough wavy skirt model (10 um sawtooth, 0.2 um roughness riding on
/// it) from crest contact to 200 um: within 0.2 % on 8192 points centred
/// where the crests touch. Interpolation is second order where the
/// coefficients are smooth and first order at the kinks of the Patir-Cheng
/// clamps and the crest cut-off, which set the bound.
#[test]
fn rough_wavy_model_is_tabulated_closely() {
    let amplitude = 10e-6;
    let model =
        WavyFilmModel::rough(WaveProfile::Sawtooth, amplitude, PatirCheng::new(0.2e-6, 1.0, 0.5).unwrap()).unwrap();
    let table = Tabulated::new(&model, amplitude, 0.02e-6, 5e-3, 8192);
    let e = worst_error(&model, &table, 0.0, 200e-6);
    assert!(e < 2e-3, "worst relative error {e:e}");
}

/// Plain Patir-Cheng roughness, centred at zero gap: within 0.1 %.
#[test]
fn patir_cheng_is_tabulated_closely() {
    let model = PatirCheng::new(0.3e-6, 1.0 / 3.0, 0.5).unwrap();
    let table = Tabulated::new(&model, 0.0, 0.02e-6, 5e-3, 8192);
    let e = worst_error(&model, &table, -1e-6, 200e-6);
    assert!(e < 1e-3, "worst relative error {e:e}");
}
