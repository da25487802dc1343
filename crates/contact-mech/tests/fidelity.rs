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

use contact_mech::exact::{ExactCurve, ExactParams, ExactSolver, compare, model_curve};
use contact_mech::{
    BearingParams, CLEARANCE, INTERACTION, PressureLaw, Reference, TyreParams,
    strip_bearing_curve_from, surface_bearing_curve,
};
use envelope::EnvelopeParams;
use profile_core::Surface;
use profile_core::strip::StripVariant;
use profile_core::synth::{ParticulateParams, particulate_surface};

const PRESSURES: [f64; 7] = [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6];
/// Seeds of the surface-input and paper checks (each test solves three).
const SEEDS: [u64; 3] = [1, 2, 3];
/// Seeds of the single-strip check: one strip samples a sixth of the window, so its error on
/// one seed is set by where the strip lies (2-50 %); the seed-mean over twelve estimates the
/// law's own bias (on three seeds it moves by up to fifteen points).
const STRIP_SEEDS: [u64; 12] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12];
/// Side of the square surfaces (m) and their spacing: 256 x 256 cells.
const SIDE: f64 = 0.064;
const DX: f64 = 0.25e-3;

/// Stone gradings (mm): fine, medium, coarse.
const GRADINGS: [(f64, f64); 3] = [(2e-3, 6e-3), (4e-3, 10e-3), (6e-3, 14e-3)];

/// The tyre of a grading's checks: the default tyre, strips of 10 mm on every grading.
/// `FIDELITY_D=dmax` makes the strips as wide as the grading's largest stone (the study of
/// `docs/method.md`, section 12).
fn tyre_of(grading: usize) -> TyreParams {
    let d = match std::env::var("FIDELITY_D").as_deref() {
        Ok("dmax") => GRADINGS[grading].1,
        _ => 0.01,
    };
    TyreParams {
        strip_width: d,
        ..TyreParams::default()
    }
}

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
    paper_rms_over(paper, exact, 5)
}

