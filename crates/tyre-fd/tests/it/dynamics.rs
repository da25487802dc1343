//! Verification of the belt dynamics: free vibration against the dispersion
//! relation, the static limit, energy conservation and decay, 2-D reducing to 1-D, the
//! absorbing sponge, and typed errors.

use std::sync::atomic::AtomicBool;

use contact_mech::TyreParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tyre_fd::FdError;
use tyre_fd::dynamics::belt::{Belt, BeltGrid, BeltPhysics, static_displacement};
use tyre_fd::dynamics::modal::ModalBelt;
use tyre_fd::dynamics::split::SplitBelt;
use tyre_fd::dynamics::{
    BeltSolver, DynamicsInput, DynamicsParams, DynamicsVariant, Track, run_dynamics, sponge_profile,
};

const M: f64 = 10.0;
const N: f64 = 3e4;
const KW: f64 = 1.4e7;

fn undamped(ny_tension: f64) -> BeltPhysics {
    BeltPhysics {
        mass_per_area: M,
        tension_x: N,
        tension_y: ny_tension,
        sidewall_stiffness: KW,
        alpha: 0.0,
        beta: 0.0,
        sponge: Vec::new(),
    }
}

/// Simulated angular frequency of the standing wave `sin(m pi x / L) cos(p pi y / W)` on a
/// belt with fixed ends at x = 0, L and free edges at y = 0, W: the modal amplitude a_n is
/// an exact discrete eigen-solution, so cos(theta) is fitted by least squares from
/// a_{n+1} + a_{n-1} = 2 cos(theta) a_n over the run, and omega = theta / dt.
fn simulated_omega(intervals: usize, ny: usize, m: usize, p: usize, periods: f64) -> (f64, f64) {
    let len = 0.5;
    let width = 0.14;
    let dx = len / intervals as f64;
    let grid = BeltGrid {
        nx: intervals - 1,
        ny,
        dx,
        dy: width / ny as f64,
    };
    let phys = undamped(2e4);
    let kx = m as f64 * std::f64::consts::PI / len;
    let ky = p as f64 * std::f64::consts::PI / width;
    let omega = ((N * kx * kx + 2e4 * ky * ky + KW) / M).sqrt();
    let dt = dx / 55.0; // the time step scales with the grid
    let shape: Vec<f64> = (0..grid.len())
        .map(|k| {
            let (i, j) = (k / ny, k % ny);
            let x = (i + 1) as f64 * dx;
            let y = (j as f64 + 0.5) * grid.dy;
            (kx * x).sin() * (ky * y).cos()
        })
        .collect();
    let mut belt = Belt::new(grid, phys, dt, None).unwrap();
    let zero = vec![0.0; grid.len()];
    belt.set_state(&shape, &zero, &zero, None).unwrap();
    let norm: f64 = shape.iter().map(|s| s * s).sum();
    let steps = (periods * 2.0 * std::f64::consts::PI / omega / dt).ceil() as usize;
    let mut a = vec![1.0];
    for _ in 0..steps {
        belt.step(&zero, None).unwrap();
        let proj: f64 = belt
            .displacement()
            .iter()
            .zip(&shape)
            .map(|(u, s)| u * s)
            .sum::<f64>()
            / norm;
        a.push(proj);
    }
    let (mut num, mut den) = (0.0, 0.0);
    for n in 1..a.len() - 1 {
        num += a[n] * (a[n + 1] + a[n - 1]);
        den += 2.0 * a[n] * a[n];
    }
    let theta = (num / den).acos();
    // Closed-form prediction of the discrete scheme: FD eigenvalue, then Newmark's phase.
    let lam_x = 4.0 / (dx * dx) * (kx * dx / 2.0).sin().powi(2);
    let dy = grid.dy;
    let lam_y = 4.0 / (dy * dy) * (ky * dy / 2.0).sin().powi(2);
    let omega_h = ((N * lam_x + 2e4 * lam_y + KW) / M).sqrt();
    let omega_scheme = 2.0 / dt * (omega_h * dt / 2.0).atan();
    assert!(
        ((theta / dt) / omega_scheme - 1.0).abs() < 1e-9,
        "simulated {} vs scheme prediction {}",
        theta / dt,
        omega_scheme
    );
    (theta / dt, omega)
}

#[test]
fn free_vibration_matches_dispersion_relation_at_second_order() {
    // 1-D belt (one cell across), mode 3 on 0.5 m: f = 250 Hz.
    let mut errors = Vec::new();
    for intervals in [50, 100, 200, 400] {
        let (sim, exact) = simulated_omega(intervals, 1, 3, 0, 4.0);
        errors.push((sim - exact).abs() / exact);
    }
    eprintln!("1-D relative frequency errors: {errors:?}");
    assert!(errors[3] < 2e-4, "finest-grid error {}", errors[3]);
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.8..4.2).contains(&ratio),
            "error ratio per halving {ratio}"
        );
    }
}

#[test]
fn free_vibration_2d_includes_cross_tension() {
    // 2-D belt, mode (2, 1): the y mode cos(pi y / W) on free edges, N_y = 2e4.
    let mut errors = Vec::new();
    for (intervals, ny) in [(50, 7), (100, 14), (200, 28)] {
        let (sim, exact) = simulated_omega(intervals, ny, 2, 1, 3.0);
        errors.push((sim - exact).abs() / exact);
    }
    eprintln!("2-D relative frequency errors: {errors:?}");
    assert!(errors[2] < 1e-3, "finest-grid error {}", errors[2]);
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(
            (3.7..4.3).contains(&ratio),
            "error ratio per halving {ratio}"
        );
    }
}

