//! The road's pressure-displacement law as the rolling model sees it.
//!
//! The static patch needs two things from the road (METHOD.md section 4): the texture
//! penetration `w_s` at a pressure `p` (the static envelope, from eq. 15 or the computed
//! table) and the dynamic stiffness `K_d` at a penetration `w_s` (eq. 13). Both come from
//! contact-mech; the trait keeps this crate independent of how they were obtained.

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
