//! The road's pressure-displacement law as the rolling model sees it.
//!
//! The static patch needs two things from the road (`docs/method.md`, section 9): the texture
//! penetration `w_s` at a pressure `p` (the static envelope) and the dynamic stiffness `K_d`
//! at a penetration `w_s`. The trait keeps this crate independent of how they were obtained.
//!
//! - [`ConsistentRoadLaw`] (default of the command line and the report): the law the force
//!   pass of eq. 22 itself implies on the tracks it reads,
//!   $$ p_c(w) = \frac{E^\ast Q}{b} \cdot \frac1Q \sum_q g_q(w), \qquad
//!   g_q(w) = \frac1R \sum_r \max\bigl(0, w_{NL,q,r} + w\bigr), $$
//!   inverted for $w_s(p)$, with $K_d = dp_c/dw$. With it the whole-pass mean of the total
//!   contact force equals the wheel load.
//! - [`TableRoadLaw`] and [`FittedRoadLaw`]: the envelope law of eq. 14 (the computed table)
//!   or its fits (eq. 15, eq. 13, the first reading), from contact-mech. With them the force
//!   pass carries a few times the wheel load (`docs/method.md`, section 9, gives the factor).
//!
//! `docs/method-choices.md` gives the reasons and the numbers.

/// The road's contact law: static envelope and dynamic stiffness.
pub trait RoadLaw: Sync {
    /// Texture penetration `w_s` (m) at contact pressure `pressure` (Pa, > 0).
    fn static_envelope(&self, pressure: f64) -> f64;
    /// Dynamic contact stiffness per area `K_d` (N/m^3) at penetration `w_s` (m) (eq. 13).
    fn dynamic_stiffness(&self, w_s: f64) -> f64;
}

/// A linear road: `w_s = p / K_s0`, and a constant dynamic stiffness `K_d0`. The closed-form
/// law of the tests and the fallback when no road curve is at hand.
///
/// ```
/// use tyre_fd::road_law::{LinearRoadLaw, RoadLaw};
/// let law = LinearRoadLaw { static_stiffness: 4.25e8, dynamic_stiffness: 1.5e9 };
/// assert!((law.static_envelope(2e5) - 2e5 / 4.25e8).abs() < 1e-15);
/// assert_eq!(law.dynamic_stiffness(1e-4), 1.5e9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearRoadLaw {
    /// Static secant stiffness `K_s0` (N/m^3).
    pub static_stiffness: f64,
    /// Dynamic stiffness `K_d0` (N/m^3).
    pub dynamic_stiffness: f64,
}

impl RoadLaw for LinearRoadLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        pressure.max(0.0) / self.static_stiffness
    }
    fn dynamic_stiffness(&self, _w_s: f64) -> f64 {
        self.dynamic_stiffness
    }
}

/// A law from two closures (e.g. the contact-mech fits of eq. 15 and eq. 13).
pub struct FnRoadLaw<S, D> {
    /// `p -> w_s`.
    pub static_envelope: S,
    /// `w_s -> K_d`.
    pub dynamic_stiffness: D,
}

impl<S, D> RoadLaw for FnRoadLaw<S, D>
where
    S: Fn(f64) -> f64 + Sync,
    D: Fn(f64) -> f64 + Sync,
{
    fn static_envelope(&self, pressure: f64) -> f64 {
        (self.static_envelope)(pressure)
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        (self.dynamic_stiffness)(w_s)
    }
}

/// The road's fitted laws from contact-mech: the static envelope from eq. 15
/// ([`contact_mech::Eq15Fit::displacement`]) and the dynamic stiffness from eq. 13
/// ([`contact_mech::Eq13Fit::eval`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FittedRoadLaw {
    /// Fit of eq. 15 (pressure to displacement).
    pub eq15: contact_mech::Eq15Fit,
    /// Fit of eq. 13 (displacement to dynamic stiffness).
    pub eq13: contact_mech::Eq13Fit,
}

impl FittedRoadLaw {
    /// Both fits of a road's pressure-displacement curve, with the default saturation values
    /// (the last level's).
    pub fn from_curve(
        curve: &contact_mech::ContactCurve,
    ) -> Result<Self, contact_mech::ContactError> {
        Ok(Self {
            eq15: contact_mech::Eq15Fit::fit(curve, None, None)?,
            eq13: contact_mech::Eq13Fit::fit(curve, None)?,
        })
    }
}

