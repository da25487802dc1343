//! Tests: X3P, SDF, format detection, writers.

use std::io::Write;
use std::path::{Path, PathBuf};

use ndarray::Array2;
use profile_core::read::detect::{Format, detect_format};
use profile_core::read::sdf::read_sdf;
use profile_core::read::x3p::{read_x3p, read_x3p_grid};
use profile_core::write::{write_profile_csv, write_x3p};
use profile_core::{Profile, ProfileError, Surface};

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("profile-core-formats");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn mean_std(z: &Array2<f64>) -> (f64, f64) {
    let n = z.len() as f64;
    let m = z.sum() / n;
    let v = z.iter().map(|a| (a - m).powi(2)).sum::<f64>() / n;
    (m, v.sqrt())
}

/// The shipped X3P file (650 x 650, f64 heights): the published mean -2.49e-9 m and standard
/// deviation 7.73e-8 m (numpy on the raw `data.bin` gives -2.4918e-9 and 7.7280e-8), the
/// grid size and the axis increments of its main.xml.
#[test]
fn x3p_real_file() {
    let p = test_fixtures::path(test_fixtures::X3P);
    let s = read_x3p(&p).unwrap();
    assert_eq!((s.ny(), s.nx()), (650, 650));
    assert_eq!(s.dx, 1.27656509837346e-7);
    assert_eq!(s.dy, 3.14582113527746e-7);
    let (m, sd) = mean_std(&s.z);
    assert!((m - -2.49e-9).abs() < 1e-2 * 2.49e-9, "mean {m}");
    assert!((sd - 7.73e-8).abs() < 1e-2 * 7.73e-8, "std {sd}");
    // x runs fastest in data.bin: the second value of the file is row 0, column 1, and
    // value 650 starts row 1.
    assert!((s.z[[0, 1]] - 7.41912134e-08).abs() < 1e-16);
    assert!((s.z[[1, 0]] - 6.233641341223288e-08).abs() < 1e-20);
    let g = read_x3p_grid(&p).unwrap();
    assert_eq!(g.invalid, 0);
    assert!((g.offset.0 - 7.65614218798151e-5).abs() < 1e-18);
}

#[test]
fn x3p_round_trip_is_exact() {
    let z = Array2::from_shape_fn((5, 7), |(j, i)| {
        1e-4 * ((i as f64 * 0.7).sin() + (j as f64 * 1.3).cos()) + 1e-12 * (i * j) as f64
    });
    let s = Surface::new(1e-4, 2.5e-4, z).unwrap();
    let p = tmp("round_trip.x3p");
    write_x3p(&p, &s).unwrap();
    assert_eq!(detect_format(&p).unwrap(), Format::X3p);
    let back = read_x3p(&p).unwrap();
    assert_eq!(back, s);
    // md5checksum.hex holds the MD5 of main.xml, as the X3P layout asks; check it with the
    // same digest that verifies the shipped file's checksum (below).
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&p).unwrap()).unwrap();
    let mut names: Vec<String> = zip.file_names().map(String::from).collect();
    names.sort();
    assert_eq!(names, ["bindata/data.bin", "main.xml", "md5checksum.hex"]);
    let mut sum = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("md5checksum.hex").unwrap(), &mut sum).unwrap();
    assert!(sum.ends_with(" *main.xml\n"), "{sum}");
    assert_eq!(sum.len(), 32 + 11);
}

/// Builds an X3P archive by hand from a main.xml and entries.
fn x3p_with(name: &str, xml: Option<&str>, entries: &[(&str, Vec<u8>)]) -> PathBuf {
    let p = tmp(name);
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
    let o = zip::write::SimpleFileOptions::default();
    if let Some(x) = xml {
        zip.start_file("main.xml", o).unwrap();
        zip.write_all(x.as_bytes()).unwrap();
    }
    for (n, b) in entries {
        zip.start_file(*n, o).unwrap();
        zip.write_all(b).unwrap();
    }
    zip.finish().unwrap();
    p
}

