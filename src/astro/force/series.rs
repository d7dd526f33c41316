//! The Taylor series of drag and of the Moon's and Sun's pull, added order by order to the
//! zonal field's (`zonal_series::integrate_zonal_with`).
//!
//! A third body at b pulls with mu_b (d |d|^-3 - b |b|^-3), d = b - r. The series of b and
//! of b |b|^-3 are the ephemeris window's polynomials shifted to the step's start; those
//! of |d|^2 and of its power -3/2 follow by the same recurrences as the Earth's r^-3.
//! Drag is k exp(-(|r| - R - h0) / H) |v_r| v_r, v_r = v - w x r: the series of |r| and
//! |v_r| by the square root's recurrence, the exponential by n E_n = sum j q_j E_{n-j}.
//!
//! A step never crosses what would change a formula within it: the end of an ephemeris
//! window (past it the polynomials are another fit), or a band of Vallado's atmosphere
//! (whose joins are kinks): such a step is cut where the band changes, found on the
//! step's own series of |r|^2 (split at an apse, so that a perigee dipping through a join
//! and back is seen) by regula falsi. A body that comes down to the surface ends the
//! integration with an error.

use super::atmosphere::Atmosphere;
use super::bracket::{estrin, illinois};
use super::ephemeris::{self, Body};
use super::zonal_series::{Cut, LX, ZX};
use super::{EARTH_ROTATION_RAD_S, ForceModel, MU_MOON_KM3_S2, MU_SUN_KM3_S2};
use crate::astro::taylor::mid::{self, Mid};
use crate::astro::taylor::recurrence;
use crate::astro::taylor::{Extra, Lanes, Series, madd3, sums};

type C = Mid<LX, ZX>;

/// 1 / n for the orders (a product where the recurrences would divide).
const INV: [f64; LX] = {
    let mut t = [0.0; LX];
    let mut n = 1;
    while n < LX {
        t[n] = 1.0 / n as f64;
        n += 1;
    }
    t
};

/// A third body's series over one step.
struct Third {
    body: Body,
    mu_km3_s2: f64,
    /// The window in use with its key, and where it ends in the integration's direction
    /// (TT s).
    window: Option<(i64, ephemeris::Window)>,
    edge_tt_s: f64,
    /// b's and b |b|^-3's coefficients (zero past the window polynomials' degree).
    b: [[f64; LX]; 3],
    pull: [[f64; LX]; 3],
    d: [C; 3],
    /// |d|^2 without its constant term, and j |d|^2_j (`ZX` slots: forward sides).
    d2_tail: [f64; ZX],
    jd2: [f64; ZX],
    /// 1 / |d|^2 at the step's start.
    inv_d2_0: f64,
    w: C,
}

impl Third {
    fn new(body: Body, mu_km3_s2: f64) -> Self {
        Third {
            body,
            mu_km3_s2,
            window: None,
            edge_tt_s: 0.0,
            b: [[0.0; LX]; 3],
            pull: [[0.0; LX]; 3],
            d: [C::ZERO; 3],
            d2_tail: [0.0; ZX],
            jd2: [0.0; ZX],
            inv_d2_0: 0.0,
            w: C::ZERO,
        }
    }

    /// The body's series from `tt_s` on, integrating in direction `dir`.
    #[inline(always)]
    fn begin(&mut self, tt_s: f64, dir: f64) {
        let width = self.body.window_s();
        // The window the step runs into: forwards the one holding tt, backwards the one
        // ending there when tt sits on a join (within a microsecond: a step cut at a join
        // arrives there up to rounding).
        let key = if dir > 0.0 {
            ((tt_s + 1e-6) / width).floor()
        } else {
            ((tt_s - 1e-6) / width).ceil() - 1.0
        };
        let win = match &self.window {
            Some((k, w)) if *k == key as i64 => w,
            _ => {
                &self
                    .window
                    .insert((key as i64, ephemeris::window(self.body, key as i64)))
                    .1
            }
        };
        let start = key * width;
        self.edge_tt_s = if dir > 0.0 { start + width } else { start };
        let kappa = 2.0 / width;
        let coefs = win.taylor(2.0 * (tt_s - start) / width - 1.0, kappa);
        for (j, c) in coefs.iter().enumerate() {
            for i in 0..3 {
                self.b[i][j] = c[i];
                self.pull[i][j] = c[i + 3];
            }
        }
    }

