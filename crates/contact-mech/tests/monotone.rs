//! Property tests: load against displacement, and the roughness scaling law.

use contact_mech::{ContactCurve, TyreParams, contact_curve};
use envelope::{EnvelopeParams, decompose};
use profile_core::Profile;
use proptest::prelude::*;

fn curve(z: &[f64]) -> ContactCurve {
    let p = Profile::new(1e-4, z.to_vec()).unwrap();
    let d = decompose(&p, &EnvelopeParams::default()).unwrap();
    contact_curve(&d.levels, &TyreParams::default()).unwrap()
}

/// A rough profile: a bounded random walk from the drawn increments (mm scale).
fn walk(steps: &[f64]) -> Vec<f64> {
    let mut v = 0.0;
    steps
        .iter()
        .map(|s| {
            v = 0.8 * v + s;
            v
        })
        .collect()
}

/// Does the secant stiffness p/w never decrease along the curve's points?
fn secant_non_decreasing(c: &ContactCurve) -> bool {
    let pts = c.monotone_points();
    pts.windows(2)
        .skip(1)
        .all(|w| w[1].pressure / w[1].displacement >= w[0].pressure / w[0].displacement)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// More load never gives less displacement, and the inverse returns the pressure.
    #[test]
    fn more_load_never_less_displacement(
        steps in prop::collection::vec(-1e-3f64..1e-3, 200..1500),
        fractions in prop::collection::vec(0.0f64..=1.0, 2..20),
    ) {
        let c = curve(&walk(&steps));
        let pmax = c.max_pressure();
        prop_assume!(pmax > 0.0);
        let mut ps: Vec<f64> = fractions.iter().map(|f| f * pmax).collect();
        ps.sort_by(f64::total_cmp);
        let mut prev = 0.0;
        for &p in &ps {
            let w = c.displacement_at_pressure(p).unwrap();
            prop_assert!(w >= prev, "w({p}) = {w} < {prev}");
            prev = w;
            if p > 0.0 {
                let back = c.pressure_at_displacement(w).unwrap();
                prop_assert!((back / p - 1.0).abs() < 1e-9, "{p} -> {w} -> {back}");
            }
        }
    }

    /// Scaling the heights by s = 2^k (exact in floating point) keeps every d_n, L_n, K_n
    /// and multiplies W_n, the displacement and the pressure by s, so that the rougher
    /// copy's curve is w_s(p) = s w(p / s) exactly. At equal pressure it is then never
    /// stiffer whenever the original's secant stiffness p/w does not fall with load (which
    /// the test checks before asserting), since K_s,rough(p) = K_s(p / s) <= K_s(p).
    #[test]
    fn rougher_copy_scaling_law(
        steps in prop::collection::vec(-1e-3f64..1e-3, 200..1500),
        k in 1i32..4,
        fractions in prop::collection::vec(0.0f64..=1.0, 2..12),
    ) {
        let s = 2f64.powi(k);
        let z = walk(&steps);
        let zs: Vec<f64> = z.iter().map(|v| v * s).collect();
        let (c, cs) = (curve(&z), curve(&zs));
        for (a, b) in c.levels.iter().zip(&cs.levels) {
            prop_assert_eq!(a.k_total, b.k_total);
            prop_assert_eq!(a.contact_diameter, b.contact_diameter);
            prop_assert!((b.pressure - s * a.pressure).abs() <= 1e-12 * b.pressure.abs().max(1e-300));
            prop_assert!((b.displacement - s * a.displacement).abs() <= 1e-12 * b.displacement.abs().max(1e-300));
        }
        let pmax = cs.max_pressure();
        prop_assume!(pmax > 0.0);
        let monotone = secant_non_decreasing(&c);
        for f in &fractions {
            let p = f * pmax;
            let ws = cs.displacement_at_pressure(p).unwrap();
            let w = c.displacement_at_pressure(p / s).unwrap();
            prop_assert!((ws - s * w).abs() <= 1e-9 * ws.max(1e-300), "{ws} vs {}", s * w);
            if monotone && p > 0.0 && p <= c.max_pressure() {
                let w_orig = c.displacement_at_pressure(p).unwrap();
                prop_assert!(ws >= w_orig * (1.0 - 1e-12), "rougher stiffer at {p}: {ws} < {w_orig}");
            }
        }
    }
}

/// The scaling statement is conditional: a profile whose secant stiffness falls with load
/// gives a rougher copy that is *stiffer* at some pressure. Constructed directly from levels:
/// a stiff first contact, then a softer range.
#[test]
fn rougher_copy_can_be_stiffer_when_secant_stiffness_falls() {
    use envelope::Level;
    let mk = |n: usize, step: f64, w: f64, d: f64, l: f64| Level {
        n,
        q: 1,
        search_length: 0.0,
        peaks: 0,
        mean_envelope: -w,
        step,
        displacement: w,
        contacts: 1,
        contact_diameter: d,
        mean_interval: l,
    };
    // level 1 dense contact (stiff), then sparse (soft), as after a negative-slope region
    let levels = |s: f64| {
        vec![
            mk(0, 0.0, 0.0, 4e-3, 5e-3),
            mk(1, 1e-4 * s, 1e-4 * s, 4e-3, 5e-3),
            mk(2, 1e-3 * s, 1.1e-3 * s, 1e-4, 5e-2),
        ]
    };
    let tyre = TyreParams::default();
    let c = contact_curve(&levels(1.0), &tyre).unwrap();
    let cs = contact_curve(&levels(2.0), &tyre).unwrap();
    assert!(!secant_non_decreasing(&c));
    let p = c.levels[1].pressure * 1.5;
    let (w, ws) = (
        c.displacement_at_pressure(p).unwrap(),
        cs.displacement_at_pressure(p).unwrap(),
    );
    assert!(
        ws < w,
        "expected the rougher copy to be stiffer here: {ws} vs {w}"
    );
}
