//! fidelity: the pressure laws against the exact contact (`contact_mech::exact`) on seeded
//! particulate surfaces of three stone gradings and on the X3P fixture.
//!
//! The figure is the RMS, over the mean pressures 1e4..2e6 Pa, of the relative difference of
//! the model's mean displacement from the exact approach (`exact::compare`). Surface input:
//! the bearing law of every strip of the area, first contact at the area's highest point.
//! Single strip: the centre strip of the area alone, first contact extrapolated from its own
//! summits. The paper's law (eq. 9-14 on the centre triple strip, what `tyre-contact pressure`
//! reads) is computed beside it and must be worse. `cargo test -p contact-mech --test
//! fidelity -- --nocapture` prints the tables of `docs/method.md`, section 12.

use std::sync::OnceLock;

use contact_mech::exact::{
    ExactCurve, ExactParams, ExactSolver, centred_window, compare, model_curve,
};
use contact_mech::{
    BearingParams, INTERACTION, PressureLaw, Reference, TyreParams, strip_bearing_curve_from,
    surface_bearing_curve,
};
use envelope::EnvelopeParams;
use profile_core::Surface;
use profile_core::strip::StripVariant;
use profile_core::synth::{ParticulateParams, particulate_surface};

const PRESSURES: [f64; 7] = [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6];
/// Seeds of the surface-input and paper checks (each test solves three).
const SEEDS: [u64; 3] = [1, 2, 3];
/// Seeds of the single-strip check: one strip samples a sixth of the window, so its error on
/// one seed is set by where the strip lies (5-60 %); the seed-mean over six estimates the
/// law's own bias (on three seeds it moves by up to ten points).
const STRIP_SEEDS: [u64; 6] = [1, 2, 3, 4, 5, 6];
/// Side of the square surfaces (m) and their spacing: 256 x 256 cells.
const SIDE: f64 = 0.064;
const DX: f64 = 0.25e-3;

/// Stone gradings (mm): fine, medium, coarse.
const GRADINGS: [(f64, f64); 3] = [(2e-3, 6e-3), (4e-3, 10e-3), (6e-3, 14e-3)];

struct Case {
    surface: Surface,
    exact: ExactCurve,
}

/// The surface of a grading and seed and its exact curve, solved once for the whole binary.
fn case(grading: usize, seed: u64) -> &'static Case {
    const N: usize = STRIP_SEEDS.len();
    static CASES: [[OnceLock<Case>; N]; 3] = [const { [const { OnceLock::new() }; N] }; 3];
    let k = STRIP_SEEDS.iter().position(|&s| s == seed).unwrap();
    CASES[grading][k].get_or_init(|| {
        let (d_min, d_max) = GRADINGS[grading];
        let surface = particulate_surface(&ParticulateParams {
            length: SIDE,
            width: SIDE,
            dx: DX,
            dy: DX,
            d_min,
            d_max,
            seed,
            ..ParticulateParams::default()
        })
        .unwrap();
        let exact = ExactSolver::new(&surface, ExactParams::default())
            .unwrap()
            .curve(&PRESSURES)
            .unwrap();
        Case { surface, exact }
    })
}

/// The cases of `seeds`.
fn cases_of(grading: usize, seeds: &[u64]) -> Vec<&'static Case> {
    seeds.iter().map(|&s| case(grading, s)).collect()
}

/// The cases of the surface-input checks.
fn cases(grading: usize) -> Vec<&'static Case> {
    cases_of(grading, &SEEDS)
}

/// Signed relative differences of a law from the exact approach, and their RMS.
fn errors(law: &impl PressureLaw, exact: &ExactCurve) -> (Vec<f64>, f64) {
    let e: Vec<f64> = exact
        .points
        .iter()
        .map(|x| (law.displacement_at_pressure(x.pressure).unwrap() - x.approach) / x.approach)
        .collect();
    let rms = (e.iter().map(|v| v * v).sum::<f64>() / e.len() as f64).sqrt();
    (e, rms)
}

