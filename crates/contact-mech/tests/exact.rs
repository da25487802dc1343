//! The exact contact solver against closed forms: Hertz, Westergaard (full and partial
//! contact), grid convergence on a particulate surface, serial against rayon, and its errors.

use std::f64::consts::PI;

use contact_mech::ContactError;
use contact_mech::exact::{Boundary, ExactParams, ExactSolver};
use profile_core::Parallelism;
use profile_core::synth::{ParticulateParams, particulate_surface};

const E_STAR: f64 = 4e7;

fn params(boundary: Boundary) -> ExactParams {
    ExactParams {
        e_star: E_STAR,
        boundary,
        ..ExactParams::default()
    }
}

/// Hertz: a paraboloid of radius `R` on the flat, isolated (zero padding), with the contact
/// radius 20 cells (40 across). Contact radius, peak pressure and approach within 1 %.
#[test]
fn hertz_isolated() {
    let (n, dx, radius) = (128usize, 1e-4, 0.05);
    let c = (n / 2) as f64 * dx;
    let mut h = vec![0.0; n * n];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 * dx - c, j as f64 * dx - c);
            h[j * n + i] = -(x * x + y * y) / (2.0 * radius);
        }
    }
    // Load for a = 20 dx: F = 4 E* a^3 / (3 R).
    let a = 20.0 * dx;
    let force = 4.0 * E_STAR * a.powi(3) / (3.0 * radius);
    let area = (n as f64 * dx).powi(2);
    let mut params = params(Boundary::Isolated);
    params.keep_field = true;
    let mut solver = ExactSolver::from_grid(&h, n, n, dx, dx, params).unwrap();
    assert_eq!(solver.full_contact_pressure(), None);
    let pt = solver.solve(force / area).unwrap();
    let a_num = (pt.contact_fraction * area / PI).sqrt();
    let p0 = 3.0 * force / (2.0 * PI * a * a);
    let delta = a * a / radius;
    let rel = |x: f64, y: f64| (x - y).abs() / y;
    eprintln!(
        "Hertz: a {:.3e}, p0 {:.3e}, delta {:.3e} relative error; {} iterations",
        rel(a_num, a),
        rel(pt.max_pressure, p0),
        rel(pt.approach, delta),
        pt.iterations
    );
    assert!(rel(a_num, a) < 0.01, "contact radius {a_num} vs {a}");
    assert!(
        rel(pt.max_pressure, p0) < 0.01,
        "peak {} vs {p0}",
        pt.max_pressure
    );
    assert!(
        rel(pt.approach, delta) < 0.01,
        "approach {} vs {delta}",
        pt.approach
    );
    assert_eq!(pt.islands, 1);
    assert!(pt.residual <= 1e-8);
    // Equilibrium: the field carries the load.
    let field = pt.field.unwrap();
    let load: f64 = field.pressure.iter().sum::<f64>() * dx * dx;
    assert!(rel(load, force) < 1e-12, "load {load} vs {force}");
}

fn wavy(nx: usize, ny: usize, dx: f64, amplitude: f64) -> Vec<f64> {
    let lambda = nx as f64 * dx;
    (0..ny)
        .flat_map(|_| (0..nx).map(move |i| amplitude * (2.0 * PI * i as f64 * dx / lambda).cos()))
        .collect()
}

/// Westergaard in full contact: the limit is `p* = pi E* Delta / lambda` and at it the
/// pressure is `pbar + p* cos(2 pi x / lambda)`, the approach `Delta`.
#[test]
fn westergaard_full_contact() {
    let (nx, ny, dx, amp) = (64, 4, 1e-4, 1e-5);
    let lambda = nx as f64 * dx;
    let p_star = PI * E_STAR * amp / lambda;
    let mut params = params(Boundary::Periodic);
    params.keep_field = true;
    let mut solver =
        ExactSolver::from_grid(&wavy(nx, ny, dx, amp), nx, ny, dx, dx, params).unwrap();
    let limit = solver.full_contact_pressure().unwrap();
    assert!(
        (limit - p_star).abs() < 1e-12 * p_star,
        "{limit} vs {p_star}"
    );
    let pt = solver.solve(limit).unwrap();
    let field = pt.field.unwrap();
    for ((j, i), &p) in field.pressure.indexed_iter() {
        let exact = limit + p_star * (2.0 * PI * i as f64 / nx as f64).cos();
        assert!(
            (p - exact).abs() < 1e-6 * p_star,
            "({j}, {i}): {p} vs {exact}"
        );
    }
    assert!(
        (pt.approach - amp).abs() < 1e-6 * amp,
        "{} vs {amp}",
        pt.approach
    );
    assert!(pt.mean_gap.abs() < 1e-6 * amp);
    // Every cell but the trough (where p = 0) carries pressure.
    assert!(pt.contact_fraction >= 1.0 - 1.0 / nx as f64 - 1e-12);
}

