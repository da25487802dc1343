//! The consistent road law: the pressure law the force pass of eq. 22 implies on its own
//! tracks, and the whole-pass mean contact force it gives (the wheel load), against the
//! paper's construction (the envelope law of eq. 14, a few times the load).

use contact_mech::{ContactCurve, DEFAULT_OPERATING_PRESSURE, TyreParams, curves_for_strips};
use envelope::EnvelopeParams;
use profile_core::strip::{StripVariant, strips_across};
use profile_core::synth::{default_surface, default_surface_with_seed};
use profile_core::{Parallelism, Profile};
use tyre_fd::forces::{full_pass_mean_force, penetration_pressure};
use tyre_fd::road_law::{ConsistentRoadLaw, RoadLaw, RoadLawKind};
use tyre_fd::rolling::{
    Prepared, RollingParams, RollingResult, StaticStiffness, prepare, run_on_tracks,
};
use tyre_fd::static_patch::StaticParams;
use tyre_fd::tracks::{TrackSource, Tracks, build_tracks};

fn no_progress(_: u64) {}

/// Tracks written by hand: the profiles as `w_NL`, one track each, unshifted.
fn hand_tracks(w_nl: Vec<Vec<f64>>, dx: f64) -> Tracks {
    let n = w_nl.len();
    Tracks {
        dx,
        profile_of: (0..n).collect(),
        shifts: vec![0; n],
        w_l: vec![0.0; w_nl[0].len()],
        levels: vec![0; n],
        w_nl,
    }
}

/// Heights `z_k = -k h` (k = 0..R-1): pressed to depth w the track carries
/// g(w) = (1/R) sum_{k h < w} (w - k h), a closed form; two such tracks of different h.
/// The law is (E* Q / b) mean_q g_q(w), its tangent (E* Q / b) times the mean fraction in
/// contact, and the static envelope its exact inverse.
#[test]
fn law_of_staircase_tracks_is_the_closed_form() {
    let r = 1000;
    let hs = [1e-6, 2.5e-6];
    let tracks = hand_tracks(
        hs.iter()
            .map(|&h| (0..r).map(|k| -(k as f64) * h).collect())
            .collect(),
        1e-4,
    );
    let (e_star, width) = (2.9e6, 0.02);
    let law = ConsistentRoadLaw::from_tracks(&tracks, e_star, width).unwrap();
    assert!((law.strip_width() - 0.01).abs() < 1e-15);
    assert_eq!(law.first_contact(), 0.0);
    let g = |h: f64, w: f64| -> f64 {
        (0..r).map(|k| (w - k as f64 * h).max(0.0)).sum::<f64>() / r as f64
    };
    let frac = |h: f64, w: f64| -> f64 {
        (0..r).filter(|&k| (k as f64 * h) < w).count() as f64 / r as f64
    };
    let scale = e_star / 0.01;
    for i in 1..=60 {
        let w = 5e-5 * i as f64 + 1.3e-7;
        let p = scale * 0.5 * (g(hs[0], w) + g(hs[1], w));
        assert!((law.pressure(w) / p - 1.0).abs() < 1e-12, "p at w = {w}");
        // the independent implementation of the force module (D = b / Q)
        let p22 = penetration_pressure(&tracks, w, e_star, 0.01);
        assert!((p22 / p - 1.0).abs() < 1e-12, "p22 at w = {w}");
        let k = scale * 0.5 * (frac(hs[0], w) + frac(hs[1], w));
        assert!(
            (law.dynamic_stiffness(w) / k - 1.0).abs() < 1e-12,
            "K at {w}"
        );
        let back = law.static_envelope(p);
        assert!((back - w).abs() < 1e-12 * w, "inverse at {w}: {back}");
    }
    // beyond the deepest sample every sample is in contact: p = scale (w + mean z)
    let w = 5e-3;
    let mean_z = -0.5 * (hs[0] + hs[1]) * (r - 1) as f64 / 2.0;
    assert!((law.pressure(w) / (scale * (w + mean_z)) - 1.0).abs() < 1e-12);
    assert!((law.static_envelope(scale * (w + mean_z)) / w - 1.0).abs() < 1e-12);
    assert!((law.dynamic_stiffness(w) / scale - 1.0).abs() < 1e-12);
    // secant at 2e5 Pa
    let ws = law.static_envelope(2e5);
    assert!((law.secant_stiffness(2e5).unwrap() - 2e5 / ws).abs() < 1e-6 * 2e5 / ws);
}

