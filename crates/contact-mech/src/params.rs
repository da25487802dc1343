use serde::{Deserialize, Serialize};

use crate::ContactError;

/// Tyre parameters: the paper's car tyre (Pinnington sections 2, 4 and 6, from its ref. 5)
/// and, for what the paper does not give, this project's estimates (`docs/method.md`,
/// section 3, where each is justified).
///
/// Every field has a default, so a TOML or JSON file need only name what differs:
///
/// ```
/// let t = contact_mech::TyreParams::from_toml_str("tension = 2.5e4\nwidth = 0.2").unwrap();
/// assert_eq!(t.tension, 2.5e4);
/// assert_eq!(t.youngs_modulus, 3e7);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TyreParams {
    /// Tread rubber Young's modulus E (Pa). Paper: 3e7.
    pub youngs_modulus: f64,
    /// Tread rubber Poisson ratio nu, in [0, 0.5]. Paper: 0.5 (incompressible).
    pub poisson_ratio: f64,
    /// Belt tension per length N_x (N/m). Paper: 3e4.
    pub tension: f64,
    /// Cross-belt tension per length N_y (N/m) for the 2-D belt. Not in the paper: taken
    /// equal to N_x (isotropic membrane), an assumption.
    pub tension_y: f64,
    /// Belt shear force per length S_x (N/m). Paper: 1.5e5.
    pub shear: f64,
    /// Belt bending stiffness per length B_x (N m). Paper: 90.
    pub bending: f64,
    /// Tread block depth h (m); the tread stiffness per area is E/h. Paper: 0.01.
    pub tread_depth: f64,
    /// Belt mass per area M (kg/m^2). Estimate: 10 (wave speed 55 m/s).
    pub mass_per_area: f64,
    /// Sidewall stiffness per belt area K_w (N/m^3). Estimate: 1.4e7.
    pub sidewall_stiffness: f64,
    /// Belt (contact) width b (m). Paper: 0.14.
    pub width: f64,
    /// Tyre radius a (m). Estimate: 0.3.
    pub radius: f64,
    /// Tyre (carcass) vertical stiffness K_tyre (N/m). Estimate: 2e5.
    pub tyre_stiffness: f64,
    /// Strip width D (m), the largest stone. Paper: 0.01.
    pub strip_width: f64,
    /// Nominal contact length L_s (m). Paper: 0.1.
    pub contact_length: f64,
}

/// The physical range of every tyre parameter: `(field, min, max, unit)`, bounds included.
/// Wide enough for bicycle to truck tyres around the paper's car tyre, narrow enough that
/// every derived stiffness, wave speed and run size stays finite and bounded
/// (`docs/limits.md`). Zero is allowed where the model has a meaning for
/// it (no tension, no shear, no bending, a rigid carcass).
pub const TYRE_RANGES: &[(&str, f64, f64, &str)] = &[
    ("youngs_modulus", 1e5, 1e10, "Pa"),
    ("poisson_ratio", 0.0, 0.5, ""),
    ("tension", 0.0, 1e6, "N/m"),
    ("tension_y", 0.0, 1e6, "N/m"),
    ("shear", 0.0, 1e7, "N/m"),
    ("bending", 0.0, 1e5, "N m"),
    ("tread_depth", 1e-4, 0.1, "m"),
    ("mass_per_area", 0.1, 1e3, "kg/m^2"),
    ("sidewall_stiffness", 1e5, 1e10, "N/m^3"),
    ("width", 0.01, 1.0, "m"),
    ("radius", 0.05, 2.0, "m"),
    ("tyre_stiffness", 0.0, 1e8, "N/m"),
    ("strip_width", 1e-4, 0.1, "m"),
    ("contact_length", 0.01, 1.0, "m"),
];

impl Default for TyreParams {
    fn default() -> Self {
        Self {
            youngs_modulus: 3e7,
            poisson_ratio: 0.5,
            tension: 3e4,
            tension_y: 3e4,
            shear: 1.5e5,
            bending: 90.0,
            tread_depth: 0.01,
            mass_per_area: 10.0,
            sidewall_stiffness: 1.4e7,
            width: 0.14,
            radius: 0.3,
            tyre_stiffness: 2e5,
            strip_width: 0.01,
            contact_length: 0.1,
        }
    }
}