#[test]
fn constant_load_settles_to_static_solution() {
    // Uniform pressure p0 on |x| <= a on a 2 m belt, default damping: after 0.6 s the belt is
    // at the static FD solution, and that matches the closed form
    // w = p0/K_w (1 - exp(-g a) cosh(g x)), g = sqrt(K_w/N), inside the loaded band.
    let dx = 5e-3;
    let nx = 399; // x_i = (i - 199) dx, ends at +-1 m
    let grid = BeltGrid {
        nx,
        ny: 1,
        dx,
        dy: 1.0,
    };
    let (alpha, beta) = DynamicsParams::default().rayleigh();
    let phys = BeltPhysics {
        alpha,
        beta,
        ..undamped(0.0)
    };
    let (p0, a) = (2e4, 0.2);
    let x: Vec<f64> = (0..nx).map(|i| (i as f64 - 199.0) * dx).collect();
    let load: Vec<f64> = x
        .iter()
        .map(|&xi| {
            if xi.abs() < a - 1e-12 {
                p0
            } else if (xi.abs() - a).abs() < 1e-12 {
                p0 / 2.0 // node on the load edge carries half its cell
            } else {
                0.0
            }
        })
        .collect();
    let dt = 1e-4;
    let mut belt = Belt::new(grid, phys.clone(), dt, None).unwrap();
    let zero = vec![0.0; nx];
    belt.set_state(&zero, &zero, &load, None).unwrap();
    for _ in 0..6000 {
        belt.step(&load, None).unwrap();
    }
    let w_static = static_displacement(&grid, &phys, &zero, &load).unwrap();
    let peak = w_static[199];
    let max_diff = belt
        .displacement()
        .iter()
        .zip(&w_static)
        .map(|(u, s)| (u - s).abs())
        .fold(0.0, f64::max);
    eprintln!("dynamic - static: {:.3e} of the peak", max_diff / peak);
    assert!(max_diff / peak < 1e-6);
    let g = (KW / N).sqrt();
    for &i in &[199usize, 199 + 20, 199 + 39] {
        let closed = p0 / KW * (1.0 - (-g * a).exp() * (g * x[i]).cosh());
        let rel = (w_static[i] - closed).abs() / closed;
        eprintln!(
            "x = {:.3}: static FD {:.6e}, closed form {:.6e}",
            x[i], w_static[i], closed
        );
        assert!(rel < 2e-4, "x = {}: relative error {rel}", x[i]);
    }
    // Far from the ends and deep inside the band, w = p0 / K_w.
    assert!((w_static[199] / (p0 / KW) - 1.0).abs() < 0.015);
}

fn random_state(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = (0..n).map(|_| rng.random_range(-1e-4..1e-4)).collect();
    let v = (0..n).map(|_| rng.random_range(-1e-2..1e-2)).collect();
    (u, v)
}

#[test]
fn energy_conserved_without_damping_and_decays_with_it() {
    let grid = BeltGrid {
        nx: 80,
        ny: 6,
        dx: 2e-3,
        dy: 0.01,
    };
    let n = grid.len();
    let kd: Vec<f64> = (0..n)
        .map(|k| {
            if (30..50).contains(&(k / 6)) {
                1.5e9
            } else {
                0.0
            }
        })
        .collect();
    let (u, v) = random_state(n, 7);
    let zero = vec![0.0; n];
    let dt = 2e-3 / 13.9;

    let mut belt = Belt::new(grid, undamped(3e4), dt, Some(&kd)).unwrap();
    belt.set_state(&u, &v, &zero, None).unwrap();
    let e0 = belt.energy();
    let mut worst: f64 = 0.0;
    for _ in 0..5000 {
        belt.step(&zero, None).unwrap();
        worst = worst.max((belt.energy() / e0 - 1.0).abs());
    }
    eprintln!("undamped relative energy drift over 5000 steps: {worst:.2e}");
    assert!(worst < 1e-13, "drift {worst}");

    // Damped (Rayleigh + a sponge on the last 20 nodes): the energy falls every step, by
    // exactly dt/4 (v_n + v_n+1)^T C (v_n + v_n+1) (times the cell area).
    let (alpha, beta) = DynamicsParams::default().rayleigh();
    let sponge: Vec<f64> = (0..80)
        .map(|i| {
            if i >= 60 {
                500.0 * ((i - 59) as f64 / 20.0).powi(2)
            } else {
                0.0
            }
        })
        .collect();
    let phys = BeltPhysics {
        alpha,
        beta,
        sponge: sponge.clone(),
        ..undamped(3e4)
    };
    let mut belt = Belt::new(grid, phys.clone(), dt, Some(&kd)).unwrap();
    belt.set_state(&u, &v, &zero, None).unwrap();
    let mut e_prev = belt.energy();
    let e_start = e_prev;
    let mut worst_balance: f64 = 0.0;
    let mut k0s = vec![0.0; n];
    for _ in 0..2000 {
        let v_old = belt.velocity().to_vec();
        belt.step(&zero, None).unwrap();
        let e = belt.energy();
        assert!(e < e_prev, "energy rose: {e_prev} -> {e}");
        let s: Vec<f64> = v_old
            .iter()
            .zip(belt.velocity())
            .map(|(a, b)| a + b)
            .collect();
        belt.apply_k0(&s, &mut k0s);
        let mut sc = 0.0;
        for k in 0..n {
            let damp = (alpha + sponge[k / 6]) * M;
            sc += s[k] * (damp * s[k] + beta * k0s[k]);
        }
        let predicted = dt / 4.0 * sc * grid.cell_area();
        worst_balance = worst_balance.max(((e_prev - e) - predicted).abs() / e_start);
        e_prev = e;
    }
    eprintln!(
        "damped: E_end/E_0 = {:.3e}, balance error {worst_balance:.2e}",
        e_prev / e_start
    );
    assert!(worst_balance < 1e-13, "balance {worst_balance}");
    assert!(e_prev / e_start < 0.5);
}

