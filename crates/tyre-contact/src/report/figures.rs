//! The figures, each a function of plain data (so each is testable on synthetic input).
//!
//! Numbering follows the paper: fig05 (envelopes and search intervals), fig06 (strip
//! profiles), fig07 (per-level statistics), fig08 (stiffness against displacement), fig09
//! (pressure against displacement), fig11 (static solution across the patch), fig12
//! (long-wavelength profile), fig13 (static envelope pushed into `w_NL`), and two the paper
//! does not draw: the contact force against time for one pass and its one-third-octave
//! spectrum. Lengths on linear axes are drawn in mm; log axes keep SI units (m, Pa, N/m^3).

use std::path::{Path, PathBuf};

use super::plot::{Axis, Figure, LegendPos, Panel, PlotError, Series, Style};

const MM: f64 = 1e3;

fn mm(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x * MM).collect()
}

fn positions(n: usize, dx: f64, x0: f64) -> Vec<f64> {
    (0..n).map(|r| (x0 + r as f64 * dx) * MM).collect()
}

/// One envelope of [`fig05_envelopes`].
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeLine {
    /// Level index `n`.
    pub n: usize,
    /// Search interval `q_n` (samples).
    pub q: usize,
    /// `w_n` over the stretch (m).
    pub w: Vec<f64>,
}

/// Fig. 5: a short stretch of profile with the envelopes `w_n` of several levels; the search
/// windows `[m q_n, (m+1) q_n)` of each level are marked as ticked bars under the profile.
/// `start` is the sample index of the stretch in the analysed profile (windows are counted
/// from sample 0 of the profile).
pub fn fig05_envelopes(
    dir: &Path,
    dx: f64,
    start: usize,
    z: &[f64],
    envelopes: &[EnvelopeLine],
) -> Result<(PathBuf, PathBuf), PlotError> {
    let x = positions(z.len(), dx, start as f64 * dx);
    let zmin = z.iter().copied().fold(f64::INFINITY, f64::min) * MM;
    let zmax = z.iter().copied().fold(f64::NEG_INFINITY, f64::max) * MM;
    let span = (zmax - zmin).max(1e-6);
    let mut panel = Panel::new(
        "",
        Axis::linear("distance along the road x (mm)"),
        Axis::linear("height (mm)"),
    )
    .with(Series::new(
        "profile z",
        x.clone(),
        mm(z),
        Style::Line(1),
        7,
    ))
    .legend_at(LegendPos::UpperRight);
    let end = start + z.len();
    for (k, e) in envelopes.iter().enumerate() {
        let c = k;
        panel = panel.with(Series::new(
            format!("w{} (search length {:.1} mm)", e.n, e.q as f64 * dx * MM),
            x.clone(),
            mm(&e.w),
            Style::Line(3),
            c,
        ));
        // Window bars: a horizontal bar with a tick at every window boundary, one row a level.
        let y = zmin - span * (0.12 + 0.09 * k as f64);
        let tick = span * 0.03;
        let (mut bx, mut by) = (Vec::new(), Vec::new());
        bx.extend([x[0], *x.last().unwrap_or(&x[0]), f64::NAN]);
        by.extend([y, y, f64::NAN]);
        let q = e.q.max(1);
        let mut b = start.div_ceil(q) * q;
        while b <= end {
            let xb = b as f64 * dx * MM;
            bx.extend([xb, xb, f64::NAN]);
            by.extend([y - tick, y + tick, f64::NAN]);
            b += q;
        }
        panel = panel.with(Series::new("", bx, by, Style::Line(2), c));
    }
    let fig = Figure::single(
        "fig05_envelopes",
        "Fig. 5: profile, envelopes w_n and search windows (bars under the profile)",
        panel,
    );
    fig.save(dir)
}

