//! Tests: the readers of real-world text exports (units in headers, encodings, separators,
//! decimal comma, headerless columns, x,y,z points, gzip, stylus metadata), Gwyddion ASCII
//! and Digital Surf `.sur`, on the hand-made fixtures of `fixtures/text` and `fixtures/sur`
//! (values listed in `fixtures/README.md`).

use std::path::PathBuf;

use profile_core::read::decode::TextEncoding;
use profile_core::read::table::Separator;
use profile_core::read::{
    DropoutPolicy, Format, ReadOptions, ReadReport, SurfaceData, Units, detect_format,
    read_path_report,
};
use profile_core::{ProfileError, Surface};

fn fx(rel: &str) -> PathBuf {
    test_fixtures::path(rel)
}

/// The fixtures are a few samples long: a single dropout is a large fraction and gap.
fn lenient(opts: &ReadOptions) -> ReadOptions {
    ReadOptions {
        dropouts: DropoutPolicy {
            max_gap: 1.0,
            max_fraction: 0.5,
        },
        ..opts.clone()
    }
}

fn read(rel: &str, opts: &ReadOptions) -> (SurfaceData, ReadReport) {
    read_path_report(&fx(rel), &lenient(opts)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The profile of a file read with default options except `opts`.
fn profile(rel: &str, opts: &ReadOptions) -> (f64, Vec<f64>, ReadReport) {
    match read(rel, opts) {
        (SurfaceData::Profile(m), r) => (m.profile.dx, m.profile.z, r),
        (other, _) => panic!("{rel}: expected a profile, got {other:?}"),
    }
}

fn surface(rel: &str, opts: &ReadOptions) -> (Surface, ReadReport) {
    match read(rel, opts) {
        (SurfaceData::Surface(s), r) => (s, r),
        (other, _) => panic!("{rel}: expected a surface, got {other:?}"),
    }
}

/// Heights equal to `want` (in the file's unit) times `metres`, to rounding of the scaling.
fn assert_heights(got: &[f64], want: &[f64], metres: f64) {
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w * metres).abs() <= 1e-12 * metres * w.abs().max(1.0),
            "{got:?} vs {want:?} x {metres}"
        );
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs()
}

/// Three exports seen in practice: `X_(microns),y1`, UTF-16 `x in µm,y in µm`, one headerless
/// column.
#[test]
fn the_issues_three_files() {
    let (dx, z, r) = profile("text/microns-y1.csv", &ReadOptions::default());
    assert!(close(dx, 0.5e-6), "{dx}");
    assert_heights(&z, &[1.5, 2.5, -3.25, 4.0, 0.5], 1e-6);
    assert_eq!(r.units[0].unit, "µm");
    assert!(r.units[1].source.contains("one unit"), "{:?}", r.units);
    assert_eq!(r.encoding, Some(TextEncoding::Utf8));

    let (dx, z, r) = profile("text/utf16le-bom.csv", &ReadOptions::default());
    assert!(close(dx, 2e-6), "{dx}");
    assert_heights(&z, &[10.0, 20.0, -5.0, 0.0], 1e-6);
    assert_eq!(r.encoding, Some(TextEncoding::Utf16Le));
    assert_eq!(r.header.as_deref(), Some("x in µm,y in µm"));

    let p = fx("text/headerless-z.txt");
    let e = read_path_report(&p, &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("--dx"), "{e}");
    let opts = ReadOptions {
        dx: Some(0.25e-3),
        ..ReadOptions::default()
    };
    let (dx, z, r) = profile("text/headerless-z.txt", &opts);
    assert_eq!(dx, 0.25e-3);
    assert_heights(&z, &[0.001, 0.002, -0.001, 0.0005], 1.0);
    assert!(r.units[0].source.contains("--units m"), "{:?}", r.units);
}

