//! # contact-mech: contact stiffness and pressure against displacement
//!
//! Sections 2, 4 and 5 of Pinnington, "Tyre contact forces on a particulate road surface",
//! as read in `docs/method.md` sections 3 and 4. SI units throughout; stiffness per area per
//! displacement in N/m^3.
//!
//! **This crate does no I/O.** [`TyreParams`] parses from TOML or JSON *strings*; reading
//! files is the command line's job.
//!
//! ## Single particle (eq. 1a, 1b)
//! A flat-ended view of indentation: the stiffness of a particle whose section in the plane
//! of the rubber surface has diameter `d = 2a`, and the force at penetration `w_i`, are
//!
//! $$ K_I = 2E^\ast a = E^\ast d, \qquad F = E^\ast \int_0^{w_i} 2a\ dw, \qquad E^\ast = \frac{E}{1-\nu^2}, $$
//!
//! i.e. `E*` times the area of the vertical section above the rubber surface
//! ([`particle_stiffness`], [`particle_force`]). For a sphere this is `sqrt(2)` times the
//! Hertz force at small penetration ([`sphere_force_ratio_to_hertz`]).
//!
//! ## Uniform array (eq. 10a-c, 9)
//! Identical peaks at spacing `L` with contact diameter `d`, per unit area:
//!
//! $$ K_i = \frac{E^\ast d}{L^2 (1 - d/L)}, \qquad K_{ts} = \frac{2\pi^2 (N_x + S_x)}{L^2},
//!    \qquad K_b = \frac{32\pi^4 B_x}{L^4}, \qquad
//!    \frac{1}{K} = \frac{1}{K_i} + \frac{1}{K_{ts}} + \frac{1}{K_b}. $$
//!
//! The tread blocks add `K_tr = E/h` ([`TyreParams::tread_stiffness`]); it is not part of
//! the road's `K_n` and `p_n` and enters only the rolling model.
//!
//! ## Envelope levels (eq. 10, 11, 12)
//! The non-uniform surface is represented at level `n` of the envelope decomposition by the
//! mean contact diameter `d_n` and mean interval `L_n` of the intersection of the mean
//! envelope with the profile ([`envelope::Level`]); eq. 10 then gives `K_in`, `K_tsn`,
//! `K_bn` and `K_n`, with `K_n = 0` where nothing is in contact. The pressure is common to
//! the three mechanisms, so the step `W_n` splits as (eq. 12)
//!
//! $$ w_{in} = \sum_{k=1}^{n} \frac{K_k}{K_{ik}} W_k, \quad
//!    w_{tsn} = \sum_{k=1}^{n} \frac{K_k}{K_{tsk}} W_k, \quad
//!    w_{bn} = \sum_{k=1}^{n} \frac{K_k}{K_{bk}} W_k, $$
//!
//! and the three shares sum to the mean displacement `wbar_n = sum W_k` (eq. 11).
//!
//! ## Pressure (eq. 14) and the operating point
//!
//! $$ p_n = \sum_{k=1}^{n} P_k, \qquad P_k = \tfrac12 (K_k + K_{k-1}) W_k, \qquad p_0 = 0 .$$
//!
//! [`ContactCurve::displacement_at_pressure`] interpolates log-log between levels (linearly
//! from the origin to the first loaded level), and refuses a pressure beyond the last level
//! with [`ContactError::PressureBeyondCurve`], which names the largest pressure the profile
//! supports. The secant stiffness `K_s0 = p_s0 / w(p_s0)` at the operating pressure
//! (default [`DEFAULT_OPERATING_PRESSURE`] = 2e5 Pa) is the rolling model's input. By eq. 14
//! the slope $dp/dw$ across step $n$ is the mean of $K_{n-1}$ and $K_n$, so $K_n$ is the
//! tangent stiffness at $\bar w_n$: [`ContactCurve::tangent_stiffness`] interpolates it
//! log-log, the dynamic stiffness $K_d$ read from the table rather than from the fit of eq. 13.
//!
//! ## Fits (eq. 13, 15)
//! With the paper's exponents fixed and the constants by least squares on log axes
//! ([`Eq13Fit`], [`Eq15Fit`]):
//!
//! $$ K_d = \frac{C_1 \hat w + C_2 \hat w^4}{1 - \hat w^8}, \qquad
//!    \hat w = \left[1 + (C_1 \hat p^{4/7})^{-8} + (C_2 \hat p^{1/4})^{-8}\right]^{-1/8}, $$
//!
//! `w_hat = w / w_sat`, `p_hat = p / p_sat`, the saturation values by default those of the
//! last level. The residual reported is the RMS of the log10 residuals.
//!
//! ## The default pressure law and the yardstick
//! The law above (eq. 9-14, [`contact_curve`]) is the paper's. The default pressure law of
//! `tyre-contact pressure` is the bearing law ([`bearing_curve`], [`PressureModel::Bearing`];
//! `docs/method.md`, section 12): the same mechanics (each contact an indenter of stiffness
//! `E*` times its diameter, eq. 1a; the belt in series, eq. 9, 10b, 10c) with the contact
//! geometry read from the bearing fraction and chords of the strips at every depth of a fine
//! grid, and integrated as `p(w) = int K dw`. Both are measured against [`exact`], the exact
//! elastic contact of the tread on the surface grid (FFT boundary elements);
//! `tests/fidelity.rs` holds the bearing law within 10 % of it on particulate surfaces
//! (surface input and one full strip; 15 % for one line), where the paper's law is 20-70 %
//! off. The level table of eq. 14 stays in every output and is the curve the rolling
//! model's `table` and `fit` road laws read.
//!
//! ## Roughness scaling
//! Multiplying the heights by `s > 0` leaves the peak registration and the contact runs
//! unchanged, so `d_n`, `L_n` and `K_n` are the same while `W_n`, `wbar_n` and `p_n` scale
//! by `s`: the rougher copy's curve is `w_s(p) = s w(p/s)`. Its secant stiffness at
//! pressure `p` is the original's at `p/s`, so a rougher copy is never stiffer at equal
//! pressure exactly when the secant stiffness `p/w` does not decrease with load (true when
//! `K_n` grows with `n`, as on road surfaces); the tests check both statements.
//!
//! ## Cost
//! The curve is `O(levels)` on top of the decomposition; each fit is a two-parameter
//! Levenberg-Marquardt over the levels. `cargo bench -p contact-mech --bench chain` on a 1 m
//! profile at 0.1 mm (10^4 samples, seeded): about 1.0 ms for decomposition + curve +
//! operating point + both fits, of which curve and fits take about 37 us (measured on a
//! shared, loaded 2-core machine; the decomposition dominates).
//!
//! ## Assumptions
//! - Peaks act independently and in parallel (eq. 2); the belt between them deflects as a
//!   uniform array (eq. 3); the non-uniform surface at each level is replaced by its mean
//!   `d_n`, `L_n` (section 4).
//! - Indentation saturation `d -> L` makes `K_i` infinite; [`k_series`] treats it as rigid.
//! - Strip sets ([`curves_for_strips`]) are independent and run on rayon's pool or serially
//!   ([`Parallelism`], the same numbers either way); their mean is the per-level mean of the
//!   per-strip numbers.