/// [`paper_rms`] over at least `min_points` pressures.
fn paper_rms_over(
    paper: &contact_mech::ContactCurve,
    exact: &ExactCurve,
    min_points: usize,
) -> f64 {
    let mut within = exact.clone();
    within.points.retain(|p| p.pressure <= paper.max_pressure());
    assert!(
        within.points.len() >= min_points,
        "{}",
        paper.max_pressure()
    );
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
    let tyre = tyre_of(grading);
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

/// The highest point of a case's surface.
fn area_top(c: &Case) -> f64 {
    c.surface
        .z
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Signed differences of the single-profile bearing law (the centre strip of `variant`
/// alone, first contact at `reference` of the case) on each seed of `seeds`, with the first
/// contact's height above the strip's highest sample, modelled and true (the area's highest
/// point).
fn strip_errors(
    grading: usize,
    seeds: &[u64],
    variant: StripVariant,
    reference: impl Fn(&Case) -> Reference,
    params: &BearingParams,
) -> (Vec<Vec<f64>>, Vec<(f64, f64)>) {
    let tyre = tyre_of(grading);
    let mut errs = vec![];
    let mut offsets = vec![];
    for c in cases_of(grading, seeds) {
        let centre = (c.surface.ny() as f64 - 1.0) * c.surface.dy / 2.0;
        let strip =
            strip_bearing_curve_from(&c.surface, centre, variant, reference(c), &tyre, params)
                .unwrap();
        let strip_top = strip.first_contact - strip.first_contact_offset;
        offsets.push((strip.first_contact_offset, area_top(c) - strip_top));
        errs.push(errors(&strip, &c.exact).0);
    }
    (errs, offsets)
}

/// The index of the grid value that fits every grading but `out` best: the least sum of
/// `costs[g][i]` over the other gradings.
fn fitted_without(costs: &[Vec<f64>], out: usize) -> usize {
    let fit = |i: usize| {
        (0..costs.len())
            .filter(|&g| g != out)
            .map(|g| costs[g][i])
            .sum::<f64>()
    };
    (0..costs[0].len())
        .min_by(|&a, &b| fit(a).total_cmp(&fit(b)))
        .unwrap()
}

/// The squares of a table's entries.
fn squares(table: &[Vec<f64>]) -> Vec<Vec<f64>> {
    table
        .iter()
        .map(|row| row.iter().map(|v| v * v).collect())
        .collect()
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

/// One profile of `variant` (the centre full strip, or the centre row: a measured line):
/// the seed-mean curve over twelve seeds of the default first contact
/// ([`Reference::Clearance`]) within `bound` and better than the edge of the profile's own
/// summits ([`Reference::Extrapolated`], the default before); the per-seed figures and
/// the first contact's offsets are printed (`docs/method.md`, section 12: the
/// single-profile floor).
fn check_single_strip(grading: usize, variant: StripVariant, bound: f64) {
    let (d_min, d_max) = GRADINGS[grading];
    let mut seed_means = vec![];
    for reference in [Reference::Clearance, Reference::Extrapolated] {
        let (e, offsets) = strip_errors(
            grading,
            &STRIP_SEEDS,
            variant,
            |_| reference,
            &BearingParams::default(),
        );
        let per_seed: Vec<f64> = e.iter().map(|v| rms(v)).collect();
        let seed_mean = rms_of_mean(&e);
        let mm: Vec<(f64, f64)> = offsets.iter().map(|(a, b)| (a * 1e3, b * 1e3)).collect();
        let by_pressure: Vec<f64> = (0..PRESSURES.len())
            .map(|k| e.iter().map(|v| v[k]).sum::<f64>() / e.len() as f64)
            .collect();
        println!(
            "grading {:.0}-{:.0} mm, one {variant:?} profile, {reference:?}: per seed {per_seed:.3?} (mean {:.3}); seed-mean curve {seed_mean:.3} (seeds 1-3 alone {:.3}); first contact above the profile's top, model and true (mm) {mm:.3?}; seed-mean signed difference by pressure {by_pressure:.3?}",
            d_min * 1e3,
            d_max * 1e3,
            per_seed.iter().sum::<f64>() / per_seed.len() as f64,
            rms_of_mean(&e[..3]),
        );
        seed_means.push(seed_mean);
    }
    // the floor: the profile's law with each seed's true first contact (the area's top)
    let given = strip_errors(
        grading,
        &STRIP_SEEDS,
        variant,
        |c| Reference::Height(area_top(c)),
        &BearingParams::default(),
    )
    .0;
    println!(
        "grading {:.0}-{:.0} mm, one {variant:?} profile, the true first contact given: seed-mean curve {:.3}, mean of the per-seed RMS {:.3}",
        d_min * 1e3,
        d_max * 1e3,
        rms_of_mean(&given),
        given.iter().map(|v| rms(v)).sum::<f64>() / given.len() as f64,
    );
    assert!(seed_means[0] <= bound, "{seed_means:?}");
    assert!(seed_means[0] < seed_means[1], "{seed_means:?}");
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
    check_single_strip(0, StripVariant::Full, 0.10);
}

#[test]
fn medium_stones_single_strip() {
    check_single_strip(1, StripVariant::Full, 0.10);
}

#[test]
fn coarse_stones_single_strip() {
    check_single_strip(2, StripVariant::Full, 0.10);
}

/// A measured line (one row, what `tyre-contact pressure` reads from a profile): within 15 %.
#[test]
fn fine_stones_single_line() {
    check_single_strip(0, StripVariant::Single, 0.15);
}

#[test]
fn medium_stones_single_line() {
    check_single_strip(1, StripVariant::Single, 0.15);
}

#[test]
fn coarse_stones_single_line() {
    check_single_strip(2, StripVariant::Single, 0.15);
}

/// The clearance of the first contact ([`BearingParams::clearance`], the one fitted
/// constant of the single-profile law) least-squares fitted on the full strips of two
/// gradings holds the third within 10 %, and so does the default; the fitted values are
/// printed.
#[test]
fn clearance_leave_one_grading_out() {
    let grid: Vec<f64> = (0..=8).map(|i| 0.18 + 0.03 * i as f64).collect();
    let score = |grading: usize, clearance: f64| {
        let params = BearingParams {
            clearance,
            ..BearingParams::default()
        };
        let e = strip_errors(
            grading,
            &STRIP_SEEDS,
            StripVariant::Full,
            |_| Reference::Clearance,
            &params,
        )
        .0;
        rms_of_mean(&e)
    };
    let table: Vec<Vec<f64>> = (0..GRADINGS.len())
        .map(|g| grid.iter().map(|&c| score(g, c)).collect())
        .collect();
    let costs = squares(&table);
    for out in 0..GRADINGS.len() {
        let i = fitted_without(&costs, out);
        let default = score(out, CLEARANCE);
        println!(
            "left out grading {out}: fitted clearance {:.2} (default {CLEARANCE}), held-out seed-mean RMS {:.3}, with the default {default:.3}",
            grid[i], table[out][i]
        );
        assert!(table[out][i] <= 0.10, "{}", table[out][i]);
        assert!(default <= 0.10, "{default}");
    }
}

/// A study, not a check (`cargo test -p contact-mech --test fidelity -- --ignored
/// area_summit_count --nocapture`): the seed-mean RMS of `Reference::AreaSummit` over the
/// number of summits it reads the density of summit heights from (4 by default), and the
/// count chosen on two gradings against the third. It prints the table of `docs/method.md`, section 12: the
/// figure does not fall steadily with the count and the count chosen without the coarse
/// stones does not hold them within 15 %, which is why the alternative is not the default.
#[test]
#[ignore = "a study printed for the docs: about 40 s on top of the exact solves"]
fn area_summit_count_leave_one_grading_out() {
    let counts = [2usize, 3, 4, 5, 6, 8, 10, 12, 16];
    let table: Vec<Vec<f64>> = (0..GRADINGS.len())
        .map(|g| {
            counts
                .iter()
                .map(|&summits| {
                    let params = BearingParams {
                        summits,
                        ..BearingParams::default()
                    };
                    let reference = |_: &Case| Reference::AreaSummit { area_width: None };
                    let e = strip_errors(g, &STRIP_SEEDS, StripVariant::Full, reference, &params);
                    rms_of_mean(&e.0)
                })
                .collect()
        })
        .collect();
    for (g, row) in table.iter().enumerate() {
        println!("grading {g}: seed-mean RMS by summit count {counts:?}: {row:.3?}");
    }
    let costs = squares(&table);
    for out in 0..GRADINGS.len() {
        let i = fitted_without(&costs, out);
        println!(
            "left out grading {out}: chosen summits {}, held-out seed-mean RMS {:.3}",
            counts[i], table[out][i]
        );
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
        let tyre = tyre_of(grading);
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
        let i_best = fitted_without(&table, out);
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

/// The mean of each `k` x `k` block of cells: the same area on a grid `k` times coarser.
fn block_mean(s: &Surface, k: usize) -> Surface {
    let z = ndarray::Zip::from(s.z.exact_chunks((k, k))).map_collect(|b| b.sum() / (k * k) as f64);
    Surface {
        dx: s.dx * k as f64,
        dy: s.dy * k as f64,
        z,
    }
}

/// The X3P fixture, a measured areal scan (650 x 650 cells of 0.128 x 0.315 um: 83 x 204
/// um, heights 77 nm RMS), the whole scan on a grid `X3P_BLOCK` (default 4) times coarser
/// so that the exact solve takes seconds (`X3P_BLOCK=1`: the fixture's own grid, minutes).
/// Over 1e4..2e6 Pa the exact contact covers 3-93 % of the scan and its approach tends to
/// the full-contact limit (the highest point less the mean height), where the law ends. Strips
/// of 0.1 mm, the narrowest the tyre parameters accept, are some fifty times the scan's
/// features: the law of triple strips (3 rows each) within 10 %, the paper's law worse; the
/// full strips (the maximum over 320 rows) saturate near the top and are printed
/// (`docs/method.md`, section 12).
#[test]
fn x3p_fixture() {
    let path = test_fixtures::path(test_fixtures::X3P);
    let surface = match profile_core::read::read_path(&path, &Default::default()).unwrap() {
        profile_core::read::SurfaceData::Surface(s) => s,
        other => panic!("expected a surface: {other:?}"),
    };
    let block: usize = std::env::var("X3P_BLOCK")
        .map(|s| s.parse().unwrap())
        .unwrap_or(4);
    let surface = block_mean(&surface, block);
    let tyre = TyreParams {
        strip_width: 1e-4,
        ..TyreParams::default()
    };
    let exact = ExactSolver::new(&surface, ExactParams::default())
        .unwrap()
        .curve(&PRESSURES)
        .unwrap();
    let fractions: Vec<f64> = exact.points.iter().map(|p| p.contact_fraction).collect();
    let law = |variant| {
        surface_bearing_curve(&surface, variant, &tyre, &BearingParams::default()).unwrap()
    };
    let full = law(StripVariant::Full);
    let (e_full, r_full) = errors(&full, &exact);
    let (e_triple, r_triple) = errors(&law(StripVariant::Triple), &exact);
    let (e_single, r_single) = errors(&law(StripVariant::Single), &exact);
    let paper = model_curve(
        &surface,
        StripVariant::Triple,
        &EnvelopeParams::default(),
        &tyre,
    )
    .unwrap();
    // the paper's levels of this scan stop near 1.2e5 Pa: three of the pressures
    let rp = paper_rms_over(&paper, &exact, 3);
    println!(
        "x3p ({} x {} cells): exact contact fractions {fractions:.3?}; bearing: full strips reach full contact at {:.3e} Pa, {r_full:.3} {e_full:.3?}; triple strips {r_triple:.3} {e_triple:.3?}; single rows {r_single:.3} {e_single:.3?}; paper (to {:.3e} Pa) {rp:.3}",
        surface.nx(),
        surface.ny(),
        full.max_pressure(),
        paper.max_pressure(),
    );
    assert!(r_triple <= 0.10, "{r_triple}");
    assert!(rp > r_triple, "{rp} vs {r_triple}");
}