impl RoadLaw for FittedRoadLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        self.eq15.displacement(pressure)
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        self.eq13.eval(w_s)
    }
}

/// The road's computed table itself, without fits: the static envelope by log-log
/// interpolation of the pressure-displacement points (eq. 14,
/// [`contact_mech::ContactCurve::displacement_at_pressure`]) and the dynamic stiffness as the
/// tangent stiffness $K_n$ of the levels
/// ([`contact_mech::ContactCurve::tangent_stiffness`]).
///
/// The default of the rolling command and the report. The first reading takes K_d(x) from the
/// fit of eq. 13, whose fixed exponents (1, 4, 8) follow real curves loosely (RMS log10
/// residual 0.38 on the default surface): at the operating displacement the fit is a third of
/// the curve's own slope, and K_d0 comes out at K_s0 (1.02 K_s0), where the paper finds K_s0
/// about a quarter of K_d0 (1.5e9 / 4.25e8 = 3.5). The table keeps the curve's slope (K_d0 =
/// 3.05 K_s0 on the default surface, `tests/it/road_law.rs`). Beyond the last level the surface
/// is saturated (every sample of the strip in contact): pressures above the last level's give
/// the last displacement and its stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRoadLaw {
    curve: contact_mech::ContactCurve,
    max_pressure: f64,
    max_displacement: f64,
}

impl TableRoadLaw {
    /// The law of a road's curve. Errors: [`contact_mech::ContactError::EmptyCurve`] when no
    /// level is in contact.
    pub fn from_curve(
        curve: &contact_mech::ContactCurve,
    ) -> Result<Self, contact_mech::ContactError> {
        let pts = curve.monotone_points();
        if pts.len() < 2 {
            return Err(contact_mech::ContactError::EmptyCurve);
        }
        // the stiffness table must have a level in contact too
        curve.tangent_stiffness(0.0)?;
        Ok(Self {
            curve: curve.clone(),
            max_pressure: curve.max_pressure(),
            max_displacement: curve.max_displacement(),
        })
    }
}

impl RoadLaw for TableRoadLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        let p = if pressure.is_finite() { pressure } else { 0.0 };
        self.curve
            .displacement_at_pressure(p.clamp(0.0, self.max_pressure))
            .unwrap_or(0.0)
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        let w = if w_s.is_finite() { w_s } else { 0.0 };
        self.curve
            .tangent_stiffness(w.clamp(0.0, self.max_displacement))
            .unwrap_or(0.0)
    }
}

/// Which road law the rolling model reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RoadLawKind {
    /// The law the force pass implies on its tracks ([`ConsistentRoadLaw`], default): the
    /// whole-pass mean contact force is the wheel load.
    #[default]
    Consistent,
    /// The computed table of eq. 14 ([`TableRoadLaw`], the paper's construction).
    Table,
    /// The fits of eq. 15 and eq. 13 ([`FittedRoadLaw`], the first reading).
    Fit,
}

impl std::fmt::Display for RoadLawKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Consistent => "consistent",
            Self::Table => "table",
            Self::Fit => "fit",
        })
    }
}

/// A road curve's law: the table or the fits (the consistent law needs the tracks, not the
/// curve: [`ConsistentRoadLaw::from_tracks`]).
#[derive(Debug, Clone, PartialEq)]
pub enum CurveLaw {
    /// The computed table.
    Table(TableRoadLaw),
    /// The fits of eq. 15 and eq. 13.
    Fit(FittedRoadLaw),
}

impl CurveLaw {
    /// The law of `kind` for a road's curve; [`RoadLawKind::Consistent`] is not a law of the
    /// curve and reads as the table here (the curve's own law, used before any track exists).
    pub fn from_curve(
        kind: RoadLawKind,
        curve: &contact_mech::ContactCurve,
    ) -> Result<Self, contact_mech::ContactError> {
        Ok(match kind {
            RoadLawKind::Table | RoadLawKind::Consistent => {
                Self::Table(TableRoadLaw::from_curve(curve)?)
            }
            RoadLawKind::Fit => Self::Fit(FittedRoadLaw::from_curve(curve)?),
        })
    }
}

