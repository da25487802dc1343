//! scratch
use profile_core::read::ReadOptions;
use profile_core::read::stream::ProfileStream;
fn cpu(p: &str) -> f64 {
    let s = std::fs::read_to_string(p).unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}
fn main() {
    let path = std::path::PathBuf::from(std::env::args().nth(1).unwrap());
    let reps: usize = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(5);
    let opts = ReadOptions {
        dx: Some(1e-4),
        ..Default::default()
    };
    let (c0, t0, m0) = (
        cpu("/proc/self/stat"),
        std::time::Instant::now(),
        cpu("/proc/thread-self/stat"),
    );
    let mut n = 0;
    for _ in 0..reps {
        let mut s = ProfileStream::open(&path, &opts).unwrap().unwrap();
        let mut z = Vec::with_capacity(1 << 16);
        loop {
            z.clear();
            let k = s.read(&mut z, 1 << 16).unwrap();
            if k == 0 {
                break;
            }
            n += k;
        }
        s.finish(&mut z).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64() / reps as f64;
    let cpu_all = (cpu("/proc/self/stat") - c0) / reps as f64;
    let cpu_main = (cpu("/proc/thread-self/stat") - m0) / reps as f64;
    println!(
        "{} samples a read: wall {:.1} ms ({:.2} M/s), CPU all threads {:.1} ms, main thread {:.1} ms",
        n / reps,
        wall * 1e3,
        n as f64 / reps as f64 / wall / 1e6,
        cpu_all * 1e3,
        cpu_main * 1e3
    );
}