#[test]
fn encodings_separators_and_decimal_commas() {
    // UTF-16 BE without a mark, tab separated, units in brackets, a NaN filled.
    let (dx, z, r) = profile("text/utf16be-tab.txt", &ReadOptions::default());
    assert!(close(dx, 1e-4), "{dx}");
    assert_heights(&z, &[0.25, 0.5, 0.75, 1.0], 1e-3);
    assert_eq!(r.encoding, Some(TextEncoding::Utf16Be));
    assert_eq!(r.separator, Some(Separator::Tab));
    assert_eq!(r.missing, 1);
    // UTF-8 with BOM, semicolons, decimal commas, German header `Höhe (mm)`.
    let (dx, z, r) = profile("text/semicolon-decimal-comma.csv", &ReadOptions::default());
    assert!(close(dx, 0.5e-3), "{dx}");
    assert_heights(&z, &[1.25, 1.5, -0.75, 2.0], 1e-3);
    assert_eq!(r.encoding, Some(TextEncoding::Utf8Bom));
    assert_eq!(r.separator, Some(Separator::Semicolon));
    assert!(r.decimal_comma);
    assert!(r.units[1].source.contains("Höhe"), "{:?}", r.units);
    // gzip, units `[nm]`.
    let (dx, z, r) = profile("text/nm.csv.gz", &ReadOptions::default());
    assert!(close(dx, 100e-9), "{dx}");
    assert_heights(&z, &[5.0, 7.0, 6.0, 8.0], 1e-9);
    assert!(r.gzip);
    assert_eq!(detect_format(&fx("text/nm.csv.gz")).unwrap(), Format::Csv);
    // Two headerless columns, whitespace, a comment; --units mm scales both.
    let opts = ReadOptions {
        units: Units::Mm,
        ..ReadOptions::default()
    };
    let (dx, z, _) = profile("text/headerless-xz.txt", &opts);
    assert!(close(dx, 1e-6), "{dx}");
    assert_heights(&z, &[0.001, 0.0012, 0.0008], 1e-3);
}

/// A stylus profilometer CSV: a metadata block, a header with three columns in µm and Å,
/// Latin-1 text with CRLF line ends.
#[test]
fn stylus_csv_with_a_metadata_block() {
    let (dx, z, r) = profile("text/stylus-latin1.csv", &ReadOptions::default());
    assert!(close(dx, 0.5e-6), "{dx}");
    assert_heights(&z, &[1200.0, 1300.0, 1250.0, -400.0, 900.0], 1e-10);
    assert_eq!(r.encoding, Some(TextEncoding::Latin1));
    assert_eq!(r.metadata_lines, 9);
    assert_eq!(r.header_line, Some(11));
    assert!(r.metadata[3].starts_with("Scan Length"), "{:?}", r.metadata);
    assert!(
        r.columns
            .iter()
            .any(|c| c.contains("Normal Profile") && c.contains("ignored")),
        "{:?}",
        r.columns
    );
}

