//! Long- and short-wavelength contact forces (eq. 20, 22, 24b).

use contact_mech::{DEFAULT_OPERATING_PRESSURE, TyreParams, curves_for_strips};
use envelope::EnvelopeParams;
use profile_core::strip::{StripVariant, strips_across};
use profile_core::synth::default_surface;
use profile_core::{Parallelism, Profile};
use tyre_fd::forces::{
    full_pass_mean_force, long_wave_force, mean_rms, penetration_pressure, short_wave_forces,
    track_forces,
};
use tyre_fd::road_law::{FittedRoadLaw, LinearRoadLaw};
use tyre_fd::rolling::{RollingParams, run_rolling};
use tyre_fd::static_patch::StaticParams;
use tyre_fd::tracks::{TrackSource, Tracks, build_tracks};

fn no_progress(_: u64) {}

#[test]
fn one_flat_topped_stone_gives_e_star_times_its_area() {
    // Road: far below the rubber except one flat top, 10 samples at the tip height 0.
    let dx = 1e-4;
    let mut w_nl = vec![-1.0; 300];
    for v in &mut w_nl[100..110] {
        *v = 0.0;
    }
    let w_s = vec![0.5e-3; 41];
    let e_star = 4e7;
    let s = track_forces(&w_nl, 0, &w_s, e_star, dx, 200, &no_progress);
    for step in 0..200 {
        // Patch nodes i sit on road samples step + i; the stone is samples 100..110.
        let covered = (0..41).filter(|i| (100..110).contains(&(step + i))).count();
        let f = e_star * covered as f64 * 0.5e-3 * dx;
        assert!(
            (s.force[step] - f).abs() <= 1e-12 * f.max(1.0),
            "step {step}"
        );
        assert_eq!(s.contacts[step], u32::from(covered > 0));
        assert!((s.stiffness[step] - e_star * covered as f64 * dx).abs() < 1e-9);
    }
    // Fully inside: 40 N for 1 mm x 0.5 mm at E* = 4e7 Pa... = 4e7 * 5e-7 = 20 N.
    assert!((s.force[80] - 20.0).abs() < 1e-9);
}

#[test]
fn separate_runs_are_separate_contacts() {
    let w_nl = [-1.0, 0.1, 0.1, -1.0, 0.2, -1.0, -1.0, 0.3, 0.3, 0.3];
    let w_s = [0.0; 10];
    let s = track_forces(&w_nl, 0, &w_s, 1.0, 1.0, 1, &no_progress);
    assert_eq!(s.contacts[0], 3);
    assert!((s.force[0] - 1.3).abs() < 1e-12);
    assert_eq!(s.stiffness[0], 6.0);
}

fn default_strips() -> Vec<Profile> {
    strips_across(
        &default_surface(),
        0.14,
        0.01,
        StripVariant::Triple,
        Parallelism::Rayon,
    )
    .unwrap()
}

#[test]
fn tracks_in_parallel_are_identical_to_serial_and_sum_to_the_total() {
    let strips = default_strips();
    let tracks = build_tracks(
        TrackSource::Shifted {
            profile: &strips[0],
            tracks: 14,
            seed: 7,
        },
        0.1,
        &EnvelopeParams::default(),
    )
    .unwrap();
    let w_s: Vec<f64> = (0..401)
        .map(|i| 4e-4 * (1.0 - ((i as f64 - 200.0) / 200.0).powi(2)))
        .collect();
    let par = short_wave_forces(&tracks, &w_s, 4e7, 1500, Parallelism::Rayon, &no_progress);
    let ser = short_wave_forces(&tracks, &w_s, 4e7, 1500, Parallelism::Serial, &no_progress);
    assert_eq!(par, ser);
    for k in 0..1500 {
        let sum: f64 = par.per_track.iter().map(|t| t[k]).sum();
        assert!((sum - par.total[k]).abs() <= 1e-12 * par.total[k].abs().max(1.0));
    }
    assert!(par.total.iter().all(|&f| f >= 0.0));
    assert!(par.total.iter().any(|&f| f > 0.0));
    // Shifted copies of one profile: the per-track series are the same series, shifted.
    let (a, b) = (tracks.shifts[0], tracks.shifts[1]);
    let single = |s: usize| {
        tyre_fd::forces::track_forces(&tracks.w_nl[0], s, &w_s, 4e7, tracks.dx, 1, &no_progress)
            .force[0]
    };
    assert_eq!(par.per_track[0][0], single(a));
    assert_eq!(par.per_track[1][0], single(b));
}

