//! Single-particle (eq. 1a,b) and uniform-array (eq. 10a-c, 9) stiffness.

use crate::ContactError;
use crate::error::{POSITIVE_FINITE, positive_finite};

/// Single-particle contact stiffness (eq. 1a), `K_I = 2 E* a = E* d` (N/m).
///
/// `d` is the diameter of the particle's section in the plane of the rubber surface.
///
/// ```
/// assert_eq!(contact_mech::particle_stiffness(4e7, 2e-3), 8e4);
/// ```
pub fn particle_stiffness(e_star: f64, diameter: f64) -> f64 {
    e_star * diameter
}

/// Single-particle contact force (eq. 1b), `F = E* \int_0^{w_i} 2a\,dw`: `E*` times the area
/// of the vertical section of the particle above the rubber surface (area in m^2, force
/// in N).
///
/// `section` holds the heights (m) of the particle section sampled at spacing `dx` (m); the
/// rubber surface stands `penetration` (m) below the highest sample. The area is the exact
/// integral of the positive part of the piecewise-linear interpolant of the samples above
/// the rubber surface (the crossings are located inside the segments).
///
/// A penetration `<= 0` or an empty section gives 0; non-finite input propagates as NaN
/// (use [`try_particle_force`] for a checked call).
///
/// For a sphere of radius `R` the approximation is stiffer than Hertz, see
/// [`sphere_force_ratio_to_hertz`]: the ratio tends to `sqrt(2)` at small penetration.
pub fn particle_force(e_star: f64, section: &[f64], dx: f64, penetration: f64) -> f64 {
    if section.is_empty() || penetration <= 0.0 {
        return 0.0;
    }
    let top = section.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let base = top - penetration;
    let mut area = 0.0;
    for pair in section.windows(2) {
        let (a, b) = (pair[0] - base, pair[1] - base);
        area += positive_part_integral(a, b) * dx;
    }
    e_star * area
}

/// [`particle_force`] with its input checked: a non-positive or non-finite `e_star` or `dx`,
/// a negative or non-finite penetration, fewer than two samples or a non-finite height is an
/// error.
pub fn try_particle_force(
    e_star: f64,
    section: &[f64],
    dx: f64,
    penetration: f64,
) -> Result<f64, ContactError> {
    positive_finite("e_star", e_star, POSITIVE_FINITE)?;
    positive_finite("dx", dx, POSITIVE_FINITE)?;
    if !(penetration.is_finite() && penetration >= 0.0) {
        return Err(ContactError::InvalidArgument {
            name: "penetration",
            value: penetration,
            reason: "must be non-negative and finite",
        });
    }
    if section.len() < 2 {
        return Err(ContactError::InvalidArgument {
            name: "section",
            value: section.len() as f64,
            reason: "a particle section needs at least 2 samples",
        });
    }
    if let Some(&v) = section.iter().find(|v| !v.is_finite()) {
        return Err(ContactError::InvalidArgument {
            name: "section",
            value: v,
            reason: "heights must be finite",
        });
    }
    Ok(particle_force(e_star, section, dx, penetration))
}

/// Integral over a unit interval of `max(0, f)` for `f` linear from `a` to `b`.
fn positive_part_integral(a: f64, b: f64) -> f64 {
    if a >= 0.0 && b >= 0.0 {
        0.5 * (a + b)
    } else if a <= 0.0 && b <= 0.0 {
        0.0
    } else {
        let p = a.max(b);
        let n = a.min(b);
        // positive triangle of base p / (p - n)
        0.5 * p * p / (p - n)
    }
}

/// Area of the circular segment of height `delta` cut from a circle of radius `r` (m^2):
/// `R^2 acos((R-delta)/R) - (R-delta) sqrt(2 R delta - delta^2)`, for `0 <= delta <= 2R`.
pub fn circle_segment_area(r: f64, delta: f64) -> f64 {
    let delta = delta.clamp(0.0, 2.0 * r);
    let c = r - delta;
    // acos(1 - delta/R) = 2 asin(sqrt(delta / 2R)), well conditioned at small delta
    2.0 * r * r * (delta / (2.0 * r)).sqrt().asin()
        - c * (2.0 * r * delta - delta * delta).max(0.0).sqrt()
}

