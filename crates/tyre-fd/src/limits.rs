//! Run budgets and plausible run parameters of the belt models: the one place where tyre-fd
//! decides how large a run may be (`docs/limits.md`). Every size is computed
//! from the parameters as a float and checked here before anything is allocated.
//!
//! | limit | value | checked by |
//! |---|---|---|
//! | [`MIN_SPEED`] | 0.1 km/h (and below the belt wave speed) | [`check_speed`], [`crate::static_patch::StaticParams::validate`] |
//! | [`MIN_GRID_SPACING`] .. [`MAX_GRID_SPACING`] | 1 µm .. 1 cm | static belt grid |
//! | [`MAX_BELT_NODES`] | 4e6 nodes | static belt, dynamic belt grid |
//! | [`MAX_TRACKS`] | 1000 tracks | [`crate::tracks::build_tracks`] |
//! | [`DEFAULT_MAX_STEPS`] | 4e6 time steps x tracks | [`crate::rolling::planned_steps`], [`crate::dynamics::run_dynamics`]; raised by `RollingParams::max_steps` / `DynamicsParams::max_steps` (`--max-steps`) |
//! | [`MAX_NODE_STEPS`] | 2e10 node updates | [`crate::dynamics::run_dynamics`] |

use crate::{FdError, Result};

/// Slowest rolling speed (m/s): 0.1 km/h. Below it the time step `dx / c_r` of a pass grows
/// without bound.
pub const MIN_SPEED: f64 = 0.1 / 3.6;
/// Finest static belt grid spacing (m).
pub const MIN_GRID_SPACING: f64 = 1e-6;
/// Coarsest static belt grid spacing (m): coarser cannot resolve a 0.1 m patch.
pub const MAX_GRID_SPACING: f64 = 0.01;
/// Most belt nodes of one grid (static or dynamic).
pub const MAX_BELT_NODES: f64 = 4e6;
/// Most tracks across a tyre.
pub const MAX_TRACKS: usize = 1000;
/// Default budget of time steps times tracks of one run (a few seconds of work on the
/// default tyre; the JSON of the forces stays under a few hundred MB).
pub const DEFAULT_MAX_STEPS: u64 = 4_000_000;
/// Most node updates (time steps times belt nodes) of one belt dynamics run.
pub const MAX_NODE_STEPS: f64 = 2e10;

/// `Ok` when the speed is at least [`MIN_SPEED`] and finite.
pub fn check_speed(speed: f64) -> Result<()> {
    if speed.is_finite() && speed >= MIN_SPEED {
        Ok(())
    } else {
        Err(FdError::InvalidParameter {
            name: "speed",
            value: speed,
            reason: "must be at least 0.1 km/h (0.0278 m/s) and finite",
        })
    }
}

/// `Ok` when the static grid spacing lies in [`MIN_GRID_SPACING`]..=[`MAX_GRID_SPACING`].
pub fn check_grid_spacing(h: f64) -> Result<()> {
    if h.is_finite() && (MIN_GRID_SPACING..=MAX_GRID_SPACING).contains(&h) {
        Ok(())
    } else {
        Err(FdError::InvalidParameter {
            name: "grid.spacing",
            value: h,
            reason: "must lie in 1e-6 ..= 0.01 m",
        })
    }
}

/// `Ok(n)` when `asked` (a count computed as a float) is at most `limit`, else
/// [`FdError::OverBudget`] naming what was asked and what to change.
pub fn check_count(
    what: &'static str,
    asked: f64,
    limit: f64,
    hint: &'static str,
) -> Result<usize> {
    if asked.is_finite() && asked >= 0.0 && asked <= limit {
        Ok(asked as usize)
    } else {
        Err(FdError::OverBudget {
            what,
            asked,
            limit,
            hint,
        })
    }
}

/// `Ok(steps)` when `steps * tracks` fits in `max_steps`.
pub fn check_steps(steps: f64, tracks: usize, max_steps: u64) -> Result<usize> {
    check_count(
        "time steps x tracks",
        steps * tracks.max(1) as f64,
        max_steps as f64,
        "shorten --duration, use fewer --tracks, a coarser road spacing, or raise --max-steps",
    )?;
    Ok(steps as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_refuse_infinite_and_large() {
        assert!(check_steps(f64::INFINITY, 1, DEFAULT_MAX_STEPS).is_err());
        assert!(check_steps(1e6, 14, DEFAULT_MAX_STEPS).is_err());
        assert_eq!(check_steps(1e5, 14, DEFAULT_MAX_STEPS).unwrap(), 100_000);
        let e = check_steps(1e9, 1, DEFAULT_MAX_STEPS)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("1e9") && e.contains("4e6") && e.contains("--max-steps"),
            "{e}"
        );
        assert!(check_speed(1e-300).is_err());
        assert!(check_speed(MIN_SPEED).is_ok());
        assert!(check_grid_spacing(1e-9).is_err());
    }
}