    /// The middle terms of order `n` (every factor made in an earlier order), which wait
    /// on nothing the order makes: |d|^2's, the power rule's two, and d w's three, in
    /// one pass over the groups of four.
    #[inline(always)]
    fn old<I: Lanes>(&self, lanes: I, n: usize) -> [f64; 6] {
        let m4 = mid::chunks(n);
        let rows = |s| mid::groups(s, m4);
        let (d0, d1, d2) = (
            rows(self.d[0].tail()),
            rows(self.d[1].tail()),
            rows(self.d[2].tail()),
        );
        let (j, t) = (rows(&self.jd2[1..]), rows(&self.d2_tail[1..]));
        let (b0, b1, b2, bw) = (
            rows(self.d[0].inner(n)),
            rows(self.d[1].inner(n)),
            rows(self.d[2].inner(n)),
            rows(self.w.inner(n)),
        );
        let mut s = [lanes.zero(); 6];
        for k in 0..m4 {
            let (a0, a1, a2) = (lanes.load(&d0[k]), lanes.load(&d1[k]), lanes.load(&d2[k]));
            let b = [lanes.load(&b0[k]), lanes.load(&b1[k]), lanes.load(&b2[k])];
            s[0] = madd3(lanes, s[0], [a0, a1, a2], b);
            let w = lanes.load(&bw[k]);
            s[1] = lanes.madd(s[1], lanes.load(&j[k]), w);
            s[2] = lanes.madd(s[2], lanes.load(&t[k]), w);
            s[3] = lanes.madd(s[3], a0, w);
            s[4] = lanes.madd(s[4], a1, w);
            s[5] = lanes.madd(s[5], a2, w);
        }
        sums(lanes, s)
    }

    /// The pull's coefficient of order `n`, from the older sums `old`.
    #[inline(always)]
    fn at(&mut self, n: usize, x: &[C; 6], old: [f64; 6]) -> [f64; 3] {
        let dn: [f64; 3] = std::array::from_fn(|i| self.b[i][n] - x[i].fwd[n]);
        for (c, v) in self.d.iter_mut().zip(dn) {
            c.set(n, v);
        }
        let d0 = [self.d[0].fwd[0], self.d[1].fwd[0], self.d[2].fwd[0]];
        let (wn, w0);
        if n == 0 {
            let d2 = dn[0] * dn[0] + dn[1] * dn[1] + dn[2] * dn[2];
            self.inv_d2_0 = 1.0 / d2;
            w0 = 1.0 / (d2 * d2.sqrt());
            wn = w0;
        } else {
            let d2 = old[0] + 2.0 * (d0[0] * dn[0] + d0[1] * dn[1] + d0[2] * dn[2]);
            self.d2_tail[n] = d2;
            self.jd2[n] = n as f64 * d2;
            w0 = self.w.fwd[0];
            // n D w_n = sum_{j=1..=n} (-j/2 - n) D_j w_{n-j}, its j = n term added here.
            let nf = n as f64;
            let newest = -(1.5 * nf * d2 * w0);
            wn = recurrence::power(-0.5, nf, old[1], old[2], newest, INV[n] * self.inv_d2_0);
        }
        self.w.set(n, wn);
        let mu = self.mu_km3_s2;
        let p: [f64; 3] = if n == 0 {
            std::array::from_fn(|i| dn[i] * w0)
        } else {
            std::array::from_fn(|i| old[3 + i] + dn[i] * w0 + d0[i] * wn)
        };
        std::array::from_fn(|i| mu * (p[i] - self.pull[i][n]))
    }
}

/// Drag's series over one step.
struct Drag {
    atmosphere: Atmosphere,
    /// -1/2 B per km (B in m^2/kg, rho in kg/m^3), km^-1 per kg/m^3.
    k: f64,
    radius_km: f64,
    /// The band of the step: its lower and upper heights, km, and its layer.
    band: (f64, f64),
    layer: (f64, f64, f64),
    s: C,
    /// j q_j, q = -(|r| - R - h0) / H (`ZX` slots: a forward side).
    jq: [f64; ZX],
    e: C,
    vr: [C; 3],
    speed: C,
    p: C,
    /// |r|^2's series of the step.
    r2: [f64; LX],
    /// 1 / (2 |r|), 1 / (2 |v_r|) at the step's start, and 1 / H.
    half_inv_s0: f64,
    half_inv_v0: f64,
    inv_scale: f64,
}

impl Drag {
    fn new(atmosphere: Atmosphere, ballistic_m2_kg: f64, radius_km: f64) -> Self {
        Drag {
            atmosphere,
            k: -0.5e3 * ballistic_m2_kg,
            radius_km,
            // None yet: the first step looks its band up.
            band: (f64::INFINITY, f64::NEG_INFINITY),
            layer: (0.0, 0.0, 1.0),
            s: C::ZERO,
            jq: [0.0; ZX],
            e: C::ZERO,
            vr: [C::ZERO; 3],
            speed: C::ZERO,
            p: C::ZERO,
            r2: [0.0; LX],
            half_inv_s0: 0.0,
            half_inv_v0: 0.0,
            inv_scale: 0.0,
        }
    }