/// Hertz force of a rigid sphere of radius `r` pressed `delta` into an elastic half-space of
/// plane-strain modulus `e_star`: `F = (4/3) E* R^{1/2} delta^{3/2}` (N).
pub fn hertz_sphere_force(e_star: f64, r: f64, delta: f64) -> f64 {
    4.0 / 3.0 * e_star * r.sqrt() * delta.max(0.0).powf(1.5)
}

/// Ratio of the eq. 1b force on a sphere (its vertical section is a circle, so the force is
/// `E*` times [`circle_segment_area`]) to the Hertz force, at relative penetration
/// `delta / R`:
///
/// $$ \frac{F_{1b}}{F_H} = \frac{R^2\cos^{-1}(1-\epsilon) - R^2(1-\epsilon)\sqrt{2\epsilon-\epsilon^2}}
///    {\tfrac43 R^2 \epsilon^{3/2}}, \qquad \epsilon = \delta/R, $$
///
/// which tends to `sqrt(2) = 1.41421` as `epsilon -> 0` (the segment area is
/// `(4/3) sqrt(2R) delta^{3/2} (1 - 3 epsilon/20 + ...)`), e.g. 1.41209 at `epsilon = 0.01`
/// and 1.37100 at `epsilon = 0.2`.
/// The stiffnesses compare the same way: `E* d = 2 E* sqrt(2 R delta - delta^2)` against
/// Hertz `2 E* sqrt(R delta)`, ratio `sqrt(2 - epsilon)`. The reason is that Hertz's contact
/// radius `sqrt(R delta)` is `1/sqrt(2)` of the geometric chord half-width `sqrt(2 R delta)`
/// used by eq. 1: the half-space surface sinks around the indenter. Eq. 1 therefore
/// overestimates a sphere's contact force by about 41 % at equal penetration (equivalently,
/// it underestimates the penetration at equal force by a factor `2^{-1/3} = 0.794`).
pub fn sphere_force_ratio_to_hertz(relative_penetration: f64) -> f64 {
    let e = relative_penetration;
    circle_segment_area(1.0, e) / (4.0 / 3.0 * e.powf(1.5))
}

/// Indentation stiffness per unit area of a uniform array (eq. 2, 10a), with saturation:
///
/// $$ K_i = \frac{E^\ast d}{L^2\ (1 - d/L)} \quad (\mathrm{N/m^3}). $$
///
/// `d <= 0` (no contact) gives 0. `d >= L` (the rubber fills the whole interval: full
/// saturation) gives `f64::INFINITY`, which [`k_series`] treats as a rigid element (zero
/// compliance), so the combined stiffness stays finite, set by the belt terms.
pub fn k_indentation(e_star: f64, d: f64, l: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    if d >= l {
        return f64::INFINITY;
    }
    e_star * d / (l * l * (1.0 - d / l))
}

/// Tension-shear stiffness per unit area of the belt between contacts (eq. 10b):
/// `K_ts = 2 pi^2 (N_x + S_x) / L^2` (N/m^3).
pub fn k_tension_shear(tension: f64, shear: f64, l: f64) -> f64 {
    2.0 * std::f64::consts::PI.powi(2) * (tension + shear) / (l * l)
}

/// Bending stiffness per unit area of the belt between contacts (eq. 10c):
/// `K_b = 32 pi^4 B_x / L^4` (N/m^3).
pub fn k_bending(bending: f64, l: f64) -> f64 {
    32.0 * std::f64::consts::PI.powi(4) * bending / l.powi(4)
}