/// Westergaard in partial contact (the exact two-dimensional solution that Johnson,
/// Greenwood and Higginson 1985 take as their line-contact limit): the contact width `2a`
/// obeys `pbar / p* = sin^2(pi a / lambda)` and the peak pressure is `2 pbar / sin(pi a /
/// lambda)`.
#[test]
fn westergaard_partial_contact_width() {
    let (nx, ny, dx, amp) = (512, 2, 2e-5, 1e-5);
    let lambda = nx as f64 * dx;
    let p_star = PI * E_STAR * amp / lambda;
    let mut solver = ExactSolver::from_grid(
        &wavy(nx, ny, dx, amp),
        nx,
        ny,
        dx,
        dx,
        params(Boundary::Periodic),
    )
    .unwrap();
    let ratios = [0.05, 0.2, 0.5, 0.8];
    let pressures: Vec<f64> = ratios.iter().map(|r| r * p_star).collect();
    let curve = solver.curve(&pressures).unwrap();
    for (pt, r) in curve.points.iter().zip(ratios) {
        let s = r.sqrt();
        let width = 2.0 * s.asin() / PI;
        // The cells counted in contact resolve the width to one cell at each edge.
        assert!(
            (pt.contact_fraction - width).abs() <= 2.0 / nx as f64,
            "pbar/p* = {r}: fraction {} vs {width}",
            pt.contact_fraction
        );
        let peak = 2.0 * r * p_star / s;
        eprintln!(
            "Westergaard pbar/p* = {r}: width {:.5} vs {width:.5}, peak error {:.2e}, {} iterations",
            pt.contact_fraction,
            (pt.max_pressure - peak) / peak,
            pt.iterations
        );
        assert!(
            (pt.max_pressure - peak).abs() < 0.01 * peak,
            "pbar/p* = {r}: peak {} vs {peak}",
            pt.max_pressure
        );
        assert_eq!(pt.islands, 1);
    }
}

fn particulate(n: usize, dx: f64) -> Vec<f64> {
    let s = particulate_surface(&ParticulateParams {
        length: n as f64 * dx,
        width: n as f64 * dx,
        dx,
        dy: dx,
        d_min: 4e-3,
        d_max: 8e-3,
        seed: 7,
        ..ParticulateParams::default()
    })
    .unwrap();
    s.z.iter().copied().collect()
}

/// Every `step`-th sample of a square grid of side `n`.
fn subsample(z: &[f64], n: usize, step: usize) -> Vec<f64> {
    let m = n / step;
    (0..m)
        .flat_map(|j| (0..m).map(move |i| z[(j * step) * n + i * step]))
        .collect()
}

/// Grid convergence of the approach on one particulate surface sampled at 0.4, 0.2, 0.1 and
/// 0.05 mm: the differences between successive grids shrink at an observed order between 1
/// and 2 (measured: see the module docs of `contact_mech::exact`).
#[test]
fn particulate_grid_convergence() {
    let (n, dx) = (512usize, 0.05e-3);
    let fine = particulate(n, dx);
    let mut approach = Vec::new();
    for step in [8, 4, 2, 1] {
        let z = subsample(&fine, n, step);
        let m = n / step;
        let h = dx * step as f64;
        let mut solver =
            ExactSolver::from_grid(&z, m, m, h, h, params(Boundary::Periodic)).unwrap();
        let pt = solver.solve(2e5).unwrap();
        // Periodic identity: approach = h_max - mean(h) - mean gap.
        let h_max = z.iter().copied().fold(f64::MIN, f64::max);
        let h_mean = z.iter().sum::<f64>() / z.len() as f64;
        assert!((pt.approach - (h_max - h_mean - pt.mean_gap)).abs() < 1e-9 * pt.approach);
        approach.push(pt.approach);
    }
    let d: Vec<f64> = approach.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let orders: Vec<f64> = d.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("approach {approach:?}, differences {d:?}, orders {orders:?}");
    for o in &orders {
        assert!((0.8..2.5).contains(o), "observed order {o} ({orders:?})");
    }
    // The finest step changes the approach by well under 1 %.
    assert!(d[2] < 0.01 * approach[3], "{d:?} {approach:?}");
}

