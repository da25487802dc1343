//! Tests: ISO 13473-1 mean profile depth.

use profile_core::read::captif::read_captif_raw;
use profile_core::texture::{MpdParams, SlopeSuppression, mean_profile_depth};

/// The published processing of this file by CAPTIF's open ISO 13473-1 implementation
/// (captif-slp, its test suite): MPD 3.2777511138235296 mm, standard deviation of MSD
/// 0.8530880184893223 mm (pandas' `std`, the sample standard deviation), 17 valid segments.
#[test]
fn captif_published_mpd() {
    let p = test_fixtures::path(test_fixtures::CAPTIF);
    let raw = read_captif_raw(&p).unwrap();
    let r = mean_profile_depth(&raw.x, &raw.z, &MpdParams::captif()).unwrap();
    let mpd_mm = r.mpd * 1e3;
    // Agreement to 1e-4 mm is the requirement; following every convention gives 1e-8 mm.
    assert!((mpd_mm - 3.2777511138).abs() < 1e-6, "MPD {mpd_mm} mm");
    assert_eq!(r.valid_segments, 17);
    assert_eq!(r.total_segments, 18);
    assert_eq!(r.segments.len(), 18);
    let std_mm = r.msd_std * 1e3;
    assert!((std_mm - 0.8530880185).abs() < 1e-6, "MSD std {std_mm} mm");
    // The population standard deviation (divisor n) would not match: it is smaller by
    // sqrt(16/17).
    let pop = std_mm * (16.0f64 / 17.0).sqrt();
    assert!((pop - 0.8530880).abs() > 1e-2);
    assert!((r.etd - (0.2e-3 + 0.8 * r.mpd)).abs() < 1e-15);
    let invalid: Vec<_> = r.segments.iter().filter(|s| !s.valid).collect();
    assert_eq!(invalid.len(), 1);
    assert!(invalid[0].reason.as_deref().unwrap().contains('%'));
    // The mean of the valid MSD is the MPD.
    let mean = r
        .segments
        .iter()
        .filter(|s| s.valid)
        .map(|s| s.msd)
        .sum::<f64>()
        / 17.0;
    assert!((mean - r.mpd).abs() < 1e-15);
}

/// Each CAPTIF convention matters at the published precision: the spike factor changes the
/// valid segments, dropping the rounding and input snapping moves MPD by more than 1e-5 mm.
#[test]
fn captif_conventions_matter() {
    let p = test_fixtures::path(test_fixtures::CAPTIF);
    let raw = read_captif_raw(&p).unwrap();
    let run = |prm: MpdParams| mean_profile_depth(&raw.x, &raw.z, &prm).unwrap();
    let base = run(MpdParams::captif());
    let alpha3 = run(MpdParams {
        spike_alpha: 3.0,
        ..MpdParams::captif()
    });
    assert!(alpha3.valid_segments < 17, "{}", alpha3.valid_segments);
    let unrounded = run(MpdParams {
        round_decimals_mm: None,
        input_decimals_mm: None,
        ..MpdParams::captif()
    });
    let d = (unrounded.mpd - base.mpd).abs() * 1e3;
    assert!(d > 1e-5 && d < 1e-3, "{d} mm");
    let hp = run(MpdParams {
        slope: SlopeSuppression::HighPass { cutoff: 0.1742 },
        ..MpdParams::captif()
    });
    assert!((hp.mpd - base.mpd).abs() > 1e-5);
    // The analysed range lies between the plates (19.1-60.3 mm and 1872.4-1912.1 mm).
    assert!(
        base.range.0 > 0.0603 && base.range.1 < 1.8724,
        "{:?}",
        base.range
    );
}

