//! The whole chain (decomposition, eq. 9-14) over a set of strip profiles.

use profile_core::{Parallelism, Profile};
use serde::{Deserialize, Serialize};

use crate::{ContactCurve, ContactError, LevelContact, TyreParams, contact_curve};

/// Per-strip contact curves and their per-level mean.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StripCurves {
    /// One curve per profile, in input order.
    pub per_strip: Vec<ContactCurve>,
    /// Per-level arithmetic mean over the strips of every number of [`LevelContact`]
    /// (displacement, stiffnesses, pressure, shares; `n` is common). It is the mean of the
    /// per-strip results, not the curve of mean geometry; its pressure is the mean pressure
    /// at each level, so it is again the eq. 14 sum of the mean pressure steps.
    pub mean: ContactCurve,
}

/// Decomposes one profile and builds its curve.
pub fn curve_for_profile(
    profile: &Profile,
    env: &envelope::EnvelopeParams,
    tyre: &TyreParams,
) -> Result<ContactCurve, ContactError> {
    let d = envelope::decompose(profile, env)?;
    contact_curve(&d.levels, tyre)
}

/// The chain on every profile, on rayon's pool or serially; the result is the same bit for
/// bit whatever the choice and the thread count (each strip is computed alone, the mean is
/// summed in input order).
///
/// Errors: an empty set, any strip's decomposition or curve error (the first strip's in
/// input order), strips with different level counts ([`ContactError::LevelMismatch`]; give
/// the strips equal lengths or a fixed level count).
pub fn curves_for_strips(
    profiles: &[Profile],
    env: &envelope::EnvelopeParams,
    tyre: &TyreParams,
    par: Parallelism,
) -> Result<StripCurves, ContactError> {
    let per_strip = par
        .map_slice(profiles, |p| curve_for_profile(p, env, tyre))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    assemble(per_strip)
}

fn assemble(per_strip: Vec<ContactCurve>) -> Result<StripCurves, ContactError> {
    let mean = mean_curve(&per_strip)?;
    Ok(StripCurves { per_strip, mean })
}

/// Per-level mean of several curves (see [`StripCurves::mean`]).
pub fn mean_curve(curves: &[ContactCurve]) -> Result<ContactCurve, ContactError> {
    let first = curves.first().ok_or(ContactError::BadLevels {
        reason: "no strip profile".into(),
    })?;
    let expected = first.levels.len();
    for (strip, c) in curves.iter().enumerate() {
        if c.levels.len() != expected {
            return Err(ContactError::LevelMismatch {
                strip,
                levels: c.levels.len(),
                expected,
            });
        }
    }
    let m = curves.len() as f64;
    let levels = (0..expected)
        .map(|i| {
            let mut acc = [0.0f64; 12];
            for c in curves {
                let l = &c.levels[i];
                let v = [
                    l.displacement,
                    l.step,
                    l.contact_diameter,
                    l.mean_interval,
                    l.k_indentation,
                    l.k_tension_shear,
                    l.k_bending,
                    l.k_total,
                    l.pressure,
                    l.w_indentation,
                    l.w_tension_shear,
                    l.w_bending,
                ];
                for (a, x) in acc.iter_mut().zip(v) {
                    *a += x;
                }
            }
            let a = acc.map(|s| s / m);
            LevelContact {
                n: first.levels[i].n,
                displacement: a[0],
                step: a[1],
                contact_diameter: a[2],
                mean_interval: a[3],
                k_indentation: a[4],
                k_tension_shear: a[5],
                k_bending: a[6],
                k_total: a[7],
                pressure: a[8],
                w_indentation: a[9],
                w_tension_shear: a[10],
                w_bending: a[11],
            }
        })
        .collect();
    Ok(ContactCurve { levels })
}