    fn begin(&mut self, y0: &[f64; 6]) {
        let h = (y0[0] * y0[0] + y0[1] * y0[1] + y0[2] * y0[2]).sqrt() - self.radius_km;
        // Most steps start in the band of the one before.
        if h >= self.band.0 && h < self.band.1 {
            return;
        }
        self.layer = self.atmosphere.layer_at(h);
        self.band = self.atmosphere.band_at(h);
    }

    /// The middle terms of order `n` (every factor made in an earlier order): |r|'s and
    /// |v_r|'s square roots', |v_r|^2's, the exponential's, E |v_r|'s, and the three of
    /// the acceleration, in one pass over the groups of four.
    #[inline(always)]
    fn old<I: Lanes>(&self, lanes: I, n: usize) -> [f64; 8] {
        let m4 = mid::chunks(n);
        let rows = |s| mid::groups(s, m4);
        let (v0, v1, v2) = (
            rows(self.vr[0].tail()),
            rows(self.vr[1].tail()),
            rows(self.vr[2].tail()),
        );
        let (sp, e, r, j) = (
            rows(self.speed.tail()),
            rows(self.e.tail()),
            rows(self.s.tail()),
            rows(&self.jq[1..]),
        );
        let (bv0, bv1, bv2) = (
            rows(self.vr[0].inner(n)),
            rows(self.vr[1].inner(n)),
            rows(self.vr[2].inner(n)),
        );
        let (bp, bsp, br, be) = (
            rows(self.p.inner(n)),
            rows(self.speed.inner(n)),
            rows(self.s.inner(n)),
            rows(self.e.inner(n)),
        );
        let mut s = [lanes.zero(); 8];
        for k in 0..m4 {
            s[0] = lanes.madd(s[0], lanes.load(&r[k]), lanes.load(&br[k]));
            let b = lanes.load(&bsp[k]);
            s[1] = lanes.madd(s[1], lanes.load(&sp[k]), b);
            s[4] = lanes.madd(s[4], lanes.load(&e[k]), b);
            let (a0, a1, a2) = (lanes.load(&v0[k]), lanes.load(&v1[k]), lanes.load(&v2[k]));
            let bv = [
                lanes.load(&bv0[k]),
                lanes.load(&bv1[k]),
                lanes.load(&bv2[k]),
            ];
            s[2] = madd3(lanes, s[2], [a0, a1, a2], bv);
            s[3] = lanes.madd(s[3], lanes.load(&j[k]), lanes.load(&be[k]));
            let p = lanes.load(&bp[k]);
            s[5] = lanes.madd(s[5], a0, p);
            s[6] = lanes.madd(s[6], a1, p);
            s[7] = lanes.madd(s[7], a2, p);
        }
        sums(lanes, s)
    }

    /// Drag's coefficient of order `n`, from r^2's and the older sums `old`.
    #[inline(always)]
    fn at(&mut self, n: usize, x: &[C; 6], r2n: f64, old: [f64; 8]) -> [f64; 3] {
        let (rho0, h0, scale) = self.layer;
        let w = EARTH_ROTATION_RAD_S;
        let vr = [
            x[3].fwd[n] + w * x[1].fwd[n],
            x[4].fwd[n] - w * x[0].fwd[n],
            x[5].fwd[n],
        ];
        for (c, v) in self.vr.iter_mut().zip(vr) {
            c.set(n, v);
        }
        let vr0 = [self.vr[0].fwd[0], self.vr[1].fwd[0], self.vr[2].fwd[0]];
        let (sn, en, vn);
        if n == 0 {
            sn = r2n.sqrt();
            en = (-(sn - self.radius_km - h0) / scale).exp() * self.k * rho0;
            vn = (vr[0] * vr[0] + vr[1] * vr[1] + vr[2] * vr[2]).sqrt();
            self.half_inv_s0 = 0.5 / sn;
            self.half_inv_v0 = 0.5 / vn;
            self.inv_scale = 1.0 / scale;
        } else {
            // Square roots: 2 s_0 s_n = u_n - sum_{j=1..n-1} s_j s_{n-j}.
            sn = recurrence::sqrt(r2n, old[0], self.half_inv_s0);
            let v2 = old[2] + 2.0 * (vr0[0] * vr[0] + vr0[1] * vr[1] + vr0[2] * vr[2]);
            vn = recurrence::sqrt(v2, old[1], self.half_inv_v0);
            // n E_n = sum_{j=1..=n} j q_j E_{n-j}, q_n = -s_n / H: its j = n term here.
            let jq = -(n as f64) * sn * self.inv_scale;
            self.jq[n] = jq;
            en = recurrence::exp(old[3], jq * self.e.fwd[0], INV[n]);
        }
        self.s.set(n, sn);
        self.e.set(n, en);
        self.speed.set(n, vn);
        let (e0, v0) = (self.e.fwd[0], self.speed.fwd[0]);
        let pn = if n == 0 {
            en * vn
        } else {
            old[4] + en * v0 + e0 * vn
        };
        self.p.set(n, pn);
        let p0 = self.p.fwd[0];
        if n == 0 {
            vr.map(|v| pn * v)
        } else {
            std::array::from_fn(|i| old[5 + i] + pn * vr0[i] + p0 * vr[i])
        }
    }