impl RoadLaw for CurveLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        match self {
            Self::Table(l) => l.static_envelope(pressure),
            Self::Fit(l) => l.static_envelope(pressure),
        }
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        match self {
            Self::Table(l) => l.dynamic_stiffness(w_s),
            Self::Fit(l) => l.dynamic_stiffness(w_s),
        }
    }
}

/// The pressure-displacement law that the force pass of eq. 22 implies on its own tracks:
/// the belt of width `b` pressed uniformly to depth `w` below the tips of the `Q` tracks
/// carries, per area,
///
/// $$ p_c(w) = \frac{E^\ast}{D_c} \cdot \frac1Q \sum_q g_q(w), \qquad D_c = \frac{b}{Q},
///    \qquad g_q(w) = \frac1{R_q} \sum_r \max\bigl(0,\ w_{NL,q,r} + w\bigr), $$
///
/// the contact force of each strip (eq. 1b summed over its runs, $E^\ast g_q$ per length) over
/// the width $D_c$ of belt each track stands for ($D_c = D$ when $Q = \lfloor b/D \rfloor$ and
/// $b$ is a whole number of strips; it is `forces::penetration_pressure` with `D = b/Q`).
///
/// - Static envelope: $w_s(p) = p_c^{-1}(p)$, exact ($p_c$ is continuous, piecewise linear and
///   strictly increasing once a sample is in contact).
/// - Dynamic stiffness: the tangent
///   $K_d(w) = dp_c/dw = \frac{E^\ast}{D_c} \frac1Q \sum_q \beta_q(w)$, $\beta_q$ the fraction of
///   track $q$'s samples above the rubber surface: the time mean of the moving stiffness
///   $(E^\ast/D)\,w_{r0}$ of eq. 23.
///
/// Why: over one whole pass every patch node $x_i$ meets every road sample of every track
/// once, so the mean total force is $E^\ast \Delta x \sum_q \sum_i g_q(w_s(x_i)) =
/// b\,\Delta x \sum_i p_c(w_s(x_i))$; with $w_s = p_c^{-1}(p_s)$ that is $b \int p_s\,dx$, the
/// wheel load. The envelope law of eq. 14 (the [`TableRoadLaw`]) is softer than $p_c$, so
/// with it the force pass carries a few times the load (`docs/method.md`, section 9).
///
/// ```
/// use profile_core::Profile;
/// use tyre_fd::road_law::{ConsistentRoadLaw, RoadLaw};
/// use tyre_fd::tracks::{build_tracks, TrackSource};
/// let z: Vec<f64> = (0..4000).map(|i| 2e-3 * (i as f64 * 0.37).sin().powi(9)).collect();
/// let p = Profile { dx: 2.5e-4, z };
/// let tracks = build_tracks(TrackSource::Strips(&[p]), 0.1, &Default::default()).unwrap();
/// let law = ConsistentRoadLaw::from_tracks(&tracks, 2.0e6, 0.14).unwrap();
/// let w = law.static_envelope(2e5);
/// assert!((law.pressure(w) / 2e5 - 1.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ConsistentRoadLaw {
    /// `E* / D_c` (N/m^3 per unit mean penetration).
    scale: f64,
    /// Heights of every track's samples, descending.
    z: Vec<f64>,
    /// Running sums of the weights `1 / (Q R_q)` (index `k`: the first `k` heights).
    cum_c: Vec<f64>,
    /// Running sums of weight times height.
    cum_cz: Vec<f64>,
    /// `p_c` at the breakpoints `w = -z_k` (ascending).
    p_break: Vec<f64>,
    /// `D_c = b / Q` (m).
    strip_width: f64,
}