#[test]
fn law_refuses_bad_input() {
    let tracks = hand_tracks(vec![vec![0.0, -1e-4, f64::NAN]], 1e-4);
    assert!(matches!(
        ConsistentRoadLaw::from_tracks(&tracks, 1e6, 0.14),
        Err(tyre_fd::FdError::NonFinite { index: 2, .. })
    ));
    let tracks = hand_tracks(vec![vec![0.0, -1e-4]], 1e-4);
    assert!(matches!(
        ConsistentRoadLaw::from_tracks(&tracks, 1e6, -0.14),
        Err(tyre_fd::FdError::InvalidParameter { name: "width", .. })
    ));
}

fn strips_of(seed: u64) -> Vec<Profile> {
    let surface = if seed == profile_core::synth::DEFAULT_SEED {
        default_surface()
    } else {
        default_surface_with_seed(seed)
    };
    strips_across(
        &surface,
        0.14,
        0.01,
        StripVariant::Triple,
        Parallelism::Rayon,
    )
    .unwrap()
}

fn curve_of(strips: &[Profile]) -> ContactCurve {
    curves_for_strips(
        strips,
        &EnvelopeParams::default(),
        &TyreParams::default(),
        Parallelism::Rayon,
    )
    .unwrap()
    .mean
}

/// The chain of the rolling command on a set of strips: K_s0 first guess the curve's secant
/// at 2e5 Pa, the law of `kind`, one whole pass.
fn run(
    kind: RoadLawKind,
    strips: &[Profile],
    single: Option<u64>,
) -> (Prepared, RollingResult, f64) {
    let curve = curve_of(strips);
    let statics = StaticParams {
        static_contact_stiffness: curve.secant_stiffness(DEFAULT_OPERATING_PRESSURE).unwrap(),
        ..StaticParams::default()
    };
    let env = EnvelopeParams::default();
    let mut tracks_for = |l: f64| {
        let source = match single {
            None => TrackSource::Strips(strips),
            Some(seed) => TrackSource::Shifted {
                profile: &strips[strips.len() / 2],
                tracks: 14,
                seed,
            },
        };
        build_tracks(source, l, &env)
    };
    let prepared = prepare(
        kind,
        Some(&curve),
        &statics,
        StaticStiffness::LawSecant(DEFAULT_OPERATING_PRESSURE),
        &mut tracks_for,
    )
    .unwrap();
    let params = RollingParams {
        statics: prepared.params.clone(),
        ..RollingParams::default()
    };
    let r = run_on_tracks(
        &params,
        &prepared.law,
        prepared.statics.clone(),
        &prepared.tracks,
        &no_progress,
    )
    .unwrap();
    let whole = full_pass_mean_force(
        &prepared.tracks,
        &r.patch_static_envelope,
        TyreParams::default().e_star(),
    );
    (prepared, r, whole)
}