/// A cosine of amplitude A and wavelength 10 mm, sampled on its peaks at 0.5 mm: away from
/// the ends, every MSD is A times the zero-phase gain |H_lp|^2 |H_hp|^2 of the two
/// Butterworth filters at 10 mm, |H|^2 = 1 / (1 + (tan(pi dx / lambda) / tan(pi dx /
/// lambda_c))^{+-4}) (bilinear transform, pre-warped).
#[test]
fn iso_msd_of_a_cosine_is_the_filtered_amplitude() {
    let (dx, a, wl) = (0.5e-3, 1e-3, 10e-3);
    let n = 4001;
    let z: Vec<f64> = (0..n)
        .map(|i| a * (2.0 * std::f64::consts::PI * i as f64 * dx / wl).cos())
        .collect();
    let prof = profile_core::Profile::new(dx, z).unwrap();
    let r = profile_core::texture::mean_profile_depth_profile(&prof, &MpdParams::iso()).unwrap();
    let t = |l: f64| (std::f64::consts::PI * dx / l).tan();
    let g_lp = 1.0 / (1.0 + (t(wl) / t(2.4e-3)).powi(4));
    let g_hp = 1.0 / (1.0 + (t(0.1742) / t(wl)).powi(4));
    let expect = a * g_lp * g_hp;
    assert!((g_lp - 0.99819).abs() < 1e-5);
    assert_eq!(r.total_segments, 20);
    assert_eq!(r.valid_segments, 20);
    // Segments 3 to 15: 300 mm clear of the ends, where the high-pass start-up transient
    // (cut-off 174.2 mm) has decayed below 2e-4.
    for s in &r.segments[3..16] {
        assert!(
            (s.msd - expect).abs() < 2e-4 * expect,
            "segment {}: {} vs {expect}",
            s.index,
            s.msd
        );
    }
    assert!((r.etd - (0.2e-3 + 0.8 * r.mpd)).abs() < 1e-15);
    // The spectrum puts A^2/2 in the 10 mm band: 10 log10(5e-7 / 1e-12) = 56.99 dB.
    let b = r
        .third_octave
        .iter()
        .find(|b| (b.wavelength - 0.01).abs() < 1e-6)
        .unwrap();
    assert!((b.level_db - 56.99).abs() < 0.05, "{}", b.level_db);
}

/// Validity rules: a segment with more than 10 % dropouts, and one with more than 5 %
/// spikes, are invalid with the reason; the others stay valid.
#[test]
fn dropout_and_spike_limits() {
    let dx = 0.5e-3;
    let n = 1001; // 500 mm: 5 segments
    let x: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
    let mut z: Vec<f64> = x
        .iter()
        .map(|&v| 1e-3 * (2.0 * std::f64::consts::PI * v / 8e-3).sin())
        .collect();
    // Segment 1 ((100, 200] mm, samples 201..=400): 24 dropouts = 12 %.
    for i in (210..400).step_by(8) {
        z[i] = f64::NAN;
    }
    // Segment 3 ((300, 400] mm, samples 601..=800): 4 spikes of 10 mm, 3 samples each = 6 %.
    for i in [620, 660, 700, 740] {
        z[i] += 10e-3;
    }
    let prm = MpdParams {
        slope: SlopeSuppression::LineFit,
        ..MpdParams::iso()
    };
    let r = mean_profile_depth(&x, &z, &prm).unwrap();
    assert_eq!(r.total_segments, 5);
    let bad: Vec<(usize, String)> = r
        .segments
        .iter()
        .filter(|s| !s.valid)
        .map(|s| (s.index, s.reason.clone().unwrap()))
        .collect();
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert_eq!(bad[0].0, 1);
    assert!(bad[0].1.starts_with("dropouts 12.0 %"), "{}", bad[0].1);
    assert_eq!(bad[1].0, 3);
    assert!(bad[1].1.starts_with("spikes 6.0 %"), "{}", bad[1].1);
    assert_eq!(r.valid_segments, 3);
}

#[test]
fn bad_input_is_a_typed_error() {
    let prm = MpdParams::iso();
    assert!(mean_profile_depth(&[0.0], &[0.0], &prm).is_err());
    assert!(mean_profile_depth(&[0.0, 1e-3], &[0.0], &prm).is_err());
    // Decreasing positions.
    assert!(mean_profile_depth(&[0.0, 2e-3, 1e-3], &[0.0; 3], &prm).is_err());
    // Too coarse (2 mm spacing).
    let x: Vec<f64> = (0..200).map(|i| i as f64 * 2e-3).collect();
    assert!(mean_profile_depth(&x, &vec![0.0; 200], &prm).is_err());
    // Too short for one segment.
    let x: Vec<f64> = (0..100).map(|i| i as f64 * 0.5e-3).collect();
    assert!(mean_profile_depth(&x, &vec![0.0; 100], &prm).is_err());
    // Bad parameter.
    let bad = MpdParams {
        dropout_limit: 1.5,
        ..MpdParams::iso()
    };
    let x: Vec<f64> = (0..1000).map(|i| i as f64 * 0.5e-3).collect();
    assert!(mean_profile_depth(&x, &vec![0.0; 1000], &bad).is_err());
    // All dropouts.
    assert!(mean_profile_depth(&x, &vec![f64::NAN; 1000], &prm).is_err());
}