/// A deterministic synthetic short-wavelength road: peaks of a seeded random height and
/// spacing, w_NL <= 0.
fn synthetic_road(len: usize, dx: f64, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut w = vec![-1e-3f64; len];
    let mut i = 0usize;
    while i < len {
        let half = rng.random_range(2..6usize);
        let h: f64 = rng.random_range(0.0..4e-4);
        for k in 0..=2 * half {
            let idx = i + k;
            if idx >= len {
                break;
            }
            let s = (k as f64 - half as f64) * dx / (half as f64 * dx);
            w[idx] = w[idx].max(-h - 6e-4 * s * s);
        }
        i += 2 * half + rng.random_range(0..4usize);
    }
    w
}

struct Case {
    sx: Vec<f64>,
    ws: Vec<f64>,
    kd: Vec<f64>,
    road: Vec<f64>,
}

fn case(dx: f64) -> Case {
    let sx: Vec<f64> = (-100..=100).map(|k| k as f64 * 5e-4).collect();
    let ws = sx
        .iter()
        .map(|&x: &f64| (4e-4 * (1.0 - (x / 0.05).powi(2))).max(0.0))
        .collect();
    let kd = sx
        .iter()
        .map(|&x: &f64| if x.abs() < 0.05 { 1.5e9 } else { 0.0 })
        .collect();
    Case {
        sx,
        ws,
        kd,
        road: synthetic_road(4000, dx, 3),
    }
}

impl Case {
    /// The run of `tracks` (road at `dx`) at 50 km/h over this case's static solution, for
    /// `duration` seconds with `probes` and `snapshots`.
    fn input<'a>(
        &'a self,
        tracks: Vec<Track<'a>>,
        dx: f64,
        duration: f64,
        probes: Vec<f64>,
        snapshots: Vec<f64>,
    ) -> DynamicsInput<'a> {
        DynamicsInput {
            tracks,
            road_dx: dx,
            speed: 50.0 / 3.6,
            static_x: &self.sx,
            static_envelope: &self.ws,
            k_dynamic: &self.kd,
            static_pressure: &[],
            approach: 0.0,
            duration,
            probes,
            snapshots,
        }
    }
}

/// Asserts that two runs have the same steps, force and probe series to `rel` of their
/// largest values (the force must load the belt); returns the largest probe displacement.
fn same_series(
    a: &tyre_fd::dynamics::DynamicsResult,
    b: &tyre_fd::dynamics::DynamicsResult,
    rel: f64,
) -> f64 {
    assert_eq!(a.steps, b.steps);
    let fmax = a.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(fmax > 1.0, "the road must load the belt: max force {fmax}");
    for (x, y) in a.force.iter().zip(&b.force) {
        assert!((x - y).abs() <= rel * fmax, "{x} vs {y}");
    }
    let umax = a.displacement_probe[0]
        .iter()
        .fold(0.0f64, |m, u| m.max(u.abs()));
    assert!(umax > 0.0);
    for (pa, pb) in a.displacement_probe.iter().zip(&b.displacement_probe) {
        for (x, y) in pa.iter().zip(pb) {
            assert!((x - y).abs() <= rel * umax, "{x} vs {y}");
        }
    }
    umax
}

/// The default damping on `grid` (x centred on its middle node, N_y = 2e4 N/m) with end
/// sponges a quarter of the length long: the belt x nodes and the physics.
fn damped_belt(grid: &BeltGrid) -> (Vec<f64>, BeltPhysics) {
    let half = grid.nx / 2;
    let x: Vec<f64> = (0..grid.nx)
        .map(|i| (i as f64 - half as f64) * grid.dx)
        .collect();
    let length = (grid.nx - 1) as f64 * grid.dx;
    let p = DynamicsParams {
        domain_length: length,
        sponge_length: length / 4.0,
        ..DynamicsParams::default()
    };
    let (alpha, beta) = p.rayleigh();
    let phys = BeltPhysics {
        mass_per_area: M,
        tension_x: N,
        tension_y: 2e4,
        sidewall_stiffness: KW,
        alpha,
        beta,
        sponge: sponge_profile(&x, &p, (N / M).sqrt()),
    };
    (x, phys)
}

/// `run_dynamics` without cancellation or progress.
fn run_quiet(
    variant: DynamicsVariant,
    tyre: &TyreParams,
    params: &DynamicsParams,
    input: &DynamicsInput<'_>,
) -> Result<tyre_fd::dynamics::DynamicsResult, FdError> {
    run_dynamics(
        variant,
        tyre,
        params,
        input,
        &AtomicBool::new(false),
        &mut |_, _| {},
    )
}

fn small_params() -> DynamicsParams {
    DynamicsParams {
        domain_length: 0.4,
        sponge_length: 0.1,
        ..DynamicsParams::default()
    }
}

#[test]
fn two_d_with_identical_tracks_is_the_one_d_belt() {
    let dx = 2e-3;
    let c = case(dx);
    let nq = 5;
    let tyre = TyreParams {
        width: nq as f64 * 0.01,
        ..TyreParams::default()
    };
    let tracks = vec![
        Track {
            w_nl: &c.road,
            start: 17,
        };
        nq
    ];
    let input = c.input(tracks, dx, 0.02, vec![0.0, 0.03], vec![0.01]);
    let p = small_params();
    let one = run_quiet(DynamicsVariant::OneD, &tyre, &p, &input).unwrap();
    let two = run_quiet(DynamicsVariant::TwoD, &tyre, &p, &input).unwrap();
    // the default against the sparse Cholesky, moving stiffness: on this 2 mm grid (72 us
    // steps doubled) the split belt's contraction bound exceeds 0.25 and Auto takes the
    // block factor; the 1-D belt (nothing across, bound 0) runs split
    assert_eq!(two.solver, BeltSolver::Block);
    assert_eq!(one.solver, BeltSolver::Split);
    let sparse = DynamicsParams {
        solver: BeltSolver::Sparse,
        ..p.clone()
    };
    let two_sparse = run_quiet(DynamicsVariant::TwoD, &tyre, &sparse, &input).unwrap();
    same_series(&two_sparse, &two, 1e-10);
    assert_eq!(two_sparse.factorizations, two.factorizations);
    assert!(one.steps >= 138);
    let umax = same_series(&one, &two, 1e-9);
    // Every strip of the 2-D snapshot equals the 1-D belt.
    let (s1, s2) = (&one.snapshots[0].w, &two.snapshots[0].w);
    for i in 0..one.x.len() {
        for q in 0..nq {
            assert!((s2[i * nq + q] - s1[i]).abs() <= 1e-9 * umax);
        }
    }
    assert!(one.factorizations > 10, "the moving stiffness refactors");
}

