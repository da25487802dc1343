//! Plausibility limits and memory budgets of the readers (`profile_core::limits`): every
//! hostile file of `fixtures/malformed/` is a typed one-line error naming the file, and a
//! seeded loop of mutated fixture files through every reader returns a typed error or
//! finite, plausible data, never a panic.

use std::path::{Path, PathBuf};

use profile_core::ProfileError;
use profile_core::limits::{MAX_HEIGHT_RANGE, MAX_SPACING, MIN_SPACING, check_road_length};
use profile_core::read::{ReadOptions, SurfaceData, Units, read_path};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fx(rel: &str) -> PathBuf {
    test_fixtures::path(rel)
}

fn err(rel: &str, opts: &ReadOptions) -> String {
    let path = fx(rel);
    let e = read_path(&path, opts).expect_err(rel);
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "{rel}: {msg}");
    let n = test_fixtures::message_len(&msg, &[&path.display().to_string()]);
    assert!(n < 300, "{rel}: {n} bytes without the path: {msg}");
    assert!(
        msg.contains(path.file_name().unwrap().to_str().unwrap()),
        "{rel}: {msg}"
    );
    msg
}

#[test]
fn wild_positions_are_refused_before_allocating() {
    let o = ReadOptions::default();
    let m = err("malformed/x-jump.csv", &o);
    assert!(m.contains("memory budget") && m.contains("100000 m"), "{m}");
    let m = err("malformed/x-1e300.csv", &o);
    assert!(m.contains("dx = 1e300") && m.contains("plausible"), "{m}");
    let m = err("malformed/captif-far-distance.dat", &o);
    assert!(m.contains("memory budget"), "{m}");
}

#[test]
fn wild_heights_are_refused_with_a_hint() {
    let o = ReadOptions::default();
    let m = err("malformed/z-1e308.csv", &o);
    assert!(m.contains("1e308"), "{m}");
    let m = err("malformed/z-1e9.csv", &o);
    assert!(m.contains("height") && m.contains("1.6e9"), "{m}");
    let m = err("malformed/z-millimetres.csv", &o);
    assert!(m.contains("--units mm"), "{m}");
    // The same file in millimetres is a road: a 6 mm range.
    let mm = ReadOptions {
        units: Units::Mm,
        ..ReadOptions::default()
    };
    let SurfaceData::Profile(p) = read_path(&fx("malformed/z-millimetres.csv"), &mm).unwrap()
    else {
        panic!("a profile")
    };
    let (lo, hi) = p
        .profile
        .z
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!((hi - lo - 6e-3).abs() < 1e-4, "{lo} {hi}");
}

#[test]
fn wild_header_scales_and_sizes_are_refused() {
    let o = ReadOptions::default();
    let m = err("malformed/sdf-xscale-1e308.sdf", &o);
    assert!(m.contains("dx = 1e308"), "{m}");
    let m = err("malformed/sdf-xscale-1e-320.sdf", &o);
    assert!(m.contains("dx = 1e-320"), "{m}");
    let m = err("malformed/sdf-huge-matrix.sdf", &o);
    assert!(m.contains("memory budget") && m.contains("1e12"), "{m}");
    let m = err("malformed/x3p-declares-2gib.x3p", &o);
    assert!(
        m.contains("16384 x 16384") && m.contains("memory budget") && m.contains("GiB"),
        "{m}"
    );
    let m = err("malformed/x3p-increment-1e308.x3p", &o);
    assert!(m.contains("1e308"), "{m}");
}

#[test]
fn user_spacings_are_checked_against_the_limits() {
    for dx in [-1.0, 0.0, 1e-320, 1e-9, 0.5, f64::NAN] {
        let o = ReadOptions {
            dx: Some(dx),
            ..ReadOptions::default()
        };
        let e = read_path(&fx("text/headerless-z.txt"), &o).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, ProfileError::Implausible { name: "dx", .. }),
            "{dx}: {msg}"
        );
        let n = test_fixtures::message_len(&msg, &[]);
        assert!(n < 200, "{n} bytes: {msg}");
    }
    const { assert!(MIN_SPACING <= 1e-6 && MAX_SPACING >= 0.01) };
}

