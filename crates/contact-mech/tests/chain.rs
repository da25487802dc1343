//! The chain decompose -> contact_curve -> fits on profiles with known answers.

use contact_mech::{
    ContactCurve, ContactError, Eq13Fit, Eq15Fit, LevelContact, Parallelism, TyreParams,
    contact_curve, curves_for_strips, k_bending, k_indentation, k_series, k_tension_shear,
};
use envelope::{EnvelopeParams, Level, LevelSpec, decompose};
use profile_core::Profile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A regular array of identical spherical caps: radius `r`, height `h` above a flat floor at
/// 0, spacing `period` samples, top sample at the centre of each period.
fn caps(dx: f64, period: usize, count: usize, r: f64, h: f64) -> Profile {
    let z = (0..period * count)
        .map(|i| {
            let x = ((i % period) as f64 - (period / 2) as f64) * dx;
            let c = (r * r - x * x).max(0.0).sqrt() - (r - h);
            c.max(0.0)
        })
        .collect();
    Profile::new(dx, z).unwrap()
}

#[test]
fn spherical_caps_match_closed_form_d_l_and_ki() {
    let (dx, period, count, r, h) = (1e-4, 64, 32, 5e-3, 1e-3);
    let l_closed = period as f64 * dx; // 6.4 mm
    let p = caps(dx, period, count, r, h);
    let params = EnvelopeParams {
        detrend: false,
        ..Default::default()
    };
    let dec = decompose(&p, &params).unwrap();
    let tyre = TyreParams::default();
    let curve = contact_curve(&dec.levels, &tyre).unwrap();
    let e_star = tyre.e_star();

    // At the last level the envelope is the profile, so the mean envelope is the mean height,
    // in closed form the circle-segment area over the spacing: the cut height is known.
    let area = contact_mech::circle_segment_area(r, h); // 4.0875e-6 m^2
    assert!((area - 4.0875e-6).abs() < 1e-9, "{area}");
    let cut = area / l_closed; // 0.6387 mm
    let last = dec.levels.last().unwrap();
    assert!(
        (last.mean_envelope - cut).abs() < 0.01 * cut,
        "{} vs {cut}",
        last.mean_envelope
    );
    let delta = h - cut;
    let d_closed = 2.0 * (2.0 * r * delta - delta * delta).sqrt(); // 3.732 mm
    assert!((d_closed - 3.732e-3).abs() < 1e-6, "{d_closed}");
    let lc = curve.levels.last().unwrap();
    assert_eq!(last.contacts, count);
    assert!((lc.mean_interval - l_closed).abs() < 1e-15);
    // sampling: the diameter is counted in whole samples and the cut height is a sampled mean
    assert!(
        (lc.contact_diameter - d_closed).abs() <= 2.0 * dx,
        "{}",
        lc.contact_diameter
    );
    let ki_lo = k_indentation(e_star, d_closed - 2.0 * dx, l_closed);
    let ki_hi = k_indentation(e_star, d_closed + 2.0 * dx, l_closed);
    let ki_closed = k_indentation(e_star, d_closed, l_closed); // 8.74e9 N/m^3
    assert!((ki_closed / 8.74e9 - 1.0).abs() < 0.005, "{ki_closed}");
    assert!(lc.k_indentation >= ki_lo && lc.k_indentation <= ki_hi);

    // Every level that cuts the caps: one contact per cap, L exact, d the sampled chord at
    // the chain's own cut height (2 floor(a/dx) + 1 samples, a the half-chord).
    let mut checked = 0;
    for (lv, c) in dec.levels.iter().zip(&curve.levels) {
        if lv.mean_envelope >= h || lv.mean_envelope <= 0.0 {
            assert_eq!(c.k_total, 0.0, "level {} has no contact", lv.n);
            continue;
        }
        let delta = h - lv.mean_envelope;
        let a = (2.0 * r * delta - delta * delta).sqrt();
        let samples = 2.0 * (a / dx).floor() + 1.0;
        assert_eq!(lv.contacts, count, "level {}", lv.n);
        assert!((c.mean_interval - l_closed).abs() < 1e-15);
        assert!(
            (c.contact_diameter - samples * dx).abs() < 1e-12,
            "level {}",
            lv.n
        );
        assert!((c.contact_diameter - 2.0 * a).abs() <= dx);
        let ki = k_indentation(e_star, samples * dx, l_closed);
        assert!((c.k_indentation / ki - 1.0).abs() < 1e-12);
        let k = k_series(&[
            ki,
            k_tension_shear(3e4, 1.5e5, l_closed),
            k_bending(90.0, l_closed),
        ]);
        assert!((c.k_total / k - 1.0).abs() < 1e-12);
        checked += 1;
    }
    assert!(checked >= 3, "only {checked} levels cut the caps");
}

