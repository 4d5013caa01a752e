//! One-dimensional maximization used for the optimum over altitude and over throttle: a global
//! scan of a grid, then golden-section refinement in the two grid cells around the best grid
//! point. A local search alone could lock onto one branch of a multimodal objective; the scan
//! picks the branch, the refinement polishes it.

/// Maximizes `f` (returning `f64::NEG_INFINITY` where infeasible) over the sorted `grid`, then
/// refines by golden section between the neighbours of the best grid point until the bracket
/// is shorter than `tolerance`. Returns (x, f(x)) or `None` if no grid point is feasible.
/// Deterministic: the evaluation sequence depends only on the inputs.
pub fn maximize_scan_then_golden(
    mut f: impl FnMut(f64) -> f64,
    grid: &[f64],
    tolerance: f64,
) -> Option<(f64, f64)> {
    let values: Vec<f64> = grid.iter().map(|&x| f(x)).collect();
    let (best, &fbest) = values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .fold(None, |acc: Option<(usize, &f64)>, (i, v)| match acc {
            Some((_, b)) if *b >= *v => acc,
            _ => Some((i, v)),
        })?;
    if grid.len() < 2 {
        return Some((grid[best], fbest));
    }
    let lo = grid[best.saturating_sub(1)];
    let hi = grid[(best + 1).min(grid.len() - 1)];
    let (x, fx) = golden_section_max(&mut f, lo, hi, tolerance);
    if fx.is_finite() && fx > fbest {
        Some((x, fx))
    } else {
        Some((grid[best], fbest))
    }
}

/// Golden-section search for the maximum of `f` on [lo, hi] to bracket width `tolerance`;
/// returns the best point evaluated.
pub fn golden_section_max(
    f: &mut impl FnMut(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    tolerance: f64,
) -> (f64, f64) {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    while hi - lo > tolerance {
        if f1 >= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        }
    }
    if f1 >= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Evenly spaced grid from `lo` to `hi` with spacing at most `step` (both ends included).
pub fn even_grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if hi <= lo {
        return vec![lo];
    }
    let n = ((hi - lo) / step).ceil().max(1.0) as usize;
    (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_global_peak_of_a_bimodal_function() {
        // Two peaks: a broad low one at x = 2 (value 1) and a narrow high one at x = 7.3
        // (value 2); a local search started at 2 would stay there.
        let f = |x: f64| (-(x - 2.0).powi(2)).exp() + 2.0 * (-4.0 * (x - 7.3).powi(2)).exp();
        let grid = even_grid(0.0, 10.0, 0.5);
        let (x, fx) = maximize_scan_then_golden(f, &grid, 1e-9).unwrap();
        assert!((x - 7.3).abs() < 1e-4, "x = {x}");
        assert!((fx - 2.0).abs() < 1e-8);
    }

    #[test]
    fn boundary_maximum_and_infeasible_points() {
        let f = |x: f64| if x < 1.0 { f64::NEG_INFINITY } else { x };
        let grid = even_grid(0.0, 4.0, 1.0);
        let (x, fx) = maximize_scan_then_golden(f, &grid, 1e-9).unwrap();
        assert_eq!((x, fx), (4.0, 4.0));
        assert!(maximize_scan_then_golden(|_| f64::NEG_INFINITY, &grid, 1e-3).is_none());
    }
}
