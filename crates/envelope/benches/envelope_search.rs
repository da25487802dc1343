//! The envelope search against its floors, a vectorised maximum over the same samples and a
//! copy of them into fresh memory (the copy that [`decompose`] puts in its result, which
//! [`decompose_owned`] avoids), and against the level-by-level reference implementation it
//! replaced.
//!
//! `cargo bench -p envelope --bench envelope_search -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use envelope::{decompose, decompose_owned, reference};

mod common;
use common::{params, profile, vector_max, vector_max_parallel};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("envelope_search");
    group.sample_size(10);
    for samples in [100_000usize, 1_000_000, 10_000_000] {
        let p = profile(samples);
        group.throughput(Throughput::Elements(samples as u64));
        let params = params();
        // The headline case: the profile given away (cloned outside the timing, one clone per
        // run), as a survey's segments are.
        group.bench_with_input(BenchmarkId::new("decompose_owned", samples), &p, |b, p| {
            b.iter_batched(
                || p.clone(),
                |p| decompose_owned(p, &params).unwrap().levels.len(),
                BatchSize::PerIteration,
            )
        });
        // the profile borrowed: its heights copied into the result
        group.bench_with_input(BenchmarkId::new("decompose", samples), &p, |b, p| {
            b.iter(|| decompose(black_box(p), &params).unwrap().levels.len())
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
        // the same on every core, the floor of the decomposition's parallel chunks
        group.bench_with_input(
            BenchmarkId::new("vector_max_parallel", samples),
            &p,
            |b, p| b.iter(|| vector_max_parallel(black_box(&p.z))),
        );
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
