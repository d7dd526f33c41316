//! A solved mission's records: every event's, each station's segments and report, and the
//! solution they make.

use super::*;

impl Solver<'_> {
    /// The records of every event, the largest miss of a catch and every payload's arcs.
    #[allow(clippy::type_complexity)]
    fn records(&self) -> Result<(Vec<EventRecord>, f64, Vec<Vec<Segment>>), EngineError> {
        // Osculating elements; the energy is the model's conserved one.
        let summary = |s: &State, e: usize| -> Result<OrbitSummary, EngineError> {
            OrbitSummary::osculating(s, &self.grav).map_err(|err| self.transfer_error(e, err))
        };
        let mut events = Vec::with_capacity(self.g.events.len());
        let mut max_miss: f64 = 0.0;
        let mut payload_arcs = vec![Vec::new(); self.scn.payloads.len()];
        for (e, ev) in self.g.events.iter().enumerate() {
            let before = self.before[e];
            let after = self.after[e].expect("every event is solved");
            let tether = self.tethers.record(e);
            let (pv_before, pv_after, v_rel, delta_v, miss, min_r, angle) = match ev.kind {
                EventKind::Ejection => {
                    let v1 = self.departure[e].v_km_s;
                    let dv = (v1 - before.v_km_s).norm();
                    let (flight_s, periapsis_km) = self.flight_s(e)?;
                    let min_r = match periapsis_km {
                        _ if self.lean => None,
                        // A whole two-body revolution passes its periapsis.
                        Some(rp_km) if self.grav.is_kepler() => Some(rp_km),
                        _ => Some(
                            self.payload_gravity(ev.payload)
                                .min_radius_km(&self.departure[e], ev.time_s, flight_s)
                                .map_err(|err| self.transfer_error(e, err))?,
                        ),
                    };
                    payload_arcs[ev.payload].push(Segment {
                        t0_s: ev.time_s,
                        t1_s: ev.time_s + flight_s,
                        start: self.departure[e],
                        ballistic_m2_kg: self.scn.payload_ballistic_m2_kg(ev.payload),
                        thrust: None,
                    });
                    let angle = ev.tip.is_none().then_some(self.transfer_angle[e]);
                    (before.v_km_s, v1, dv, Some(dv), None, min_r, angle)
                }
                EventKind::Attachment => {
                    let arr = self.arrival[e];
                    let miss = match &tether {
                        // Measured from the tip, and held to the grapple's envelope.
                        Some(tip) => tip.miss_m.unwrap_or(0.0) * 1e-3,
                        None => (arr.r_km - before.r_km).norm(),
                    };
                    max_miss = max_miss.max(miss);
                    if ev.tip.is_some() && ev.partner == usize::MAX {
                        let (start, t0_s) = self.free_flight_start(e);
                        payload_arcs[ev.payload].push(Segment {
                            t0_s,
                            t1_s: ev.time_s,
                            start,
                            ballistic_m2_kg: self.scn.payload_ballistic_m2_kg(ev.payload),
                            thrust: None,
                        });
                    }
                    let v_rel = (after.v_km_s - arr.v_km_s).norm();
                    (
                        arr.v_km_s,
                        after.v_km_s,
                        v_rel,
                        None,
                        Some(miss),
                        None,
                        None,
                    )
                }
            };
            events.push(EventRecord {
                event: ev.clone(),
                station_before: before,
                station_after: after,
                payload_v_before_km_s: pv_before,
                payload_v_after_km_s: pv_after,
                payload_mass_kg: self.scn.payloads[ev.payload].mass_kg,
                before: summary(&before, e)?,
                after: summary(&after, e)?,
                v_rel_km_s: v_rel,
                delta_v_km_s: delta_v,
                miss_km: miss,
                arc_min_radius_km: min_r,
                transfer_angle_rad: angle,
                tether,
            });
        }
        Ok((events, max_miss, payload_arcs))
    }

    /// How long the payload thrown at `e` flies: to its catch, or, after a toss that no
    /// tip catches, one revolution of the orbit it is tossed onto (or nothing if that
    /// orbit is open), s; with the revolution, its osculating periapsis radius, km.
    fn flight_s(&self, e: usize) -> Result<(f64, Option<f64>), EngineError> {
        let ev = &self.g.events[e];
        if ev.tip.is_none() || ev.partner != usize::MAX {
            return Ok((ev.tof_s, None));
        }
        let el = crate::astro::state_to_shape(&self.departure[e], self.mu)
            .map_err(|err| self.transfer_error(e, err))?;
        Ok(if el.e < 1.0 {
            (el.period_s(self.mu), Some(el.rp_km()))
        } else {
            (0.0, None)
        })
    }

    /// Each station's segments (one per event-free stretch) and its report at the
    /// mission time.
    fn stations(
        &self,
        events: &[EventRecord],
        mission_time_s: f64,
    ) -> Result<(Vec<StationReport>, Vec<Vec<Segment>>), EngineError> {
        let g = self.g;
        let mut stations = Vec::with_capacity(self.scn.stations.len());
        let mut station_segments = vec![Vec::new(); self.scn.stations.len()];
        for (s, spec) in self.scn.stations.iter().enumerate() {
            let segs = &mut station_segments[s];
            segs.push(Segment {
                t0_s: 0.0,
                t1_s: mission_time_s,
                start: self.initial[s],
                ballistic_m2_kg: g.initial_ballistic_m2_kg[s],
                thrust: None,
            });
            for (e, ev) in g
                .events
                .iter()
                .enumerate()
                .filter(|(_, ev)| ev.station == s)
            {
                segs.last_mut().expect("starts non-empty").t1_s = ev.time_s;
                segs.push(Segment {
                    t0_s: ev.time_s,
                    t1_s: mission_time_s,
                    start: events[e].station_after,
                    ballistic_m2_kg: ev.station_ballistic_after_m2_kg,
                    thrust: None,
                });
            }
            if self.lean {
                continue;
            }
            let last_after = g.last_at_station[s].map(|e| events[e].after);
            stations.push(station_report(
                &self.grav,
                spec,
                (&self.initial[s], g.initial_ballistic_m2_kg[s]),
                segs.last().expect("starts non-empty"),
                mission_time_s,
                last_after,
            )?);
        }
        Ok((stations, station_segments))
    }

    pub(super) fn finish(
        self,
        iterations: u32,
        residual_history_km: Vec<f64>,
        max_residual_km: f64,
        cycles: Vec<Vec<usize>>,
    ) -> Result<Solution, EngineError> {
        let (events, max_miss_km, payload_arcs) = self.records()?;
        let mission_time_s = self.g.events.last().map_or(0.0, |e| e.time_s);
        let (stations, station_segments) = self.stations(&events, mission_time_s)?;
        let costs = costs_of(&stations);
        Ok(Solution {
            events,
            stations,
            costs,
            mission_time_s,
            convergence: Convergence {
                iterations,
                residual_history_km,
                max_residual_km,
                max_miss_km,
                cyclic_components: cycles.len(),
                cycles,
            },
            station_segments,
            payload_arcs,
            mu_km3_s2: self.mu,
            gravity: self.grav,
            burns: Vec::new(),
            restore_arcs: Vec::new(),
            cycles: Vec::new(),
        })
    }
}
