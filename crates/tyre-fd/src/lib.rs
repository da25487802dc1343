//! # tyre-fd: the rolling tyre (Pinnington, section 6)
//!
//! Finite-difference belt models fed by the road's contact law (contact-mech) and its
//! long/short-wavelength split (envelope). SI units; stiffness per area in N/m^3.
//!
//! - [`static_patch`]: the static belt in the contact patch (eq. 16-19),
//!   $$ N\bigl(1 - c_r^2/c^2\bigr) w^{\prime\prime} - (K_w + K_t) w = -K_t w_{s0}, \quad
//!   K_t = \frac{K_{tr}K_{s0}}{K_{tr}+K_{s0}}, \quad w_{s0} = \delta - \frac{x^2}{2a}, $$
//!   solved with faer's sparse Cholesky; the patch is an output (active set) or the paper's
//!   fixed `|x| <= L_s/2`; the load case is an approach or a wheel load. Verified against the
//!   closed forms of [`closed_form`] at second order.
//! - [`forces`]: long wavelength (eq. 20) `F_L = K_tyre K_L w_L/(K_tyre + K_L)`,
//!   `K_L = b L_s K_d0`; short wavelength (eq. 22) `F = E* integral(w_r dx)` per contact run.
//! - [`tracks`]: the strips across the tyre (eq. 24b): adjacent strip profiles or seeded
//!   random shifts of one profile; parallel with rayon, identical to serial.
//! - [`rolling`]: the chain, `run_rolling`, and `prepare` (static solution, tracks and road
//!   law), as the `tyre-contact rolling` command and the report run it.
//! - [`road_law`]: the road's static envelope and dynamic stiffness: by default the law the
//!   force pass implies on its tracks, $p_c(w) = (E^\ast Q/b)\ \overline{g_q(w)}$, so that the
//!   whole-pass mean contact force is the wheel load; or the envelope law of eq. 14 / the fits
//!   of eq. 15 and eq. 13 (the paper's construction).
//! - `dynamics`: belt dynamics (eq. 23-24); `penetration`: eq. 22, shared.
//! - [`paper`]: the paper's reference values (`K_s0 = 4.25e8`, `K_d0`, load, ...).
//! - [`limits`]: the run budgets (speed, grid spacing, belt nodes, tracks, time steps x
//!   tracks, node updates), checked before a run allocates (`docs/limits.md`); errors are
//!   [`FdError`].
//!
//! With the defaults (paper's tyre, the estimates of `docs/method.md`, `K_s0 = 4.25e8`), 2500 N
//! at 50 km/h gives a contact length of 0.1038 m, a peak pressure of 2.17e5 Pa and a mean
//! pressure of 1.72e5 Pa (test `papers_load_case`).

pub mod closed_form;
pub mod dynamics;
pub mod error;
pub mod forces;
pub mod limits;
pub mod paper;
pub mod penetration;
pub mod road_law;
pub mod rolling;
pub mod static_patch;
pub mod tracks;

pub use error::{FdError, Result};
/// Serial or rayon, for the force pass (re-exported from profile-core).
pub use profile_core::Parallelism;
