//! The envelope search against its floors, a vectorised maximum over the same samples and a
//! copy of them into fresh memory (the copy that [`decompose`] puts in its result, which
//! [`decompose_owned`] avoids), and against the level-by-level reference implementation it
//! replaced.
//!
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use envelope::{EnvelopeParams, LevelSpec, decompose, decompose_owned, reference};
use profile_core::Profile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A rough road-like profile at 0.1 mm: a random walk plus white roughness, seeded.
fn profile(samples: usize) -> Profile {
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

/// The maximum of the samples with eight independent accumulators, which the compiler turns
/// into packed maxima: one streaming pass at memory speed, the floor of any search over
/// the samples.
fn vector_max(z: &[f64]) -> f64 {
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

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("envelope_search");
    group.sample_size(10);
    for samples in [100_000usize, 1_000_000, 10_000_000] {
        let p = profile(samples);
        group.throughput(Throughput::Elements(samples as u64));
        // 0.2 m coarsest search at 0.1 mm: q_0 = 2048, 12 levels
        let params = EnvelopeParams {
            levels: LevelSpec::Coarsest(0.2),
            detrend: false,
            ..Default::default()
        };
        group.bench_with_input(BenchmarkId::new("decompose", samples), &p, |b, p| {
            b.iter(|| decompose(black_box(p), &params).unwrap().levels.len())
        });
        // the profile cloned outside the timing, one clone per run
        group.bench_with_input(BenchmarkId::new("decompose_owned", samples), &p, |b, p| {
            b.iter_batched(
                || p.clone(),
                |p| decompose_owned(p, &params).unwrap().levels.len(),
                BatchSize::PerIteration,
            )
        });
        group.bench_with_input(BenchmarkId::new("reference", samples), &p, |b, p| {
            b.iter(|| {
                reference::decompose(black_box(p), &params)
                    .unwrap()
                    .levels
                    .len()
            })
        });
        group.bench_with_input(BenchmarkId::new("vector_max", samples), &p, |b, p| {
            b.iter(|| vector_max(black_box(&p.z)))
        });
        // the samples copied into freshly allocated memory (page faults included), as the
        // borrowing decomposition's result must hold them
        group.bench_with_input(BenchmarkId::new("copy", samples), &p, |b, p| {
            b.iter(|| black_box(&p.z).clone())
        });
        group.bench_with_input(BenchmarkId::new("streaming_max", samples), &p, |b, p| {
            b.iter(|| black_box(&p.z).iter().cloned().fold(f64::MIN, f64::max))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
