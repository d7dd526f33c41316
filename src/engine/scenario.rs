//! The plain-data description of a mission: network, payloads, operations, settings.

use crate::astro::force::ForceModel;
use crate::astro::force::atmosphere::Atmosphere;
use crate::astro::force::zonal::{EARTH_ZONALS, MAX_DEGREE};
use crate::astro::gravity::Gravity;
use crate::astro::j2::{DEFAULT_RTOL, J2Field};
use crate::astro::{Branch, EARTH_RADIUS_KM, Elements, MU_EARTH_THESIS_KM3_S2};
use serde::{Deserialize, Serialize};

/// How the Lambert arc of each ejection is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ArcRule {
    /// Same sense of motion as the payload (the station it leaves).
    #[default]
    Prograde,
    /// Transfer angle <= 180 deg, retrograde if need be.
    Short,
}

/// Which gravity the mission is solved under.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GravityModel {
    /// A point mass: exact Kepler motion (the default).
    #[default]
    TwoBody,
    /// A point mass plus the J2 zonal term, integrated numerically.
    J2,
    /// The zonal terms J2 to J_N (N = 3 ..= 8), integrated numerically.
    Zonal(u8),
}

impl GravityModel {
    /// The highest zonal degree: 0 for a point mass.
    pub fn degree(self) -> usize {
        match self {
            GravityModel::TwoBody => 0,
            GravityModel::J2 => 2,
            GravityModel::Zonal(n) => n as usize,
        }
    }
}

/// The Moon and Sun, where they pull (`set third_body`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub struct ThirdBodies {
    /// The Moon pulls.
    pub moon: bool,
    /// The Sun pulls.
    pub sun: bool,
}

impl ThirdBodies {
    /// Whether either pulls.
    pub fn any(self) -> bool {
        self.moon || self.sun
    }
}

/// The Earth's J2 (EGM-96/WGS-84 value).
pub const J2_EARTH: f64 = 1.082_626_68e-3;

/// Solver settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Gravitational parameter, km^3/s^2.
    pub mu_km3_s2: f64,
    /// Gravity model.
    #[serde(default)]
    pub gravity: GravityModel,
    /// The J2 coefficient used under J2 gravity.
    #[serde(default = "default_j2")]
    pub j2: f64,
    /// The body's equatorial radius used under J2 gravity, km.
    #[serde(default = "default_body_radius")]
    pub body_radius_km: f64,
    /// Default Lambert arc rule.
    pub arc: ArcRule,
    /// Coupling tolerance on target positions, km.
    pub tolerance_km: f64,
    /// Largest number of passes over a cyclic component.
    pub max_iterations: u32,
    /// Largest acceptable relative speed of a throw or catch, km/s.
    pub vrel_limit_km_s: Option<f64>,
    /// The thruster of every station that does not declare its own.
    #[serde(default)]
    pub thruster: Thruster,
    /// Specific impulse of the payloads' own engines, for the propellant ledger, s.
    #[serde(default = "default_payload_isp")]
    pub payload_isp_s: f64,
    /// The calendar epoch of t = 0 (None: none set; outputs that need one take J2000).
    #[serde(default)]
    pub epoch: Option<super::epoch::MissionEpoch>,
    /// The zonal coefficients J_n at index n (J2 is `j2`; J3 ..= J8 EGM2008's unless set).
    #[serde(default = "default_zonals")]
    pub zonals: [f64; MAX_DEGREE + 1],
    /// The atmosphere drag acts in, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag: Option<Atmosphere>,
    /// The ballistic coefficient (Cd A / m, m^2/kg) of every body that gives none.
    #[serde(default)]
    pub ballistic_m2_kg: f64,
    /// The Moon and Sun.
    #[serde(default)]
    pub third_body: ThirdBodies,
    /// A tether's material, for `report sizing` (None: no tether mass or section).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<crate::astro::tether::Material>,
}

fn default_zonals() -> [f64; MAX_DEGREE + 1] {
    EARTH_ZONALS
}

