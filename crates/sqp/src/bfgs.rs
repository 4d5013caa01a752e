//! Damped (Powell) BFGS approximation of the Lagrangian Hessian, one dense matrix per
//! variable block (a single block 0..n gives dense BFGS).

use std::ops::Range;

/// Block-diagonal damped BFGS matrices.
#[derive(Debug, Clone)]
pub(crate) struct DampedBfgs {
    blocks: Vec<Range<usize>>,
    /// Row-major dense matrix of each block.
    matrices: Vec<Vec<f64>>,
    /// Whether the block has been updated at least once (first update rescales).
    updated: Vec<bool>,
}

/// Counts of what one BFGS update did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct BfgsUpdate {
    /// Blocks whose update was damped (s'y < 0.2 s'Bs).
    pub damped: usize,
    /// Blocks skipped because the step was negligible.
    pub skipped: usize,
}

impl DampedBfgs {
    /// Identity matrices on the given blocks.
    pub fn new(blocks: Vec<Range<usize>>) -> Self {
        let matrices = blocks
            .iter()
            .map(|b| {
                let k = b.len();
                let mut m = vec![0.0; k * k];
                for i in 0..k {
                    m[i * k + i] = 1.0;
                }
                m
            })
            .collect();
        let updated = vec![false; blocks.len()];
        DampedBfgs {
            blocks,
            matrices,
            updated,
        }
    }

    /// Upper-triangle (row <= col) entries of all blocks, in the order used by
    /// [`DampedBfgs::upper_values`].
    pub fn pattern(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for b in &self.blocks {
            for j in b.clone() {
                for i in b.start..=j {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// Values of the entries listed by [`DampedBfgs::pattern`].
    pub fn upper_values(&self) -> impl Iterator<Item = f64> + '_ {
        self.blocks.iter().zip(&self.matrices).flat_map(|(b, m)| {
            let k = b.len();
            (0..k).flat_map(move |j| (0..=j).map(move |i| m[i * k + j]))
        })
    }

    /// Damped BFGS update with step `s` and Lagrangian-gradient change `y` (length n).
    pub fn update(&mut self, s: &[f64], y: &[f64]) -> BfgsUpdate {
        let mut result = BfgsUpdate::default();
        for (bi, b) in self.blocks.iter().enumerate() {
            let k = b.len();
            let sb = &s[b.clone()];
            let yb = &y[b.clone()];
            let ss: f64 = sb.iter().map(|v| v * v).sum();
            let ymax = yb.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if ss <= 1e-300 || !ss.is_finite() || !ymax.is_finite() {
                result.skipped += 1;
                continue;
            }
            let m = &mut self.matrices[bi];
            let sy: f64 = sb.iter().zip(yb).map(|(a, c)| a * c).sum();
            if !self.updated[bi] {
                // Shanno-Phua scaling of the initial identity before the first update
                let yy: f64 = yb.iter().map(|v| v * v).sum();
                if sy > 0.0 && yy > 0.0 {
                    let scale = yy / sy;
                    for v in m.iter_mut() {
                        *v *= scale;
                    }
                }
                self.updated[bi] = true;
            }
            let mut bs = vec![0.0; k];
            for i in 0..k {
                bs[i] = (0..k).map(|j| m[i * k + j] * sb[j]).sum();
            }
            let sbs: f64 = sb.iter().zip(&bs).map(|(a, c)| a * c).sum();
            if sbs <= 0.0 || !sbs.is_finite() {
                result.skipped += 1;
                continue;
            }
            let theta = if sy >= 0.2 * sbs {
                1.0
            } else {
                result.damped += 1;
                0.8 * sbs / (sbs - sy)
            };
            let r: Vec<f64> = yb
                .iter()
                .zip(&bs)
                .map(|(yv, bv)| theta * yv + (1.0 - theta) * bv)
                .collect();
            let sr: f64 = sb.iter().zip(&r).map(|(a, c)| a * c).sum();
            if sr <= 0.0 || !sr.is_finite() {
                result.skipped += 1;
                continue;
            }
            for i in 0..k {
                for j in 0..k {
                    m[i * k + j] += -bs[i] * bs[j] / sbs + r[i] * r[j] / sr;
                }
            }
            // keep exact symmetry
            for i in 0..k {
                for j in 0..i {
                    let avg = 0.5 * (m[i * k + j] + m[j * k + i]);
                    m[i * k + j] = avg;
                    m[j * k + i] = avg;
                }
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undamped_update_satisfies_secant_equation() {
        let mut bfgs = DampedBfgs::new(std::iter::once(0..2).collect());
        let s = [1.0, 0.5];
        let y = [2.0, 1.5];
        let u = bfgs.update(&s, &y);
        assert_eq!(u.damped, 0);
        let m = &bfgs.matrices[0];
        for i in 0..2 {
            let bs: f64 = (0..2).map(|j| m[i * 2 + j] * s[j]).sum();
            assert!((bs - y[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn damped_update_stays_positive_definite() {
        let mut bfgs = DampedBfgs::new(std::iter::once(0..2).collect());
        bfgs.update(&[1.0, 0.0], &[1.0, 0.0]);
        // negative curvature along s: damping keeps B positive definite
        let u = bfgs.update(&[0.0, 1.0], &[0.0, -1.0]);
        assert_eq!(u.damped, 1);
        let m = &bfgs.matrices[0];
        let det = m[0] * m[3] - m[1] * m[2];
        assert!(m[0] > 0.0 && det > 0.0);
    }
}