#[test]
fn short_profiles_state_the_minimum() {
    for (rel, samples) in [
        ("malformed/three-samples.csv", 3),
        ("malformed/twenty-samples.csv", 20),
    ] {
        let SurfaceData::Profile(m) = read_path(&fx(rel), &ReadOptions::default()).unwrap() else {
            panic!("a profile")
        };
        assert_eq!(m.profile.len(), samples);
        let e = check_road_length(&m.profile, 0.01).unwrap_err();
        // 4 stones of 10 mm at 0.2 mm: 200 samples.
        assert!(
            matches!(e, ProfileError::TooShortRoad { needed: 200, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("200 needed"), "{e}");
    }
}

/// Every file of the reader fixtures small enough to mutate quickly, and a head of the CAPTIF
/// scan.
fn seeds() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for dir in ["text", "crg", "sur", "formats", "malformed", "small"] {
        let d = test_fixtures::root().join(dir);
        let mut names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        names.sort();
        for p in names {
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            if name.ends_with(".md") || name == "LICENSE" {
                continue;
            }
            let bytes = std::fs::read(&p).unwrap();
            if bytes.len() <= 64 * 1024 {
                out.push((name, bytes));
            }
        }
    }
    let captif = std::fs::read(fx("captif/20211011_aylesbury_dec_station_0.dat")).unwrap();
    out.push(("captif-head.dat".into(), captif[..12_000].to_vec()));
    out
}

/// Tokens a hostile user types into numbers.
const WILD: &[&str] = &[
    "1e300",
    "-1e300",
    "1e308",
    "1e-320",
    "5e-324",
    "NaN",
    "inf",
    "-0",
    "1e9",
    "0",
    "-1",
    "18446744073709551616",
    "4294967295",
    "65535",
    "",
];

fn mutate(rng: &mut ChaCha8Rng, bytes: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..rng.random_range(1..4) {
        if b.is_empty() {
            b.extend_from_slice(b"1");
        }
        let at = rng.random_range(0..b.len());
        match rng.random_range(0..5) {
            0 => b[at] ^= 1 << rng.random_range(0..8),
            1 => b[at] = rng.random(),
            2 => b.truncate(at),
            3 => {
                // Replace the number (run of digits) around `at` by a wild token.
                let is_num = |c: u8| c.is_ascii_digit() || c == b'.' || c == b'e' || c == b'-';
                let (mut s, mut e) = (at, at);
                while s > 0 && is_num(b[s - 1]) {
                    s -= 1;
                }
                while e < b.len() && is_num(b[e]) {
                    e += 1;
                }
                let tok = WILD[rng.random_range(0..WILD.len())].as_bytes();
                b.splice(s..e, tok.iter().copied());
            }
            _ => {
                // Four bytes of a little-endian size field set to a large value.
                let v: u32 = [u32::MAX, 1 << 30, 1 << 16, 0][rng.random_range(0..4)];
                let end = (at + 4).min(b.len());
                b.splice(at..end, v.to_le_bytes());
            }
        }
    }
    b
}

pub(crate) fn check_data(name: &str, d: &SurfaceData) {
    let (dx, z): (f64, Vec<f64>) = match d {
        SurfaceData::Profile(m) => (m.profile.dx, m.profile.z.clone()),
        SurfaceData::Surface(s) => {
            assert!(s.dy.is_finite() && s.dy > 0.0, "{name}: dy {}", s.dy);
            (s.dx, s.z.iter().copied().collect())
        }
    };
    assert!((MIN_SPACING..=MAX_SPACING).contains(&dx), "{name}: dx {dx}");
    assert!(z.iter().all(|v| v.is_finite()), "{name}: non-finite height");
    let (lo, hi) = z
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(
        z.is_empty() || hi - lo <= MAX_HEIGHT_RANGE,
        "{name}: range {}",
        hi - lo
    );
}

/// Mutations of each seed file in [`mutated_fixture_files_give_typed_errors_or_plausible_data`].
const MUTATIONS: usize = 40;

/// Seeded and bounded: [`MUTATIONS`] mutations of every seed file, read by detection and as each
/// format; each read returns a typed error or plausible data, and never panics.
#[test]
fn mutated_fixture_files_give_typed_errors_or_plausible_data() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-readers");
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let formats = [
        None,
        Some(profile_core::read::Format::Csv),
        Some(profile_core::read::Format::Grid),
    ];
    let (mut ok, mut refused) = (0, 0);
    for (name, bytes) in seeds() {
        for k in 0..MUTATIONS {
            let m = mutate(&mut rng, &bytes);
            let path = dir.join(format!("{k}-{name}"));
            std::fs::write(&path, &m).unwrap();
            let opts = ReadOptions {
                format: formats[k % formats.len()],
                dx: (k % 2 == 0).then_some(1e-4),
                dy: Some(1e-3),
                ..ReadOptions::default()
            };
            let label = format!("{} ({k}, {:?})", path.display(), opts.format);
            let got = std::panic::catch_unwind(|| read_path(&path, &opts))
                .unwrap_or_else(|_| panic!("{label}: panicked"));
            match got {
                Ok(d) => {
                    check_data(&label, &d);
                    ok += 1;
                }
                Err(e) => {
                    let msg = e.to_string();
                    let n = test_fixtures::message_len(&msg, &[&path.display().to_string()]);
                    assert!(
                        !msg.is_empty() && n < test_fixtures::MESSAGE_LIMIT,
                        "{label}: {n} bytes: {msg}"
                    );
                    refused += 1;
                }
            }
        }
    }
    eprintln!("mutated reader inputs: {ok} read, {refused} refused");
    // Both outcomes occur: the loop exercises the readers, not only their first check.
    assert!(ok > 20 && refused > 50, "{ok} read, {refused} refused");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// Arbitrary bytes through every reader: a typed error or plausible data, never a panic.
    #[test]
    fn arbitrary_bytes_through_every_reader(
        bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..2048),
        text in "[0-9eE.,;+\\- \t\n]{0,400}",
    ) {
        use profile_core::read::Format;
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("proptest-readers");
        std::fs::create_dir_all(&dir).unwrap();
        for (k, content) in [bytes.clone(), text.into_bytes()].into_iter().enumerate() {
            let path = dir.join(format!("input-{k}"));
            std::fs::write(&path, &content).unwrap();
            for format in [
                None,
                Some(Format::Csv),
                Some(Format::Captif),
                Some(Format::Grid),
                Some(Format::X3p),
                Some(Format::Sdf),
                Some(Format::Gwyddion),
                Some(Format::Sur),
                Some(Format::Crg),
            ] {
                let opts = ReadOptions {
                    format,
                    dx: Some(1e-4),
                    dy: Some(1e-3),
                    ..ReadOptions::default()
                };
                let got = std::panic::catch_unwind(|| read_path(&path, &opts));
                proptest::prop_assert!(got.is_ok(), "{format:?}: panicked on {content:?}");
                if let Ok(Ok(d)) = got {
                    check_data(&format!("{format:?}"), &d);
                }
            }
        }
    }
}
