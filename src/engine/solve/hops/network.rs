//! Every hop of a mission against one solve, and the `spin: auto` tethers they share:
//! one vector of unknowns, one residual, and the Gauss-Newton that closes them.

use super::model::{End, HopModel, Rows, SPEED_SCALE_S, Update};
use crate::engine::error::EngineError;
use crate::engine::scenario::Scenario;
use crate::engine::solution::Solution;
use crate::engine::solve::throw_problem;
use crate::engine::tether::Spin;
use nalgebra::{DMatrix, DVector};

/// Gauss-Newton iterations against one solved mission.
const MAX_STEPS: usize = 40;

/// Every hop against one solved mission, and the `spin: auto` tethers they share: one
/// vector of unknowns (each hop's, then each solved spin's change) and one residual.
pub(super) struct Network<'a> {
    hops: Vec<HopModel<'a>>,
    /// The stations whose spin is solved, and each one's spin as solved, rad/s.
    autos: Vec<(usize, f64)>,
    /// Where each hop's unknowns start in the vector; the spins start at `spins_at`.
    offsets: Vec<usize>,
    spins_at: usize,
    /// Per hop: whether it is its payload's next throw after the hop before it (so that
    /// it leaves when that one arrives, plus its wait).
    chained: Vec<bool>,
    /// Each unknown's kind (0 a time, 1 a phase, 2 a spin) and the hops whose rows it
    /// moves.
    kinds: Vec<u8>,
    touched: Vec<Vec<usize>>,
    tol_km: f64,
}

impl<'a> Network<'a> {
    pub(super) fn of(
        scn: &'a Scenario,
        sol: &Solution,
        list: &[(usize, usize)],
    ) -> Result<Self, EngineError> {
        let autos: Vec<(usize, f64)> = scn
            .stations
            .iter()
            .enumerate()
            .filter_map(|(s, st)| match st.tether.as_ref()?.spin {
                Spin::AutoRadS(w) => Some((s, w)),
                _ => None,
            })
            .collect();
        let ids: Vec<usize> = autos.iter().map(|a| a.0).collect();
        let hops = list
            .iter()
            .map(|&h| HopModel::of(scn, sol, h, &ids))
            .collect::<Result<Vec<_>, _>>()?;
        let mut offsets = Vec::with_capacity(hops.len());
        let mut n = 0;
        for h in &hops {
            offsets.push(n);
            n += h.len();
        }
        let chained = (0..list.len())
            .map(|k| {
                let (p, j) = list[k];
                k > 0
                    && list[k - 1] == (p, j.wrapping_sub(1))
                    && scn.payloads[p].ops[j].at_s.is_none()
            })
            .collect();
        let mut kinds: Vec<u8> = hops.iter().flat_map(|h| h.kinds()).collect();
        kinds.extend(autos.iter().map(|_| 2));
        let mut net = Self {
            hops,
            autos,
            offsets,
            spins_at: n,
            chained,
            kinds,
            touched: Vec::new(),
            tol_km: 1e-3 * scn.settings.tolerance_km,
        };
        net.touched = (0..net.kinds.len()).map(|c| net.touched_by(c)).collect();
        Ok(net)
    }

    pub(super) fn z0(&self) -> DVector<f64> {
        let mut z: Vec<f64> = self.hops.iter().flat_map(|h| h.x0()).collect();
        z.extend(self.autos.iter().map(|_| 0.0));
        DVector::from_vec(z)
    }