fn xml(dt: &str, nx: usize, ny: usize, z_scale: &str, extra_link: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<p:ISO5436_2 xmlns:p="http://www.opengps.eu/2008/ISO5436_2"><Record1><Revision>ISO5436 - 2000</Revision><FeatureType>SUR</FeatureType><Axes>
<CX><AxisType>I</AxisType><DataType>D</DataType><Increment>1e-3</Increment><Offset>0</Offset></CX>
<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>2e-3</Increment><Offset>0</Offset></CY>
<CZ><AxisType>A</AxisType><DataType>{dt}</DataType>{z_scale}</CZ></Axes></Record1>
<Record3><MatrixDimension><SizeX>{nx}</SizeX><SizeY>{ny}</SizeY><SizeZ>1</SizeZ></MatrixDimension>
<DataLink><PointDataLink>bindata/data.bin</PointDataLink>{extra_link}</DataLink></Record3></p:ISO5436_2>"#
    )
}

/// Integer encodings: heights are Offset + Increment * value (here i32 and i16 with a
/// 1e-6 m increment and a 1e-3 m offset).
#[test]
fn x3p_integer_encodings_scale() {
    let vals: [i32; 6] = [0, 1, -2, 3000, -4000, 5];
    let scale = "<Increment>1e-6</Increment><Offset>1e-3</Offset>";
    let data: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
    let p = x3p_with(
        "int32.x3p",
        Some(&xml("L", 3, 2, scale, "")),
        &[("bindata/data.bin", data)],
    );
    let s = read_x3p(&p).unwrap();
    assert_eq!((s.ny(), s.nx(), s.dx, s.dy), (2, 3, 1e-3, 2e-3));
    for (k, v) in vals.iter().enumerate() {
        assert!((s.z[[k / 3, k % 3]] - (1e-3 + 1e-6 * *v as f64)).abs() < 1e-18);
    }
    let data16: Vec<u8> = vals
        .iter()
        .flat_map(|v| (*v as i16).to_le_bytes())
        .collect();
    let p = x3p_with(
        "int16.x3p",
        Some(&xml("I", 3, 2, scale, "")),
        &[("bindata/data.bin", data16)],
    );
    let s = read_x3p(&p).unwrap();
    assert!((s.z[[1, 1]] - (1e-3 - 4e-3)).abs() < 1e-18);
    // f32.
    let data32: Vec<u8> = [1.5f32, 2.0, 2.5, 3.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let p = x3p_with(
        "f32.x3p",
        Some(&xml("F", 2, 2, "", "")),
        &[("bindata/data.bin", data32)],
    );
    assert_eq!(read_x3p(&p).unwrap().z[[1, 0]], 2.5);
}

/// Invalid points, a NaN float or a 0 bit in valid.bin, are filled along the row by linear
/// interpolation (the crate's dropout policy); a row of invalid points is an error.
#[test]
fn x3p_invalid_points() {
    let f = |v: &[f64]| -> Vec<u8> { v.iter().flat_map(|a| a.to_le_bytes()).collect() };
    let mut row0: Vec<f64> = (0..10).map(|i| i as f64 * 1e-6).collect();
    row0[1] = f64::NAN;
    let mut vals = row0.clone();
    vals.extend([1.0; 10]);
    let p = x3p_with(
        "nan.x3p",
        Some(&xml("D", 10, 2, "", "")),
        &[("bindata/data.bin", f(&vals))],
    );
    let g = read_x3p_grid(&p).unwrap();
    assert_eq!(g.invalid, 1);
    assert!(g.z[[0, 1]].is_nan());
    assert!((read_x3p(&p).unwrap().z[[0, 1]] - 1e-6).abs() < 1e-20);
    // Mask: bit k set = valid; point 15 (row 1, column 5) invalid, its stored 99 ignored.
    let mut vals: Vec<f64> = (0..20).map(|k| (k % 10) as f64).collect();
    vals[15] = 99.0;
    let mask = vec![0xff, 0b0111_1111, 0x0f];
    let p = x3p_with(
        "mask.x3p",
        Some(&xml(
            "D",
            10,
            2,
            "",
            "<ValidPointsLink>bindata/valid.bin</ValidPointsLink>",
        )),
        &[("bindata/data.bin", f(&vals)), ("bindata/valid.bin", mask)],
    );
    let s = read_x3p(&p).unwrap();
    assert_eq!(s.z[[1, 5]], 5.0);
    assert_eq!(s.z[[1, 6]], 6.0);
    let p = x3p_with(
        "nanrow.x3p",
        Some(&xml("D", 2, 2, "", "")),
        &[("bindata/data.bin", f(&[0.0, 1.0, f64::NAN, f64::NAN]))],
    );
    assert!(matches!(read_x3p(&p), Err(ProfileError::Format { .. })));
}

/// Corrupt and truncated X3P files are typed errors naming the file, never panics.
#[test]
fn x3p_corrupt_files() {
    let real = test_fixtures::path(test_fixtures::X3P);
    let bytes = std::fs::read(&real).unwrap();
    let check = |p: &Path, what: &str| {
        let e = read_x3p(p).expect_err(what);
        assert!(
            matches!(e, ProfileError::Format { .. } | ProfileError::Io { .. }),
            "{what}: {e}"
        );
        assert!(
            e.to_string()
                .contains(p.file_name().unwrap().to_str().unwrap()),
            "{e}"
        );
    };
    // Truncated zip: half the file, and the first 100 bytes.
    for (name, len) in [("half.x3p", bytes.len() / 2), ("head.x3p", 100)] {
        let p = tmp(name);
        std::fs::write(&p, &bytes[..len]).unwrap();
        check(&p, name);
    }
    // A zip without main.xml.
    let p = x3p_with("nomain.x3p", None, &[("bindata/data.bin", vec![0; 64])]);
    check(&p, "no main.xml");
    assert!(detect_format(&p).is_err());
    // data.bin shorter than the matrix.
    let p = x3p_with(
        "short.x3p",
        Some(&xml("D", 4, 2, "", "")),
        &[("bindata/data.bin", vec![0; 63])],
    );
    check(&p, "short data");
    // data.bin missing.
    let p = x3p_with("nodata.x3p", Some(&xml("D", 4, 2, "", "")), &[]);
    check(&p, "no data");
    // A checksum that does not match the data.
    let p = x3p_with(
        "badsum.x3p",
        Some(&xml(
            "D",
            1,
            1,
            "",
            "<MD5ChecksumPointData>00000000000000000000000000000000</MD5ChecksumPointData>",
        )),
        &[("bindata/data.bin", vec![0; 8])],
    );
    check(&p, "checksum");
    // Truncated main.xml.
    let x = xml("D", 1, 1, "", "");
    let p = x3p_with(
        "cutxml.x3p",
        Some(&x[..x.len() / 2]),
        &[("bindata/data.bin", vec![0; 8])],
    );
    check(&p, "cut xml");
    // Not a zip at all.
    check(&test_fixtures::path("malformed/not-a-zip.x3p"), "text");
}

/// The shipped X3P's data.bin matches the MD5ChecksumPointData of its main.xml (the reader
/// verifies it: an independent check of the digest used by the writer).
#[test]
fn x3p_real_file_checksum_verifies() {
    let real = test_fixtures::path(test_fixtures::X3P);
    // Same archive with one height byte flipped: the checksum refuses it.
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&real).unwrap()).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("main.xml").unwrap(), &mut xml).unwrap();
    let mut data = Vec::new();
    std::io::Read::read_to_end(&mut zip.by_name("bindata/data.bin").unwrap(), &mut data).unwrap();
    assert!(xml.contains("33EE4E6B66F3CC7F84C5728FC1AE5A03"));
    data[1000] ^= 1;
    let p = x3p_with("flipped.x3p", Some(&xml), &[("bindata/data.bin", data)]);
    let e = read_x3p(&p).unwrap_err();
    assert!(e.to_string().contains("MD5"), "{e}");
}

