//! The atmosphere's density for drag: Vallado's exponential bands or one exponential layer.

use serde::{Deserialize, Serialize};

/// How the density depends on height above the spherical Earth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Atmosphere {
    /// Vallado's table of 28 exponential bands, 0 to 1000 km (above: the last band).
    Table,
    /// One layer rho0 exp(-(h - h0) / H) at every height.
    Layer {
        /// Density at `h0_km`, kg/m^3.
        rho0_kg_m3: f64,
        /// Its height, km.
        h0_km: f64,
        /// Scale height H, km.
        scale_km: f64,
    },
}

/// Vallado, Fundamentals of Astrodynamics and Applications, Table 8-4: each band's base
/// height (km), nominal density there (kg/m^3) and scale height (km).
pub const VALLADO_BANDS: [(f64, f64, f64); 28] = [
    (0.0, 1.225, 7.249),
    (25.0, 3.899e-2, 6.349),
    (30.0, 1.774e-2, 6.682),
    (40.0, 3.972e-3, 7.554),
    (50.0, 1.057e-3, 8.382),
    (60.0, 3.206e-4, 7.714),
    (70.0, 8.770e-5, 6.549),
    (80.0, 1.905e-5, 5.799),
    (90.0, 3.396e-6, 5.382),
    (100.0, 5.297e-7, 5.877),
    (110.0, 9.661e-8, 7.263),
    (120.0, 2.438e-8, 9.473),
    (130.0, 8.484e-9, 12.636),
    (140.0, 3.845e-9, 16.149),
    (150.0, 2.070e-9, 22.523),
    (180.0, 5.464e-10, 29.740),
    (200.0, 2.789e-10, 37.105),
    (250.0, 7.248e-11, 45.546),
    (300.0, 2.418e-11, 53.628),
    (350.0, 9.518e-12, 53.298),
    (400.0, 3.725e-12, 58.515),
    (450.0, 1.585e-12, 60.828),
    (500.0, 6.967e-13, 63.822),
    (600.0, 1.454e-13, 71.835),
    (700.0, 3.614e-14, 88.667),
    (800.0, 1.170e-14, 124.64),
    (900.0, 5.245e-15, 181.05),
    (1000.0, 3.019e-15, 268.00),
];

impl Atmosphere {
    /// The layer in force at height `h_km`: (rho0 kg/m^3, h0 km, H km).
    pub fn layer_at(&self, h_km: f64) -> (f64, f64, f64) {
        match *self {
            Atmosphere::Table => {
                let k = VALLADO_BANDS.partition_point(|b| b.0 <= h_km);
                let (h0, rho0, scale) = VALLADO_BANDS[k.saturating_sub(1)];
                (rho0, h0, scale)
            }
            Atmosphere::Layer {
                rho0_kg_m3,
                h0_km,
                scale_km,
            } => (rho0_kg_m3, h0_km, scale_km),
        }
    }

    /// The heights between which the layer of `h_km` holds, km: its band of the table
    /// (below 0 km the first, above 1000 km the last), or every height for one layer.
    pub fn band_at(&self, h_km: f64) -> (f64, f64) {
        match self {
            Atmosphere::Table => {
                let k = VALLADO_BANDS.partition_point(|b| b.0 <= h_km);
                let lo = if k <= 1 {
                    f64::NEG_INFINITY
                } else {
                    VALLADO_BANDS[k - 1].0
                };
                let hi = VALLADO_BANDS.get(k).map_or(f64::INFINITY, |b| b.0);
                (lo, hi)
            }
            Atmosphere::Layer { .. } => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The density at height `h_km`, kg/m^3.
    pub fn density_kg_m3(&self, h_km: f64) -> f64 {
        let (rho0, h0, scale) = self.layer_at(h_km);
        rho0 * (-(h_km - h0) / scale).exp()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_gives_each_band_its_nominal_density_at_its_base() {
        for (h0, rho0, _) in VALLADO_BANDS {
            let rho = Atmosphere::Table.density_kg_m3(h0);
            assert!((rho / rho0 - 1.0).abs() < 1e-15, "{h0} km: {rho} vs {rho0}");
        }
        // Between bases the density falls by e over a scale height.
        let rho = Atmosphere::Table.density_kg_m3(440.0);
        let want = 3.725e-12 * (-40.0_f64 / 58.515).exp();
        assert!((rho / want - 1.0).abs() < 1e-14);
        // Above 1000 km the last band goes on; below 0 the first.
        assert!(Atmosphere::Table.density_kg_m3(1268.0) < 3.019e-15 / 2.7);
        assert!(Atmosphere::Table.density_kg_m3(-1.0) > 1.225);
    }

    #[test]
    fn each_band_joins_the_next_within_a_few_percent() {
        // Vallado's bands are fitted separately: the density is continuous to a few
        // percent at each band's top, not exactly.
        for w in VALLADO_BANDS.windows(2) {
            let (h0, rho0, scale) = w[0];
            let top = rho0 * (-(w[1].0 - h0) / scale).exp();
            assert!(
                (top / w[1].1 - 1.0).abs() < 0.2,
                "{h0} km: {top} vs {}",
                w[1].1
            );
        }
    }
}
