//! The paper's values (Pinnington, section 6 and fig. 9-11): one table, used as the defaults
//! of the parameter structs and in the report's comparison with the paper.

/// Static contact stiffness `K_s0` at the operating pressure (N/m^3).
pub const STATIC_CONTACT_STIFFNESS: f64 = 4.25e8;
/// Dynamic contact stiffness `K_d0` (N/m^3).
pub const DYNAMIC_CONTACT_STIFFNESS: f64 = 1.5e9;
/// Wheel load (N).
pub const LOAD: f64 = 2500.0;
/// Contact length `L_s` (m).
pub const CONTACT_LENGTH: f64 = 0.1;
/// Belt width `b` (m).
pub const BELT_WIDTH: f64 = 0.14;
/// Mean static pressure `p_s0` (Pa; the paper quotes 1.8e5 to 2e5).
pub const MEAN_PRESSURE: f64 = 1.9e5;
/// Mean displacement at the operating pressure, `w_s0` (m).
pub const OPERATING_DISPLACEMENT: f64 = 0.415e-3;
/// Saturation displacement of eq. 15 (m).
pub const SATURATION_DISPLACEMENT: f64 = 0.72e-3;
/// Saturation pressure of eq. 15 (Pa).
pub const SATURATION_PRESSURE: f64 = 2e6;
/// Displacement at 2e5 Pa of the full, triple and single strip profiles (m, fig. 9).
pub const STRIP_DISPLACEMENTS: [(&str, f64); 3] =
    [("full", 0.42e-3), ("triple", 0.49e-3), ("single", 0.65e-3)];