    /// The step cut where the series leaves the band, on the step's series of |r|^2
    /// (`r2`, of order `order`): sampled at its middle and end (a step, a fraction of an
    /// orbit, holds one apse at most), each half split at an apse
    /// (where d|r|^2/dt changes sign, by bisection) so that |r| is monotonic on each piece,
    /// and the first piece that ends outside the band cut at the join, the root of
    /// |r|^2 - (R + edge)^2, by the Illinois variant of regula falsi. The step ends on
    /// the far side of the join, so that the next starts in the next band.
    fn limit(&self, r2: &[f64; LX], order: usize, sr: &Series<LX>, dir: f64, h_s: f64) -> f64 {
        // |r|^2 and its rate at tau (seconds along the integration's direction), from the
        // series and its derivative's, zero-padded to 32 terms.
        let (mut c, mut dc) = ([0.0; 32], [0.0; 32]);
        c[..order].copy_from_slice(&r2[..order]);
        for j in 1..order {
            dc[j - 1] = j as f64 * r2[j];
        }
        let at = |tau: f64| {
            let t = dir * tau;
            (estrin(&c, t), estrin(&dc, t) * dir)
        };
        let outside = |r2: f64| {
            let h = r2.sqrt() - self.radius_km;
            h < self.band.0 || h >= self.band.1
        };
        // Most steps stay well inside their band: |r|^2 moves by at most
        // sum_k |r2_k| h^k over the step.
        let (mut reach, mut hk) = (0.0, 1.0);
        for c in &r2[1..order] {
            hk *= h_s;
            reach += c.abs() * hk;
        }
        if r2[0] > reach && !outside(r2[0] - reach) && !outside(r2[0] + reach) {
            return h_s;
        }
        const SAMPLES: usize = 2;
        let (mut t_prev, mut d_prev) = (0.0, at(0.0).1);
        for k in 1..=SAMPLES {
            let t_k = h_s * k as f64 / SAMPLES as f64;
            let (p_k, d_k) = at(t_k);
            // An apse within: the pieces on either side of it.
            let mut pieces = [(t_prev, t_k, p_k); 2];
            let mut count = 1;
            if d_prev != 0.0 && (d_prev > 0.0) != (d_k > 0.0) {
                let (lo, _) = illinois(|t| at(t).1, t_prev, t_k, d_prev, d_k, h_s);
                pieces = [(t_prev, lo, at(lo).0), (lo, t_k, p_k)];
                count = 2;
            }
            for &(t0, t1, p1) in &pieces[..count] {
                if outside(p1) {
                    return self.join(&at, sr, dir, t0, t1, p1, h_s);
                }
            }
            (t_prev, d_prev) = (t_k, d_k);
        }
        h_s
    }

    /// The join crossed between `t0` (inside the band) and `t1` (outside, |r|^2 = `p1`),
    /// |r| monotonic between: found on the series, then stepped past by the state's own.
    #[allow(clippy::too_many_arguments)]
    fn join(
        &self,
        at: &impl Fn(f64) -> (f64, f64),
        sr: &Series<LX>,
        dir: f64,
        t0: f64,
        t1: f64,
        p1: f64,
        h_s: f64,
    ) -> f64 {
        let h1 = p1.sqrt() - self.radius_km;
        let edge = if h1 >= self.band.1 {
            self.band.1
        } else {
            self.band.0
        };
        let edge_r2 = (self.radius_km + edge).powi(2);
        let f = |tau: f64| at(tau).0 - edge_r2;
        let (_, hi) = illinois(f, t0, t1, f(t0), f(t1), h_s);
        // Past the join by the state's own series (which the next step starts from).
        let past = |tau: f64| {
            let h = sr.radius_km(dir * tau) - self.radius_km;
            h < self.band.0 || h >= self.band.1
        };
        let (mut tau, mut nudge) = (hi, 1e-12 * h_s.max(1.0));
        while !past(tau) && tau < h_s {
            tau = (tau + nudge).min(h_s);
            nudge *= 2.0;
        }
        tau
    }
}

