//! Belt dynamics bench: 50 km/h on a belt grid of 1 mm along x over 1 m (1001
//! nodes) and 14 strips across (14,014 unknowns), dt = 1 mm / c_r = 72 us, so 1 s of
//! rolling is 13,889 steps. Per-step costs of the linear 2-D variant (constant factor), the
//! moving-stiffness 2-D and 1-D variants (numeric refactorization per step), and the floor:
//! one pair of sparse triangular solves with the factor of that grid; the linear 2-D step by
//! the modal fast path (cosine modes across, tridiagonal solves along); and 0.1 s of rolling
//! end to end through `run_dynamics` with either solver; the moving-stiffness steps with the
//! twisted block factorization and on the split belt (cosine modes outside the patch, strips
//! inside it), and 1 s of the moving 2-D belt end to end on the split belt. faer runs
//! sequentially (one core).
//!
//! Run: `cargo bench -p tyre-fd --bench belt_dynamics`. The figures measured are stated in
//! the docs of `tyre_fd::dynamics`.

use std::hint::black_box;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use contact_mech::TyreParams;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tyre_fd::dynamics::belt::{Belt, BeltGrid, BeltPhysics};
use tyre_fd::dynamics::modal::ModalBelt;
use tyre_fd::dynamics::split::SplitBelt;
use tyre_fd::dynamics::{
    BeltSolver, DynamicsInput, DynamicsParams, DynamicsVariant, Track, run_dynamics,
};
use tyre_fd::penetration::penetration;

const DX: f64 = 1e-3;
const NX: usize = 1001;
const NQ: usize = 14;
const SPEED: f64 = 50.0 / 3.6;

/// Seeded synthetic short-wavelength road (peaks 2-10 mm wide, tips up to 0.4 mm apart in
/// height), w_NL <= 0.
fn road(len: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut w = vec![-1e-3f64; len];
    let mut i = 0;
    while i < len {
        let half = rng.random_range(1..5usize);
        let h: f64 = rng.random_range(0.0..4e-4);
        for k in 0..=2 * half {
            if i + k < len {
                let s = (k as f64 - half as f64) / half as f64;
                w[i + k] = w[i + k].max(-h - 6e-4 * s * s);
            }
        }
        i += 2 * half + rng.random_range(0..3usize);
    }
    w
}

/// Static envelope (parabola, 0.1 m patch, 0.4 mm deep) on the belt grid.
fn envelope(x: &[f64]) -> Vec<f64> {
    x.iter()
        .map(|&xi| (4e-4 * (1.0 - (xi / 0.05).powi(2))).max(0.0))
        .collect()
}

struct Setup {
    grid: BeltGrid,
    phys: BeltPhysics,
    dt: f64,
    kd: Vec<f64>,
    /// First and one-past-last x row of the patch (where the load can be non-zero).
    patch: (usize, usize),
    loads: Vec<Vec<f64>>,
    kcs: Vec<Vec<f64>>,
}

fn setup(ny: usize) -> Setup {
    let tyre = TyreParams::default();
    let p = DynamicsParams::default();
    let x: Vec<f64> = (0..NX).map(|i| (i as f64 - (NX / 2) as f64) * DX).collect();
    let phys = BeltPhysics::of(&tyre, &p, &x);
    let dy = if ny == 1 {
        tyre.width
    } else {
        tyre.strip_width
    };
    let grid = BeltGrid {
        nx: NX,
        ny,
        dx: DX,
        dy,
    };
    let ws = envelope(&x);
    let e = tyre.e_star() / tyre.strip_width;
    let mut kd = vec![0.0; grid.len()];
    for i in 0..NX {
        if ws[i] > 0.0 {
            for j in 0..ny {
                kd[i * ny + j] = 1.5e9;
            }
        }
    }
    let tracks: Vec<Vec<f64>> = (0..ny).map(|q| road(20_000, q as u64)).collect();
    let mut loads = Vec::new();
    let mut kcs = Vec::new();
    let mut wr = vec![0.0; NX];
    for step in 0..64 {
        let mut f = vec![0.0; grid.len()];
        let mut k = vec![0.0; grid.len()];
        for (q, t) in tracks.iter().enumerate() {
            penetration(t, step, &ws, &mut wr);
            for i in 0..NX {
                f[i * ny + q] = e * wr[i];
                k[i * ny + q] = if wr[i] > 0.0 { e } else { 0.0 };
            }
        }
        loads.push(f);
        kcs.push(k);
    }
    let first = ws.iter().position(|&w| w > 0.0).unwrap();
    let last = ws.iter().rposition(|&w| w > 0.0).unwrap() + 1;
    Setup {
        grid,
        phys,
        dt: DX / SPEED,
        kd,
        patch: (first, last),
        loads,
        kcs,
    }
}