/// Fig. 6: strip profiles (name, heights in m) of one strip over a stretch starting at `x0`.
pub fn fig06_strips(
    dir: &Path,
    dx: f64,
    x0: f64,
    strips: &[(String, Vec<f64>)],
) -> Result<(PathBuf, PathBuf), PlotError> {
    let mut panel = Panel::new(
        "",
        Axis::linear("distance along the road x (mm)"),
        Axis::linear("strip profile height (mm)"),
    )
    .legend_at(LegendPos::LowerRight);
    // Drawn from the highest (full) to the lowest (single) so every line stays visible.
    let colours = [0usize, 1, 2];
    for (k, (name, z)) in strips.iter().enumerate() {
        panel = panel.with(Series::new(
            name.clone(),
            positions(z.len(), dx, x0),
            mm(z),
            Style::Line(2),
            colours[k % 3],
        ));
    }
    Figure::single(
        "fig06_strips",
        "Fig. 6: strip profiles of one strip (element-wise maximum)",
        panel,
    )
    .save(dir)
}

/// Per-level statistics of one strip variant for [`fig07_levels`] (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelStats {
    /// Variant name (`single`, `triple`, `full`, or the profile's name).
    pub name: String,
    /// Level indices `n`.
    pub n: Vec<usize>,
    /// Mean envelope `wbar_n` (m).
    pub mean_envelope: Vec<f64>,
    /// Step `W_n` (m).
    pub step: Vec<f64>,
    /// Contact diameter `d_n` (m).
    pub contact_diameter: Vec<f64>,
    /// Mean interval `L_n` (m).
    pub mean_interval: Vec<f64>,
}

/// Fig. 7: per level `n`, the mean envelope, the step `W_n`, the contact diameter `d_n` and
/// the mean interval `L_n`, one line a strip variant.
pub fn fig07_levels(dir: &Path, stats: &[LevelStats]) -> Result<(PathBuf, PathBuf), PlotError> {
    let xl = "level n";
    let mut p1 = Panel::new(
        "mean envelope",
        Axis::linear(xl),
        Axis::linear("mean envelope (mm)"),
    )
    .legend_at(LegendPos::UpperRight);
    let mut p2 = Panel::new("step W_n", Axis::linear(xl), Axis::log("step W_n (m)"))
        .legend_at(LegendPos::LowerLeft);
    let mut p3 = Panel::new(
        "contact diameter d_n",
        Axis::linear(xl),
        Axis::log("contact diameter d_n (m)"),
    )
    .legend_at(LegendPos::LowerLeft);
    let mut p4 = Panel::new(
        "mean interval L_n",
        Axis::linear(xl),
        Axis::log("mean interval L_n (m)"),
    )
    .legend_at(LegendPos::LowerLeft);
    for (k, s) in stats.iter().enumerate() {
        let n: Vec<f64> = s.n.iter().map(|&v| v as f64).collect();
        p1 = p1.with(Series::new(
            s.name.clone(),
            n.clone(),
            mm(&s.mean_envelope),
            Style::LinePoints(2),
            k,
        ));
        p2 = p2.with(Series::new(
            s.name.clone(),
            n.clone(),
            s.step.clone(),
            Style::LinePoints(2),
            k,
        ));
        p3 = p3.with(Series::new(
            s.name.clone(),
            n.clone(),
            s.contact_diameter.clone(),
            Style::LinePoints(2),
            k,
        ));
        p4 = p4.with(Series::new(
            s.name.clone(),
            n,
            s.mean_interval.clone(),
            Style::LinePoints(2),
            k,
        ));
    }
    Figure::grid(
        "fig07_levels",
        "Fig. 7: envelope statistics per level n",
        vec![p1, p2, p3, p4],
        2,
    )
    .save(dir)
}

/// The stiffness curve of [`fig08_stiffness`] (SI units, per level).
#[derive(Debug, Clone, PartialEq)]
pub struct StiffnessData {
    /// Mean displacement (m).
    pub displacement: Vec<f64>,
    /// Indentation stiffness K_i (N/m^3).
    pub k_indentation: Vec<f64>,
    /// Tension-shear stiffness K_ts (N/m^3).
    pub k_tension_shear: Vec<f64>,
    /// Bending stiffness K_b (N/m^3).
    pub k_bending: Vec<f64>,
    /// Combined (series) stiffness K_n (N/m^3).
    pub k_total: Vec<f64>,
    /// Tread-block stiffness E/h (N/m^3).
    pub tread: f64,
    /// The eq. 13 fit evaluated on a fine displacement grid: (displacement, stiffness).
    pub fit: Option<(Vec<f64>, Vec<f64>)>,
}

