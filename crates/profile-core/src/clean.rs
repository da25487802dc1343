//! Cleaning of measured profiles: trend removal (this file), resampling and dropout filling.

/// Removes the least-squares straight line from `z` (uniform spacing assumed), in place.
///
/// With fewer than two samples the mean is removed instead (a single sample becomes 0).
pub fn remove_trend(z: &mut [f64]) {
    let n = z.len();
    if n == 0 {
        return;
    }
    if n == 1 {
        z[0] = 0.0;
        return;
    }
    // Centred abscissa r - (n-1)/2 makes the normal equations diagonal.
    let nf = n as f64;
    let xm = (nf - 1.0) / 2.0;
    let mean = z.iter().sum::<f64>() / nf;
    let mut sxz = 0.0;
    let mut sxx = 0.0;
    for (r, &v) in z.iter().enumerate() {
        let x = r as f64 - xm;
        sxz += x * (v - mean);
        sxx += x * x;
    }
    let slope = sxz / sxx;
    for (r, v) in z.iter_mut().enumerate() {
        *v -= mean + slope * (r as f64 - xm);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_an_exact_line() {
        let mut z: Vec<f64> = (0..101).map(|r| 0.3 + 2e-4 * r as f64).collect();
        remove_trend(&mut z);
        assert!(z.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn keeps_a_zero_mean_symmetric_signal() {
        // cos is orthogonal to the line on a symmetric grid: unchanged.
        let n = 201;
        let z0: Vec<f64> = (0..n)
            .map(|r| (2.0 * std::f64::consts::PI * (r as f64 - 100.0) / 50.0).cos())
            .collect();
        let mean = z0.iter().sum::<f64>() / n as f64;
        let mut z = z0.clone();
        remove_trend(&mut z);
        for (a, b) in z.iter().zip(&z0) {
            assert!((a - (b - mean)).abs() < 1e-12);
        }
    }
}
