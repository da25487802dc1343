//! The streamed reader of long text profiles (`read::stream::ProfileStream`) on a survey of
//! 10^6 samples written as `x_mm,z_mm` CSV (about 19 MB, as `cargo xtask survey` writes):
//! samples parsed per second, and, for scale, `read_path` of the same file in memory.
//!
//! Run: `cargo bench -p profile-core --bench stream`.

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use profile_core::read::stream::ProfileStream;
use profile_core::read::{ReadOptions, read_path};

const SAMPLES: usize = 1_000_000;

fn survey() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("profile-core-bench");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("survey-1e6.csv");
    let mut text = String::from("x_mm,z_mm\n");
    for i in 0..SAMPLES {
        let u = (i as f64 * 0.618_033_988_7).fract();
        writeln!(text, "{:.1},{:.4}", i as f64 * 0.1, (u - 0.5) * 8.0).unwrap();
    }
    std::fs::write(&path, text).unwrap();
    path
}

fn bench(c: &mut Criterion) {
    let path = survey();
    let opts = ReadOptions {
        dx: Some(1e-4),
        ..Default::default()
    };
    let mut g = c.benchmark_group("stream_csv_1e6");
    g.sample_size(10);
    g.throughput(Throughput::Elements(SAMPLES as u64));
    g.bench_function("profile_stream", |b| {
        b.iter(|| {
            let mut s = ProfileStream::open(black_box(&path), &opts)
                .unwrap()
                .unwrap();
            let mut z = Vec::with_capacity(1 << 16);
            let mut n = 0;
            loop {
                z.clear();
                let k = s.read(&mut z, 1 << 16).unwrap();
                if k == 0 {
                    break;
                }
                n += k;
            }
            s.finish(&mut z).unwrap();
            n + z.len()
        })
    });
    g.bench_function("read_path_in_memory", |b| {
        b.iter(|| read_path(black_box(&path), &opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