    fn own<'z>(&self, k: usize, z: &'z DVector<f64>) -> &'z [f64] {
        let h = &self.hops[k];
        &z.as_slice()[self.offsets[k]..self.offsets[k] + h.len()]
    }

    /// How far hop `k`'s release moves at `z`: its payload's earlier hops' arrivals.
    fn shift_s(&self, k: usize, z: &DVector<f64>) -> f64 {
        let mut first = k;
        while first > 0 && self.chained[first] {
            first -= 1;
        }
        let mut shift = 0.0;
        for i in first..k {
            shift = self.hops[i].arrival_shift_s(self.own(i, z), shift);
        }
        shift
    }

    /// Hop `k`'s rows at `z` (`base`: the point the Gauss-Newton stands on or tries, not
    /// a Jacobian's column).
    fn hop_residual(&self, k: usize, z: &DVector<f64>, base: bool) -> Result<Rows, EngineError> {
        let h = &self.hops[k];
        let dspin = (h.from.dspin(z, self.spins_at), h.to.dspin(z, self.spins_at));
        h.residual(self.own(k, z), dspin, self.shift_s(k, z), base)
            .map_err(|e| h.error(e))
    }

    /// The hops whose rows unknown `c` moves: its own hop and those chained after it, or,
    /// for a spin, the hops at that tether.
    fn touched_by(&self, c: usize) -> Vec<usize> {
        if c >= self.spins_at {
            let a = c - self.spins_at;
            return (0..self.hops.len())
                .filter(|&k| self.hops[k].from.auto == Some(a) || self.hops[k].to.auto == Some(a))
                .collect();
        }
        let k = self.offsets.partition_point(|&o| o <= c) - 1;
        let mut out = vec![k];
        let mut next = k + 1;
        while next < self.hops.len() && self.chained[next] {
            out.push(next);
            next += 1;
        }
        out
    }

    pub(super) fn residual(&self, z: &DVector<f64>) -> Result<DVector<f64>, EngineError> {
        let mut r = Vec::with_capacity(self.hops.iter().map(HopModel::rows).sum());
        for k in 0..self.hops.len() {
            r.extend_from_slice(&self.hop_residual(k, z, true)?);
        }
        Ok(DVector::from_vec(r))
    }

    /// The residual's Jacobian by forward differences, each column over the hops its
    /// unknown moves.
    fn jacobian(&self, z: &DVector<f64>, r: &DVector<f64>) -> Result<DMatrix<f64>, EngineError> {
        let mut jac = DMatrix::zeros(r.len(), z.len());
        let mut rows = Vec::with_capacity(self.hops.len());
        let mut row = 0;
        for h in &self.hops {
            rows.push(row);
            row += h.rows();
        }
        let step_of = |c: usize| match self.kinds[c] {
            0 => 1e-3,
            1 => 1e-7,
            _ => 1e-6 * self.autos[c - self.spins_at].1.max(1e-6),
        };
        // One perturbed copy, each unknown moved and put back in turn.
        let mut zp = z.clone();
        for (c, touched) in self.touched.iter().enumerate() {
            let step = step_of(c);
            zp[c] += step;
            for &k in touched {
                let rp = self.hop_residual(k, &zp, false)?;
                for (i, v) in rp.iter().enumerate() {
                    jac[(rows[k] + i, c)] = (v - r[rows[k] + i]) / step;
                }
            }
            zp[c] = z[c];
        }
        Ok(jac)
    }

    /// The largest fraction of `dz` a step may take: times by 5 % of the hop's tof (at
    /// least a minute), phases by 0.3 rad, spins by 5 %.
    fn step_limit(&self, dz: &DVector<f64>) -> f64 {
        let mut worst: f64 = 1.0;
        for (k, h) in self.hops.iter().enumerate() {
            let limit_s = (0.05 * h.tof0_s).max(60.0);
            for c in self.offsets[k]..self.offsets[k] + h.len() {
                let d = dz[c].abs();
                let lim = if self.kinds[c] == 0 { limit_s } else { 0.3 };
                worst = worst.max(d / lim);
            }
        }
        for (a, (_, w)) in self.autos.iter().enumerate() {
            worst = worst.max(dz[self.spins_at + a].abs() / (0.05 * w));
        }
        1.0 / worst
    }

    /// Gauss-Newton from `z`: each step the least-squares solution of the linearised
    /// residual (the least-norm one, where the hops leave more unknowns than
    /// conditions), its columns scaled to unit norm, limited, and halved until it lowers
    /// the residual. The Jacobian is differenced afresh at every step: the steps'
    /// least-norm path is what picks the solution where the hops leave it free (`spin:
    /// auto`), and a quasi-Newton update would move it.
    pub(super) fn close(
        &self,
        mut z: DVector<f64>,
        enough_km: f64,
    ) -> Result<(DVector<f64>, DVector<f64>), EngineError> {
        let mut r = self.residual(&z)?;
        let tol_km = self.tol_km.max(enough_km);
        for _ in 0..MAX_STEPS {
            if r.amax() <= tol_km {
                break;
            }
            let jac = self.jacobian(&z, &r)?;
            let taken = match step(&jac, &r) {
                Some(dz) => self.line_search(&z, &r, &dz)?,
                None => None,
            };
            let Some((zt, rt)) = taken else {
                break;
            };
            z = zt;
            r = rt;
        }
        Ok((z, r))
    }

    /// The step `dz` from `z` (residual `r`) limited, then halved until it lowers the
    /// residual: the point and its residual (None: no halving helps).
    #[allow(clippy::type_complexity)]
    fn line_search(
        &self,
        z: &DVector<f64>,
        r: &DVector<f64>,
        dz: &DVector<f64>,
    ) -> Result<Option<(DVector<f64>, DVector<f64>)>, EngineError> {
        let mut lambda = self.step_limit(dz);
        for _ in 0..16 {
            let zt = z + dz * lambda;
            if let Ok(rt) = self.residual(&zt)
                && rt.norm() < r.norm()
            {
                return Ok(Some((zt, rt)));
            }
            lambda *= 0.5;
        }
        Ok(None)
    }

    pub(super) fn updates(&self, z: &DVector<f64>) -> Vec<Update> {
        (0..self.hops.len())
            .map(|k| self.hops[k].update(self.own(k, z)))
            .collect()
    }

    pub(super) fn spins(&self, z: &DVector<f64>) -> Vec<(usize, f64)> {
        self.autos
            .iter()
            .enumerate()
            .map(|(a, &(s, w))| (s, w + z[self.spins_at + a]))
            .collect()
    }

    /// The error of hops that do not close (`z` where the pass began, `r` the residual
    /// the solve came down to), named by the one that misses most: the closest it came;
    /// where its tethers orbit in different planes, the plane each spin would need;
    /// beside each tip's speed, the speed the two-body arc between its ends needs there.
    pub(super) fn mismatch(&self, z: &DVector<f64>, r: &DVector<f64>) -> EngineError {
        let mut worst = (0, -1.0, 0);
        let mut row = 0;
        for (k, h) in self.hops.iter().enumerate() {
            let v = r.rows(row, h.rows()).amax();
            if v > worst.1 {
                worst = (k, v, row);
            }
            row += h.rows();
        }
        let (k, _, row) = worst;
        let h = &self.hops[k];
        let miss_m = r.rows(row, 3).norm() * 1e3;
        let closing_m_s = if h.rows() == 6 {
            r.rows(row + 3, 3).norm() / SPEED_SCALE_S * 1e3
        } else {
            0.0
        };
        let mut parts = vec![format!(
            "the closest the wait, tof and phases come is a miss of {miss_m:.3} m closing at {closing_m_s:.4} m/s"
        )];
        // In the plane: where the payload meets the tip (2) and, at a tether catcher, at
        // what velocity (2); an ideal thrower's aim meets the point by itself.
        let conditions = match (h.from.arm.is_some(), h.to.arm.is_some()) {
            (true, true) => 4,
            _ => 2,
        };
        if h.len() < conditions {
            parts.push(format!(
                "the hop leaves relay {} unknown{} for {conditions} conditions (where the payload meets the tip and, at a tether, at what velocity): a written `after` or `tof` fixes one",
                h.len(),
                if h.len() == 1 { "" } else { "s" }
            ));
        }
        let name = |e: &End| h.scn.stations[e.station].name.clone();
        let normal = |e: &End| e.before.r_km.cross(&e.before.v_km_s).normalize();
        let mut apart = false;
        if h.from.arm.is_some() && h.to.arm.is_some() {
            let (n1, n2) = (normal(&h.from), normal(&h.to));
            let apart_deg = n1.cross(&n2).norm().min(1.0).asin().to_degrees();
            if apart_deg > 1e-3 {
                apart = true;
                parts.push(format!(
                    "{} and {} orbit in planes {apart_deg:.4} deg apart, and each spins in its own: the payload leaves {}'s tip in that plane and meets {}'s in the other, so {}'s spin would need {}'s orbital plane (normal [{:.5}, {:.5}, {:.5}])",
                    name(&h.from), name(&h.to), name(&h.from), name(&h.to), name(&h.from), name(&h.to), n2.x, n2.y, n2.z
                ));
            }
        }
        let x = self.own(k, z);
        let (t1, tof, rel, cat) = h.times(x, self.shift_s(k, z));
        let ends = (h.from.point(t1, rel, 0.0), h.to.point(t1 + tof, cat, 0.0));
        // Between planes apart, the two-body arc's speeds say nothing of the spins.
        if let (false, Ok(a), Ok(b)) = (apart, ends.0, ends.1) {
            let problem = throw_problem(h.scn, (h.payload, h.op), &a, b.r_km, tof);
            if let Ok(l) = crate::astro::solve_lambert(&problem) {
                let sides = [(&h.from, l.v1_km_s, t1), (&h.to, l.v2_km_s, t1 + tof)];
                for (end, v, t_s) in sides {
                    let (Some((arm, _)), Ok(c)) = (end.arm, end.centre(t_s)) else {
                        continue;
                    };
                    parts.push(format!(
                        "{}'s tip moves at {:.4} km/s about its centre, and the hop as estimated needs {:.4} km/s there",
                        name(end),
                        arm.tip_speed_km_s(),
                        (v - c.v_km_s).norm()
                    ));
                }
            }
        }
        EngineError::Tip {
            payload: h.scn.payloads[h.payload].name.clone(),
            index: Some(h.payload),
            op: h.op + 1,
            time_s: t1,
            message: format!("the tips do not meet: {}", parts.join("; ")),
            help: "give the tethers the speeds the hop needs (`spin: auto` solves them with the hops), or free another time (`tof hohmann`, no `after`)".into(),
        }
    }
}

