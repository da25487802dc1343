//! The case the envelope bench and the `cpu_time` example share: the profile, the
//! parameters and the vectorised floor.

use envelope::{EnvelopeParams, LevelSpec};
use profile_core::Profile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A rough road-like profile at 0.1 mm: a random walk plus white roughness, seeded.
pub fn profile(samples: usize) -> Profile {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut walk = 0.0f64;
    let z = (0..samples)
        .map(|_| {
            walk = 0.995 * walk + rng.random_range(-1e-4..1e-4);
            walk + rng.random_range(-5e-4..5e-4)
        })
        .collect();
    Profile::new(1e-4, z).unwrap()
}

/// 0.2 m coarsest search at 0.1 mm: `q_0` = 2048, 12 levels, no detrending.
pub fn params() -> EnvelopeParams {
    EnvelopeParams {
        levels: LevelSpec::Coarsest(0.2),
        detrend: false,
        ..Default::default()
    }
}

/// The maximum of the samples with eight independent accumulators, which the compiler turns
/// into packed maxima: one streaming pass at memory speed, the floor of any search over
/// the samples.
pub fn vector_max(z: &[f64]) -> f64 {
    let mut acc = [f64::NEG_INFINITY; 8];
    let chunks = z.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            acc[k] = if c[k] > acc[k] { c[k] } else { acc[k] };
        }
    }
    for (k, &v) in tail.iter().enumerate() {
        acc[k] = if v > acc[k] { v } else { acc[k] };
    }
    acc.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// [`vector_max`] over chunks of 2^20 samples in parallel (rayon), the floor of a pass that
/// uses every core, as the decomposition of a profile of several such chunks does.
#[allow(dead_code)]
pub fn vector_max_parallel(z: &[f64]) -> f64 {
    use rayon::prelude::*;
    z.par_chunks(1 << 20)
        .map(vector_max)
        .reduce(|| f64::NEG_INFINITY, f64::max)
}