/// A station's thruster for restoring its orbit: electric propulsion, efficient and slow.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Thruster {
    /// Specific impulse, s.
    pub isp_s: f64,
    /// Thrust, N.
    pub thrust_n: f64,
    /// The propellant the station carries for its restores, kg (None: no tank is given,
    /// and only the rocket equation bounds what it can burn).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propellant_kg: Option<f64>,
    /// An electrodynamic tether: the electric power it draws, W (its thrust is its
    /// efficiency times this, with no propellant; `isp_s` is then unused).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub electrodynamic_power_w: Option<f64>,
    /// The share of each orbit it may thrust, centred on the apse (None: a third).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duty: Option<f64>,
}

impl Thruster {
    /// Whether this is an electrodynamic tether (no propellant).
    pub fn is_electrodynamic(&self) -> bool {
        self.electrodynamic_power_w.is_some()
    }

    /// The mass flow at full thrust, kg/s: F / (g0 Isp), none for an electrodynamic tether.
    pub fn mdot_kg_s(&self) -> f64 {
        if self.is_electrodynamic() {
            0.0
        } else {
            self.thrust_n / (crate::astro::manoeuvre::G0_M_S2 * self.isp_s)
        }
    }

    /// The share of an orbit one thrust arc may take.
    pub fn arc_share(&self) -> f64 {
        self.duty.unwrap_or(1.0 / 3.0)
    }
}

impl Default for Thruster {
    /// A gridded-ion cluster: 3000 s and 0.5 N.
    fn default() -> Self {
        Self {
            isp_s: 3000.0,
            thrust_n: 0.5,
            propellant_kg: None,
            electrodynamic_power_w: None,
            duty: None,
        }
    }
}

/// The payloads' engine in the ledger: a storable bipropellant, 300 s.
pub const DEFAULT_PAYLOAD_ISP_S: f64 = 300.0;

fn default_payload_isp() -> f64 {
    DEFAULT_PAYLOAD_ISP_S
}

fn default_j2() -> f64 {
    J2_EARTH
}

fn default_body_radius() -> f64 {
    EARTH_RADIUS_KM
}

impl Settings {
    /// The dynamics these settings describe (for a body of the default ballistic
    /// coefficient; `Gravity::with_ballistic` gives another body's).
    pub fn dynamics(&self) -> Gravity {
        let beyond_j2 = matches!(self.gravity, GravityModel::Zonal(_))
            || self.drag.is_some()
            || self.third_body.any();
        if beyond_j2 {
            let mut zonal = self.zonals;
            zonal[2] = self.j2;
            return Gravity::Model(ForceModel {
                mu_km3_s2: self.mu_km3_s2,
                radius_km: self.body_radius_km,
                zonal,
                degree: self.gravity.degree(),
                drag: self.drag,
                ballistic_m2_kg: self.ballistic_m2_kg,
                moon: self.third_body.moon,
                sun: self.third_body.sun,
                epoch_tt_s: self.epoch_tt_s(),
                rtol: DEFAULT_RTOL,
            });
        }
        match self.gravity {
            GravityModel::TwoBody => Gravity::TwoBody {
                mu_km3_s2: self.mu_km3_s2,
            },
            _ => Gravity::J2(J2Field {
                mu_km3_s2: self.mu_km3_s2,
                j2: self.j2,
                radius_km: self.body_radius_km,
                rtol: DEFAULT_RTOL,
            }),
        }
    }

    /// The model in words: `two-body`, `J2`, `zonal 6 + drag + Moon + Sun`.
    pub fn model_name(&self) -> String {
        let mut parts = vec![match self.gravity {
            GravityModel::TwoBody => "two-body".to_string(),
            GravityModel::J2 => "J2".to_string(),
            GravityModel::Zonal(n) => format!("zonal {n}"),
        }];
        if self.drag.is_some() {
            parts.push("drag".into());
        }
        if self.third_body.moon {
            parts.push("Moon".into());
        }
        if self.third_body.sun {
            parts.push("Sun".into());
        }
        parts.join(" + ")
    }