/// The parameters written before the choice was an enum still read: `"parallel"` is the
/// JSON boolean it was, and the names read too.
#[test]
fn parallel_reads_and_writes_the_json_boolean() {
    let mut v = serde_json::to_value(ExactParams::default()).unwrap();
    assert_eq!(v["parallel"], serde_json::json!(true));
    v["parallel"] = serde_json::json!(false);
    let p: ExactParams = serde_json::from_value(v.clone()).unwrap();
    assert_eq!(p.parallel, Parallelism::Serial);
    v["parallel"] = serde_json::json!("rayon");
    let p: ExactParams = serde_json::from_value(v).unwrap();
    assert_eq!(p.parallel, Parallelism::Rayon);
}

/// rayon and the serial loop give the same bits, periodic and isolated, over a warm-started
/// curve.
#[test]
fn parallel_equals_serial() {
    let n = 96;
    let z = particulate(n, 0.2e-3);
    for boundary in [Boundary::Periodic, Boundary::Isolated] {
        let run = |parallel: Parallelism| {
            let p = ExactParams {
                parallel,
                keep_field: true,
                ..params(boundary)
            };
            let mut s = ExactSolver::from_grid(&z, n, n, 0.2e-3, 0.2e-3, p).unwrap();
            s.curve(&[1e4, 1e5, 1e6]).unwrap()
        };
        let (a, b) = (run(Parallelism::Rayon), run(Parallelism::Serial));
        assert_eq!(a, b, "{boundary:?}");
        for pt in &a.points {
            assert!(pt.residual <= 1e-8 && pt.iterations > 0);
        }
    }
}

/// Typed errors for bad grids and loads.
#[test]
fn errors() {
    let p = || params(Boundary::Periodic);
    let mut z = wavy(16, 16, 1e-4, 1e-5);
    z[37] = f64::NAN;
    match ExactSolver::from_grid(&z, 16, 16, 1e-4, 1e-4, p()) {
        Err(ContactError::NonFiniteHeight {
            row: 2, column: 5, ..
        }) => {}
        other => panic!("{other:?}"),
    }
    let z = wavy(16, 16, 1e-4, 1e-5);
    let mut s = ExactSolver::from_grid(&z, 16, 16, 1e-4, 1e-4, p()).unwrap();
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            s.solve(bad),
            Err(ContactError::NonPositivePressure { .. })
        ));
    }
    let limit = s.full_contact_pressure().unwrap();
    match s.curve(&[0.5 * limit, 1.01 * limit]) {
        Err(ContactError::AboveFullContact { pressure, limit: l }) => {
            assert_eq!((pressure, l), (1.01 * limit, limit));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        ExactSolver::from_grid(&[0.0, 1.0], 1, 2, 1e-4, 1e-4, p()),
        Err(ContactError::GridTooSmall { .. })
    ));
    // Refused before anything is allocated.
    assert!(matches!(
        ExactSolver::from_grid(&[], 1 << 13, 1 << 12, 1e-4, 1e-4, p()),
        Err(ContactError::GridTooLarge { .. })
    ));
    assert!(matches!(
        ExactSolver::from_grid(&[1.0; 16], 4, 4, 1e-4, 1e-4, p()),
        Err(ContactError::FlatSurface { .. })
    ));
    assert!(matches!(
        ExactSolver::from_grid(&z, 16, 15, 1e-4, 1e-4, p()),
        Err(ContactError::GridShape { .. })
    ));
}