/// Series combination (eq. 9): `1/K = sum 1/K_j`.
///
/// Any zero stiffness makes the result 0 (an element that carries nothing); infinite
/// stiffnesses are rigid (zero compliance) and drop out; an empty or all-infinite list gives
/// `f64::INFINITY`.
///
/// ```
/// use contact_mech::k_series;
/// assert_eq!(k_series(&[2.0, 2.0]), 1.0);
/// assert_eq!(k_series(&[2.0, f64::INFINITY]), 2.0);
/// assert_eq!(k_series(&[2.0, 0.0]), 0.0);
/// ```
pub fn k_series(stiffnesses: &[f64]) -> f64 {
    let mut compliance = 0.0;
    for &k in stiffnesses {
        if k <= 0.0 {
            return 0.0;
        }
        compliance += 1.0 / k;
    }
    if compliance == 0.0 {
        f64::INFINITY
    } else {
        1.0 / compliance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_against_hertz_is_sqrt2_at_small_penetration() {
        // closed-form ratio
        let small = sphere_force_ratio_to_hertz(1e-6);
        assert!((small - 2f64.sqrt()).abs() < 1e-5, "{small}");
        // series sqrt(2) (1 - 3 eps/20): at eps = 1e-3, 1.414214 * 0.99985 = 1.414002
        let r001 = sphere_force_ratio_to_hertz(1e-3);
        assert!((r001 - 1.414002).abs() < 2e-6, "{r001}");
        // closed form evaluated independently (acos form): 1.412090 at 0.01, 1.370998 at 0.2
        assert!((sphere_force_ratio_to_hertz(0.01) - 1.412090).abs() < 1e-6);
        assert!((sphere_force_ratio_to_hertz(0.2) - 1.370998).abs() < 1e-6);

        // the sampled sphere section through particle_force gives the same ratio
        let (r, e_star, dx) = (5e-3, 4e7, 1e-7);
        let half = (r / dx) as i64;
        let section: Vec<f64> = (-half..=half)
            .map(|i| {
                let x = i as f64 * dx;
                (r * r - x * x).max(0.0).sqrt()
            })
            .collect();
        for eps in [0.01, 0.05, 0.2] {
            let delta = eps * r;
            let f = particle_force(e_star, &section, dx, delta);
            let exact = e_star * circle_segment_area(r, delta);
            assert!((f / exact - 1.0).abs() < 1e-5, "eps {eps}: {f} vs {exact}");
            let ratio = f / hertz_sphere_force(e_star, r, delta);
            assert!(
                (ratio - sphere_force_ratio_to_hertz(eps)).abs() < 1e-4,
                "eps {eps}: {ratio}"
            );
            assert!(ratio > 1.35 && ratio < 1.415, "{ratio}");
        }
    }

    #[test]
    fn triangle_force_is_exact() {
        // a 90-degree wedge z = -|x|: section area above depth delta is delta^2
        let dx = 0.1;
        let section: Vec<f64> = (-10..=10).map(|i| -(i as f64 * dx).abs()).collect();
        let f = particle_force(2.0, &section, dx, 0.35);
        assert!((f - 2.0 * 0.35 * 0.35).abs() < 1e-12, "{f}");
        assert_eq!(particle_force(2.0, &section, dx, 0.0), 0.0);
        assert!(try_particle_force(2.0, &section, -1.0, 0.1).is_err());
        assert!(try_particle_force(2.0, &[1.0, f64::NAN], 0.1, 0.1).is_err());
    }

    #[test]
    fn array_stiffness_closed_forms() {
        let pi = std::f64::consts::PI;
        assert!((k_indentation(4e7, 1e-3, 4e-3) - 4e7 * 1e-3 / (16e-6 * 0.75)).abs() < 1e-3);
        assert_eq!(k_indentation(4e7, 0.0, 4e-3), 0.0);
        assert_eq!(k_indentation(4e7, 4e-3, 4e-3), f64::INFINITY);
        assert!((k_tension_shear(3e4, 1.5e5, 0.01) - 2.0 * pi * pi * 1.8e5 / 1e-4).abs() < 1e-3);
        assert!((k_bending(90.0, 0.01) - 32.0 * pi.powi(4) * 90.0 / 1e-8).abs() < 1.0);
        assert!((k_series(&[1.0, 2.0, 2.0]) - 0.5).abs() < 1e-15);
        assert_eq!(k_series(&[]), f64::INFINITY);
    }
}
