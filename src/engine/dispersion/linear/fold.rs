//! A long campaign's columns folded: once every throw before a new cycle is caught, what
//! their sources left in the stations' deviations (and spins) is carried by as few
//! columns as those have rows, a square root of their joint covariance, so that the
//! analysis grows with a cycle and not with the campaign. Every later covariance is a sum
//! of products of deviations over the columns, which the folded ones give exactly.

use super::super::columns::MEAN;
use super::Linear;
use nalgebra::{DMatrix, Matrix6xX, RowDVector};

impl Linear<'_> {
    /// Before throw `j` begins: folds the columns of the throws before it, if it begins a
    /// new cycle of a campaign and nothing is in flight.
    pub(super) fn fold_before(&mut self, j: usize) {
        let c = &self.columns;
        if !self.fold || !self.flights.is_empty() || j <= c.first_live || j >= self.throws.len() {
            return;
        }
        let cycle = |k: usize| self.sol.cycle_of(self.throws.pairs[k].0.event.time_s);
        match (cycle(j - 1), cycle(j)) {
            (Some(a), Some(b)) if a != b => {}
            _ => return,
        }
        let n = self.stations.len();
        let k_old = c.total();
        // Every body's rows: each station's six, then each spin.
        let rows = 7 * n;
        let mut m = DMatrix::<f64>::zeros(rows, k_old - 1);
        for (s, st) in self.stations.iter().enumerate() {
            for i in 0..6 {
                for k in 1..k_old {
                    m[(6 * s + i, k - 1)] = st.d[(i, k)];
                }
            }
            for k in 1..k_old {
                m[(6 * n + s, k - 1)] = self.spins[s][k];
            }
        }
        // M = L Q^T with L = R^T from the QR of M^T: L L^T = M M^T without squaring M's
        // conditioning; each row scaled to unit length first, so that metres and
        // millimetres per second, and a spin, round alike.
        let scale: Vec<f64> = m
            .row_iter()
            .map(|r| {
                let n = r.norm();
                if n > 0.0 { n } else { 1.0 }
            })
            .collect();
        for (i, mut r) in m.row_iter_mut().enumerate() {
            r /= scale[i];
        }
        let mut root = m.transpose().qr().r().transpose();
        for (i, mut r) in root.row_iter_mut().enumerate() {
            r *= scale[i];
        }
        let kept = root.ncols();
        self.columns.first_live = j;
        self.columns.folded = kept;
        let k_new = self.columns.total();
        for (s, st) in self.stations.iter_mut().enumerate() {
            let mut d = Matrix6xX::zeros(k_new);
            d.column_mut(MEAN).copy_from(&st.d.column(MEAN));
            for i in 0..6 {
                for k in 0..kept {
                    d[(i, 1 + k)] = root[(6 * s + i, k)];
                }
            }
            st.d = d;
            let mut spin = RowDVector::zeros(k_new);
            spin[MEAN] = self.spins[s][MEAN];
            for k in 0..kept {
                spin[1 + k] = root[(6 * n + s, k)];
            }
            self.spins[s] = spin;
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn folded_columns_give_the_covariances_all_of_them_would() {
        // Three cycles of a campaign with corrections and navigation, folded at each new
        // cycle and not: every catch's covariance alike.
        let text = std::fs::read_to_string("tests/missions/dispersion_campaign.relay").unwrap();
        let src = crate::driver::Source::text("c.relay", &text);
        let run = crate::driver::run(&src, &Default::default()).unwrap();
        let (scn, sol) = (&run.program.scenario, run.solution.as_ref().unwrap());
        let spec = scn.dispersion.as_ref().unwrap();
        let folded = super::super::analyse_with(scn, sol, spec, true, true).unwrap();
        let whole = super::super::analyse_with(scn, sol, spec, true, false).unwrap();
        assert_eq!(folded.throws.len(), 24);
        for (a, b) in folded.throws.iter().zip(&whole.throws) {
            let (ca, cb) = (
                &a.correction.as_ref().unwrap().covariance_rsw,
                &b.correction.as_ref().unwrap().covariance_rsw,
            );
            let rel = (ca - cb).norm() / cb.norm();
            assert!(rel <= 1e-9, "{rel:e}");
            let open = (a.covariance_rsw - b.covariance_rsw).norm() / b.covariance_rsw.norm();
            assert!(open <= 1e-9, "{open:e}");
        }
    }
}