    /// The mission's t = 0 in TT seconds after J2000 (J2000 itself when no epoch is set).
    pub fn epoch_tt_s(&self) -> f64 {
        self.epoch.map_or(0.0, super::epoch::tt_seconds_after_j2000)
    }

    /// The same settings with another gravity model and none of the forces beyond it
    /// (drag, the Moon and Sun): a lower-fidelity model, such as the plan `report drift`
    /// measures.
    pub fn with_only_gravity(&self, gravity: GravityModel) -> Settings {
        Settings {
            gravity,
            drag: None,
            third_body: ThirdBodies::default(),
            material: None,
            ..self.clone()
        }
    }
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            mu_km3_s2: MU_EARTH_THESIS_KM3_S2,
            gravity: GravityModel::TwoBody,
            j2: J2_EARTH,
            body_radius_km: EARTH_RADIUS_KM,
            arc: ArcRule::Prograde,
            tolerance_km: 1e-6,
            max_iterations: 50,
            vrel_limit_km_s: None,
            thruster: Thruster::default(),
            payload_isp_s: DEFAULT_PAYLOAD_ISP_S,
            epoch: None,
            zonals: EARTH_ZONALS,
            drag: None,
            ballistic_m2_kg: 0.0,
            third_body: ThirdBodies::default(),
            material: None,
        }
    }
}

/// A relay station: its own mass (without payloads) and its initial orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StationSpec {
    /// Name used in reports.
    pub name: String,
    /// Mass without any payload, kg.
    pub mass_kg: f64,
    /// Orbit at t = 0.
    pub elements: Elements,
    /// Its own thruster (None: the network's, `Settings::thruster`).
    #[serde(default)]
    pub thruster: Option<Thruster>,
    /// Its ballistic coefficient Cd A / m, m^2/kg (None: `Settings::ballistic_m2_kg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballistic_m2_kg: Option<f64>,
    /// Its rotating tether (None: the thesis's ideal station, which throws and catches at
    /// its centre with any velocity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tether: Option<super::tether::TetherSpec>,
}

impl StationSpec {
    /// The whole mass before any payload, kg: the station's own and, with a tether, the
    /// tether's and its grapple's.
    pub fn total_mass_kg(&self) -> f64 {
        self.mass_kg
            + self
                .tether
                .as_ref()
                .map_or(0.0, |t| t.make.tether_kg + t.make.grapple_kg)
    }
}

/// A wait or a time of flight: given, or left to the Hohmann estimator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Timing {
    /// A given duration, s.
    Seconds(f64),
    /// Estimated (thesis 4.2).
    Hohmann,
    /// A wait that ends at this time, s after the mission epoch (`at EPOCH`).
    At(f64),
}

impl Timing {
    /// The duration if given.
    pub fn seconds(self) -> Option<f64> {
        match self {
            Timing::Seconds(s) => Some(s),
            Timing::Hohmann | Timing::At(_) => None,
        }
    }
}

/// One operation of a payload: wait, be ejected toward `target`, arrive `tof` later.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Operation {
    /// Station the plan says the payload leaves from (checked), if stated.
    pub from: Option<usize>,
    /// Index of the target station.
    pub target: usize,
    /// Wait counted from the previous attachment (or t = 0).
    pub wait: Timing,
    /// Time of flight.
    pub tof: Timing,
    /// Arc rule for this operation, overriding the settings.
    pub arc: Option<ArcRule>,
    /// Full revolutions of the transfer arc.
    pub revs: u32,
    /// Branch of a multi-revolution arc.
    pub branch: Branch,
    /// A prescribed v_rel at ejection, km/s: the tof is solved for it (`tof` is then the
    /// first guess), the shortest such tof unless `vrel_longest`.
    #[serde(default)]
    pub vrel_km_s: Option<f64>,
    /// Take the longest tof that gives `vrel_km_s` (within three Hohmann times).
    #[serde(default)]
    pub vrel_longest: bool,
    /// The absolute ejection time this operation was planned at (`at EPOCH`), s after the
    /// epoch; kept by the estimator, so that tofs solved later before it do not move it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_s: Option<f64>,
    /// A catch or toss at a tether's tip (None: a throw aimed at `target`). `target` is
    /// then the tether station.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<super::tether::TipOp>,
    /// A throw from or to a tether's tip: its phases and free times (set by the
    /// estimator, solved by `hop::resolve_hops`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hop: Option<super::tether::Hop>,
    /// This flight's own correction burns, as shares of it (`correct_at`), in place of the
    /// `correct` block's `at` and `before` (None: the block's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correct_at: Option<Vec<f64>>,
}

