//! A correction burn of the linear analysis: re-aimed from the payload's estimated state
//! at the plan's catch point or at the tracked catcher's predicted one, and executed with
//! its error.

use super::super::columns::{MEAN, Source, reaim_maps};
use super::super::norm::norm_stats_about;
use super::super::schedule::{navigation_map, predict_stm};
use super::{CorrectionBurn, Linear};
use crate::engine::error::EngineError;
use crate::engine::walk::transfer_error;
use nalgebra::{Matrix3, Matrix3xX, SymmetricEigen};

impl Linear<'_> {
    /// Burn `b` of throw `j`, at its time: the payload's deviation just after it.
    pub(super) fn correction(&mut self, j: usize, b: usize) -> Result<(), EngineError> {
        let Some(c) = self.spec.correction.as_ref() else {
            return Ok(());
        };
        let (throw, catch) = self.throws.pairs[j];
        let (tk, time_s) = (self.schedule.times[j][b], catch.event.time_s);
        let scn = self.scn;
        let fail = |err| transfer_error(scn, &catch.event, err);
        // Where the burn aims, as a deviation from the planned catch point: the catcher's
        // estimated deviation now, carried through its planned events to the catch. The
        // catcher's navigation error (fresh at this burn) is kept apart, as its map.
        let target = if self.station_aim {
            let cat = catch.event.station;
            let st = &mut self.stations[cat];
            st.advance(tk).map_err(fail)?;
            let changes = &self.schedule.changes[j][b];
            let psi =
                predict_stm(self.sol, st.grav, &st.state, (tk, time_s), changes).map_err(fail)?;
            let psi_r = psi.fixed_rows::<3>(0).into_owned();
            let nav = navigation_map(&self.spec.navigation_of_station(cat), &st.state);
            Some((psi_r * &st.d, navigation_covariance(&psi_r, &nav)))
        } else {
            None
        };
        let Some(flight) = self.flights.get_mut(&j) else {
            return Ok(());
        };
        let flown = &mut flight.flown;
        flown.advance(tk).map_err(fail)?;
        let (_, phi) = flown
            .grav
            .propagate_with_stm(&flown.state, tk, time_s - tk)
            .map_err(fail)?;
        let (g, keep, pinv) = reaim_maps(&phi);
        // The burn from what the payload believes its deviation is: its deviation, and
        // apart, the covariance its own navigation error gives the burn (and the
        // catcher's, through the aim), each fresh at this burn.
        let mut reaim = nalgebra::Matrix3x6::zeros();
        reaim.fixed_columns_mut::<3>(0).copy_from(&g);
        reaim
            .fixed_columns_mut::<3>(3)
            .copy_from(&(keep - Matrix3::identity()));
        let mut burn: Matrix3xX<f64> = reaim * &flown.d;
        let nav = navigation_map(
            &self.spec.navigation_of_payload(throw.event.payload),
            &flown.state,
        );
        let mut navigation = navigation_covariance(&reaim, &nav);
        if let Some((t, catcher)) = target {
            burn += pinv * t;
            navigation += pinv * catcher * pinv.transpose();
        }
        // The nominal flight still arrives at the plan's miss: the correction aims that
        // away too.
        let aim = -pinv * flight.plan_miss_km;
        for axis in 0..3 {
            burn[(axis, MEAN)] += aim[axis];
        }
        // The execution error: its covariance from the burn's second moment.
        let mean = burn.column(MEAN).into_owned();
        let sources = burn.columns(MEAN + 1, burn.ncols() - MEAN - 1);
        let known = sources * sources.transpose() + navigation;
        let root = square_root(&c.error_covariance(&(mean * mean.transpose() + known)));
        let fresh_cov = navigation + root * root.transpose();
        // The burn's fresh errors (its execution and the navigation it burned on) are
        // independent of every other source and reach nothing but this burn: their three
        // columns carry their covariance exactly.
        if let Some(col) = self.columns.burn(j, b, Source::Correction) {
            burn.fixed_columns_mut::<3>(col)
                .copy_from(&square_root(&fresh_cov));
        }
        let (dv_mean_km_s, dv_p99_km_s) = if self.burn_stats {
            let sources = burn.columns(MEAN + 1, burn.ncols() - MEAN - 1);
            let cov = sources * sources.transpose();
            norm_stats_about(&burn.column(MEAN).into_owned(), &cov, 0.99)
        } else {
            (f64::NAN, f64::NAN)
        };
        let mut v = flown.d.fixed_rows_mut::<3>(3);
        v += &burn;
        flight.burns.push(CorrectionBurn {
            time_s: tk,
            dv_mean_km_s,
            dv_p99_km_s,
        });
        Ok(())
    }
}

/// The covariance a navigation error (its position and velocity maps, per unit
/// Gaussian) gives `m` (3 x 6, acting on a state's deviation); zero for exact knowledge.
fn navigation_covariance(
    m: &nalgebra::Matrix3x6<f64>,
    (pos, vel): &(Matrix3<f64>, Matrix3<f64>),
) -> Matrix3<f64> {
    let (p, v) = (m.fixed_columns::<3>(0) * pos, m.fixed_columns::<3>(3) * vel);
    p * p.transpose() + v * v.transpose()
}

/// A square root L (L L^T = m) of a symmetric positive semi-definite 3 x 3 matrix.
fn square_root(m: &Matrix3<f64>) -> Matrix3<f64> {
    let eig = SymmetricEigen::new(*m);
    let mut v = eig.eigenvectors;
    for (k, mut col) in v.column_iter_mut().enumerate() {
        col *= eig.eigenvalues[k].max(0.0).sqrt();
    }
    v
}