fn bench(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let s = setup(NQ);
    let n = s.grid.len();
    let zero = vec![0.0; n];

    let mut lin = Belt::new(s.grid, s.phys.clone(), s.dt, Some(&s.kd)).unwrap();
    lin.set_state(&zero, &zero, &s.loads[0], None).unwrap();
    let mut k = 0;
    c.bench_function("linear_2d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            lin.step(black_box(&s.loads[k]), None).unwrap();
        })
    });

    // The same linear 2-D step by the modal fast path (cosine modes across, 14 tridiagonal
    // systems along x), the load given on the patch rows only.
    let kd_x: Vec<f64> = s.kd.iter().step_by(NQ).copied().collect();
    let mut modal = ModalBelt::new(s.grid, &s.phys, s.dt, &kd_x).unwrap();
    modal.set_state(&zero, &zero, &s.loads[0]).unwrap();
    let (r0, r1) = s.patch;
    let mut k = 0;
    c.bench_function("modal_linear_2d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            modal
                .step(black_box(&s.loads[k][r0 * NQ..r1 * NQ]), r0)
                .unwrap();
        })
    });

    let mut rhs = s.loads[1].clone();
    c.bench_function("triangular_solve_pair_2d", |b| {
        b.iter(|| {
            lin.solve_in_place(black_box(&mut rhs));
        })
    });

    let mut mov = Belt::new(s.grid, s.phys.clone(), s.dt, None).unwrap();
    mov.set_state(&zero, &zero, &s.loads[0], Some(&s.kcs[0]))
        .unwrap();
    let mut k = 0;
    c.bench_function("moving_2d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            mov.step(black_box(&s.loads[k]), Some(&s.kcs[k])).unwrap();
        })
    });

    // The same moving-stiffness step with the twisted block factorization: only the patch
    // rows are refactored when the contact set changes.
    let mut blk = Belt::new_block(s.grid, s.phys.clone(), s.dt, None).unwrap();
    blk.set_state(&zero, &zero, &s.loads[0], Some(&s.kcs[0]))
        .unwrap();
    let mut k = 0;
    c.bench_function("block_moving_2d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            blk.step(black_box(&s.loads[k]), Some(&s.kcs[k])).unwrap();
        })
    });
    // The same moving-stiffness step on the split belt: the free belt outside the patch in
    // cosine modes, the patch rows by strips.
    let (r0, r1) = s.patch;
    let mut split = SplitBelt::new(s.grid, &s.phys, s.dt, &zero, s.patch).unwrap();
    split
        .set_state(&zero, &zero, &s.loads[0], Some(&s.kcs[0][r0 * NQ..r1 * NQ]))
        .unwrap();
    let mut k = 0;
    c.bench_function("split_moving_2d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            split
                .step(
                    black_box(&s.loads[k][r0 * NQ..r1 * NQ]),
                    Some(&s.kcs[k][r0 * NQ..r1 * NQ]),
                )
                .unwrap();
        })
    });
    eprintln!(
        "split belt: {} steps, {:.2} sweeps a step, contraction bound {:.3}",
        split.refactorizations(),
        split.sweeps() as f64 / split.refactorizations() as f64,
        split.contraction()
    );
    let mut rhs = s.loads[1].clone();
    c.bench_function("block_solve_2d", |b| {
        b.iter(|| {
            blk.solve_in_place(black_box(&mut rhs));
        })
    });

    let s1 = setup(1);
    let zero1 = vec![0.0; s1.grid.len()];
    let mut one = Belt::new(s1.grid, s1.phys.clone(), s1.dt, None).unwrap();
    one.set_state(&zero1, &zero1, &s1.loads[0], Some(&s1.kcs[0]))
        .unwrap();
    let mut k = 0;
    c.bench_function("moving_1d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            one.step(black_box(&s1.loads[k]), Some(&s1.kcs[k])).unwrap();
        })
    });
    let (q0, q1) = s1.patch;
    let mut one_s = SplitBelt::new(s1.grid, &s1.phys, s1.dt, &zero1, s1.patch).unwrap();
    one_s
        .set_state(&zero1, &zero1, &s1.loads[0], Some(&s1.kcs[0][q0..q1]))
        .unwrap();
    let mut k = 0;
    c.bench_function("split_moving_1d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            one_s
                .step(black_box(&s1.loads[k][q0..q1]), Some(&s1.kcs[k][q0..q1]))
                .unwrap();
        })
    });
    let mut one_b = Belt::new_block(s1.grid, s1.phys.clone(), s1.dt, None).unwrap();
    one_b
        .set_state(&zero1, &zero1, &s1.loads[0], Some(&s1.kcs[0]))
        .unwrap();
    let mut k = 0;
    c.bench_function("block_moving_1d_step", |b| {
        b.iter(|| {
            k = (k + 1) % 64;
            one_b
                .step(black_box(&s1.loads[k]), Some(&s1.kcs[k]))
                .unwrap();
        })
    });

    // End to end through the library entry point, penetration and outputs included: 1 s of
    // rolling (13,889 steps, 13.9 m of road) of the linear 2-D variant by the modal path,
    // 0.1 s (1,388 steps) by each solver, and 1 s of the moving 2-D variant.
    let tyre = TyreParams::default();
    let roads: Vec<Vec<f64>> = (0..NQ).map(|q| road(20_000, q as u64)).collect();
    let sx: Vec<f64> = (-300..=300).map(|k| k as f64 * 2.5e-4).collect();
    let sws = envelope(&sx);
    let skd = vec![1.5e9; sx.len()];
    let input = DynamicsInput {
        tracks: roads.iter().map(|r| Track { w_nl: r, start: 0 }).collect(),
        road_dx: DX,
        speed: SPEED,
        static_x: &sx,
        static_envelope: &sws,
        k_dynamic: &skd,
        static_pressure: &[],
        approach: 0.0,
        duration: 0.1,
        probes: vec![0.0],
        snapshots: vec![],
    };
    let stop = AtomicBool::new(false);
    // The moving-stiffness 2-D belt, 1 s end to end on the split belt (Auto).
    for (name, variant, solver, duration) in [
        (
            "linear_2d_run_1s",
            DynamicsVariant::Linear,
            BeltSolver::Auto,
            1.0,
        ),
        (
            "linear_2d_run_0.1s",
            DynamicsVariant::Linear,
            BeltSolver::Auto,
            0.1,
        ),
        (
            "linear_2d_run_0.1s_sparse",
            DynamicsVariant::Linear,
            BeltSolver::Sparse,
            0.1,
        ),
        (
            "moving_2d_run_1s",
            DynamicsVariant::TwoD,
            BeltSolver::Auto,
            1.0,
        ),
    ] {
        let p = DynamicsParams {
            solver,
            ..DynamicsParams::default()
        };
        let input = DynamicsInput {
            duration,
            ..input.clone()
        };
        c.bench_function(name, |b| {
            b.iter(|| run_dynamics(variant, &tyre, &p, &input, &stop, &mut |_, _| {}).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
