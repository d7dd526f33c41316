//! The samples' statistics that shards can join: sums for a mean and standard deviation,
//! percentiles of sorted samples, and Wilson's interval of a fraction.

use crate::astro::Vec3;

/// Wilson's 95 % interval of a binomial fraction.
pub fn wilson_interval(k: usize, n: usize) -> [f64; 2] {
    wilson_interval_z(k, n, 1.959_963_984_540_054)
}

/// Wilson's interval of `k` successes in `n` trials at `z` standard normal deviations
/// (3.29 for 99.9 %).
pub fn wilson_interval_z(k: usize, n: usize, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * nf)) / (1.0 + z2 / nf);
    let half = z * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / (1.0 + z2 / nf);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The `p` quantile (0 to 1) of `sorted` samples: the nearest rank; NaN of none.
pub fn percentile<T: Copy + Into<f64>>(sorted: &[T], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k.min(sorted.len() - 1)].into()
}

/// Sums of a vector quantity, for its mean and standard deviation; the sums of two groups
/// of samples add, so shards merge into the whole.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
pub struct Moments {
    n: f64,
    sum: Vec3,
    sum_sq: Vec3,
}

impl Moments {
    /// One sample more.
    pub fn add(&mut self, x: &Vec3) {
        self.n += 1.0;
        self.sum += x;
        self.sum_sq += x.component_mul(x);
    }

    /// The sums of `n` samples of mean `mean` and sample standard deviation `sigma` (a
    /// shard's summary).
    pub fn of_summary(n: f64, mean: [f64; 3], sigma: [f64; 3]) -> Self {
        let (mean, sigma) = (Vec3::from(mean), Vec3::from(sigma));
        Self {
            n,
            sum: mean * n,
            sum_sq: sigma.component_mul(&sigma) * (n - 1.0).max(0.0)
                + mean.component_mul(&mean) * n,
        }
    }

    /// The samples of `other` joined to these.
    pub fn merge(&mut self, other: &Moments) {
        self.n += other.n;
        self.sum += other.sum;
        self.sum_sq += other.sum_sq;
    }

    /// How many samples.
    pub fn count(&self) -> f64 {
        self.n
    }

    /// Their mean.
    pub fn mean(&self) -> Vec3 {
        self.sum / self.n.max(1.0)
    }

    /// Their sample standard deviation.
    pub fn sigma(&self) -> [f64; 3] {
        let n = self.n;
        let m = self.mean();
        let var = (self.sum_sq - m.component_mul(&m) * n) / (n - 1.0).max(1.0);
        var.map(|v| v.max(0.0).sqrt()).into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_merge_into_the_whole() {
        let xs: Vec<Vec3> = (0..10)
            .map(|i| {
                let t = i as f64;
                Vec3::new(t.sin(), 2.0 + t.cos(), t * t)
            })
            .collect();
        let mut whole = Moments::default();
        xs.iter().for_each(|x| whole.add(x));
        let mut joined = Moments::default();
        for part in xs.chunks(4) {
            let mut m = Moments::default();
            part.iter().for_each(|x| m.add(x));
            joined.merge(&Moments::of_summary(m.count(), m.mean().into(), m.sigma()));
        }
        // Against the two-pass formulas.
        let mean = xs.iter().sum::<Vec3>() / 10.0;
        for k in 0..3 {
            let ss: f64 = xs.iter().map(|x| (x[k] - mean[k]).powi(2)).sum();
            let sd = (ss / 9.0).sqrt();
            assert!((whole.sigma()[k] - sd).abs() < 1e-12 * sd.max(1.0));
            assert!((joined.sigma()[k] - sd).abs() < 1e-12 * sd.max(1.0));
            assert!((joined.mean()[k] - mean[k]).abs() < 1e-12 * mean[k].abs().max(1.0));
        }
    }

    #[test]
    fn percentiles_are_nearest_ranks() {
        let x = [1.0f32, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(percentile(&x, 0.0), 1.0);
        assert_eq!(percentile(&x, 0.5), 3.0);
        assert_eq!(percentile(&x, 1.0), 5.0);
        assert!(percentile::<f64>(&[], 0.5).is_nan());
    }
}