#[test]
fn linear_variant_factors_once_and_different_tracks_differ() {
    let dx = 2e-3;
    let c = case(dx);
    let tyre = TyreParams {
        width: 0.04,
        ..TyreParams::default()
    };
    let tracks: Vec<Track> = (0..4)
        .map(|q| Track {
            w_nl: &c.road,
            start: 500 * q,
        })
        .collect();
    let input = c.input(tracks, dx, 0.01, vec![0.0], vec![]);
    let p = small_params();
    let lin = run_quiet(DynamicsVariant::Linear, &tyre, &p, &input).unwrap();
    assert_eq!(lin.factorizations, 1);
    assert!(lin.force.iter().all(|f| f.is_finite()));
    // Repeatable bit for bit.
    let again = run_quiet(DynamicsVariant::Linear, &tyre, &p, &input).unwrap();
    assert_eq!(lin.force, again.force);
    // Cancellation returns the (empty) run so far.
    let stop = AtomicBool::new(true);
    let cut = run_dynamics(
        DynamicsVariant::TwoD,
        &tyre,
        &p,
        &input,
        &stop,
        &mut |_, _| {},
    )
    .unwrap();
    assert!(!cut.completed);
    assert_eq!(cut.steps, 0);
}

#[test]
fn sponge_absorbs_a_pulse_launched_from_the_patch() {
    // A Gaussian pulse at the patch centre of a 1 m belt. Reference: the same belt 4 m long
    // without sponge, whose ends are too far for a reflection to return within 40 ms. The
    // difference in the central 0.5 m is what the ends reflect back.
    let dx = 2e-3;
    let dt = dx / 13.9;
    let steps = (0.04 / dt) as usize;
    let run = |len: f64, sponge_on: bool| -> (Vec<f64>, Vec<f64>, f64) {
        let nx = ((len / dx).round() as usize) | 1;
        let x: Vec<f64> = (0..nx).map(|i| (i as f64 - (nx / 2) as f64) * dx).collect();
        let p = DynamicsParams::default();
        let sponge = if sponge_on {
            sponge_profile(&x, &p, (N / M).sqrt())
        } else {
            Vec::new()
        };
        let phys = BeltPhysics {
            sponge,
            ..undamped(0.0)
        };
        let grid = BeltGrid {
            nx,
            ny: 1,
            dx,
            dy: 1.0,
        };
        let u0: Vec<f64> = x
            .iter()
            .map(|&xi| 1e-4 * (-(xi / 0.01).powi(2)).exp())
            .collect();
        let zero = vec![0.0; nx];
        let mut belt = Belt::new(grid, phys, dt, None).unwrap();
        belt.set_state(&u0, &zero, &zero, None).unwrap();
        let e0 = belt.energy();
        for _ in 0..steps {
            belt.step(&zero, None).unwrap();
        }
        (x, belt.displacement().to_vec(), e0)
    };
    let (xr, ur, e0) = run(4.0, false);
    let central = |x: &[f64], u: &[f64]| -> Vec<f64> {
        x.iter()
            .zip(u)
            .filter(|(xi, _)| xi.abs() <= 0.25)
            .map(|(_, ui)| *ui)
            .collect()
    };
    let reference = central(&xr, &ur);
    // Energy of the difference field in the centre (strain of K_w and tension, unit width).
    let diff_energy = |u: &[f64]| -> f64 {
        let d: Vec<f64> = u.iter().zip(&reference).map(|(a, b)| a - b).collect();
        let mut e = 0.0;
        for i in 0..d.len() {
            e += 0.5 * KW * d[i] * d[i] * dx;
            if i + 1 < d.len() {
                e += 0.5 * N * (d[i + 1] - d[i]).powi(2) / dx;
            }
        }
        e
    };
    let (xs, us, _) = run(1.0, true);
    let (xn, un, _) = run(1.0, false);
    let with_sponge = diff_energy(&central(&xs, &us)) / e0;
    let without = diff_energy(&central(&xn, &un)) / e0;
    eprintln!(
        "reflected strain energy in the centre / initial: sponge {with_sponge:.2e}, rigid ends {without:.2e}"
    );
    assert!(without > 0.05, "the rigid ends must reflect: {without}");
    assert!(with_sponge < 1e-4, "sponge {with_sponge}");
    assert!(
        with_sponge < 1e-3 * without,
        "sponge {with_sponge} vs rigid {without}"
    );
}