/// The Gauss-Newton step of `jac` at residual `r`, its columns scaled to unit norm.
/// Singular values below a millionth of the largest are the directions the hops leave
/// free (and the differences' noise): no step along them, so that a closed hop stays
/// where it is while the others close.
fn step(jac: &DMatrix<f64>, r: &DVector<f64>) -> Option<DVector<f64>> {
    let norms: Vec<f64> = (0..jac.ncols())
        .map(|c| jac.column(c).norm().max(1e-300))
        .collect();
    let mut scaled = jac.clone();
    for (c, n) in norms.iter().enumerate() {
        scaled.column_mut(c).scale_mut(1.0 / n);
    }
    let dy = least_norm(&scaled, &(-r))?;
    Some(DVector::from_iterator(
        jac.ncols(),
        dy.iter().zip(&norms).map(|(d, n)| d / n),
    ))
}

/// The least-squares solution of `jac dy = rhs` of least norm, the directions whose
/// singular values are below about a millionth of the largest left out: Tikhonov's
/// (J^T J + mu I) dy = J^T rhs with mu a 1e-12 of the largest squared singular value
/// (bounded by the trace), whose Cholesky factor is many times cheaper than the SVD of
/// J. A direction well above the cut takes nearly its full step, one well below it
/// nearly none, so the hops' free directions are left alone much as the truncated SVD
/// leaves them.
fn least_norm(jac: &DMatrix<f64>, rhs: &DVector<f64>) -> Option<DVector<f64>> {
    let mut gram = jac.transpose() * jac;
    let mu = 1e-12 * gram.trace();
    if !(mu > 0.0) || !mu.is_finite() {
        return None;
    }
    for k in 0..gram.nrows() {
        gram[(k, k)] += mu;
    }
    let chol = nalgebra::Cholesky::new(gram)?;
    Some(chol.solve(&(jac.transpose() * rhs)))
}