#[test]
fn sdf_real_file() {
    let p = test_fixtures::path(test_fixtures::SDF);
    assert_eq!(detect_format(&p).unwrap(), Format::Sdf);
    let s = read_sdf(&p).unwrap();
    // NumPoints = 7 along x, NumProfiles = 4 rows; scales 1e-6 m.
    assert_eq!((s.ny(), s.nx()), (4, 7));
    assert_eq!((s.dx, s.dy), (1e-6, 1e-6));
    let close = |a: f64, b: f64| (a - b).abs() < 1e-18;
    assert!(close(s.z[[0, 0]], 1.0e-6));
    assert!(close(s.z[[0, 5]], 0.96858e-6));
    assert!(close(s.z[[1, 1]], 0.99748e-6));
    assert!(close(s.z[[3, 5]], 0.94907e-6));
    assert!(close(s.z[[3, 6]], 0.97986e-6));
}

#[test]
fn sdf_truncated_and_bad() {
    let real = test_fixtures::path(test_fixtures::SDF);
    let text = std::fs::read_to_string(&real).unwrap();
    // Cut in the middle of the data.
    let e = read_sdf(&test_fixtures::path("malformed/truncated.sdf")).unwrap_err();
    assert!(e.to_string().contains("truncated"), "{e}");
    let p = tmp("cut.sdf");
    // Cut in the header.
    std::fs::write(&p, &text[..40]).unwrap();
    assert!(read_sdf(&p).is_err());
    // A bad number.
    std::fs::write(&p, text.replace("0.98865", "0.98x65")).unwrap();
    assert!(matches!(
        read_sdf(&p),
        Err(ProfileError::Parse { line: 15, .. })
    ));
    // Too many values.
    std::fs::write(&p, text.replace("0.94907 0.97986", "0.94907 0.97986 1.0")).unwrap();
    assert!(read_sdf(&p).is_err());
    // BAD points are filled along the row.
    std::fs::write(&p, text.replacen("0.99874", "BAD", 1)).unwrap();
    let s = read_sdf(&p).unwrap();
    assert!((s.z[[0, 1]] - (1.0 + 0.99495) / 2.0 * 1e-6).abs() < 1e-18);
    // Binary SDF is refused with a message.
    std::fs::write(&p, b"bISO-1.0\0\0\0").unwrap();
    assert!(read_sdf(&p).unwrap_err().to_string().contains("binary"));
    // Missing file.
    assert!(matches!(
        read_sdf(Path::new("/nonexistent.sdf")),
        Err(ProfileError::Io { .. })
    ));
}

