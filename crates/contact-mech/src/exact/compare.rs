//! The envelope model against the exact solution on the same surface.
//!
//! At each mean pressure `p` of an exact curve the model's mean displacement `wbar(p)`
//! ([`ContactCurve::displacement_at_pressure`], eq. 11 and 14 interpolated log-log) is set
//! beside the exact approach `delta(p)` (module [`crate::exact`]); the figure of merit is the
//! RMS relative difference over the pressures,
//!
//! $$ e_{rms} = \sqrt{\frac1m \sum_{k=1}^{m} \left(\frac{\bar w(p_k) - \delta(p_k)}{\delta(p_k)}\right)^2 } . $$

use envelope::{EnvelopeParams, SegmentSpec, decompose_segmented};
use profile_core::Surface;
use profile_core::strip::{StripVariant, strip_profile};
use serde::{Deserialize, Serialize};

use super::ExactCurve;
use crate::{ContactCurve, ContactError, PressureLaw, TyreParams, contact_curve, mean_curve};

/// One pressure of a comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparePoint {
    /// Mean pressure (Pa).
    pub pressure: f64,
    /// Exact approach `delta` (m).
    pub approach: f64,
    /// Model mean displacement `wbar` at the pressure (m).
    pub model_displacement: f64,
    /// `(wbar - delta) / delta`.
    pub relative_difference: f64,
}

/// The model against the exact curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// One point per exact pressure, in its order.
    pub points: Vec<ComparePoint>,
    /// RMS of the relative differences (module doc).
    pub rms_relative_difference: f64,
}

/// The model curve of one strip variant beside the exact curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantComparison {
    /// Strip variant of the model's profile.
    pub variant: StripVariant,
    /// The model's curve (per-level mean over segments for profiles longer than 2 m).
    pub curve: ContactCurve,
    /// The comparison.
    pub comparison: Comparison,
}

/// Compares a model's law (the paper's [`ContactCurve`] or the bearing law, any
/// [`PressureLaw`]) with an exact curve at the exact curve's pressures. Errors: a pressure
/// beyond the model's law ([`ContactError::PressureBeyondCurve`]), an exact approach that is
/// not positive.
pub fn compare(model: &impl PressureLaw, exact: &ExactCurve) -> Result<Comparison, ContactError> {
    let mut points = Vec::with_capacity(exact.points.len());
    for e in &exact.points {
        if e.approach.is_nan() || e.approach <= 0.0 {
            return Err(ContactError::InvalidArgument {
                name: "approach",
                value: e.approach,
                reason: "the exact approach must be positive to compare with",
            });
        }
        let w = model.displacement_at_pressure(e.pressure)?;
        points.push(ComparePoint {
            pressure: e.pressure,
            approach: e.approach,
            model_displacement: w,
            relative_difference: (w - e.approach) / e.approach,
        });
    }
    if points.is_empty() {
        return Err(ContactError::EmptyCurve);
    }
    let ms = points
        .iter()
        .map(|p| p.relative_difference * p.relative_difference)
        .sum::<f64>()
        / points.len() as f64;
    Ok(Comparison {
        points,
        rms_relative_difference: ms.sqrt(),
    })
}

/// The model's curve of a surface: the strip profile of width `tyre.strip_width` at the
/// centre of the surface, decomposed as `tyre-contact pressure` does (1 m segments beyond
/// 2 m, their per-level mean curve).
pub fn model_curve(
    surface: &Surface,
    variant: StripVariant,
    env: &EnvelopeParams,
    tyre: &TyreParams,
) -> Result<ContactCurve, ContactError> {
    let centre = (surface.ny() as f64 - 1.0) * surface.dy / 2.0;
    let profile = strip_profile(surface, centre, tyre.strip_width, variant)?;
    let d = decompose_segmented(&profile, env, SegmentSpec::Auto)?;
    let curves = d
        .segments
        .iter()
        .map(|s| contact_curve(&s.levels, tyre))
        .collect::<Result<Vec<_>, _>>()?;
    if curves.len() == 1 {
        Ok(curves.into_iter().next().expect("one curve"))
    } else {
        mean_curve(&curves)
    }
}

/// [`model_curve`] and [`compare`] for each strip variant, on the surface the exact curve
/// was solved on.
pub fn compare_variants(
    surface: &Surface,
    exact: &ExactCurve,
    variants: &[StripVariant],
    env: &EnvelopeParams,
    tyre: &TyreParams,
) -> Result<Vec<VariantComparison>, ContactError> {
    variants
        .iter()
        .map(|&variant| {
            let curve = model_curve(surface, variant, env, tyre)?;
            let comparison = compare(&curve, exact)?;
            Ok(VariantComparison {
                variant,
                curve,
                comparison,
            })
        })
        .collect()
}