#[test]
fn shifts_are_seeded() {
    let strips = default_strips();
    let make = |seed| {
        build_tracks(
            TrackSource::Shifted {
                profile: &strips[0],
                tracks: 6,
                seed,
            },
            0.1,
            &EnvelopeParams::default(),
        )
        .unwrap()
        .shifts
    };
    assert_eq!(make(3), make(3));
    assert_ne!(make(3), make(4));
    assert!(make(3).iter().all(|&s| s < strips[0].len()));
}

#[test]
fn long_wave_force_is_the_series_spring_on_w_l() {
    let n = 1000;
    let amp = 1e-3;
    let w_l: Vec<f64> = (0..n)
        .map(|r| 0.2 + amp * (2.0 * std::f64::consts::PI * r as f64 / n as f64).sin())
        .collect();
    let (k_l, k_tyre) = (2.1e7, 2e5);
    let f = long_wave_force(&w_l, 0, k_l, k_tyre, n);
    let gain = k_tyre * k_l / (k_tyre + k_l);
    let (mean, rms) = mean_rms(&f);
    assert!(mean.abs() < 1e-9);
    assert!((rms - gain * amp / 2f64.sqrt()).abs() < 1e-9 * gain * amp);
    assert!((f[n / 4] - gain * amp).abs() < 1e-9);
}

#[test]
fn tracks_refuse_bad_input() {
    let short = Profile::new(1e-3, vec![0.0; 50]).unwrap();
    assert!(matches!(
        build_tracks(
            TrackSource::Strips(&[short]),
            0.1,
            &EnvelopeParams::default()
        ),
        Err(tyre_fd::FdError::TrackTooShort { .. })
    ));
    let a = Profile::new(1e-3, vec![0.0; 500]).unwrap();
    let b = Profile::new(2e-3, vec![0.0; 500]).unwrap();
    assert!(matches!(
        build_tracks(
            TrackSource::Strips(&[a, b]),
            0.1,
            &EnvelopeParams::default()
        ),
        Err(tyre_fd::FdError::SpacingMismatch { .. })
    ));
    assert!(build_tracks(TrackSource::Strips(&[]), 0.1, &EnvelopeParams::default()).is_err());
}

fn _tracks_is_send(t: Tracks) -> impl Send {
    t
}