#[test]
fn bad_input_is_a_typed_error() {
    let dx = 2e-3;
    let c = case(dx);
    let tyre = TyreParams::default();
    let nan_road = vec![f64::NAN; 100];
    let base = DynamicsInput {
        tracks: vec![Track {
            w_nl: &c.road,
            start: 0,
        }],
        road_dx: dx,
        speed: 13.9,
        static_x: &c.sx,
        static_envelope: &c.ws,
        k_dynamic: &c.kd,
        static_pressure: &[],
        approach: 0.0,
        duration: 0.01,
        probes: vec![],
        snapshots: vec![],
    };
    let stop = AtomicBool::new(false);
    let p = small_params();
    let go = |i: &DynamicsInput, v, p: &DynamicsParams| {
        run_dynamics(v, &tyre, p, i, &stop, &mut |_, _| {}).unwrap_err()
    };
    let mut i = base.clone();
    i.speed = 0.0;
    assert!(matches!(
        go(&i, DynamicsVariant::OneD, &p),
        FdError::InvalidParameter { name: "speed", .. }
    ));
    let mut i = base.clone();
    i.tracks[0].w_nl = &nan_road;
    assert!(matches!(
        go(&i, DynamicsVariant::OneD, &p),
        FdError::NonFinite { .. }
    ));
    let mut i = base.clone();
    i.k_dynamic = &c.kd[..10];
    assert!(matches!(
        go(&i, DynamicsVariant::Linear, &p),
        FdError::InvalidParameter {
            name: "k_dynamic",
            ..
        }
    ));
    let short = DynamicsParams {
        domain_length: 0.25,
        sponge_length: 0.1,
        ..p.clone()
    };
    let e = go(&base, DynamicsVariant::TwoD, &short);
    assert!(
        matches!(
            e,
            FdError::InvalidParameter {
                name: "domain_length",
                ..
            }
        ),
        "{e}"
    );
    let bad = DynamicsParams {
        damping_ratio: f64::NAN,
        ..p.clone()
    };
    assert!(matches!(
        go(&base, DynamicsVariant::TwoD, &bad),
        FdError::InvalidParameter {
            name: "damping_ratio",
            ..
        }
    ));
}

#[test]
fn other_time_steps_resample_the_road() {
    // A smooth road (cosine of 0.1 m wavelength) and the linear variant, at dt = dx / c_r
    // and at dt/2, dt/4, dt/8 (the road read between samples by linear interpolation): the
    // belt displacement at the patch centre agrees at the common instants to within 1 % of
    // its peak (measured 0.27 %, 0.50 %, 0.30 % between successive halvings). The
    // differences do not shrink at the scheme's order because the interpolated road is
    // piecewise linear in time and its kinks excite the ~2 kHz contact resonance
    // sqrt((K_d + K_w)/M) a little differently at each step. (The net force is a small
    // difference of two large terms, E*/D w_r and K_d w, so the displacement is the
    // well-conditioned quantity to compare.)
    let dx = 2e-3;
    let c = case(dx);
    let road: Vec<f64> = (0..2000)
        .map(|k| 1e-4 * ((2.0 * std::f64::consts::PI * k as f64 * dx / 0.1).cos() - 1.0))
        .collect();
    let tyre = TyreParams {
        width: 0.02,
        ..TyreParams::default()
    };
    let input = c.input(
        vec![
            Track {
                w_nl: &road,
                start: 0,
            };
            2
        ],
        dx,
        0.02,
        vec![0.0, 0.04],
        vec![],
    );
    let p = small_params();
    let dt = dx / input.speed;
    let runs: Vec<Vec<f64>> = [1usize, 2, 4, 8]
        .iter()
        .map(|&r| {
            let pr = DynamicsParams {
                time_step: Some(dt / r as f64),
                ..p.clone()
            };
            let res = run_quiet(DynamicsVariant::Linear, &tyre, &pr, &input).unwrap();
            // Belt displacement at the patch centre at the instants (n + 1) dt, n < 130.
            (0..130)
                .map(|n| res.displacement_probe[0][(n + 1) * r - 1])
                .collect()
        })
        .collect();
    let scale = runs[3].iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / scale
    };
    let d: Vec<f64> = (0..3).map(|k| diff(&runs[k], &runs[k + 1])).collect();
    eprintln!("centre displacement differences between successive halvings of dt: {d:?}");
    assert!(d.iter().all(|&x| x < 1e-2), "{d:?}");
    assert!(
        d.iter().all(|&x| x > 0.0),
        "the runs must differ: resampling is exercised"
    );
}

/// The modal fast path (cosine modes across, tridiagonal along) is the same discrete system
/// as the sparse Cholesky belt: with damping, a sponge, a patch of K_d(x) and random loads
/// on the patch rows, 400 steps from a random state agree to round-off.
#[test]
fn modal_belt_is_the_sparse_belt() {
    let grid = BeltGrid {
        nx: 241,
        ny: 7,
        dx: 2e-3,
        dy: 0.01,
    };
    let (ny, n) = (grid.ny, grid.len());
    let (x, phys) = damped_belt(&grid);
    let kd_x: Vec<f64> = x
        .iter()
        .map(|&xi| {
            if xi.abs() < 0.05 {
                1.5e9 * (1.0 - 100.0 * xi * xi)
            } else {
                0.0
            }
        })
        .collect();
    let kd_full: Vec<f64> = (0..n).map(|k| kd_x[k / ny]).collect();
    let dt = 1e-3 / 13.9;
    let mut sparse = Belt::new(grid, phys.clone(), dt, Some(&kd_full)).unwrap();
    let mut modal = ModalBelt::new(grid, &phys, dt, &kd_x).unwrap();
    let (u0, v0) = random_state(n, 11);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let (r0, r1) = (95, 146); // loaded rows: the patch
    let load = |rng: &mut ChaCha8Rng| -> Vec<f64> {
        let mut f = vec![0.0; n];
        for v in &mut f[r0 * ny..r1 * ny] {
            *v = rng.random_range(0.0..2e5);
        }
        f
    };
    let f0 = load(&mut rng);
    sparse.set_state(&u0, &v0, &f0, None).unwrap();
    modal.set_state(&u0, &v0, &f0).unwrap();
    let mut worst = 0.0f64;
    for _ in 0..400 {
        let f = load(&mut rng);
        sparse.step(&f, None).unwrap();
        modal.step(&f[r0 * ny..r1 * ny], r0).unwrap();
        let a = sparse.displacement();
        let b = modal.displacement();
        let umax = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let err = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        worst = worst.max(err / umax);
    }
    assert!(worst < 1e-11, "modal vs sparse: {worst:e}");
    // rows read back on their own are the same numbers
    let mut rows = vec![0.0; 3 * ny];
    modal.displacement_rows(100, &mut rows);
    assert_eq!(rows, modal.displacement()[100 * ny..103 * ny]);
}