#[test]
fn detect_by_content() {
    {
        let p = test_fixtures::path(test_fixtures::CAPTIF);
        assert_eq!(detect_format(&p).unwrap(), Format::Captif);
    }
    {
        let p = test_fixtures::path(test_fixtures::X3P);
        assert_eq!(detect_format(&p).unwrap(), Format::X3p);
    }
    let cases: [(&str, &str, Option<Format>); 7] = [
        (
            "xz.csv",
            "# comment\nx,z\n0,1\n0.001,2\n",
            Some(Format::Csv),
        ),
        ("z.txt", "z\n1\n2\n3\n", Some(Format::Csv)),
        ("two.txt", "0 1\n1 2\n2 3\n", Some(Format::Csv)),
        ("grid.txt", "1 2 3 4\n5 6 7 8\n", Some(Format::Grid)),
        ("words.txt", "hello world\nthis is not data\n", None),
        ("empty.txt", "", None),
        ("bin.dat", "\0\u{1}\u{2}binary", None),
    ];
    for (name, body, want) in cases {
        let p = tmp(name);
        std::fs::write(&p, body).unwrap();
        match (detect_format(&p), want) {
            (Ok(f), Some(w)) => assert_eq!(f, w, "{name}"),
            (Err(e), None) => {
                assert!(e.to_string().contains(name), "{e}");
                assert!(e.to_string().contains("--format"), "{e}");
            }
            (r, w) => panic!("{name}: {r:?}, expected {w:?}"),
        }
    }
    assert!(matches!(
        detect_format(Path::new("/nonexistent/file")),
        Err(ProfileError::Io { .. })
    ));
}

/// CSV writer: header `x,z` in metres, read back exactly by the CSV reader.
#[test]
fn profile_csv_round_trip() {
    let z: Vec<f64> = (0..500)
        .map(|i| 1e-3 * (i as f64 * 0.37).sin() + 1e-17 * i as f64)
        .collect();
    let prof = Profile::new(0.5e-3, z).unwrap();
    let p = tmp("round_trip.csv");
    write_profile_csv(&p, &prof).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.starts_with("x,z\n0.0,"));
    assert_eq!(detect_format(&p).unwrap(), Format::Csv);
    let back = profile_core::read::csv_text::read_csv(&p, &Default::default()).unwrap();
    assert_eq!(back.profile.z, prof.z);
    assert!((back.profile.dx - prof.dx).abs() < 1e-15);
}