/// The mean short-wavelength force against the wheel load, on the embedded default surface
/// with its own contact law (eq. 13/15 fits of its mean strip curve, K_s0 its secant stiffness
/// at 2e5 Pa), 14 adjacent strips, one pass over the 1 m surface.
///
/// Measured: ratio 2.97 (mean 7416 N for 2500 N; contact length 0.109 m, about 98 contacts
/// over the 14 strips). The paper argues for order one, not one. The test pins down where
/// the factor comes from. Over one whole pass every patch node meets every road sample once,
/// so the time-stepped mean must equal E* dx sum_q sum_i g_q(w_s(x_i)), g_q(w) the mean
/// penetration of track q pressed to depth w (asserted to 1e-9: the force pass is right).
/// That sum is b times the integral of the pressure law eq. 22 implies,
/// p22(w) = (E*/D) mean_q g_q(w), so the ratio is the integral of p22 over that of eq. 14's
/// p(w) on the same static envelope. At the operating displacement (0.78 mm) p22/p = 2.42:
/// each strip of width D counts its contacts as if they stood D apart across the tyre, while
/// eq. 10a spaces them L_n (15-20 mm here) apart both ways, and eq. 22 spends all of w_s in
/// the rubber while eq. 12 shares it with the belt. A wrong unit (D, dx) or a lost track
/// would move the ratio by a factor of 10 or more.
#[test]
fn mean_short_wave_force_is_of_the_order_of_the_wheel_load() {
    let strips = default_strips();
    let tyre = TyreParams::default();
    let env = EnvelopeParams::default();
    let curves = curves_for_strips(&strips, &env, &tyre, Parallelism::Rayon).unwrap();
    let k_s0 = curves
        .mean
        .secant_stiffness(DEFAULT_OPERATING_PRESSURE)
        .unwrap();
    let law = FittedRoadLaw::from_curve(&curves.mean).unwrap();
    let params = RollingParams {
        statics: StaticParams {
            static_contact_stiffness: k_s0,
            ..StaticParams::default()
        },
        ..RollingParams::default()
    };
    let r = run_rolling(&params, &law, TrackSource::Strips(&strips), &no_progress).unwrap();
    let ratio = r.forces.mean / r.statics.load;
    eprintln!(
        "K_s0 = {k_s0:.3e}, contact length {:.4} m, mean force {:.1} N, rms {:.1} N, load {:.1} N, ratio {ratio:.3}, mean contacts {:.1}",
        r.statics.contact_length,
        r.forces.mean,
        r.forces.rms,
        r.statics.load,
        r.forces.contacts.iter().map(|&c| c as f64).sum::<f64>() / r.forces.contacts.len() as f64
    );
    assert_eq!(r.forces.total.len(), strips[0].len());
    assert_eq!(r.forces.per_track.len(), 14);
    assert!((r.forces.dt - strips[0].dx / (50.0 / 3.6)).abs() < 1e-15);
    assert!(!r.forces.third_octave.is_empty());
    assert!(ratio > 1.0 && ratio < 4.0, "ratio {ratio}");

    // Independent check of the force pass: one whole pass means every patch node meets
    // every road sample once, so the mean force is E* dx sum_q sum_i g_q(w_s(x_i)).
    let tracks =
        build_tracks(TrackSource::Strips(&strips), r.statics.contact_length, &env).unwrap();
    let e_star = tyre.e_star();
    let predicted = full_pass_mean_force(&tracks, &r.patch_static_envelope, e_star);
    assert!(
        (predicted / r.forces.mean - 1.0).abs() < 1e-9,
        "time stepping {} vs full-pass identity {predicted}",
        r.forces.mean
    );
    // Where the ratio comes from: the law eq. 22 implies, p22(w) = (E*/D) mean_q g_q(w),
    // against the envelope law p(w) of eq. 14 at the same displacement.
    let d = tyre.strip_width;
    let w_op = curves
        .mean
        .displacement_at_pressure(DEFAULT_OPERATING_PRESSURE)
        .unwrap();
    let r_op = penetration_pressure(&tracks, w_op, e_star, d) / DEFAULT_OPERATING_PRESSURE;
    // The load the eq. 22 law carries on the static envelope, over the load: the ratio again.
    let dx = tracks.dx;
    let carried: f64 = r
        .patch_static_envelope
        .iter()
        .map(|&w| penetration_pressure(&tracks, w, e_star, d) * dx * tyre.width)
        .sum();
    eprintln!(
        "w_op {w_op:.4e} m, p22(w_op) / p(w_op) = {r_op:.3}, eq. 22 law over the load {:.3}",
        carried / r.statics.load
    );
    assert!((carried / r.forces.mean - 1.0).abs() < 1e-9);
    // At the operating displacement the eq. 22 law is a few times stiffer than eq. 14's.
    assert!(r_op > 1.5 && r_op < 6.0, "p22/p at w_op: {r_op}");
}

#[test]
fn rolling_with_a_linear_law_runs_and_is_deterministic() {
    let strips = default_strips();
    let law = LinearRoadLaw {
        static_stiffness: 4.25e8,
        dynamic_stiffness: 1.5e9,
    };
    let params = RollingParams {
        duration: Some(0.02),
        ..RollingParams::default()
    };
    let source = TrackSource::Shifted {
        profile: &strips[3],
        tracks: 14,
        seed: 11,
    };
    let a = run_rolling(&params, &law, source, &no_progress).unwrap();
    let b = run_rolling(
        &RollingParams {
            parallel: Parallelism::Serial,
            ..params.clone()
        },
        &law,
        source,
        &no_progress,
    )
    .unwrap();
    assert_eq!(a, b);
    let steps = (0.02 * (50.0 / 3.6) / strips[3].dx).round() as usize;
    assert_eq!(a.forces.total.len(), steps);
    assert!((a.k_l - 0.14 * a.statics.contact_length * 1.5e9).abs() < 1e-3);
    assert!(a.patch_static_envelope.iter().all(|&w| w > 0.0));
}
