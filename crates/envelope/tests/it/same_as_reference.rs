//! The shared-work decomposition (borrowing the profile or owning it) against the
//! level-by-level reference: bit for bit (compared through their JSON text, which round-trips
//! every f64 exactly and tells -0 from 0).

use envelope::{
    Decomposition, EnvelopeParams, LevelSpec, PeakRule, decompose, decompose_owned, reference,
};
use profile_core::Profile;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn text(d: &Decomposition) -> String {
    serde_json::to_string(d).unwrap()
}

fn assert_same(p: &Profile, params: &EnvelopeParams) {
    let fast = decompose(p, params).unwrap();
    let slow = reference::decompose(p, params).unwrap();
    assert_eq!(fast.levels.len(), slow.levels.len());
    for (f, s) in fast.levels.iter().zip(&slow.levels) {
        assert_eq!(
            serde_json::to_string(f).unwrap(),
            serde_json::to_string(s).unwrap()
        );
    }
    assert!(fast.registered_at == slow.registered_at);
    assert!(text(&fast) == text(&slow));
    // the heights given away instead of borrowed
    let owned = decompose_owned(p.clone(), params).unwrap();
    assert!(text(&owned) == text(&slow));
}

/// Heights with many ties (a few integer levels, zeros of both signs), smooth ones, and rough
/// continuous ones.
fn heights() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(-5.0e-3..5.0e-3f64, 3..3000),
        prop::collection::vec((-3i32..4).prop_map(|v| v as f64 * 1e-3), 3..3000),
        prop::collection::vec(prop_oneof![Just(0.0), Just(-0.0), Just(1e-3)], 3..500),
        (3usize..3000, 0.01..0.5f64)
            .prop_map(|(n, w)| (0..n).map(|r| (r as f64 * w).sin() * 1e-3).collect()),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn fast_equals_reference(
        z in heights(),
        levels in 0usize..14,
        ordered in any::<bool>(),
        detrend in any::<bool>(),
        keep in any::<bool>(),
    ) {
        let p = Profile::new(1e-4, z).unwrap();
        let params = EnvelopeParams {
            levels: LevelSpec::Levels(levels),
            detrend,
            keep_envelopes: keep,
            rule: if ordered { PeakRule::Ordered } else { PeakRule::MiddleThird },
        };
        assert_same(&p, &params);
    }
}

/// More levels than the profile has samples for: the coarse windows cover everything.
#[test]
fn levels_beyond_the_profile() {
    let z: Vec<f64> = (0..37).map(|r| ((r * 13) % 7) as f64).collect();
    let p = Profile::new(1.0, z).unwrap();
    for levels in [5, 6, 7, 20, 40] {
        for rule in [PeakRule::MiddleThird, PeakRule::Ordered] {
            let params = EnvelopeParams {
                levels: LevelSpec::Levels(levels),
                detrend: false,
                keep_envelopes: true,
                rule,
            };
            assert_same(&p, &params);
        }
    }
}

/// The bench's kind of profile (a random walk plus roughness at 0.1 mm), 12 levels, 300 000
/// samples.
#[test]
fn long_rough_profile() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut walk = 0.0f64;
    let z = (0..300_000)
        .map(|_| {
            walk = 0.995 * walk + rng.random_range(-1e-4..1e-4);
            walk + rng.random_range(-5e-4..5e-4)
        })
        .collect();
    let p = Profile::new(1e-4, z).unwrap();
    for rule in [PeakRule::MiddleThird, PeakRule::Ordered] {
        let params = EnvelopeParams {
            rule,
            ..EnvelopeParams::default()
        };
        assert_same(&p, &params);
    }
}

/// The CAPTIF fixture, both rules, with and without detrending.
#[test]
fn captif_fixture() {
    let path = test_fixtures::path(test_fixtures::CAPTIF);
    let p = profile_core::read::captif::read_captif(&path, &Default::default())
        .unwrap()
        .profile;
    for rule in [PeakRule::MiddleThird, PeakRule::Ordered] {
        for detrend in [true, false] {
            let params = EnvelopeParams {
                rule,
                detrend,
                ..EnvelopeParams::default()
            };
            assert_same(&p, &params);
        }
    }
}

/// A profile of several of the walk's chunks (2^20 samples each, walked in parallel and
/// their sums added in order): equal to the reference, which adds its terms in the same
/// chunks, and the same whatever the number of threads. Rough heights, and integer heights
/// with many ties (so that chunk ends fall on tied maxima).
#[test]
fn several_chunks_any_threads() {
    let samples = (2 << 20) + 12_345;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut walk = 0.0f64;
    let rough: Vec<f64> = (0..samples)
        .map(|_| {
            walk = 0.995 * walk + rng.random_range(-1e-4..1e-4);
            walk + rng.random_range(-5e-4..5e-4)
        })
        .collect();
    let ties: Vec<f64> = (0..samples)
        .map(|_| f64::from(rng.random_range(-2i32..3)) * 1e-3)
        .collect();
    for (z, levels) in [
        (rough.clone(), LevelSpec::Coarsest(0.2)),
        (rough, LevelSpec::Levels(1)),
        (ties.clone(), LevelSpec::Levels(9)),
        (ties, LevelSpec::Levels(0)),
    ] {
        let p = Profile::new(1e-4, z).unwrap();
        for rule in [PeakRule::MiddleThird, PeakRule::Ordered] {
            let params = EnvelopeParams {
                levels,
                rule,
                detrend: true,
                keep_envelopes: false,
            };
            assert_same(&p, &params);
            let in_pool = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                text(&pool.install(|| decompose(&p, &params).unwrap()))
            };
            assert!(in_pool(1) == in_pool(3), "{levels:?} {rule:?}");
        }
    }
}

/// A non-finite height in a profile of several chunks, in a chunk's first window, in the
/// window that ends the chunk before (which both chunks read) or deep in the last chunk:
/// refused with the index of the first one, as the reference does, never a panic.
#[test]
fn non_finite_in_several_chunks() {
    let samples = (2 << 20) + 777;
    let base: Vec<f64> = (0..samples)
        .map(|r| ((r * 7919) % 1009) as f64 * 1e-6)
        .collect();
    let params = EnvelopeParams {
        levels: LevelSpec::Coarsest(0.2),
        detrend: false,
        keep_envelopes: false,
        rule: PeakRule::MiddleThird,
    };
    for (bad, at) in [
        (f64::NAN, 1 << 20),
        (f64::INFINITY, (1 << 20) - 5),
        (f64::NEG_INFINITY, samples - 3),
    ] {
        let mut z = base.clone();
        z[at] = bad;
        z[samples - 1] = f64::NAN;
        let p = Profile { dx: 1e-4, z };
        for result in [decompose(&p, &params), reference::decompose(&p, &params)] {
            match result {
                Err(envelope::EnvelopeError::NonFinite { index }) => assert_eq!(index, at),
                other => panic!("{bad} at {at}: {:?}", other.map(|d| d.levels.len())),
            }
        }
    }
}
