//! Where the linear analysis (the screen) and the Monte Carlo (the truth) part: a catch
//! whose sampled miss sigmas or pickup the linear model does not reproduce.

use super::stats::wilson_interval_z;
use super::{CatchStats, ThrowDispersion};
use serde::{Deserialize, Serialize};

/// How far a sampled miss sigma may be from the linear one, relative to the larger.
pub const SIGMA_TOLERANCE: f64 = 0.2;
/// The interval a sampled pickup's linear value must fall in: Wilson's at 99.9 %, so a
/// mission of many catches that agree is rarely flagged by chance.
const PICKUP_Z: f64 = 3.290_526_731_491_926;
/// An axis whose sigmas are both below this share of the catch's largest is noise.
const AXIS_FLOOR: f64 = 1e-2;
/// How many standard errors of a sampled sigma (sigma / sqrt(2 (n - 1)) for n Gaussian
/// samples) a difference must also exceed: a few samples' sigmas are that noisy.
const SIGMA_NOISE: f64 = 4.0;

/// Why the linear model does not hold at a catch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Disagreement {
    /// The axes (0 R, 1 S, 2 W) whose sigmas differ by more than the tolerance, with the
    /// linear and sampled sigma, km.
    pub sigmas: Vec<(usize, f64, f64)>,
    /// The linear pickup, when it lies outside the sampled 99.9 % interval.
    pub pickup: Option<(f64, [f64; 2])>,
}

impl Disagreement {
    /// One line saying where they part.
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> = self
            .sigmas
            .iter()
            .map(|&(axis, lin, mc)| {
                format!(
                    "its {} miss sigma is {:.3} m linear against {:.3} m sampled",
                    ["R", "S", "W"][axis],
                    lin * 1e3,
                    mc * 1e3
                )
            })
            .collect();
        if let Some((p, [lo, hi])) = self.pickup {
            parts.push(format!(
                "its linear pickup {:.2} % is outside the sampled 99.9 % interval [{:.2}, {:.2}] %",
                p * 100.0,
                lo * 100.0,
                hi * 100.0
            ));
        }
        parts.join("; ")
    }
}

/// Where catch `lin`'s linear statistics (with its corrections, if any) and its samples
/// `mc` over `samples` part, if they do.
pub fn compare(lin: &ThrowDispersion, mc: &CatchStats, samples: usize) -> Option<Disagreement> {
    let (sigma, pickup) = match &lin.correction {
        Some(c) => (c.miss_sigma_km, c.pickup),
        None => (lin.miss_sigma_km, lin.pickup),
    };
    let largest = sigma
        .iter()
        .chain(&mc.miss_sigma_km)
        .fold(0.0f64, |a, &b| a.max(b));
    let noise = SIGMA_NOISE / (2.0 * (samples.max(2) - 1) as f64).sqrt();
    let sigmas: Vec<(usize, f64, f64)> = (0..3)
        .filter_map(|k| {
            let (l, m) = (sigma[k], mc.miss_sigma_km[k]);
            let big = l.max(m);
            let off = (l - m).abs();
            (big > AXIS_FLOOR * largest && off > SIGMA_TOLERANCE * big && off > noise * l)
                .then_some((k, l, m))
        })
        .collect();
    let hits = (mc.pickup * samples as f64).round() as usize;
    let interval = wilson_interval_z(hits, samples, PICKUP_Z);
    // Rounding may leave an interval's end a hair inside 0 or 1.
    let outside = samples > 0 && (pickup < interval[0] - 1e-9 || pickup > interval[1] + 1e-9);
    (!sigmas.is_empty() || outside).then(|| Disagreement {
        sigmas,
        pickup: outside.then_some((pickup, interval)),
    })
}