impl ConsistentRoadLaw {
    /// The law of `tracks` for a tread of plane-strain modulus `e_star` (Pa) on a belt of
    /// width `width` (m). Errors: [`crate::FdError::InvalidParameter`] when there is no track,
    /// a track is empty, `e_star` or `width` is not positive, or a height is not finite.
    pub fn from_tracks(
        tracks: &crate::tracks::Tracks,
        e_star: f64,
        width: f64,
    ) -> crate::Result<Self> {
        crate::error::positive_finite("e_star", e_star, crate::error::POSITIVE_FINITE)?;
        crate::error::positive_finite("width", width, crate::error::POSITIVE_FINITE)?;
        let q = tracks.len();
        if q == 0 {
            return Err(crate::FdError::InvalidParameter {
                name: "tracks",
                value: 0.0,
                reason: "the consistent road law needs at least one track",
            });
        }
        let mut counts = vec![0usize; tracks.w_nl.len()];
        for &p in &tracks.profile_of {
            counts[p] += 1;
        }
        let mut pairs: Vec<(f64, f64)> = Vec::new();
        for (&count, w_nl) in counts.iter().zip(&tracks.w_nl) {
            if count == 0 {
                continue;
            }
            if w_nl.is_empty() {
                return Err(crate::FdError::InvalidParameter {
                    name: "tracks",
                    value: 0.0,
                    reason: "a track has no sample",
                });
            }
            if let Some(index) = w_nl.iter().position(|v| !v.is_finite()) {
                return Err(crate::FdError::NonFinite {
                    what: "short-wavelength track",
                    index,
                });
            }
            let c = count as f64 / (q as f64 * w_nl.len() as f64);
            pairs.extend(w_nl.iter().map(|&z| (z, c)));
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let n = pairs.len();
        let strip_width = width / q as f64;
        let scale = e_star / strip_width;
        let mut cum_c = Vec::with_capacity(n + 1);
        let mut cum_cz = Vec::with_capacity(n + 1);
        cum_c.push(0.0);
        cum_cz.push(0.0);
        for &(z, c) in &pairs {
            cum_c.push(cum_c[cum_c.len() - 1] + c);
            cum_cz.push(cum_cz[cum_cz.len() - 1] + c * z);
        }
        let z: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        // at w = -z_k the first k heights are in contact (the k-th just touches)
        let p_break = (0..n)
            .map(|k| (scale * (cum_c[k] * -z[k] + cum_cz[k])).max(0.0))
            .collect();
        Ok(Self {
            scale,
            z,
            cum_c,
            cum_cz,
            p_break,
            strip_width,
        })
    }

    /// Number of heights above the rubber surface at depth `w`.
    fn in_contact(&self, w: f64) -> usize {
        self.z.partition_point(|&z| z > -w)
    }

    /// The pressure $p_c(w)$ (Pa) at depth `w` (m) below the reference of the tracks
    /// (`w_NL = 0`, the long-wave spline).
    pub fn pressure(&self, w: f64) -> f64 {
        let k = self.in_contact(w);
        (self.scale * (self.cum_c[k] * w + self.cum_cz[k])).max(0.0)
    }

    /// The depth of first contact (m): the highest sample sits at `-first_contact()`, and
    /// $p_c = 0$ at or above it.
    pub fn first_contact(&self) -> f64 {
        -self.z[0]
    }

    /// The width of belt each track stands for, $D_c = b/Q$ (m).
    pub fn strip_width(&self) -> f64 {
        self.strip_width
    }

    /// Secant stiffness $p / w_s(p)$ (N/m^3) at pressure `p` (Pa); `None` when the static
    /// envelope there is not positive (a road whose highest samples carry `p` above the
    /// reference).
    pub fn secant_stiffness(&self, p: f64) -> Option<f64> {
        let w = self.static_envelope(p);
        (w > 0.0 && p > 0.0).then(|| p / w)
    }
}

impl RoadLaw for ConsistentRoadLaw {
    fn static_envelope(&self, pressure: f64) -> f64 {
        let p = if pressure.is_finite() {
            pressure.max(0.0)
        } else {
            0.0
        };
        if p <= 0.0 {
            return self.first_contact();
        }
        // the last breakpoint at or below p: on [w_j, w_j+1] the heights 0..=j are in contact
        let j = self.p_break.partition_point(|&pb| pb <= p).max(1) - 1;
        let k = j + 1;
        (p / self.scale - self.cum_cz[k]) / self.cum_c[k]
    }
    fn dynamic_stiffness(&self, w_s: f64) -> f64 {
        let w = if w_s.is_finite() { w_s } else { 0.0 };
        self.scale * self.cum_c[self.in_contact(w)]
    }
}
