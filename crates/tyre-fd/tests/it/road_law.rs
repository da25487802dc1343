//! The road's laws as the rolling model reads them: the computed table (the default) against
//! the fits of eq. 13 and eq. 15 (the first reading).

use contact_mech::{DEFAULT_OPERATING_PRESSURE, TyreParams, curves_for_strips};
use envelope::EnvelopeParams;
use profile_core::Parallelism;
use profile_core::strip::{StripVariant, strips_across};
use profile_core::synth::default_surface;
use tyre_fd::road_law::{FittedRoadLaw, RoadLaw, TableRoadLaw};

fn default_curve() -> contact_mech::ContactCurve {
    let strips = strips_across(
        &default_surface(),
        0.14,
        0.01,
        StripVariant::Triple,
        Parallelism::Rayon,
    )
    .unwrap();
    curves_for_strips(
        &strips,
        &EnvelopeParams::default(),
        &TyreParams::default(),
        Parallelism::Rayon,
    )
    .unwrap()
    .mean
}

/// The table's tangent stiffness is K_n at every level of the monotone curve, and the slope
/// of the curve's own p(w) (a central difference, independent of K_n) agrees with it at the
/// operating displacement within the spread of a log-log interpolation between levels
/// (measured: 7.81e8 against 8.23e8 N/m^3 at 0.78 mm).
#[test]
fn tangent_stiffness_is_the_slope_of_the_curve() {
    let c = default_curve();
    let (mut lp, mut lw) = (0.0, 0.0);
    let mut checked = 0;
    for l in &c.levels {
        if l.pressure > lp && l.displacement > lw {
            lp = l.pressure;
            lw = l.displacement;
            if l.k_total > 0.0 {
                let k = c.tangent_stiffness(l.displacement).unwrap();
                assert!((k / l.k_total - 1.0).abs() < 1e-12, "level {}", l.n);
                checked += 1;
            }
        }
    }
    assert!(checked >= 6, "{checked} levels");
    let w = c
        .displacement_at_pressure(DEFAULT_OPERATING_PRESSURE)
        .unwrap();
    let h = 0.02 * w;
    let slope = (c.pressure_at_displacement(w + h).unwrap()
        - c.pressure_at_displacement(w - h).unwrap())
        / (2.0 * h);
    let k = c.tangent_stiffness(w).unwrap();
    eprintln!("w_op {w:.4e}: dp/dw {slope:.3e}, tangent K {k:.3e}");
    assert!((k / slope - 1.0).abs() < 0.25, "K {k:e} vs slope {slope:e}");
    assert!(c.tangent_stiffness(c.max_displacement() * 1.01).is_err());
}

/// The better default: K_d from the table keeps the curve's slope, so K_d0 / K_s0 at the
/// operating point is a few (the paper: K_s0 about a quarter of K_d0), while eq. 13's fit
/// with its fixed exponents gives K_d0 close to K_s0 on this surface (measured: table 3.05,
/// fit 1.02 times K_s0 = 2.56e8 N/m^3; the paper: 1.5e9 / 4.25e8 = 3.5). The static envelopes of
/// both laws agree (eq. 15 fits the curve closely).
#[test]
fn table_law_keeps_the_dynamic_stiffness_of_the_curve() {
    let c = default_curve();
    let table = TableRoadLaw::from_curve(&c).unwrap();
    let fit = FittedRoadLaw::from_curve(&c).unwrap();
    let p = DEFAULT_OPERATING_PRESSURE;
    let k_s0 = c.secant_stiffness(p).unwrap();
    let w_table = table.static_envelope(p);
    let w_fit = fit.static_envelope(p);
    assert!((w_table - c.displacement_at_pressure(p).unwrap()).abs() < 1e-15);
    assert!((w_fit / w_table - 1.0).abs() < 0.15, "{w_fit} vs {w_table}");
    let kd_table = table.dynamic_stiffness(w_table);
    let kd_fit = fit.dynamic_stiffness(w_fit);
    let (r_table, r_fit) = (kd_table / k_s0, kd_fit / k_s0);
    eprintln!(
        "K_s0 {k_s0:.3e}; K_d0 table {kd_table:.3e} ({r_table:.2} K_s0), fit {kd_fit:.3e} ({r_fit:.2} K_s0)"
    );
    assert!(
        (2.5..5.0).contains(&r_table),
        "table K_d0 / K_s0 = {r_table}"
    );
    assert!(r_table > 1.5 * r_fit, "table {r_table} vs fit {r_fit}");
    // saturation: beyond the last level, the last displacement and stiffness
    let last = c.max_pressure();
    assert_eq!(table.static_envelope(10.0 * last), c.max_displacement());
    assert!(table.dynamic_stiffness(1.0) > 0.0);
    assert_eq!(table.static_envelope(0.0), 0.0);
}