/// The consistent law on the default surface (14 adjacent triple strips), another seed of the
/// same particulate generator, and 14 shifted copies of one strip: over one whole pass the
/// mean total short-wave force is the wheel load within 2 % (measured: see the eprintln), the
/// static load is 2500 N to 1e-6, the time-stepped mean equals the whole-pass identity to
/// 1e-9, and the force still fluctuates (RMS and spectrum).
#[test]
fn consistent_law_carries_the_wheel_load_over_a_whole_pass() {
    for (name, seed, single) in [
        ("default surface", 1, None),
        ("particulate surface seed 7", 7, None),
        ("one strip, 14 shifted copies", 1, Some(3)),
    ] {
        let strips = strips_of(seed);
        let (p, r, whole) = run(RoadLawKind::Consistent, &strips, single);
        let load = r.statics.load;
        let ratio = r.forces.mean / load;
        eprintln!(
            "{name}: K_s0 {:.3e}, contact length {:.4} m, {} rounds (converged {}), mean {:.1} N = {ratio:.5} x load, whole-pass {:.5} x load, RMS {:.1} N, K_d0 {:.3e}",
            p.params.static_contact_stiffness,
            r.statics.contact_length,
            p.rounds,
            p.converged,
            r.forces.mean,
            whole / load,
            r.forces.rms,
            r.k_d0
        );
        assert!((load / 2500.0 - 1.0).abs() < 1e-6, "{name}: load {load}");
        assert_eq!(r.forces.total.len(), p.tracks.max_samples(), "{name}");
        // equilibrium asks for the load; 2 % would do, the quadrature of the patch gives far less
        assert!((ratio - 1.0).abs() < 1e-3, "{name}: mean / load {ratio}");
        assert!((whole / r.forces.mean - 1.0).abs() < 1e-9, "{name}");
        assert!(r.forces.rms > 0.01 * load, "{name}: RMS {}", r.forces.rms);
        assert!(
            r.forces
                .third_octave
                .iter()
                .any(|b| b.level_db.is_finite() && b.level_db > 0.0),
            "{name}: spectrum"
        );
        assert!(p.converged, "{name}: split level did not settle");
        // K_s0 is the law's own secant at 2e5 Pa, K_d the law's tangent
        let law = consistent(&p);
        let w0 = law.static_envelope(DEFAULT_OPERATING_PRESSURE);
        assert!(
            (p.params.static_contact_stiffness * w0 / DEFAULT_OPERATING_PRESSURE - 1.0).abs()
                < 1e-12
        );
        let i = r.statics.pressure.iter().position(|&v| v > 0.0).unwrap() + 3;
        assert_eq!(
            r.statics.k_dynamic[i],
            law.dynamic_stiffness(r.statics.static_envelope[i])
        );
    }
}

fn consistent(p: &Prepared) -> &ConsistentRoadLaw {
    match &p.law {
        tyre_fd::rolling::RollingLaw::Consistent(l) => l,
        other => panic!("not the consistent law: {other:?}"),
    }
}

/// The paper's construction (the envelope law of eq. 14, `table`) on the same surface: the
/// force pass then carries more than twice the load (measured 2.56 on the default surface's
/// strips; the run prints it), the whole-pass identity still holds.
#[test]
fn papers_law_carries_a_multiple_of_the_load() {
    let strips = strips_of(1);
    let (_, table, whole) = run(RoadLawKind::Table, &strips, None);
    let ratio = table.forces.mean / table.statics.load;
    eprintln!("table law: mean / load {ratio:.4}");
    assert!((whole / table.forces.mean - 1.0).abs() < 1e-9);
    assert!(ratio > 2.0 && ratio < 4.0, "table: {ratio}");
}

/// A given K_s0 is kept, and the mean force is still the load: the law does not depend on
/// the belt's road spring, only the patch does.
#[test]
fn given_static_stiffness_is_kept() {
    let strips = strips_of(1);
    let env = EnvelopeParams::default();
    let statics = StaticParams {
        static_contact_stiffness: 6e8,
        ..StaticParams::default()
    };
    let p = prepare(
        RoadLawKind::Consistent,
        None,
        &statics,
        StaticStiffness::Given,
        &mut |l| build_tracks(TrackSource::Strips(&strips), l, &env),
    )
    .unwrap();
    assert_eq!(p.params.static_contact_stiffness, 6e8);
    let whole = full_pass_mean_force(
        &p.tracks,
        &p.statics.sample_patch(p.tracks.dx).1,
        TyreParams::default().e_star(),
    );
    assert!(
        (whole / p.statics.load - 1.0).abs() < 0.02,
        "{}",
        whole / p.statics.load
    );
}
