//! Tests: readers (CSV, CAPTIF, grid), cleaning, strip profiles, synthetic surfaces.

use std::path::PathBuf;

use ndarray::Array2;
use profile_core::Parallelism;
use profile_core::read::{
    DropoutPolicy, Format, ReadOptions, SurfaceData, Units, captif, csv_text, grid, read_path,
};
use profile_core::strip::{StripVariant, strip_profile, strips_across};
use profile_core::synth::{
    ParticulateParams, WmParams, default_surface, particulate_surface, weierstrass_mandelbrot,
    wm_phases,
};
use profile_core::{ProfileError, Surface};

/// A file with `content` in a fresh temporary folder (unique per test and process).
fn temp_file(name: &str, content: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "profile-core-surface-{}-{}",
        std::process::id(),
        name.replace('.', "_")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

fn csv_opts() -> ReadOptions {
    ReadOptions {
        format: Some(Format::Csv),
        ..ReadOptions::default()
    }
}

#[test]
fn csv_x_z_in_mm_with_comments_and_a_filled_dropout() {
    let p = test_fixtures::path("small/dropout.csv");
    let opts = ReadOptions {
        units: Units::Mm,
        ..csv_opts()
    };
    let m = csv_text::read_csv(&p, &opts).unwrap();
    assert_eq!(m.profile.dx, 0.5e-3);
    // The NaN at x = 1 mm is the mean of its neighbours 2 and 4 mm.
    let want = [1e-3, 2e-3, 3e-3, 4e-3, 5e-3];
    for (a, b) in m.profile.z.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    assert_eq!(m.dropout_fraction, 0.2);
    assert!((m.longest_gap - 0.5e-3).abs() < 1e-15);
    // Whitespace separated and shuffled rows read the same.
    let q = temp_file("b.txt", "x z\n1.5 4\n0 1\n1.0 nan\n0.5 2\n2.0 5\n");
    let m2 = csv_text::read_csv(&q, &opts).unwrap();
    assert_eq!(m2.profile.z, m.profile.z);
}

#[test]
fn csv_single_z_column_needs_dx() {
    let p = temp_file("z.csv", "z\n0.001\n0.002\n0.003\n");
    let err = csv_text::read_csv(&p, &csv_opts()).unwrap_err();
    assert!(matches!(err, ProfileError::Format { .. }), "{err}");
    assert!(err.to_string().contains("--dx"), "{err}");
    assert!(err.to_string().contains("z.csv"), "{err}");
    let opts = ReadOptions {
        dx: Some(2e-4),
        ..csv_opts()
    };
    let m = csv_text::read_csv(&p, &opts).unwrap();
    assert_eq!(m.profile.dx, 2e-4);
    assert_eq!(m.profile.z, vec![0.001, 0.002, 0.003]);
}

#[test]
fn csv_errors_name_file_and_line() {
    // A header whose bracketed unit is not a length names the file, the line and the unit.
    let p = temp_file("h.csv", "# c\ndistance (s),height\n0,1\n1,2\n");
    match csv_text::read_csv(&p, &csv_opts()) {
        Err(ProfileError::Parse {
            path,
            line,
            message,
        }) => {
            assert_eq!(path, p);
            assert_eq!(line, 2);
            assert!(message.contains("`s` is not a length unit"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    // One sample is not a profile.
    let p = temp_file("h1.csv", "distance,height\n0,1\n");
    assert!(
        csv_text::read_csv(&p, &csv_opts())
            .unwrap_err()
            .to_string()
            .contains("at least 2 samples")
    );
    let p = test_fixtures::path("malformed/bad-number.csv");
    match csv_text::read_csv(&p, &csv_opts()) {
        Err(ProfileError::Parse { line, message, .. }) => {
            assert_eq!(line, 3);
            assert!(message.contains("abc"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let p = temp_file("f.csv", "x,z\n0,1\n1,2,3\n");
    assert!(matches!(
        csv_text::read_csv(&p, &csv_opts()),
        Err(ProfileError::Parse { line: 3, .. })
    ));
    let p = temp_file("inf.csv", "x,z\n0,1\n1,inf\n");
    assert!(matches!(
        csv_text::read_csv(&p, &csv_opts()),
        Err(ProfileError::Parse { line: 3, .. })
    ));
    let missing = std::env::temp_dir().join("profile-core-surface-no-such-file.csv");
    let err = read_path(&missing, &csv_opts()).unwrap_err();
    assert!(matches!(err, ProfileError::Io { .. }));
    assert!(err.to_string().contains("no-such-file"), "{err}");
}

#[test]
fn csv_long_gap_is_refused_with_place_and_length() {
    // 1 mm spacing, samples 10..=24 missing: a 15 mm gap starting at x = 10 mm.
    let mut s = String::from("x,z\n");
    for r in 0..50 {
        let z = if (10..25).contains(&r) {
            "NaN".to_string()
        } else {
            format!("{}", r % 3)
        };
        s += &format!("{},{}\n", r, z);
    }
    let p = temp_file("gap.csv", &s);
    let opts = ReadOptions {
        units: Units::Mm,
        ..csv_opts()
    };
    let err = csv_text::read_csv(&p, &opts).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("gap.csv"), "{msg}");
    assert!(msg.contains("15.000 mm at x = 10.000 mm"), "{msg}");
    // A larger limit fills it, and reports fraction and gap.
    let opts = ReadOptions {
        dropouts: DropoutPolicy {
            max_gap: 0.02,
            max_fraction: 0.5,
        },
        ..opts
    };
    let m = csv_text::read_csv(&p, &opts).unwrap();
    assert_eq!(m.dropout_fraction, 15.0 / 50.0);
    assert!((m.longest_gap - 0.015).abs() < 1e-12);
    // Line from z(9) = 0 mm to z(25) = 1 mm.
    assert!((m.profile.z[17] - 1e-3 * 8.0 / 16.0).abs() < 1e-15);
}

#[test]
fn csv_non_uniform_spacing_is_bin_averaged_to_the_median_step() {
    // Steps of 1 mm with one doubled sample pair and one missing row.
    let p = temp_file("nu.csv", "x,z\n0,0\n1,1\n2,2\n2.2,4\n3,3\n5,5\n6,6\n");
    let opts = ReadOptions {
        units: Units::Mm,
        ..csv_opts()
    };
    let m = csv_text::read_csv(&p, &opts).unwrap();
    assert!((m.profile.dx - 1e-3).abs() < 1e-15);
    // Bins at 0..6 mm: bin 2 averages 2 and 4 -> 3; bin 4 is empty -> (3+5)/2 = 4.
    let want = [0.0, 1.0, 3.0, 3.0, 4.0, 5.0, 6.0];
    assert_eq!(m.profile.len(), 7);
    for (a, b) in m.profile.z.iter().zip(want) {
        assert!((a - b * 1e-3).abs() < 1e-15, "{a} vs {b}");
    }
    assert!((m.dropout_fraction - 1.0 / 7.0).abs() < 1e-15);
    // Too-fine data resampled to 2 mm: pairs averaged.
    let opts2 = ReadOptions {
        resample_dx: Some(2e-3),
        ..opts.clone()
    };
    let m2 = csv_text::read_csv(&p, &opts2).unwrap();
    assert_eq!(m2.profile.len(), 4);
    // Bins of 2 mm centred 0, 2, 4, 6 mm (x/2 rounded half away from zero): {0}, {1, 2, 2.2},
    // {3}, {5, 6}.
    let want = [0.0, 7e-3 / 3.0, 3e-3, 5.5e-3];
    for (a, b) in m2.profile.z.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    }
    // A spacing finer than the data is refused.
    let opts3 = ReadOptions {
        dx: Some(0.5e-3),
        ..opts
    };
    assert!(matches!(
        csv_text::read_csv(&p, &opts3),
        Err(ProfileError::Format { .. })
    ));
}

#[test]
fn grid_reads_rows_fills_nan_and_needs_spacings() {
    let p = temp_file("g.txt", "# grid\n1 2 3 4\n5,NaN,7,8\n9 10 11 12\n");
    let opts = ReadOptions {
        format: Some(Format::Grid),
        units: Units::Mm,
        dx: Some(1e-3),
        dy: Some(2e-3),
        dropouts: DropoutPolicy {
            max_gap: 0.01,
            max_fraction: 0.5,
        },
        ..ReadOptions::default()
    };
    let s = grid::read_grid(&p, &opts).unwrap();
    assert_eq!((s.ny(), s.nx()), (3, 4));
    assert_eq!(s.dy, 2e-3);
    assert!((s.z[[1, 1]] - 6e-3).abs() < 1e-15);
    assert!((s.z[[2, 3]] - 12e-3).abs() < 1e-15);
    match read_path(&p, &opts).unwrap() {
        SurfaceData::Surface(s2) => assert_eq!(s2, s),
        other => panic!("expected a surface, got {other:?}"),
    }
    let no_dy = ReadOptions {
        dy: None,
        ..opts.clone()
    };
    let err = grid::read_grid(&p, &no_dy).unwrap_err();
    assert!(err.to_string().contains("--dy"), "{err}");
    let ragged = test_fixtures::path("malformed/ragged-grid.txt");
    assert!(matches!(
        grid::read_grid(&ragged, &opts),
        Err(ProfileError::Parse { line: 2, .. })
    ));
    // A row with too many dropouts names its row and line.
    let bad = temp_file("bad.txt", "1 2 3 4\nNaN NaN NaN 4\n");
    match grid::read_grid(&bad, &opts) {
        Err(ProfileError::Parse { line, message, .. }) => {
            assert_eq!(line, 2);
            assert!(message.contains("row 1"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn captif_file() -> PathBuf {
    test_fixtures::path(test_fixtures::CAPTIF)
}

#[test]
fn captif_raw_is_sorted_and_complete() {
    let p = captif_file();
    let raw = captif::read_captif_raw(&p).unwrap();
    // 51078 lines - 11 header lines.
    assert_eq!(raw.x.len(), 51_067);
    assert!(raw.x.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(raw.x[0], 0.0);
    assert!((raw.x[raw.x.len() - 1] - 1.914413).abs() < 1e-9);
    let nan = raw.z.iter().filter(|v| v.is_nan()).count();
    assert_eq!(nan, 4373);
}

#[test]
fn captif_plates_are_trimmed_and_dropouts_filled() {
    let p = captif_file();
    let m = captif::read_captif(&p, &ReadOptions::default()).unwrap();
    // Plates (python check of the file): 19.082-60.282 mm and 1872.388-1912.126 mm. The
    // texture runs from the first valid sample after 60.282 + 1 mm to the last before
    // 1872.388 - 1 mm.
    let (a, b) = m.trimmed.expect("plates found");
    assert!((a - 0.061295).abs() < 1e-9, "{a}");
    assert!((b - 1.871376).abs() < 1e-9, "{b}");
    // The scan's own interval over the analysed range: 1810.081 mm / 48283 steps.
    assert!((m.profile.dx - (1.871376 - 0.061295) / 48_283.0).abs() < 1e-15);
    assert!((m.profile.dx - 0.0375e-3).abs() < 0.0001e-3);
    assert_eq!(m.profile.len(), 48_284);
    // No plate left: the texture stays within -4.7..7.0 mm (the plates stand at 45-47.5).
    let zmax = m.profile.z.iter().cloned().fold(f64::MIN, f64::max);
    let zmin = m.profile.z.iter().cloned().fold(f64::MAX, f64::min);
    assert!((zmax - 6.956e-3).abs() < 1e-9, "{zmax}");
    assert!((zmin + 4.685e-3).abs() < 1e-9, "{zmin}");
    // Dropouts between the plates: 2328 of 48284 samples (4.82 %; the first reading quoted 5-7
    // % for the CAPTIF files), the longest run 119 samples = 4.46 mm at 0.0375 mm.
    assert!(
        (m.dropout_fraction - 0.048215).abs() < 1e-5,
        "{}",
        m.dropout_fraction
    );
    assert!(
        (m.longest_gap - 119.0 * m.profile.dx).abs() < 1e-12,
        "{}",
        m.longest_gap
    );
    // A 4 mm limit refuses that gap and says where.
    let strict = ReadOptions {
        dropouts: DropoutPolicy {
            max_gap: 0.004,
            ..DropoutPolicy::default()
        },
        ..ReadOptions::default()
    };
    let err = captif::read_captif(&p, &strict).unwrap_err().to_string();
    assert!(err.contains("4.461 mm at x = 133."), "{err}");
}

#[test]
fn captif_wrong_header_names_file_and_line() {
    let p = test_fixtures::path("malformed/wrong-header.dat");
    match captif::read_captif_raw(&p) {
        Err(ProfileError::Parse {
            path,
            line,
            message,
        }) => {
            assert_eq!(path, p);
            assert_eq!(line, 11);
            assert!(message.contains("Distance (mm)"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let short = temp_file("short.dat", "Road Name\tCAPTIF\r\n");
    assert!(matches!(
        captif::read_captif_raw(&short),
        Err(ProfileError::Format { .. })
    ));
}

#[test]
fn captif_synthetic_plates_detected_from_both_ends() {
    // 0.1 mm grid, 200 mm: plates 20 mm high on 5..15 mm and 180..195 mm with NaN tops,
    // texture sin elsewhere, and a 30 mm spike at 100 mm that must not trim anything.
    let mut s = String::new();
    for k in 0..9 {
        s += &format!("Key {k}\tv\t\r\n");
    }
    s += "*****DATA*****\t\t\r\nData Point No:\tDistance (mm)\tDepth (mm)\r\n";
    for r in (0..2000).rev() {
        let x = r as f64 * 0.1;
        let z = if (50..150).contains(&r) || (1800..1950).contains(&r) {
            if r % 7 == 0 {
                "NaN".to_string()
            } else {
                "20.0".to_string()
            }
        } else if r == 1000 {
            "30.0".into()
        } else {
            format!("{:.3}", (x * 0.7).sin())
        };
        s += &format!("{}\t{:.1}\t{}\r\n", r + 1, x, z);
    }
    let p = temp_file("syn.dat", &s);
    let m = captif::read_captif(&p, &ReadOptions::default()).unwrap();
    let (a, b) = m.trimmed.unwrap();
    // Last plate sample 14.9 mm (+1 mm margin), first of the second plate 180.0 mm (-1 mm).
    assert!((a - 0.0159).abs() < 1e-9, "{a}");
    assert!((b - 0.1790).abs() < 1e-9, "{b}");
    assert_eq!(m.profile.len(), 1632);
    assert!(
        m.profile.z.iter().any(|&v| (v - 0.030).abs() < 1e-12),
        "spike kept"
    );
}

/// A surface whose rows are known: z[j][i] = j * 1e-3 + (i % 3) * 1e-4, so every strip's
/// maximum is its highest row.
fn ramp_surface(ny: usize, nx: usize, dy: f64) -> Surface {
    let z = Array2::from_shape_fn((ny, nx), |(j, i)| j as f64 * 1e-3 + (i % 3) as f64 * 1e-4);
    Surface::new(1e-3, dy, z).unwrap()
}

#[test]
fn strip_variants_take_the_max_over_their_rows() {
    // 31 rows at 1 mm; strip of 9 mm centred on row 15.
    let s = ramp_surface(31, 10, 1e-3);
    let row = |j: usize, p: &profile_core::Profile| {
        p.z.iter()
            .enumerate()
            .all(|(i, &v)| (v - (j as f64 * 1e-3 + (i % 3) as f64 * 1e-4)).abs() < 1e-15)
    };
    let single = strip_profile(&s, 0.015, 0.009, StripVariant::Single).unwrap();
    assert!(row(15, &single));
    // Triple: rows 15 and 15 +- 3 -> max is row 18.
    let triple = strip_profile(&s, 0.015, 0.009, StripVariant::Triple).unwrap();
    assert!(row(18, &triple));
    // Full: rows with 10.5 <= y < 19.5 mm, i.e. 11..=19 -> max row 19.
    let full = strip_profile(&s, 0.015, 0.009, StripVariant::Full).unwrap();
    assert!(row(19, &full));
    // Reversed ramp: max is the lowest row of the strip.
    let mut r = s.clone();
    r.z.invert_axis(ndarray::Axis(0));
    let full = strip_profile(&r, 0.015, 0.009, StripVariant::Full).unwrap();
    assert!(row(30 - 11, &full));
    let triple = strip_profile(&r, 0.015, 0.009, StripVariant::Triple).unwrap();
    assert!(row(30 - 12, &triple));
    // Leaving the surface is an error.
    assert!(strip_profile(&s, 0.002, 0.009, StripVariant::Full).is_err());
    assert!(strip_profile(&s, 0.015, 0.0, StripVariant::Full).is_err());
}

#[test]
fn strips_across_count_centres_and_parallel_equals_serial() {
    // 61 rows at 0.5 mm: 30.5 mm wide, centre y = 15 mm; a 25 mm tyre in 5 mm strips gives
    // 5 strips centred at 15 - 12.5 + 2.5 + 5k = 5, 10, 15, 20, 25 mm.
    let s = ramp_surface(61, 20, 0.5e-3);
    let par = strips_across(&s, 0.025, 0.005, StripVariant::Full, Parallelism::Rayon).unwrap();
    let ser = strips_across(&s, 0.025, 0.005, StripVariant::Full, Parallelism::Serial).unwrap();
    assert_eq!(par, ser);
    assert_eq!(par.len(), 5);
    // Full strip around 5 mm: rows with 2.5 <= y < 7.5 mm -> rows 5..=14, max row 14.
    for (k, p) in par.iter().enumerate() {
        let top = 14 + 10 * k;
        assert!(
            (p.z[0] - top as f64 * 1e-3).abs() < 1e-15,
            "strip {k}: {}",
            p.z[0]
        );
    }
    // floor(b/D): 27 mm -> still 5 strips.
    assert_eq!(
        strips_across(&s, 0.027, 0.005, StripVariant::Single, Parallelism::Rayon)
            .unwrap()
            .len(),
        5
    );
    // Wider than the surface, or narrower than one strip: errors.
    assert!(strips_across(&s, 0.031, 0.005, StripVariant::Triple, Parallelism::Rayon).is_err());
    assert!(strips_across(&s, 0.004, 0.005, StripVariant::Triple, Parallelism::Rayon).is_err());
    // On the default surface: 14 strips of 10 mm across 0.14 m, parallel == serial.
    let d = default_surface();
    let par = strips_across(&d, 0.14, 0.01, StripVariant::Triple, Parallelism::Rayon).unwrap();
    let ser = strips_across(&d, 0.14, 0.01, StripVariant::Triple, Parallelism::Serial).unwrap();
    assert_eq!(par.len(), 14);
    assert_eq!(par, ser);
}

#[test]
fn strip_variant_parses_and_serialises_lowercase() {
    assert_eq!(
        "Triple".parse::<StripVariant>().unwrap(),
        StripVariant::Triple
    );
    assert!("double".parse::<StripVariant>().is_err());
    assert_eq!(
        serde_json::to_string(&StripVariant::Full).unwrap(),
        "\"full\""
    );
}

#[test]
fn particulate_surface_meets_coverage_and_height_bounds() {
    let p = ParticulateParams {
        length: 0.2,
        width: 0.05,
        ..ParticulateParams::default()
    };
    let s = particulate_surface(&p).unwrap();
    assert_eq!((s.nx(), s.ny()), (800, 200));
    let cells = s.z.len() as f64;
    let covered = s.z.iter().filter(|v| **v > 0.0).count() as f64 / cells;
    // Placement stops at the first stone that reaches the target; one stone covers at most
    // pi rho0^2 / (dx dy) cells = pi (10 mm)^2 s(1-s) / 0.0625 mm^2 ~ 1144 of 160000 (0.7 %).
    assert!(
        covered >= p.coverage && covered < p.coverage + 0.0072,
        "{covered}"
    );
    // Heights: binder 0 or a cap, never above the tallest cap aspect * d_max.
    let max = s.z.iter().cloned().fold(0.0, f64::max);
    assert!(s.z.iter().all(|v| *v >= 0.0));
    assert!(max <= p.aspect * p.d_max + 1e-15, "{max}");
    // Some stone near d_max has its centre close to a cell: the maximum is near the bound.
    assert!(max > 0.9 * p.aspect * p.d_max, "{max}");
    // Same seed, same surface; another seed, another.
    assert_eq!(particulate_surface(&p).unwrap(), s);
    let other = particulate_surface(&ParticulateParams {
        seed: 2,
        ..p.clone()
    })
    .unwrap();
    assert_ne!(other, s);
    // Bad parameters are refused.
    let bad = ParticulateParams {
        d_min: 0.02,
        ..p.clone()
    };
    assert!(particulate_surface(&bad).is_err());
    let bad = ParticulateParams { coverage: 1.0, ..p };
    assert!(particulate_surface(&bad).is_err());
}

#[test]
fn single_stone_cap_has_the_closed_form_height() {
    // Coverage of one cell is reached by the first stone: the surface is one cap.
    let p = ParticulateParams {
        length: 0.02,
        width: 0.02,
        dx: 1e-4,
        dy: 1e-4,
        d_min: 8e-3,
        d_max: 8e-3,
        coverage: 1e-4,
        sink: 0.5,
        aspect: 0.25,
        seed: 7,
    };
    let s = particulate_surface(&p).unwrap();
    // sink 0.5: footprint radius rho0 = d/2 = 4 mm; z = h sqrt(1 - 4 rho^2/d^2), h = 2 mm.
    let (j, i) =
        s.z.indexed_iter()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(ji, _)| ji)
            .unwrap();
    let covered = s.z.iter().filter(|v| **v > 0.0).count() as f64;
    let disc = std::f64::consts::PI * 40.0 * 40.0; // cells of 0.1 mm in a 4 mm radius
    if i > 45 && i < 155 && j > 45 && j < 155 {
        assert!((covered - disc).abs() < 0.02 * disc, "{covered} vs {disc}");
    }
    // The cap sampled 1 mm (10 cells) from its maximum follows the ellipse within a cell.
    let h = |rho: f64| 2e-3 * (1.0 - 4.0 * rho * rho / 64e-6).max(0.0).sqrt();
    let top = s.z[[j, i]];
    assert!(top <= 2e-3 && top > h(0.75e-4));
    if i + 10 < s.nx() {
        let v = s.z[[j, i + 10]];
        assert!(
            v <= h(1e-3 - 0.75e-4) + 1e-15 && v >= h(1e-3 + 0.75e-4),
            "{v}"
        );
    }
}

#[test]
fn default_surface_is_the_documented_one() {
    let s = default_surface();
    assert_eq!((s.nx(), s.ny()), (4000, 600));
    assert_eq!(
        s,
        particulate_surface(&ParticulateParams::default()).unwrap()
    );
    let covered = s.z.iter().filter(|v| **v > 0.0).count() as f64 / s.z.len() as f64;
    assert!((0.65..0.651).contains(&covered), "{covered}");
}

#[test]
fn weierstrass_mandelbrot_components_have_the_eq4_amplitudes() {
    // 4096 samples over 1 m, k0 = 2 pi / 0.25: every component has a whole number of
    // periods, so the discrete Fourier coefficient at k_n is exactly W_n = H0 eta^n, and the
    // mean is sum W_n (the +1 offsets).
    let p = WmParams {
        h0: 1e-3,
        eta: 0.6,
        gamma: 2.0,
        k0: 2.0 * std::f64::consts::PI / 0.25,
        levels: 6,
        length: 1.0,
        dx: 1.0 / 4096.0,
        seed: 3,
    };
    let w = weierstrass_mandelbrot(&p).unwrap();
    assert_eq!(w.len(), 4096);
    let r = w.len() as f64;
    let mean = w.z.iter().sum::<f64>() / r;
    let sum_w: f64 = (0..6).map(|n| 1e-3 * 0.6f64.powi(n)).sum();
    assert!((mean - sum_w).abs() < 1e-15 * r, "{mean} vs {sum_w}");
    let phases = wm_phases(3, 6);
    for n in 0..6 {
        let k = p.k0 * 2f64.powi(n);
        let (mut c, mut s) = (0.0, 0.0);
        for (i, &z) in w.z.iter().enumerate() {
            let x = i as f64 * p.dx;
            c += z * (k * x).cos();
            s += z * (k * x).sin();
        }
        let amp = 2.0 * (c * c + s * s).sqrt() / r;
        let want = 1e-3 * 0.6f64.powi(n);
        assert!((amp - want).abs() < 1e-12, "n = {n}: {amp} vs {want}");
        // sin(kx + phi) = sin kx cos phi + cos kx sin phi: phase from the coefficients.
        let phi = (c).atan2(s);
        let d = (phi - phases[n as usize]).rem_euclid(2.0 * std::f64::consts::PI);
        assert!(
            !(1e-9..=2.0 * std::f64::consts::PI - 1e-9).contains(&d),
            "n = {n}: {phi}"
        );
    }
    assert!(w.z.iter().all(|v| *v >= 0.0 && *v <= 2.0 * sum_w));
    assert_eq!(weierstrass_mandelbrot(&p).unwrap(), w);
    // Above Nyquist: refused.
    let bad = WmParams { levels: 12, ..p };
    assert!(weierstrass_mandelbrot(&bad).is_err());
}