/// Drag and the third bodies of a force model, as series.
///
/// Their pull is ten million times weaker than the Earth's, so their series need fewer
/// orders than the motion's: they are cut off where they stop mattering (`Cut`); in LEO
/// the last seven of nineteen are left out.
pub(crate) struct Perturbations {
    /// Integration direction, +1 or -1.
    dir: f64,
    /// The integration's relative tolerance.
    tol: f64,
    /// The last step's length (0 before the first), s.
    last_h_s: f64,
    cut: Cut,
    epoch_tt_s: f64,
    tt_s: f64,
    thirds: Vec<Third>,
    drag: Option<Drag>,
    /// The older terms' sums of the order being made ([`Extra::prepare`]).
    old_thirds: [[f64; 6]; 2],
    old_drag: [f64; 8],
}

impl Perturbations {
    /// The model's forces beyond the zonal field, integrating in direction `dir`.
    pub(crate) fn new(model: &ForceModel, dir: f64) -> Self {
        let tol = model.rtol;
        let mut thirds = Vec::new();
        if model.moon {
            thirds.push(Third::new(Body::Moon, MU_MOON_KM3_S2));
        }
        if model.sun {
            thirds.push(Third::new(Body::Sun, MU_SUN_KM3_S2));
        }
        let drag = match model.drag {
            Some(atm) if model.ballistic_m2_kg > 0.0 => {
                Some(Drag::new(atm, model.ballistic_m2_kg, model.radius_km))
            }
            _ => None,
        };
        Perturbations {
            dir,
            tol,
            last_h_s: 0.0,
            cut: Cut::default(),
            epoch_tt_s: model.epoch_tt_s,
            tt_s: model.epoch_tt_s,
            thirds,
            drag,
            old_thirds: [[0.0; 6]; 2],
            old_drag: [0.0; 8],
        }
    }
}

impl Extra<LX, ZX> for Perturbations {
    #[inline(always)]
    fn prepare<I: Lanes>(&mut self, lanes: I, n: usize) {
        // Order 0 has no middle terms (its `at` takes none).
        if n == 0 || self.cut.done() {
            return;
        }
        for (t, old) in self.thirds.iter().zip(&mut self.old_thirds) {
            *old = t.old(lanes, n);
        }
        if let Some(d) = &self.drag {
            self.old_drag = d.old(lanes, n);
        }
    }

    #[inline(always)]
    fn begin(&mut self, y0: &[f64; 6], t_s: f64) {
        self.tt_s = self.epoch_tt_s + t_s;
        self.cut = Cut::new(self.tol, self.last_h_s, y0);
        for t in &mut self.thirds {
            t.begin(self.tt_s, self.dir);
        }
        if let Some(d) = &mut self.drag {
            d.begin(y0);
        }
    }

    #[inline(always)]
    fn at(&mut self, n: usize, x: &[C; 6], r2n: f64) -> [f64; 3] {
        if let Some(d) = &mut self.drag {
            d.r2[n] = r2n;
        }
        if self.cut.done() {
            return [0.0; 3];
        }
        let mut a = [0.0; 3];
        for (t, old) in self.thirds.iter_mut().zip(self.old_thirds) {
            let p = t.at(n, x, old);
            for i in 0..3 {
                a[i] += p[i];
            }
        }
        if let Some(d) = &mut self.drag {
            let p = d.at(n, x, r2n, self.old_drag);
            for i in 0..3 {
                a[i] += p[i];
            }
        }
        self.cut
            .negligible(a[0].abs().max(a[1].abs()).max(a[2].abs()));
        a
    }

    fn fallen(&self, y: &[f64; 6]) -> bool {
        self.drag
            .as_ref()
            .is_some_and(|d| y[0] * y[0] + y[1] * y[1] + y[2] * y[2] < d.radius_km * d.radius_km)
    }

    fn limit(&mut self, sr: &Series<LX>, h_s: f64) -> f64 {
        self.last_h_s = h_s;
        let mut h = h_s;
        for t in &self.thirds {
            h = h.min((t.edge_tt_s - self.tt_s) * self.dir);
        }
        if let Some(d) = &self.drag {
            h = d.limit(&d.r2, sr.order(), sr, self.dir, h);
        }
        h
    }
}