mod bearing;
mod curve;
mod error;
pub mod exact;
mod fit;
mod params;
mod stiffness;
mod strips;

pub use bearing::{
    BearingCurve, BearingParams, BearingPoint, CLEARANCE, HERTZ_DIAMETER_FACTOR, INTERACTION,
    MAX_DEPTH_POINTS, PressureLaw, PressureModel, Reference, bearing_curve, compare_law,
    row_offsets, strip_bearing_curve, strip_bearing_curve_from, surface_bearing_curve,
};
pub use curve::{
    ContactCurve, DEFAULT_OPERATING_PRESSURE, LevelContact, OperatingPoint, contact_curve,
};
pub use error::ContactError;
pub use fit::{EQ15_MAX_CONSTANT, EQ15_N, Eq13Fit, Eq15Fit};
pub use params::{TYRE_RANGES, TyreParams};
/// Serial or rayon, for the strips and the exact solver (re-exported from profile-core).
pub use profile_core::Parallelism;
pub use stiffness::{
    circle_segment_area, hertz_sphere_force, k_bending, k_indentation, k_series, k_tension_shear,
    particle_force, particle_stiffness, sphere_force_ratio_to_hertz, try_particle_force,
};
pub use strips::{StripCurves, curve_for_profile, curves_for_strips, mean_curve};