/// `run_dynamics` picks the modal path for the linear variant (`BeltSolver::Auto`), and it
/// gives the sparse path's force, probes and snapshots; the modal solver refuses a belt with
/// margin strips (K_d then varies across), where `Auto` falls back to the sparse factor.
#[test]
fn linear_run_modal_equals_sparse() {
    let dx = 2e-3;
    let c = case(dx);
    let tyre = TyreParams {
        width: 0.05,
        ..TyreParams::default()
    };
    let tracks: Vec<Track> = (0..5)
        .map(|q| Track {
            w_nl: &c.road,
            start: 300 * q + 7,
        })
        .collect();
    let input = c.input(tracks, dx, 0.03, vec![0.0, 0.02], vec![0.015]);
    let run = |solver: BeltSolver, margin: usize| {
        let p = DynamicsParams {
            solver,
            margin_strips: margin,
            ..small_params()
        };
        run_quiet(DynamicsVariant::Linear, &tyre, &p, &input)
    };
    let fast = run(BeltSolver::Auto, 0).unwrap();
    let slow = run(BeltSolver::Sparse, 0).unwrap();
    assert_eq!(fast.solver, BeltSolver::Modal);
    assert_eq!(slow.solver, BeltSolver::Sparse);
    let umax = same_series(&slow, &fast, 1e-10);
    for (a, b) in fast.snapshots[0].w.iter().zip(&slow.snapshots[0].w) {
        assert!((a - b).abs() <= 1e-10 * umax);
    }
    let err = run(BeltSolver::Modal, 1).unwrap_err();
    assert!(
        matches!(
            err,
            FdError::SolverNotApplicable {
                solver: "modal",
                ..
            }
        ),
        "{err}"
    );
    let with_margin = run(BeltSolver::Auto, 1).unwrap();
    assert_eq!(with_margin.solver, BeltSolver::Block);
    same_series(&run(BeltSolver::Sparse, 1).unwrap(), &with_margin, 1e-10);
}

/// The twisted block factorization (refactoring only the contact rows) is the same direct
/// solve as the sparse Cholesky: with a moving contact stiffness that changes every step on
/// the patch rows, a fixed K_d there too, damping and a sponge, 300 steps from a random
/// state agree to round-off; the 1-D belt (blocks of one cell) likewise.
#[test]
fn block_factor_is_the_sparse_factor() {
    for ny in [6usize, 1] {
        let grid = BeltGrid {
            nx: 201,
            ny,
            dx: 2e-3,
            dy: if ny == 1 { 0.14 } else { 0.01 },
        };
        let n = grid.len();
        let (_, phys) = damped_belt(&grid);
        let (r0, r1) = (80, 121);
        let mut kd = vec![0.0; n];
        for v in &mut kd[r0 * ny..r1 * ny] {
            *v = 1.5e9;
        }
        let dt = 1e-3 / 13.9;
        let mut sparse = Belt::new(grid, phys.clone(), dt, Some(&kd)).unwrap();
        let mut block = Belt::new_block(grid, phys.clone(), dt, Some(&kd)).unwrap();
        let (u0, v0) = random_state(n, 21);
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let draw = |rng: &mut ChaCha8Rng| -> (Vec<f64>, Vec<f64>) {
            let (mut f, mut k) = (vec![0.0; n], vec![0.0; n]);
            for node in r0 * ny..r1 * ny {
                if rng.random_range(0.0..1.0) < 0.3 {
                    f[node] = rng.random_range(0.0..2e5);
                    k[node] = 4e9;
                }
            }
            (f, k)
        };
        let (f0, k0) = draw(&mut rng);
        sparse.set_state(&u0, &v0, &f0, Some(&k0)).unwrap();
        block.set_state(&u0, &v0, &f0, Some(&k0)).unwrap();
        let mut worst = 0.0f64;
        for _ in 0..300 {
            let (f, k) = draw(&mut rng);
            sparse.step(&f, Some(&k)).unwrap();
            block.step(&f, Some(&k)).unwrap();
            let (a, b) = (sparse.displacement(), block.displacement());
            let umax = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            worst = worst.max(err / umax);
        }
        assert!(worst < 1e-11, "ny = {ny}: block vs sparse {worst:e}");
        assert_eq!(sparse.refactorizations(), block.refactorizations());
        // the solve alone against the product: A x = r back to r
        let mut r = vec![0.0; n];
        for (k, v) in r.iter_mut().enumerate() {
            *v = ((k * 7919) % 101) as f64 - 50.0;
        }
        let (mut xs, mut xb) = (r.clone(), r.clone());
        sparse.solve_in_place(&mut xs);
        block.solve_in_place(&mut xb);
        let xmax = xs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            xs.iter()
                .zip(&xb)
                .all(|(a, b)| (a - b).abs() <= 1e-12 * xmax)
        );
    }
}