/// Shares of eq. 12 sum to the displacement at every level, on a rough random profile.
#[test]
fn shares_sum_to_displacement() {
    let p = random_profile(11, 4096, 1e-4, 1e-3);
    let dec = decompose(&p, &EnvelopeParams::default()).unwrap();
    let curve = contact_curve(&dec.levels, &TyreParams::default()).unwrap();
    let mut with_contact = 0;
    for c in &curve.levels {
        let s = c.w_indentation + c.w_tension_shear + c.w_bending;
        assert!(
            (s - c.displacement).abs() <= 1e-12 * c.displacement.abs().max(1e-6),
            "level {}: {s} vs {}",
            c.n,
            c.displacement
        );
        if c.k_total > 0.0 {
            with_contact += 1;
            // bending is stiffer than tension-shear below the crossover interval
            // L* = sqrt(16 pi^2 B_x / (N_x + S_x)) = 0.28099 m (eq. 10b = 10c)
            let l_star = (16.0 * std::f64::consts::PI.powi(2) * 90.0 / 1.8e5f64).sqrt();
            assert!((l_star - 0.28099).abs() < 1e-5);
            assert_eq!(
                c.k_bending > c.k_tension_shear,
                c.mean_interval < l_star,
                "level {}",
                c.n
            );
            // indentation is the softest (section 4) once the contacts are dense
            if c.mean_interval < 0.01 {
                assert!(c.k_indentation < c.k_tension_shear, "level {}", c.n);
            }
        }
    }
    assert!(with_contact > 5);
    // indentation takes the largest share of the final displacement (section 4)
    let last = curve.levels.last().unwrap();
    assert!(last.w_indentation > last.w_tension_shear && last.w_tension_shear > last.w_bending);
}

fn level(n: usize, step: f64, displacement: f64, d: f64, l: f64) -> Level {
    Level {
        n,
        q: 1 << (10 - n),
        search_length: 0.0,
        peaks: 0,
        mean_envelope: -displacement,
        step,
        displacement,
        contacts: 1,
        contact_diameter: d,
        mean_interval: l,
    }
}

/// Eq. 14 with a constant stiffness: p = K w exactly.
#[test]
fn constant_stiffness_gives_p_equal_k_w() {
    let (d, l) = (1e-3, 5e-3);
    let steps = [0.0, 3e-5, 1e-5, 7e-5, 2e-5, 4e-5];
    let mut w = 0.0;
    let levels: Vec<Level> = steps
        .iter()
        .enumerate()
        .map(|(n, &s)| {
            w += s;
            level(n, s, w, d, l)
        })
        .collect();
    let tyre = TyreParams::default();
    let curve = contact_curve(&levels, &tyre).unwrap();
    let k = curve.levels[0].k_total;
    let e_star = tyre.e_star();
    let expected = k_series(&[
        e_star * d / (l * l * (1.0 - d / l)),
        2.0 * std::f64::consts::PI.powi(2) * 1.8e5 / (l * l),
        32.0 * std::f64::consts::PI.powi(4) * 90.0 / l.powi(4),
    ]);
    assert!((k / expected - 1.0).abs() < 1e-14);
    for c in &curve.levels {
        assert!((c.pressure - k * c.displacement).abs() <= 1e-12 * k * c.displacement);
        assert!((c.k_total - k).abs() <= 1e-14 * k);
    }
    // the secant stiffness is then K at any pressure
    let pmax = curve.levels.last().unwrap().pressure;
    for f in [0.05, 0.3, 0.77, 1.0] {
        let ks = curve.secant_stiffness(f * pmax).unwrap();
        assert!((ks / k - 1.0).abs() < 1e-12, "{f}: {ks} vs {k}");
    }
}

/// The same on a real profile: flat-topped blocks with vertical walls give the same `d` and
/// `L` at every height between floor and top, so once in contact `dp = K dw` exactly.
#[test]
fn block_profile_pressure_grows_as_k_w() {
    let (dx, period, width, count) = (1e-4, 50, 12, 40);
    let z: Vec<f64> = (0..period * count)
        .map(|i| if i % period < width { 1e-3 } else { 0.0 })
        .collect();
    let p = Profile::new(dx, z).unwrap();
    let params = EnvelopeParams {
        detrend: false,
        ..Default::default()
    };
    let dec = decompose(&p, &params).unwrap();
    let curve = contact_curve(&dec.levels, &TyreParams::default()).unwrap();
    let loaded: Vec<&LevelContact> = curve.levels.iter().filter(|c| c.k_total > 0.0).collect();
    assert!(loaded.len() >= 2, "{} loaded levels", loaded.len());
    let k = loaded[0].k_total;
    let expected = k_series(&[
        k_indentation(4e7, width as f64 * dx, period as f64 * dx),
        k_tension_shear(3e4, 1.5e5, period as f64 * dx),
        k_bending(90.0, period as f64 * dx),
    ]);
    assert!((k / expected - 1.0).abs() < 1e-12);
    let first = loaded[0];
    for c in &loaded {
        assert_eq!(c.k_total, k);
        let dp = c.pressure - first.pressure;
        let dw = c.displacement - first.displacement;
        assert!(
            (dp - k * dw).abs() <= 1e-9 * (k * dw).max(1.0),
            "level {}",
            c.n
        );
    }
}