impl TyreParams {
    /// Checks every field against [`TYRE_RANGES`]; the first bad one is a
    /// [`ContactError::InvalidParameter`] that states the range.
    pub fn validate(&self) -> Result<(), ContactError> {
        for &(name, min, max, unit) in TYRE_RANGES {
            let value = self.field(name);
            if !(value.is_finite() && (min..=max).contains(&value)) {
                return Err(ContactError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                    unit,
                });
            }
        }
        Ok(())
    }

    /// The value of a field by its name in [`TYRE_RANGES`].
    fn field(&self, name: &str) -> f64 {
        match name {
            "youngs_modulus" => self.youngs_modulus,
            "poisson_ratio" => self.poisson_ratio,
            "tension" => self.tension,
            "tension_y" => self.tension_y,
            "shear" => self.shear,
            "bending" => self.bending,
            "tread_depth" => self.tread_depth,
            "mass_per_area" => self.mass_per_area,
            "sidewall_stiffness" => self.sidewall_stiffness,
            "width" => self.width,
            "radius" => self.radius,
            "tyre_stiffness" => self.tyre_stiffness,
            "strip_width" => self.strip_width,
            "contact_length" => self.contact_length,
            _ => f64::NAN,
        }
    }

    /// Validated parameters from TOML text (fields not named keep their defaults).
    pub fn from_toml_str(text: &str) -> Result<Self, ContactError> {
        let p: Self = toml::from_str(text).map_err(|e| ContactError::Parse {
            format: "TOML",
            message: e.message().to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Validated parameters from JSON text (fields not named keep their defaults).
    pub fn from_json_str(text: &str) -> Result<Self, ContactError> {
        let p: Self = serde_json::from_str(text).map_err(|e| ContactError::Parse {
            format: "JSON",
            message: e.to_string(),
        })?;
        p.validate()?;
        Ok(p)
    }

    /// Plane-strain modulus E* = E / (1 - nu^2) (Pa).
    pub fn e_star(&self) -> f64 {
        self.youngs_modulus / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }

    /// Tread block stiffness per area K_tr = E / h (N/m^3).
    pub fn tread_stiffness(&self) -> f64 {
        self.youngs_modulus / self.tread_depth
    }

    /// Free belt wave speed c = sqrt(N / M) (m/s).
    pub fn wave_speed(&self) -> f64 {
        (self.tension / self.mass_per_area).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers() {
        let t = TyreParams::default();
        t.validate().unwrap();
        assert_eq!(t.tread_stiffness(), 3e9);
        assert!((t.wave_speed() - 54.772).abs() < 1e-3);
        assert!((t.e_star() - 4e7).abs() < 1e-6);
    }

    #[test]
    fn refuses_non_physical() {
        for text in [
            "youngs_modulus = 0.0",
            "poisson_ratio = 0.6",
            "tension = -1.0",
        ] {
            let e = TyreParams::from_toml_str(text).unwrap_err();
            assert!(matches!(e, ContactError::OutOfRange { .. }), "{text}: {e}");
        }
        // The values of the fuzzed tyre files: each refused with its range, in short form.
        for (text, name, shown) in [
            ("tension = 1e300", "tension", "1e300"),
            ("tension = 9e18", "tension", "9e18"),
            ("tension = 1e10", "tension", "1e10"),
            (
                "sidewall_stiffness = 1e-320",
                "sidewall_stiffness",
                "1e-320",
            ),
            ("sidewall_stiffness = 0.5", "sidewall_stiffness", "0.5"),
            ("sidewall_stiffness = 100.0", "sidewall_stiffness", "100"),
            ("radius = 1e-10", "radius", "1e-10"),
            ("radius = 1e20", "radius", "1e20"),
            ("youngs_modulus = 1e308", "youngs_modulus", "1e308"),
            ("bending = 1e308", "bending", "1e308"),
            ("shear = 1e308", "shear", "1e308"),
            ("tread_depth = 5e-324", "tread_depth", "5e-324"),
            ("mass_per_area = 1e-320", "mass_per_area", "1e-320"),
        ] {
            let e = TyreParams::from_toml_str(text).unwrap_err();
            assert!(
                matches!(e, ContactError::OutOfRange { name: n, .. } if n == name),
                "{text}: {e}"
            );
            let msg = e.to_string();
            assert!(msg.contains(shown) && msg.len() < 120, "{text}: {msg}");
        }
        // Every range holds the paper's car tyre.
        TyreParams::default().validate().unwrap();
        assert!(matches!(
            TyreParams::from_json_str("{\"tensoin\": 1}"),
            Err(ContactError::Parse { .. })
        ));
    }

    /// Seeded and bounded: tyre files with wild values and bytes in place of their numbers
    /// parse to a typed error or to parameters whose derived stiffnesses and wave speed are
    /// finite.
    #[test]
    fn mutated_tyre_files_are_typed_errors_or_finite() {
        use rand::{Rng, SeedableRng};
        let wild = [
            "1e300", "-1e300", "1e308", "1e-320", "5e-324", "nan", "inf", "1e9", "0", "-1", "0.5",
            "100", "\"3\"", "[1]", "", "9e18",
        ];
        let base: Vec<(&str, String)> = TYRE_RANGES
            .iter()
            .map(|(name, ..)| (*name, TyreParams::default().field(name).to_string()))
            .collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
        let (mut ok, mut refused) = (0, 0);
        for _ in 0..400 {
            let mut fields = base.clone();
            for _ in 0..rng.random_range(1..4) {
                let k = rng.random_range(0..fields.len());
                fields[k].1 = wild[rng.random_range(0..wild.len())].to_string();
            }
            let mut text: String = fields.iter().map(|(n, v)| format!("{n} = {v}\n")).collect();
            if rng.random_range(0..4) == 0 {
                let at = rng.random_range(0..text.len());
                text.truncate(at); // ASCII text: every index is a boundary
            }
            match TyreParams::from_toml_str(&text) {
                Ok(t) => {
                    for v in [t.tread_stiffness(), t.wave_speed(), t.e_star()] {
                        assert!(v.is_finite() && v >= 0.0, "{text}: {v}");
                    }
                    ok += 1;
                }
                Err(e) => {
                    let msg = e.to_string();
                    assert!(!msg.is_empty() && msg.len() < 400, "{text}: {msg}");
                    refused += 1;
                }
            }
        }
        assert!(ok > 20 && refused > 200, "{ok} accepted, {refused} refused");
    }
}