/// The paper's law against the exact curve at the pressures its levels reach (on these
/// short profiles the last level can stop short of 2e6 Pa).
fn paper_rms(paper: &contact_mech::ContactCurve, exact: &ExactCurve) -> f64 {
    let mut within = exact.clone();
    within.points.retain(|p| p.pressure <= paper.max_pressure());
    assert!(within.points.len() >= 5, "{}", paper.max_pressure());
    compare(paper, &within).unwrap().rms_relative_difference
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// RMS over the pressures of the seed-mean signed difference.
fn rms_of_mean(per_seed: &[Vec<f64>]) -> f64 {
    let m = per_seed.len() as f64;
    let mean: Vec<f64> = (0..per_seed[0].len())
        .map(|k| per_seed.iter().map(|e| e[k]).sum::<f64>() / m)
        .collect();
    rms(&mean)
}

struct Figures {
    /// Per seed: RMS of the bearing law on surface input (full strips: every row).
    surface: Vec<f64>,
    /// Per seed: RMS of the paper's law (centre triple strip).
    paper: Vec<f64>,
}

fn figures(grading: usize, params: &BearingParams) -> Figures {
    let tyre = TyreParams::default();
    let env = EnvelopeParams::default();
    let mut f = Figures {
        surface: vec![],
        paper: vec![],
    };
    for c in cases(grading) {
        let law = surface_bearing_curve(&c.surface, StripVariant::Full, &tyre, params).unwrap();
        f.surface.push(errors(&law, &c.exact).1);
        let paper = model_curve(&c.surface, StripVariant::Triple, &env, &tyre).unwrap();
        f.paper.push(paper_rms(&paper, &c.exact));
    }
    f
}

/// Signed differences of the single-strip bearing law (the centre full strip alone, first
/// contact at `reference`) on each seed of `seeds`, with the first contact's height above
/// the strip's highest sample, modelled and true (the area's highest point).
fn strip_errors(
    grading: usize,
    seeds: &[u64],
    reference: Reference,
) -> (Vec<Vec<f64>>, Vec<(f64, f64)>) {
    let tyre = TyreParams::default();
    let mut errs = vec![];
    let mut offsets = vec![];
    for c in cases_of(grading, seeds) {
        let centre = (c.surface.ny() as f64 - 1.0) * c.surface.dy / 2.0;
        let strip = strip_bearing_curve_from(
            &c.surface,
            centre,
            StripVariant::Full,
            reference,
            &tyre,
            &BearingParams::default(),
        )
        .unwrap();
        let area_top = c
            .surface
            .z
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let strip_top = strip.first_contact - strip.first_contact_offset;
        offsets.push((strip.first_contact_offset, area_top - strip_top));
        errs.push(errors(&strip, &c.exact).0);
    }
    (errs, offsets)
}

fn check_grading(grading: usize) {
    let f = figures(grading, &BearingParams::default());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (d_min, d_max) = GRADINGS[grading];
    println!(
        "grading {:.0}-{:.0} mm: surface input {:?} (mean {:.3}); paper {:?} (mean {:.3})",
        d_min * 1e3,
        d_max * 1e3,
        f.surface,
        mean(&f.surface),
        f.paper,
        mean(&f.paper),
    );
    // surface input: within 10 % averaged over the seeds, 15 % on every seed
    assert!(mean(&f.surface) <= 0.10, "surface input {:?}", f.surface);
    for (s, r) in f.surface.iter().enumerate() {
        assert!(*r <= 0.15, "seed {}: surface input {r}", SEEDS[s]);
    }
    // the paper's law is worse on every seed
    for (s, (b, p)) in f.surface.iter().zip(&f.paper).enumerate() {
        assert!(
            p > b,
            "seed {}: paper {p} not worse than bearing {b}",
            SEEDS[s]
        );
    }
}

/// Single strip: the seed-mean curve over six seeds within `bound`; the per-seed figures and
/// the first contact's offsets are printed (`docs/method.md`, section 12: the single-profile
/// floor).
fn check_single_strip(grading: usize, reference: Reference, bound: f64) {
    let (e, offsets) = strip_errors(grading, &STRIP_SEEDS, reference);
    let per_seed: Vec<f64> = e.iter().map(|v| rms(v)).collect();
    let seed_mean = rms_of_mean(&e);
    let first_half = rms_of_mean(&e[..3]);
    let (d_min, d_max) = GRADINGS[grading];
    let mm: Vec<(f64, f64)> = offsets.iter().map(|(a, b)| (a * 1e3, b * 1e3)).collect();
    println!(
        "grading {:.0}-{:.0} mm, single strip, {reference:?}: per seed {per_seed:.3?} (mean {:.3}); seed-mean curve {seed_mean:.3} (seeds 1-3 alone {first_half:.3}); first contact above the strip's top, model and true (mm) {mm:.3?}",
        d_min * 1e3,
        d_max * 1e3,
        per_seed.iter().sum::<f64>() / per_seed.len() as f64,
    );
    assert!(seed_mean <= bound, "{seed_mean} {e:?}");
}

#[test]
fn fine_stones_2_6_mm() {
    check_grading(0);
}

#[test]
fn medium_stones_4_10_mm() {
    check_grading(1);
}

#[test]
fn coarse_stones_6_14_mm() {
    check_grading(2);
}

#[test]
fn fine_stones_single_strip() {
    check_single_strip(0, Reference::Extrapolated, 0.15);
}

#[test]
fn medium_stones_single_strip() {
    check_single_strip(1, Reference::Extrapolated, 0.15);
}

/// Coarse stones: 6-14 mm stones on a 64 mm window, a few dozen stones, and a 10 mm strip
/// that misses most of the highest: with the default first contact (the edge of the strip's
/// own summits) the seed-mean over six seeds is not within 15 % (`docs/method.md`,
/// section 12).
#[test]
fn coarse_stones_single_strip() {
    check_single_strip(2, Reference::Extrapolated, 0.20);
}

/// First contact at the expected highest summit of the square the strip stands for
/// (`Reference::AreaSummit`, no fitted constant): the seed-mean over six seeds within 15 % on
/// every grading, coarse stones included; the per-seed scatter is larger than the default's
/// on medium and coarse stones (printed; `docs/method.md`, section 12).
#[test]
fn area_summit_single_strip_every_grading() {
    for grading in 0..GRADINGS.len() {
        check_single_strip(grading, Reference::AreaSummit { area_width: None }, 0.15);
    }
}

/// The interaction constant least-squares fitted on two gradings holds the third within
/// 10 %, and so does the default 4/pi (not fitted); the fitted values are printed.
#[test]
fn interaction_constant_leave_one_grading_out() {
    let score = |grading: usize, c: f64| {
        let params = BearingParams {
            interaction: c,
            ..BearingParams::default()
        };
        let tyre = TyreParams::default();
        cases(grading)
            .into_iter()
            .map(|k| {
                let law =
                    surface_bearing_curve(&k.surface, StripVariant::Full, &tyre, &params).unwrap();
                let r = errors(&law, &k.exact).1;
                r * r
            })
            .sum::<f64>()
    };
    let grid: Vec<f64> = (0..=50).map(|i| 0.8 + 0.02 * i as f64).collect();
    let table: Vec<Vec<f64>> = (0..GRADINGS.len())
        .map(|g| grid.iter().map(|&c| score(g, c)).collect())
        .collect();
    for out in 0..GRADINGS.len() {
        let fit = |i: usize| {
            (0..3)
                .filter(|&g| g != out)
                .map(|g| table[g][i])
                .sum::<f64>()
        };
        let i_best = (0..grid.len())
            .min_by(|&a, &b| fit(a).total_cmp(&fit(b)))
            .unwrap();
        let best = grid[i_best];
        let held = (table[out][i_best] / SEEDS.len() as f64).sqrt();
        println!(
            "left out grading {out}: fitted c_I = {best:.2} (4/pi = {INTERACTION:.3}), held-out RMS {held:.3}"
        );
        let default = (score(out, INTERACTION) / SEEDS.len() as f64).sqrt();
        println!("  held-out RMS with 4/pi: {default:.3}");
        assert!(held <= 0.10, "{held}");
        assert!(default <= 0.10, "{default}");
    }
}

/// The X3P fixture (a measured areal grid of 650 x 650 cells, 0.128 x 0.315 um, 83 x 204 um)
/// on a centred window of `X3P_CELLS` (default 128) cells along x and its whole width: the
/// bearing law of full strips tiling the window within 10 % of the exact contact, the paper's
/// law worse. Ignored: on the 128-cell window the exact solve takes about 4 minutes on the
/// shared 2-core machine, and with strips of 0.1 mm (the narrowest the tyre parameters
/// accept) the bearing law of this micrometre scan stops short of the pressures compared
/// (2.9e4 Pa on a 32-cell window): the fixture comparison is open (`docs/method.md`,
/// section 12). `cargo test -p contact-mech --test fidelity -- --ignored x3p`.
#[test]
#[ignore = "minutes of exact solving, and the law's range is short of the pressures: open"]
fn x3p_fixture() {
    let path = test_fixtures::path(test_fixtures::X3P);
    let opts = profile_core::read::ReadOptions {
        dropouts: profile_core::read::DropoutPolicy {
            max_gap: 1.0,
            max_fraction: 1.0,
        },
        ..Default::default()
    };
    let surface = match profile_core::read::read_path(&path, &opts).unwrap() {
        profile_core::read::SurfaceData::Surface(s) => s,
        other => panic!("expected a surface: {other:?}"),
    };
    let cells: f64 = std::env::var("X3P_CELLS")
        .map(|s| s.parse().unwrap())
        .unwrap_or(128.0);
    let width = surface.ny() as f64 * surface.dy;
    let surface = centred_window(&surface, cells * surface.dx, width).unwrap();
    assert_eq!((surface.nx(), surface.ny()), (cells as usize, 650));
    // the narrowest strip the tyre parameters accept: two full strips across the scan
    let tyre = TyreParams {
        strip_width: 1e-4,
        ..TyreParams::default()
    };
    let exact = ExactSolver::new(&surface, ExactParams::default())
        .unwrap()
        .curve(&PRESSURES)
        .unwrap();
    let mut out = vec![];
    for variant in [StripVariant::Full, StripVariant::Triple] {
        let law =
            surface_bearing_curve(&surface, variant, &tyre, &BearingParams::default()).unwrap();
        out.push(errors(&law, &exact));
    }
    let paper = model_curve(
        &surface,
        StripVariant::Triple,
        &EnvelopeParams::default(),
        &tyre,
    )
    .unwrap();
    let rp = paper_rms(&paper, &exact);
    println!(
        "x3p: bearing full strips {:.3} {:?}; triple strips {:.3} {:?}; paper {rp:.3}",
        out[0].1, out[0].0, out[1].1, out[1].0
    );
    let r = out[0].1;
    assert!(r <= 0.10, "{r}");
    assert!(rp > r, "{rp} vs {r}");
}