/// Fig. 8: stiffness against mean displacement on log axes.
pub fn fig08_stiffness(dir: &Path, d: &StiffnessData) -> Result<(PathBuf, PathBuf), PlotError> {
    let mut p = Panel::new(
        "",
        Axis::log("mean displacement (m)"),
        Axis::log("stiffness per area (N/m^3)"),
    )
    .with(Series::new(
        "indentation K_i",
        d.displacement.clone(),
        d.k_indentation.clone(),
        Style::LinePoints(2),
        0,
    ))
    .with(Series::new(
        "tension-shear K_ts",
        d.displacement.clone(),
        d.k_tension_shear.clone(),
        Style::LinePoints(2),
        1,
    ))
    .with(Series::new(
        "bending K_b",
        d.displacement.clone(),
        d.k_bending.clone(),
        Style::LinePoints(2),
        2,
    ))
    .with(Series::new(
        "combined K_n",
        d.displacement.clone(),
        d.k_total.clone(),
        Style::LinePoints(3),
        6,
    ))
    .hline("tread blocks E/h", d.tread, 3)
    .legend_at(LegendPos::LowerRight);
    if let Some((w, k)) = &d.fit {
        p = p.with(Series::new(
            "eq. 13 fit",
            w.clone(),
            k.clone(),
            Style::Dashed(3),
            4,
        ));
    }
    Figure::single(
        "fig08_stiffness",
        "Fig. 8: contact stiffness against mean displacement",
        p,
    )
    .save(dir)
}

/// A further curve of fig. 9 beside the strip variants: name, displacement (m), pressure
/// (Pa) and how it is drawn (the default law, the exact contact).
pub type ReferenceCurve = (String, Vec<f64>, Vec<f64>, Style);

/// Fig. 9: pressure against displacement, one curve a strip variant (name, displacement m,
/// pressure Pa), the operating pressure, the eq. 15 fit (displacement, pressure) and the
/// `references` (the default law and the exact contact where the input is a surface).
pub fn fig09_pressure(
    dir: &Path,
    curves: &[(String, Vec<f64>, Vec<f64>)],
    operating_pressure: f64,
    fit: Option<(&[f64], &[f64])>,
    references: &[ReferenceCurve],
) -> Result<(PathBuf, PathBuf), PlotError> {
    let mut p = Panel::new(
        "",
        Axis::log("mean displacement (m)"),
        Axis::log("contact pressure (Pa)"),
    )
    .legend_at(LegendPos::UpperLeft);
    for (k, (name, w, pr)) in curves.iter().enumerate() {
        p = p.with(Series::new(
            name.clone(),
            w.clone(),
            pr.clone(),
            Style::LinePoints(2),
            k,
        ));
    }
    if let Some((w, pr)) = fit {
        p = p.with(Series::new(
            "eq. 15 fit",
            w.to_vec(),
            pr.to_vec(),
            Style::Dashed(3),
            4,
        ));
    }
    for (k, (name, w, pr, style)) in references.iter().enumerate() {
        p = p.with(Series::new(
            name.clone(),
            w.clone(),
            pr.clone(),
            *style,
            5 + k,
        ));
    }
    p = p.hline(
        format!("operating pressure {:.2e} Pa", operating_pressure),
        operating_pressure,
        7,
    );
    Figure::single(
        "fig09_pressure",
        "Fig. 9: contact pressure against mean displacement",
        p,
    )
    .save(dir)
}

/// The static solution across the patch for [`fig11_static`] (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticData {
    /// Positions along the patch (m).
    pub x: Vec<f64>,
    /// Static pressure p_s (Pa).
    pub pressure: Vec<f64>,
    /// Static envelope w_s (m).
    pub static_envelope: Vec<f64>,
    /// Static stiffness K_s = p_s / w_s (N/m^3).
    pub k_static: Vec<f64>,
    /// Dynamic stiffness K_d of the road law (eq. 13 or the table) (N/m^3).
    pub k_dynamic: Vec<f64>,
    /// Belt displacement w (m), if available.
    pub w: Option<Vec<f64>>,
}