/// Three headerless columns on a grid, shuffled, one node missing (filled along x).
#[test]
fn xyz_points_make_a_surface() {
    let opts = ReadOptions {
        units: Units::Mm,
        ..ReadOptions::default()
    };
    let (s, r) = surface("text/xyz-points.txt", &opts);
    assert_eq!((s.ny(), s.nx()), (3, 4));
    assert!(
        close(s.dx, 0.5e-3) && close(s.dy, 1e-3),
        "{} {}",
        s.dx,
        s.dy
    );
    for j in 0..3 {
        for i in 0..4 {
            // z = 10 j + i mm; the missing node (1, 2) is the mean of its neighbours.
            let want = (10 * j + i) as f64 * 1e-3;
            assert!((s.z[[j, i]] - want).abs() < 1e-15, "{j} {i}");
        }
    }
    assert_eq!(r.missing, 1);
    // A repeated node names its line.
    let p = std::env::temp_dir().join("profile-core-readers-dup.txt");
    std::fs::write(&p, "0 0 1\n1 0 2\n0 1 3\n1 1 4\n1 1 5\n").unwrap();
    match read_path_report(
        &p,
        &ReadOptions {
            format: Some(Format::Csv),
            ..ReadOptions::default()
        },
    ) {
        // Not a lattice of distinct nodes: read as three-column grid rows, which need --dx.
        Err(ProfileError::Format { message, .. }) => assert!(message.contains("--dx"), "{message}"),
        other => panic!("{other:?}"),
    }
    std::fs::write(&p, "x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n1,1,5\n").unwrap();
    match read_path_report(&p, &ReadOptions::default()) {
        Err(ProfileError::Parse {
            line: 6, message, ..
        }) => {
            assert!(message.contains("line 5"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn gwyddion_ascii_exports() {
    assert_eq!(
        detect_format(&fx("text/gwyddion.txt")).unwrap(),
        Format::Gwyddion
    );
    let (s, r) = surface("text/gwyddion.txt", &ReadOptions::default());
    assert_eq!((s.ny(), s.nx()), (3, 4));
    // Width 2 mm over 4 columns, Height 1.5 mm over 3 rows.
    assert!(close(s.dx, 0.5e-3) && close(s.dy, 0.5e-3));
    assert!(close(s.z[[1, 2]], 2.2e-5));
    assert_eq!(r.units[2].unit, "m");
    // German labels, decimal comma, heights in µm.
    let (s, r) = surface("text/gwyddion-de.txt", &ReadOptions::default());
    assert!(close(s.dx, 0.5e-3) && close(s.dy, 0.25e-3));
    assert!(close(s.z[[1, 0]], 3.5e-6) && close(s.z[[0, 1]], 2.5e-6));
    assert!(r.decimal_comma);
    // A channel that is not a height is refused, naming the line.
    let p = std::env::temp_dir().join("profile-core-readers-gwy-v.txt");
    std::fs::write(
        &p,
        "# Channel: Phase\n# Width: 1 mm\n# Height: 1 mm\n# Value units: deg\n1\t2\n3\t4\n",
    )
    .unwrap();
    match read_path_report(&p, &ReadOptions::default()) {
        Err(ProfileError::Parse {
            line: 4, message, ..
        }) => {
            assert!(message.contains("not a length"), "{message}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn digital_surf_profiles_and_surfaces() {
    for rel in [
        "sur/profile-16bit.sur",
        "sur/surface-32bit.sur",
        "sur/surface-compressed.sur",
    ] {
        assert_eq!(detect_format(&fx(rel)).unwrap(), Format::Sur, "{rel}");
    }
    // Profile, 16-bit, dx = 0.5 µm, dz = 0.25 µm, one non-measured point (zmin - 2).
    let (dx, z, r) = profile("sur/profile-16bit.sur", &ReadOptions::default());
    assert!(close(dx, 0.5e-6));
    assert_heights(
        &z,
        &[100.0, 120.0, -50.0, 0.0, 30.0, 45.0, 60.0, 80.0],
        0.25e-6,
    );
    assert_eq!(r.missing, 1);
    assert_eq!(r.units[0].unit, "µm");
    // Surface, 32-bit, mm spacings, nm heights with a 1000 nm offset; the compressed twin
    // holds the same numbers.
    let (s, _) = surface("sur/surface-32bit.sur", &ReadOptions::default());
    assert_eq!((s.ny(), s.nx()), (3, 4));
    assert!(close(s.dx, 1.5e-3) && close(s.dy, 2.5e-3));
    for j in 0..3 {
        for i in 0..4 {
            assert!(
                close(s.z[[j, i]], (100 * j + i) as f64 * 1e-9 + 1e-6),
                "{j} {i}"
            );
        }
    }
    let (c, _) = surface("sur/surface-compressed.sur", &ReadOptions::default());
    assert_eq!(c, s);
    // Truncated data name the sizes.
    let e = read_path_report(&fx("malformed/truncated.sur"), &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    // A header field out of range is named.
    let mut b = std::fs::read(fx("sur/surface-32bit.sur")).unwrap();
    b[98] = 8;
    let p = std::env::temp_dir().join("profile-core-readers-bits.sur");
    std::fs::write(&p, &b).unwrap();
    let e = read_path_report(&p, &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("bits per point = 8"), "{e}");
}

/// Bad lines keep naming their line whatever the layout.
#[test]
fn bad_lines_are_named() {
    let dir = std::env::temp_dir();
    let cases = [
        ("bad1.csv", "x (mm);z (mm)\n0;1,5\n1;zwei\n2;3\n", 3),
        ("bad2.txt", "1.0\n2.0\nabc\n3.0\n", 3),
        ("bad3.csv", "x,z\n0,1\n1,2\n2,3,4\n", 4),
        ("bad4.csv", "x,z\n0,1\n1,2\n3 4 5\n", 4),
    ];
    for (name, text, line) in cases {
        let p = dir.join(format!("profile-core-readers-{name}"));
        std::fs::write(&p, text).unwrap();
        match read_path_report(
            &p,
            &ReadOptions {
                dx: Some(1e-3),
                ..ReadOptions::default()
            },
        ) {
            Err(ProfileError::Parse { line: l, .. }) => assert_eq!(l, line, "{name}"),
            other => panic!("{name}: {other:?}"),
        }
    }
}