fn curve_from(points: &[(f64, f64, f64)]) -> ContactCurve {
    // (displacement, pressure, k_total)
    ContactCurve {
        levels: points
            .iter()
            .enumerate()
            .map(|(n, &(w, p, k))| LevelContact {
                n,
                displacement: w,
                step: 0.0,
                contact_diameter: 0.0,
                mean_interval: 1.0,
                k_indentation: 0.0,
                k_tension_shear: 0.0,
                k_bending: 0.0,
                k_total: k,
                pressure: p,
                w_indentation: 0.0,
                w_tension_shear: 0.0,
                w_bending: 0.0,
            })
            .collect(),
    }
}

/// Uniform noise in `[-a, a]`, seeded.
fn noise(rng: &mut ChaCha8Rng, a: f64) -> f64 {
    rng.random_range(-a..=a)
}

#[test]
fn eq13_fit_recovers_its_constants() {
    let (c1, c2, w_sat) = (2e8, 3e9, 0.72e-3);
    let truth = Eq13Fit {
        c1,
        c2,
        w_sat,
        residual: 0.0,
    };
    let ws: Vec<f64> = (1..=20)
        .map(|i| w_sat * 0.03 * (0.95f64 / 0.03).powf((i - 1) as f64 / 19.0))
        .collect();
    // noise free: exact
    let exact: Vec<(f64, f64, f64)> = ws.iter().map(|&w| (w, 0.0, truth.eval(w))).collect();
    let f = Eq13Fit::fit(&curve_from(&exact), Some(w_sat)).unwrap();
    assert!(
        (f.c1 / c1 - 1.0).abs() < 1e-8 && (f.c2 / c2 - 1.0).abs() < 1e-8,
        "{f:?}"
    );
    assert!(f.residual < 1e-10);
    // 5 % uniform multiplicative noise (log): constants within 5 %, residual near the noise
    // RMS 0.05/sqrt(3)/ln(10) = 0.0125 in log10
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let noisy: Vec<(f64, f64, f64)> = ws
        .iter()
        .map(|&w| (w, 0.0, truth.eval(w) * noise(&mut rng, 0.05).exp()))
        .collect();
    let f = Eq13Fit::fit(&curve_from(&noisy), Some(w_sat)).unwrap();
    assert!(
        (f.c1 / c1 - 1.0).abs() < 0.05 && (f.c2 / c2 - 1.0).abs() < 0.05,
        "{f:?}"
    );
    assert!(f.residual > 0.005 && f.residual < 0.02, "{}", f.residual);
    // the singular point is left out: a level at w_sat does not break the fit
    let mut with_sat = noisy.clone();
    with_sat.push((w_sat, 0.0, 1e12));
    let g = Eq13Fit::fit(&curve_from(&with_sat), None).unwrap();
    assert_eq!(g.w_sat, w_sat);
    assert_eq!((g.c1, g.c2), (f.c1, f.c2));
    assert_eq!(truth.eval(w_sat), f64::INFINITY);
    assert!(matches!(
        Eq13Fit::fit(&curve_from(&exact[..1]), Some(w_sat)),
        Err(ContactError::FitTooFewPoints {
            equation: 13,
            points: 1,
            ..
        })
    ));
}