/// Fig. 11: normalised static pressure and static envelope, and K_s, K_d across the patch.
pub fn fig11_static(dir: &Path, s: &StaticData) -> Result<(PathBuf, PathBuf), PlotError> {
    // The window: the loaded part of the grid and a quarter of its length on each side.
    let loaded: Vec<f64> =
        s.x.iter()
            .zip(&s.pressure)
            .filter(|(_, p)| **p > 0.0)
            .map(|(x, _)| *x)
            .collect();
    let (lo, hi) = match (loaded.first(), loaded.last()) {
        (Some(&a), Some(&b)) if b > a => (a - 0.25 * (b - a), b + 0.25 * (b - a)),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let keep: Vec<usize> = (0..s.x.len())
        .filter(|&i| s.x[i] >= lo && s.x[i] <= hi)
        .collect();
    let pick = |v: &[f64]| -> Vec<f64> { keep.iter().map(|&i| v[i]).collect() };
    let s = &StaticData {
        x: pick(&s.x),
        pressure: pick(&s.pressure),
        static_envelope: pick(&s.static_envelope),
        k_static: pick(&s.k_static),
        k_dynamic: pick(&s.k_dynamic),
        w: s.w.as_ref().map(|w| pick(w)),
    };
    let x = mm(&s.x);
    let pmax = s
        .pressure
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let wmax = s
        .static_envelope
        .iter()
        .copied()
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let pn: Vec<f64> = s.pressure.iter().map(|p| p / pmax).collect();
    let wn: Vec<f64> = s.static_envelope.iter().map(|w| w / wmax).collect();
    let p1 = Panel::new(
        "",
        Axis::linear("position in the patch x (mm)"),
        Axis::linear("normalised value (-)").with_range(0.0, 1.12),
    )
    .with(Series::new(
        format!("pressure p_s / {pmax:.3e} Pa"),
        x.clone(),
        pn,
        Style::Line(3),
        0,
    ))
    .with(Series::new(
        format!("static envelope w_s / {:.3} mm", wmax * MM),
        x.clone(),
        wn,
        Style::Dashed(3),
        1,
    ))
    .legend_at(LegendPos::LowerRight);
    let p2 = Panel::new(
        "",
        Axis::linear("position in the patch x (mm)"),
        Axis::log("stiffness per area (N/m^3)"),
    )
    .with(Series::new(
        "K_s = p_s / w_s (eq. 19)",
        x.clone(),
        s.k_static.clone(),
        Style::Line(3),
        2,
    ))
    .with(Series::new(
        "K_d (road law at w_s)",
        x,
        s.k_dynamic.clone(),
        Style::Dashed(3),
        3,
    ))
    .legend_at(LegendPos::LowerRight);
    let mut fig = Figure::grid(
        "fig11_static",
        "Fig. 11: static solution across the contact patch",
        vec![p1, p2],
        1,
    );
    fig.size = (1000, 900);
    fig.save(dir)
}

/// Fig. 12: the long-wavelength profile `w_L` with the profile, over a stretch starting at
/// `x0`, and the patch (length `contact_length`, centred at `patch_centre`) marked.
pub fn fig12_long_wave(
    dir: &Path,
    dx: f64,
    x0: f64,
    z: &[f64],
    w_l: &[f64],
    patch_centre: f64,
    contact_length: f64,
    level: usize,
) -> Result<(PathBuf, PathBuf), PlotError> {
    let x = positions(z.len(), dx, x0);
    let p = Panel::new(
        "",
        Axis::linear("distance along the road x (mm)"),
        Axis::linear("height (mm)"),
    )
    .with(Series::new(
        "profile z",
        x.clone(),
        mm(z),
        Style::Line(1),
        7,
    ))
    .with(Series::new(
        format!("long wave w_L (spline through level {level} peaks)"),
        x,
        mm(w_l),
        Style::Line(3),
        0,
    ))
    .vline(
        "contact patch edges",
        (patch_centre - contact_length / 2.0) * MM,
        1,
    )
    .vline("", (patch_centre + contact_length / 2.0) * MM, 1)
    .legend_at(LegendPos::LowerRight);
    Figure::single(
        "fig12_long_wave",
        "Fig. 12: long-wavelength profile through the contact patch",
        p,
    )
    .save(dir)
}

/// Fig. 13: at one instant, the short-wavelength road `w_NL` under the patch, the rubber
/// surface `-w_s(x)` (the static envelope pushed into `w_NL`) and the penetration
/// `wr = max(0, w_NL + w_s)` (all in m, at positions `x` in m across the patch).
pub fn fig13_penetration(
    dir: &Path,
    x: &[f64],
    w_nl: &[f64],
    w_s: &[f64],
    time: f64,
) -> Result<(PathBuf, PathBuf), PlotError> {
    let xm = mm(x);
    let rubber: Vec<f64> = w_s.iter().map(|w| -w * MM).collect();
    let wr: Vec<f64> = w_nl
        .iter()
        .zip(w_s)
        .map(|(a, b)| (a + b).max(0.0) * MM)
        .collect();
    let p = Panel::new(
        "",
        Axis::linear("position in the patch x (mm)"),
        Axis::linear("height, penetration (mm)"),
    )
    .with(Series::new(
        "short-wave road w_NL",
        xm.clone(),
        mm(w_nl),
        Style::Line(1),
        7,
    ))
    .with(Series::new(
        "rubber surface -w_s",
        xm.clone(),
        rubber,
        Style::Line(3),
        0,
    ))
    .with(Series::new(
        "penetration wr = max(0, w_NL + w_s)",
        xm,
        wr,
        Style::Line(2),
        1,
    ))
    .legend_at(LegendPos::LowerRight);
    Figure::single(
        "fig13_penetration",
        format!(
            "Fig. 13: static envelope pushed into w_NL at t = {:.1} ms",
            time * 1e3
        ),
        p,
    )
    .save(dir)
}

/// The force of a pass: each series is (name, time step in s, force in N), drawn against
/// time, with the static wheel load when given.
pub fn fig_force_time(
    dir: &Path,
    series: &[(String, f64, Vec<f64>)],
    load: Option<f64>,
    title: &str,
) -> Result<(PathBuf, PathBuf), PlotError> {
    let mut p = Panel::new("", Axis::linear("time t (ms)"), Axis::linear("force (N)"))
        .legend_at(LegendPos::LowerRight);
    for (k, (name, dt, f)) in series.iter().enumerate() {
        let t: Vec<f64> = (0..f.len()).map(|i| i as f64 * dt * 1e3).collect();
        p = p.with(Series::new(
            name.clone(),
            t,
            f.clone(),
            Style::Line(if k == 0 { 1 } else { 2 }),
            k,
        ));
    }
    if let Some(l) = load {
        p = p.hline(format!("wheel load {l:.0} N"), l, 6);
    }
    Figure::single("fig_force_time", title, p).save(dir)
}

/// One-third-octave spectrum: (name, band centre frequencies in Hz, band levels in dB).
pub fn fig_force_spectrum(
    dir: &Path,
    spectra: &[(String, Vec<f64>, Vec<f64>)],
    reference: &str,
) -> Result<(PathBuf, PathBuf), PlotError> {
    let mut p = Panel::new(
        "",
        Axis::log("one-third-octave band centre frequency (Hz)"),
        Axis::linear(format!("force band level (dB re {reference})")),
    )
    .legend_at(LegendPos::UpperRight);
    for (k, (name, f, l)) in spectra.iter().enumerate() {
        p = p.with(Series::new(
            name.clone(),
            f.clone(),
            l.clone(),
            Style::LinePoints(2),
            k,
        ));
    }
    Figure::single(
        "fig_force_spectrum",
        "One-third-octave spectrum of the contact force",
        p,
    )
    .save(dir)
}
