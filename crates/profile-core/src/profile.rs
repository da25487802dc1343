use ndarray::Array2;
use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::{ProfileError, Result};

/// A road profile: heights `z[r]` in metres at uniform spacing `dx` (m), `r = 0..R-1`.
///
/// Invariant (checked by [`Profile::new`]): `dx > 0` and finite, every height finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Sample spacing along the travel direction (m).
    pub dx: f64,
    /// Heights (m), positive up.
    pub z: Vec<f64>,
}

impl Profile {
    /// A profile from heights and spacing; refuses a non-positive or non-finite spacing and
    /// non-finite heights.
    pub fn new(dx: f64, z: Vec<f64>) -> Result<Self> {
        positive_finite("dx", dx, "sample spacing must be positive and finite")?;
        if let Some(index) = z.iter().position(|v| !v.is_finite()) {
            return Err(ProfileError::NonFinite { index });
        }
        Ok(Self { dx, z })
    }

    /// Number of samples `R`.
    pub fn len(&self) -> usize {
        self.z.len()
    }

    /// True when the profile holds no sample.
    pub fn is_empty(&self) -> bool {
        self.z.is_empty()
    }

    /// Length `R dx` (m).
    pub fn length(&self) -> f64 {
        self.z.len() as f64 * self.dx
    }

    /// Position of sample `r` (m), from 0.
    pub fn x(&self, r: usize) -> f64 {
        r as f64 * self.dx
    }
}

/// An areal surface: `z[[j, i]]` with row `j` across the travel direction (spacing `dy`) and
/// column `i` along it (spacing `dx`); heights in metres.
///
/// Invariant (checked by [`Surface::new`]): spacings positive and finite, every height finite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Surface {
    /// Spacing along the travel direction (m), between columns.
    pub dx: f64,
    /// Spacing across the travel direction (m), between rows.
    pub dy: f64,
    /// Heights (m): `ny` rows by `nx` columns.
    pub z: Array2<f64>,
}

impl Surface {
    /// A surface from a grid and spacings; refuses bad spacings and non-finite heights.
    pub fn new(dx: f64, dy: f64, z: Array2<f64>) -> Result<Self> {
        for (name, v) in [("dx", dx), ("dy", dy)] {
            positive_finite(name, v, "grid spacing must be positive and finite")?;
        }
        if let Some(index) = z.iter().position(|v| !v.is_finite()) {
            return Err(ProfileError::NonFinite { index });
        }
        Ok(Self { dx, dy, z })
    }

    /// Number of columns (samples along travel).
    pub fn nx(&self) -> usize {
        self.z.ncols()
    }

    /// Number of rows (profiles across travel).
    pub fn ny(&self) -> usize {
        self.z.nrows()
    }

    /// Row `j` as a [`Profile`] (a copy).
    pub fn row(&self, j: usize) -> Profile {
        Profile {
            dx: self.dx,
            z: self.z.row(j).to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_bad_spacing_and_nan() {
        assert!(matches!(
            Profile::new(0.0, vec![1.0]),
            Err(ProfileError::InvalidParameter { name: "dx", .. })
        ));
        assert!(matches!(
            Profile::new(1e-3, vec![0.0, f64::NAN]),
            Err(ProfileError::NonFinite { index: 1 })
        ));
        let p = Profile::new(1e-3, vec![0.0; 10]).unwrap();
        assert!((p.length() - 0.01).abs() < 1e-15);
    }
}