/// The split belt (free belt in cosine modes outside the patch rows, eliminated exactly; the
/// patch rows by strips, iterated across to round-off) is the sparse Cholesky's solve: a
/// moving contact stiffness changing every step on the patch rows, a fixed K_d there too,
/// damping and a sponge, 300 steps from a random state; 2-D with the contacts on every cell
/// across and with free margin cells either side, 1-D, and a patch that starts at the belt's
/// first row (no left exterior), one that ends at the last (no right exterior) and a patch
/// of one row; an odd number of strips too (the red-black colours of unequal size), and 14
/// and 24 strips (with AVX2: exterior rows of four registers, and patch rows of four
/// registers a colour, cut into rows of a compile-time length; other widths at run time).
/// The belt here couples its strips more strongly (N_y = 2e4 N/m on a 2 mm grid:
/// contraction bound 0.05 a sweep) than the default tyre does.
#[test]
fn split_belt_is_the_sparse_belt() {
    for (ny, margin, (r0, r1)) in [
        (6usize, 0usize, (80usize, 121usize)),
        (8, 2, (80, 121)),
        (7, 1, (80, 121)),
        (14, 0, (80, 121)),
        (24, 1, (80, 121)),
        (1, 0, (80, 121)),
        (6, 0, (0, 41)),
        (6, 0, (160, 201)),
        (6, 0, (100, 101)),
    ] {
        let grid = BeltGrid {
            nx: 201,
            ny,
            dx: 2e-3,
            dy: if ny == 1 { 0.14 } else { 0.01 },
        };
        let n = grid.len();
        let (_, phys) = damped_belt(&grid);
        let contact = |node: usize| {
            (r0..r1).contains(&(node / ny)) && {
                let j = node % ny;
                j >= margin && j < ny - margin
            }
        };
        let kd: Vec<f64> = (0..n)
            .map(|k| if contact(k) { 1.5e9 } else { 0.0 })
            .collect();
        let dt = 1e-3 / 13.9;
        let mut sparse = Belt::new(grid, phys.clone(), dt, Some(&kd)).unwrap();
        let mut split = SplitBelt::new(grid, &phys, dt, &kd, (r0, r1)).unwrap();
        let theta = split.contraction();
        assert!(theta < 0.07, "contraction bound {theta}");
        if ny == 1 {
            assert_eq!(theta, 0.0);
        }
        let (u0, v0) = random_state(n, 21);
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        let patch = r0 * ny..r1 * ny;
        let draw = |rng: &mut ChaCha8Rng| -> (Vec<f64>, Vec<f64>) {
            let (mut f, mut k) = (vec![0.0; n], vec![0.0; n]);
            for node in patch.clone() {
                if contact(node) && rng.random_range(0.0..1.0) < 0.3 {
                    f[node] = rng.random_range(0.0..2e5);
                    k[node] = 4e9;
                }
            }
            (f, k)
        };
        let (f0, k0) = draw(&mut rng);
        sparse.set_state(&u0, &v0, &f0, Some(&k0)).unwrap();
        split
            .set_state(&u0, &v0, &f0, Some(&k0[patch.clone()]))
            .unwrap();
        let mut worst = 0.0f64;
        let steps = 300;
        for _ in 0..steps {
            let (f, k) = draw(&mut rng);
            sparse.step(&f, Some(&k)).unwrap();
            split
                .step(&f[patch.clone()], Some(&k[patch.clone()]))
                .unwrap();
            let (a, b) = (sparse.displacement(), split.displacement());
            let umax = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let err = a
                .iter()
                .zip(&b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            worst = worst.max(err / umax);
        }
        // the 1-D belt's sparse reference itself differs from the block factor by 5e-13
        let tol = if ny == 1 { 1e-12 } else { 2e-13 };
        assert!(
            worst < tol,
            "ny = {ny}, margin = {margin}, patch {r0}..{r1}: split vs sparse {worst:e}"
        );
        assert_eq!(sparse.refactorizations(), split.refactorizations());
        // one sweep is the direct solve in 1-D; in 2-D the bound 0.05 needs a few
        let per_step = split.sweeps() as f64 / steps as f64;
        if ny == 1 {
            assert_eq!(split.sweeps(), steps);
        } else {
            assert!((2.0..=8.0).contains(&per_step), "{per_step} sweeps a step");
        }
        // rows read back on their own are the same numbers
        let mut row = vec![0.0; ny];
        for i in [0, r0, r1 - 1, r1.min(grid.nx - 1), grid.nx - 1] {
            split.displacement_row(i, &mut row);
            assert_eq!(row, split.displacement()[i * ny..(i + 1) * ny]);
        }
    }
}

/// `run_dynamics` on the 1 mm grid: `Auto` runs the split belt for the moving stiffness (2-D,
/// with and without margin strips; 1-D) and for the linear variant with margin strips, and it
/// gives the sparse Cholesky's force and probes, over 277 steps with the contact set
/// changing every step, and the same count of factorizations.
#[test]
fn runs_on_the_split_belt_equal_the_sparse_runs() {
    let dx = 1e-3;
    let c = case(dx);
    let tyre = TyreParams {
        width: 0.05,
        ..TyreParams::default()
    };
    let tracks: Vec<Track> = (0..5)
        .map(|q| Track {
            w_nl: &c.road,
            start: 300 * q + 7,
        })
        .collect();
    let input = c.input(tracks, dx, 0.02, vec![0.0, 0.02, 0.15], vec![0.01]);
    for (variant, margin) in [
        (DynamicsVariant::TwoD, 0),
        (DynamicsVariant::TwoD, 2),
        (DynamicsVariant::OneD, 0),
        (DynamicsVariant::Linear, 1),
    ] {
        let run = |solver: BeltSolver| {
            let p = DynamicsParams {
                solver,
                margin_strips: margin,
                ..small_params()
            };
            run_quiet(variant, &tyre, &p, &input).unwrap()
        };
        let (fast, slow) = (run(BeltSolver::Auto), run(BeltSolver::Sparse));
        assert_eq!(fast.solver, BeltSolver::Split, "{variant:?}, {margin}");
        assert!(fast.steps >= 277);
        let umax = same_series(&slow, &fast, 1e-12);
        for (a, b) in fast.snapshots[0].w.iter().zip(&slow.snapshots[0].w) {
            assert!((a - b).abs() <= 1e-12 * umax);
        }
        assert_eq!(fast.factorizations, slow.factorizations);
        if variant != DynamicsVariant::Linear {
            assert!(
                fast.factorizations > 100,
                "{variant:?}: the contact set changes"
            );
        }
    }
}

/// The default tyre's belt on the bench's grid (1 mm, 14 strips of 10 mm): the split belt's
/// contraction bound is that of the coupling across, 2 kappa N_y/dy^2 over the strips' margin
/// (0.083), plus the end rows' corners, below 0.15.
#[test]
fn split_belt_contraction_of_the_default_tyre() {
    let tyre = TyreParams::default();
    let p = DynamicsParams::default();
    let nx = 1001;
    let x: Vec<f64> = (0..nx).map(|i| (i as f64 - 500.0) * 1e-3).collect();
    let phys = BeltPhysics::of(&tyre, &p, &x);
    let grid = BeltGrid {
        nx,
        ny: 14,
        dx: 1e-3,
        dy: tyre.strip_width,
    };
    let dt = 1e-3 / (50.0 / 3.6);
    let split = SplitBelt::new(grid, &phys, dt, &vec![0.0; grid.len()], (451, 550)).unwrap();
    // 2 kappa N_y / dy^2 over M (4/dt^2 + 2 alpha/dt) + kappa (K_w + N_y/dy^2)
    let kappa = 1.0 + 2.0 * phys.beta / dt;
    let cy = tyre.tension_y / (tyre.strip_width * tyre.strip_width);
    let margin = tyre.mass_per_area * (4.0 / (dt * dt) + 2.0 * phys.alpha / dt)
        + kappa * (tyre.sidewall_stiffness + cy);
    let across = 2.0 * kappa * cy;
    let theta = split.contraction();
    // the strips' coupling (0.083) and the end rows' corners
    assert!(
        theta >= across / margin && theta < 0.15,
        "{theta} vs {}",
        across / margin
    );
}

/// The time-mean of the linear belt over whole passes of a periodic road is the static
/// solution of the mean load: M w_tt and the damping average out in the periodic steady
/// state, and over whole passes every patch node meets every road sample once, so the mean
/// load on node i is (E*/D) g(w_s(x_i)), g(w) the mean penetration of the road at depth w.
/// Then (K_0 + K_d) w_mean = (E*/D) g(w_s) and the mean transmitted force is
/// sum area ((E*/D) g(w_s) - K_d w_mean). Checked on a road of period 0.1 m (50 samples,
/// 7.2 ms a pass at 50 km/h) after 40 passes, over the next 40: measured 1.3e-9 (force) and
/// 8e-12 (centre displacement) relative, the transient having decayed.
#[test]
fn mean_of_the_linear_belt_is_the_static_solution_of_the_mean_load() {
    let dx = 2e-3;
    let c = case(dx);
    let period = 50;
    let road = synthetic_road(period, dx, 5);
    let nq = 3;
    let tyre = TyreParams {
        width: nq as f64 * 0.01,
        ..TyreParams::default()
    };
    let tracks: Vec<Track> = (0..nq)
        .map(|q| Track {
            w_nl: &road,
            start: 17 * q,
        })
        .collect();
    let speed = 50.0 / 3.6;
    let dt = dx / speed;
    let (skip, window) = (40 * period, 40 * period);
    let input = c.input(
        tracks,
        dx,
        (skip + window) as f64 * dt + 0.5 * dt,
        vec![0.0],
        vec![],
    );
    let p = small_params();
    let r = run_quiet(DynamicsVariant::Linear, &tyre, &p, &input).unwrap();
    assert_eq!(r.steps, skip + window);
    let mean = |s: &[f64]| s[skip..].iter().sum::<f64>() / window as f64;
    let f_sim = mean(&r.force);
    let w_sim = mean(&r.displacement_probe[0]);

    // The closed form on the same grid (belt nodes fall on the static grid: 2 mm = 4 x 0.5 mm).
    let nx = r.x.len();
    let d = tyre.strip_width;
    let e = tyre.e_star() / d;
    let at = |xs: &[f64], ys: &[f64], x: f64| -> f64 {
        match xs.iter().position(|&v| (v - x).abs() < 1e-9) {
            Some(k) => ys[k],
            None => 0.0,
        }
    };
    let grid = BeltGrid {
        nx,
        ny: nq,
        dx,
        dy: d,
    };
    let phys = BeltPhysics {
        mass_per_area: tyre.mass_per_area,
        tension_x: tyre.tension,
        tension_y: tyre.tension_y,
        sidewall_stiffness: tyre.sidewall_stiffness,
        alpha: 0.0,
        beta: 0.0,
        sponge: Vec::new(),
    };
    let n = grid.len();
    let (mut kc, mut load) = (vec![0.0; n], vec![0.0; n]);
    for (i, &x) in r.x.iter().enumerate() {
        let ws = at(&c.sx, &c.ws, x);
        if ws <= 0.0 {
            continue;
        }
        let g = road.iter().map(|&z| (z + ws).max(0.0)).sum::<f64>() / period as f64;
        for q in 0..nq {
            kc[i * nq + q] = at(&c.sx, &c.kd, x);
            load[i * nq + q] = e * g;
        }
    }
    let w_mean = static_displacement(&grid, &phys, &kc, &load).unwrap();
    let f_pred: f64 = (0..n).map(|k| load[k] - kc[k] * w_mean[k]).sum::<f64>() * dx * d;
    let centre = nx / 2;
    let w_pred = (0..nq).map(|q| w_mean[centre * nq + q]).sum::<f64>() / nq as f64;
    eprintln!(
        "mean force: simulated {f_sim:.6} N, static solution of the mean load {f_pred:.6} N ({:.1e}); centre displacement {w_sim:.6e} vs {w_pred:.6e} m ({:.1e})",
        f_sim / f_pred - 1.0,
        w_sim / w_pred - 1.0
    );
    assert!(f_pred > 1.0, "the road must load the belt: {f_pred}");
    assert!((f_sim / f_pred - 1.0).abs() < 1e-6, "{f_sim} vs {f_pred}");
    assert!(
        (w_sim / w_pred - 1.0).abs() < 1e-6,
        "{w_sim:e} vs {w_pred:e}"
    );
}