#[test]
fn eq15_fit_recovers_its_constants_and_inverts() {
    let (c1, c2, w_sat, p_sat) = (3.0, 1.03, 0.72e-3, 2e6);
    let truth = Eq15Fit {
        c1,
        c2,
        w_sat,
        p_sat,
        n: 8.0,
        residual: 0.0,
    };
    // the paper's full profile: about 0.42 mm at 2e5 Pa with these constants
    let w_op = truth.displacement(2e5);
    // [1 + (3 * 0.1^(4/7))^-8 + (1.03 * 0.1^(1/4))^-8]^(-1/8) * 0.72 mm = 0.41282 mm
    assert!((w_op - 0.412818e-3).abs() < 1e-9, "{w_op}");
    let ps: Vec<f64> = (0..24)
        .map(|i| p_sat * 1e-4 * 1e4f64.powf(i as f64 / 23.0) * 0.9)
        .collect();
    let exact: Vec<(f64, f64, f64)> = ps
        .iter()
        .map(|&p| (truth.displacement(p), p, 0.0))
        .collect();
    let f = Eq15Fit::fit(&curve_from(&exact), Some(w_sat), Some(p_sat)).unwrap();
    assert!(
        (f.c1 / c1 - 1.0).abs() < 1e-8 && (f.c2 / c2 - 1.0).abs() < 1e-8,
        "{f:?}"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let noisy: Vec<(f64, f64, f64)> = ps
        .iter()
        .map(|&p| (truth.displacement(p) * noise(&mut rng, 0.05).exp(), p, 0.0))
        .collect();
    let f = Eq15Fit::fit(&curve_from(&noisy), Some(w_sat), Some(p_sat)).unwrap();
    assert!(
        (f.c1 / c1 - 1.0).abs() < 0.05 && (f.c2 / c2 - 1.0).abs() < 0.05,
        "{f:?}"
    );
    assert!(f.residual > 0.005 && f.residual < 0.02, "{}", f.residual);
    // inversion round trip across the whole range
    for &p in &ps {
        let w = truth.displacement(p);
        let back = truth.pressure(w).unwrap();
        assert!((back / p - 1.0).abs() < 1e-10, "{p}: {back}");
    }
    assert!(matches!(
        truth.pressure(w_sat),
        Err(ContactError::BeyondSaturation { .. })
    ));
    assert!(truth.pressure(-1.0).is_err());
}

fn random_profile(seed: u64, n: usize, dx: f64, amp: f64) -> Profile {
    // smoothed random walk (a rough, road-like profile): 3-point mean of a bounded walk
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut z = Vec::with_capacity(n);
    let mut v: f64 = 0.0;
    for _ in 0..n {
        v = 0.9 * v + noise(&mut rng, amp);
        z.push(v);
    }
    let s: Vec<f64> = (0..n)
        .map(|i| {
            let a = z[i.saturating_sub(1)];
            let b = z[(i + 1).min(n - 1)];
            (a + z[i] + b) / 3.0
        })
        .collect();
    Profile::new(dx, s).unwrap()
}

#[test]
fn parallel_strips_equal_serial() {
    let profiles: Vec<Profile> = (0..6)
        .map(|s| random_profile(100 + s, 2048, 1e-4, 1e-3))
        .collect();
    let env = EnvelopeParams::default();
    let tyre = TyreParams::default();
    let par = curves_for_strips(&profiles, &env, &tyre, Parallelism::Rayon).unwrap();
    let ser = curves_for_strips(&profiles, &env, &tyre, Parallelism::Serial).unwrap();
    assert_eq!(par, ser);
    // the mean is the per-level mean
    let i = 7;
    let m: f64 = par
        .per_strip
        .iter()
        .map(|c| c.levels[i].pressure)
        .sum::<f64>()
        / 6.0;
    assert_eq!(par.mean.levels[i].pressure, m);
    // different level counts cannot be averaged
    let short = vec![profiles[0].clone(), random_profile(9, 300, 1e-4, 1e-3)];
    assert!(matches!(
        curves_for_strips(&short, &env, &tyre, Parallelism::Rayon),
        Err(ContactError::LevelMismatch { strip: 1, .. })
    ));
}

#[test]
fn beyond_the_curve_is_an_error_naming_the_limit() {
    let p = random_profile(3, 2048, 1e-4, 1e-3);
    let dec = decompose(&p, &EnvelopeParams::default()).unwrap();
    let curve = contact_curve(&dec.levels, &TyreParams::default()).unwrap();
    // the monotone curve ends at the level of largest pressure (the last level can step
    // back: at q = 1 the envelope becomes the profile, which rises above some chords)
    let pmax = curve.max_pressure();
    let top = curve
        .levels
        .iter()
        .max_by(|a, b| a.pressure.total_cmp(&b.pressure))
        .unwrap();
    assert_eq!(pmax, top.pressure);
    match curve.displacement_at_pressure(2.0 * pmax) {
        Err(ContactError::PressureBeyondCurve {
            pressure,
            max_pressure,
        }) => {
            assert_eq!(pressure, 2.0 * pmax);
            assert_eq!(max_pressure, pmax);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        curve.displacement_at_pressure(pmax).unwrap(),
        top.displacement
    );
    assert!(curve.displacement_at_pressure(f64::NAN).is_err());
    assert!(curve.displacement_at_pressure(-1.0).is_err());
    assert!(contact_curve(&[], &TyreParams::default()).is_err());
    let bad = TyreParams {
        poisson_ratio: 0.7,
        ..Default::default()
    };
    assert!(matches!(
        contact_curve(&dec.levels, &bad),
        Err(ContactError::OutOfRange {
            name: "poisson_ratio",
            ..
        })
    ));
    let _ = LevelSpec::Levels(3);
}
