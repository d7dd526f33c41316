//! Stations and networks: orbits, masses, spacing strategies.

use super::*;

impl Checker<'_> {
    pub(super) fn station_stmt(&mut self, id: &Ident, fields: &[BlockField], span: Span) {
        let map = self.fields("station", fields, &block_fields("station"));
        let mass = self.required_positive(&map, "mass", "a station", id.span, "1000 kg", Dim::MASS);
        let Some(elements) = self.elements_of(&map, id.span, span, "a station") else {
            return;
        };
        let Some(mass) = mass else {
            return;
        };
        let thruster = match map.get("thruster") {
            Some(f) => match self.thruster(&f.value) {
                Some(t) => Some(t),
                None => return,
            },
            None => None,
        };
        let tether = match map.get("tether") {
            Some(f) => match self.tether_block(&f.value, map.get("catch").copied()) {
                Some(t) => Some(t),
                None => return,
            },
            None => None,
        };
        self.station_dispersion(id, &map);
        self.own_navigation(id, &map, false);
        let ballistic = self.ballistic_field(&map);
        if map.contains_key("ballistic") && ballistic.is_none() {
            return;
        }
        let n = self.program.scenario.stations.len();
        self.add_station(id, mass, elements, thruster, ballistic);
        if let (Some(t), Some(s)) = (tether, self.program.scenario.stations.get_mut(n)) {
            s.tether = Some(t);
        }
    }

    /// The orbit a station's (or a free payload's) block gives: `a`, `e`, `i`, `raan`,
    /// `argp` and `nu`, or `u` for a circular orbit; checked above the Earth.
    pub(super) fn elements_of(
        &mut self,
        map: &HashMap<&str, &BlockField>,
        name_span: Span,
        span: Span,
        what: &str,
    ) -> Option<Elements> {
        let src = &self.src.clone();
        let a = self
            .required(map, "a", what, name_span, "8946.5 km")
            .and_then(|f| {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|e| self.quantity(e, Dim::LENGTH, "a"));
                self.push(r).map(|v| (v, f.value.span()))
            });
        let e = match map.get("e") {
            Some(f) => {
                let r = self
                    .expr_of(&f.value)
                    .and_then(|x| self.quantity(x, Dim::NONE, "e"));
                match self.push(r) {
                    Some(e) if (0.0..1.0).contains(&e) => Some(e),
                    Some(_) => {
                        self.problems.push(
                            err(
                                src,
                                Code::Range,
                                f.value.span(),
                                format!("{what}'s eccentricity must be in [0, 1)"),
                                "not a closed orbit",
                            )
                            .with_help(
                                "relay's orbits at t = 0 are elliptic or circular: 0 <= e < 1",
                            ),
                        );
                        None
                    }
                    None => None,
                }
            }
            None => Some(0.0),
        };
        let i = self.angle(map, "i").unwrap_or(0.0);
        let raan = self.angle(map, "raan").unwrap_or(0.0);
        let argp = self.angle(map, "argp");
        let nu = self.angle(map, "nu");
        let u = self.angle(map, "u");
        if let (Some(uf), Some(e)) = (map.get("u"), e)
            && e > 0.0
        {
            self.problems.push(
                err(
                    src,
                    Code::Field,
                    uf.name.span,
                    "`u` is for circular orbits",
                    "argument of latitude",
                )
                .with_help("for e > 0 give `argp` and `nu`"),
            );
        }
        if let (Some(uf), true) = (map.get("u"), argp.is_some() || nu.is_some()) {
            self.problems.push(
                err(
                    src,
                    Code::Field,
                    uf.name.span,
                    "give either `u` or `argp` and `nu`, not both",
                    "u with argp/nu",
                )
                .with_help("u = argp + nu: keep one form"),
            );
        }
        let (a, a_span) = a?;
        if a < EARTH_RADIUS_KM {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    a_span,
                    format!("a = {a} km is below the Earth's radius ({EARTH_RADIUS_KM} km)"),
                    "inside the Earth",
                )
                .with_help("an orbit is above 6378.137 km"),
            );
            return None;
        }
        let e = e?;
        if e > 0.0 && a * (1.0 - e) < EARTH_RADIUS_KM {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    span,
                    "this orbit's periapsis is inside the Earth",
                    "periapsis too low",
                )
                .with_help("raise a or lower e so that a (1 - e) > 6378.137 km"),
            );
            return None;
        }
        Some(Elements {
            a_km: a,
            e,
            i_rad: i,
            raan_rad: raan,
            argp_rad: argp.unwrap_or(0.0),
            nu_rad: u.or(nu).unwrap_or(0.0),
        })
    }

    pub(super) fn add_station(
        &mut self,
        id: &Ident,
        mass_kg: f64,
        elements: Elements,
        thruster: Option<crate::engine::scenario::Thruster>,
        ballistic_m2_kg: Option<f64>,
    ) {
        let src = &self.src.clone();
        if !(elements.a_km <= MAX_A_KM) {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    id.span,
                    format!(
                        "station {} would have a = {:e} km, beyond relay's limit of {MAX_A_KM:e} km",
                        id.name, elements.a_km
                    ),
                    "orbit too large",
                )
                .with_help("the Earth's sphere of influence ends near 0.93 million km: give a smaller a"),
            );
            return;
        }
        if !self.register_name(id, true) {
            return;
        }
        self.station_ids
            .insert(id.name.clone(), self.program.scenario.stations.len());
        self.program.scenario.stations.push(StationSpec {
            name: id.name.clone(),
            mass_kg,
            elements,
            thruster,
            ballistic_m2_kg,
            tether: None,
        });
    }

    /// A per-station field of `network`: one value for all, or a list of `count`.
    pub(super) fn per_station(
        &mut self,
        f: &BlockField,
        count: usize,
        dim: Dim,
    ) -> Option<Vec<f64>> {
        let src = &self.src.clone();
        match &f.value {
            Value::Expr(e) => self
                .push(self.quantity(e, dim, &f.name.name))
                .map(|v| vec![v; count]),
            Value::List(items, span) => {
                if items.len() != count {
                    self.problems.push(
                        err(
                            src,
                            Code::Value,
                            *span,
                            format!("{} values for {count} stations", items.len()),
                            "wrong length",
                        )
                        .with_help(format!("give one value, or a list of {count}")),
                    );
                    return None;
                }
                let vals: Vec<Option<f64>> = items
                    .iter()
                    .map(|e| self.push(self.quantity(e, dim, &f.name.name)))
                    .collect();
                vals.into_iter().collect()
            }
            Value::Block(..) | Value::Epoch(_) => {
                let r = self.expr_of(&f.value).map(|_| Vec::new());
                self.push(r)
            }
        }
    }

    pub(super) fn network_stmt(&mut self, id: &Ident, fields: &[BlockField], span: Span) {
        let src = &self.src.clone();
        let map = self.fields("network", fields, &block_fields("network"));
        let Some(sf) = self.required(&map, "spacing", "a network", id.span, "dv") else {
            return;
        };
        let Some(kind) = self.push(self.keyword::<Spacing>(&sf.value)) else {
            return;
        };
        let count = self
            .required(&map, "count", "a network", id.span, "5")
            .and_then(|f| {
                let r = self.expr_of(&f.value).and_then(|e| self.count(e, "count"));
                self.push(r)
            });
        let length = |this: &mut Self, name: &str, example: &str| {
            this.required_positive(&map, name, "this network", id.span, example, Dim::LENGTH)
        };
        let first = length(self, "first", "8946.5 km");
        let strategy = match kind {
            Spacing::Dv => {
                let dv = self.required_positive(
                    &map,
                    "dv",
                    "a dv network",
                    id.span,
                    "0.5 km/s",
                    Dim::SPEED,
                );
                match (first, dv) {
                    (Some(first_km), Some(dv_km_s)) => {
                        Some(SpacingStrategy::EqualDepartureDv { first_km, dv_km_s })
                    }
                    _ => None,
                }
            }
            _ => {
                let last = length(self, "last", "44782.5 km");
                match (first, last) {
                    (Some(first_km), Some(last_km)) if kind == Spacing::Radius => {
                        Some(SpacingStrategy::EqualRadius { first_km, last_km })
                    }
                    (Some(first_km), Some(last_km)) => {
                        Some(SpacingStrategy::EqualEnergy { first_km, last_km })
                    }
                    _ => None,
                }
            }
        };
        let Some(count) = count else { return };
        let mass_f = self.required(&map, "mass", "a network", id.span, "1000 kg");
        let masses = mass_f.and_then(|f| self.per_station(f, count, Dim::MASS));
        let us = match map.get("u") {
            Some(f) => self.per_station(f, count, Dim::ANGLE),
            None => Some(vec![0.0; count]),
        };
        let i = self.angle(&map, "i").unwrap_or(0.0);
        let raan = self.angle(&map, "raan").unwrap_or(0.0);
        let thruster = match map.get("thruster") {
            Some(f) => match self.thruster(&f.value) {
                Some(t) => Some(t),
                None => return,
            },
            None => None,
        };
        let ballistic = self.network_ballistic(&map, count);
        let (Some(strategy), Some(masses), Some(us), Some(ballistic)) =
            (strategy, masses, us, ballistic)
        else {
            return;
        };
        if let Some(m) = masses.iter().find(|m| **m <= 0.0) {
            self.problems.push(
                err(
                    src,
                    Code::Range,
                    mass_f.map_or(span, |f| f.value.span()),
                    format!("station mass must be positive, got {m} kg"),
                    "not positive",
                )
                .with_help("use masses above zero"),
            );
            return;
        }
        match astro::space_stations(strategy, count, self.program.scenario.settings.mu_km3_s2) {
            Ok(radii) => {
                if radii[0] < EARTH_RADIUS_KM {
                    self.problems.push(
                        err(
                            src,
                            Code::Range,
                            span,
                            "the first station is inside the Earth",
                            "too low",
                        )
                        .with_help("start above 6378.137 km"),
                    );
                    return;
                }
                for (k, a) in radii.iter().enumerate() {
                    let name = Ident {
                        name: format!("{}{}", id.name, k + 1),
                        span: id.span,
                    };
                    let el = Elements::circular(*a, us[k], i, raan);
                    self.add_station(&name, masses[k], el, thruster, ballistic[k]);
                }
            }
            Err(e) => self.problems.push(
                err(
                    src,
                    Code::Range,
                    span,
                    format!("cannot space this network: {e}"),
                    "this network",
                )
                .with_help("check the radii (increasing) and the design delta-v"),
            ),
        }
    }
}