impl Operation {
    /// A zero-revolution operation with the default arc rule.
    pub fn new(target: usize, wait: Timing, tof: Timing) -> Self {
        Self {
            from: None,
            target,
            wait,
            tof,
            arc: None,
            revs: 0,
            branch: Branch::Left,
            vrel_km_s: None,
            vrel_longest: false,
            at_s: None,
            tip: None,
            hop: None,
            correct_at: None,
        }
    }

    /// A catch or toss at tether station `station`'s tip.
    pub fn at_tip(station: usize, tip: super::tether::TipOp) -> Self {
        Self {
            tip: Some(tip),
            ..Self::new(station, Timing::Seconds(0.0), Timing::Seconds(0.0))
        }
    }
}

/// A payload: mass, the station it starts on, and its operations in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PayloadSpec {
    /// Name used in reports.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Index of the station it is attached to at t = 0.
    pub at: usize,
    /// Operations in order.
    pub ops: Vec<Operation>,
    /// When it boards its first station, s (0: there from the start). Its mass joins the
    /// station then, at the station's velocity (no momentum is exchanged).
    #[serde(default)]
    pub board_s: f64,
    /// When it leaves its last station, s (None: it stays), again at the station's velocity.
    #[serde(default)]
    pub leave_s: Option<f64>,
    /// Its ballistic coefficient Cd A / m, m^2/kg (None: `Settings::ballistic_m2_kg`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ballistic_m2_kg: Option<f64>,
    /// Its own orbit at `board_s` (t = 0 but in a campaign's later cycles) when it starts
    /// free (`at` is then the station of its first catch, and it is not on any station
    /// until then).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Elements>,
}

impl PayloadSpec {
    /// Whether its operations are catches and tosses at tethers' tips.
    pub fn at_tips(&self) -> bool {
        self.orbit.is_some() || self.ops.iter().any(|o| o.tip.is_some())
    }
}

/// A whole mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Scenario {
    /// Solver settings.
    pub settings: Settings,
    /// Stations; payloads and operations refer to them by index.
    pub stations: Vec<StationSpec>,
    /// Payloads, in declaration order (which breaks ties between simultaneous events).
    pub payloads: Vec<PayloadSpec>,
    /// The throws' errors, catch envelopes and corrections (`dispersion`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersion: Option<super::uncertainty::DispersionSpec>,
}

impl Scenario {
    /// How many operations its payloads have together.
    pub fn operations(&self) -> usize {
        self.payloads.iter().map(|p| p.ops.len()).sum()
    }

    /// The ballistic coefficient of station `s` alone (without payloads), m^2/kg.
    pub fn station_ballistic_m2_kg(&self, s: usize) -> f64 {
        self.stations[s]
            .ballistic_m2_kg
            .unwrap_or(self.settings.ballistic_m2_kg)
    }

    /// The ballistic coefficient of payload `p`, m^2/kg.
    pub fn payload_ballistic_m2_kg(&self, p: usize) -> f64 {
        self.payloads[p]
            .ballistic_m2_kg
            .unwrap_or(self.settings.ballistic_m2_kg)
    }

    /// Index of the station named `name`.
    pub fn station_index(&self, name: &str) -> Option<usize> {
        self.stations.iter().position(|s| s.name == name)
    }
}
