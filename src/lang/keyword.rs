//! Keyword sets: each one enum, with its spelling, the list of all its values and the
//! help of each. The checker's choices, the diagnostics' help, the writer and the
//! completion lists all come from here.

use crate::astro::Branch;
use crate::engine::{ArcRule, TrafficMode};
use crate::optimize::{Method, Objective};

mod dispersion;
mod expect;
/// The language reference of the user's book, written from these sets.
pub mod reference;
mod tether;
pub use expect::{CostKind, EventValue, Measure, OrbitValue};
pub use tether::{Sense, SwingPhase};

/// A set of words a script chooses one of.
pub trait Keyword: Copy + PartialEq + 'static {
    /// What the words are, for messages (`arc rule`).
    const WHAT: &'static str;
    /// Every value.
    const ALL: &'static [Self];
    /// The word as written.
    fn word(self) -> &'static str;
    /// What the value means.
    fn help(self) -> &'static str;

    /// Old spellings still read, each with the value it now is (a script that writes
    /// one is warned of the new word).
    const RENAMED: &'static [(&'static str, Self)] = &[];

    /// The value spelled `w` (an old spelling too).
    fn parse(w: &str) -> Option<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.word() == w)
            .or_else(|| Self::renamed(w))
    }

    /// The value an old spelling `w` now is.
    fn renamed(w: &str) -> Option<Self> {
        Self::RENAMED.iter().find(|(old, _)| *old == w).map(|r| r.1)
    }

    /// Every word, in order.
    fn words() -> Vec<&'static str> {
        Self::ALL.iter().map(|k| k.word()).collect()
    }
}

/// The closest of `candidates` to `name`, if it is close enough to suggest.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::jaro_winkler(name, c), c))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

macro_rules! keyword {
    ($ty:ty, $what:literal, renamed [$($old:literal => $new:expr),*], $($v:expr => $w:literal, $h:literal;)*) => {
        $crate::lang::keyword::keyword!(@impl $ty, $what, [$(($old, $new)),*], $($v => $w, $h;)*);
    };
    ($ty:ty, $what:literal, $($v:expr => $w:literal, $h:literal;)*) => {
        $crate::lang::keyword::keyword!(@impl $ty, $what, [], $($v => $w, $h;)*);
    };
    (@impl $ty:ty, $what:literal, [$($r:expr),*], $($v:expr => $w:literal, $h:literal;)*) => {
        impl Keyword for $ty {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$($v),*];
            const RENAMED: &'static [(&'static str, Self)] = &[$($r),*];
            fn word(self) -> &'static str {
                $(if self == $v { return $w; })*
                unreachable!("every value is listed")
            }
            fn help(self) -> &'static str {
                $(if self == $v { return $h; })*
                unreachable!("every value is listed")
            }
        }
    };
}
pub(crate) use keyword;

/// The words that start a statement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statement {
    /// `use`
    Use,
    /// `let`
    Let,
    /// `set`
    Set,
    /// `station`
    Station,
    /// `network`
    Network,
    /// `payload`
    Payload,
    /// `eject`
    Eject,
    /// `catch`
    Catch,
    /// `traffic`
    Traffic,
    /// `maintain`
    Maintain,
    /// `limit`
    Limit,
    /// `simulate`
    Simulate,
    /// `report`
    Report,
    /// `optimize`
    Optimize,
    /// `expect`
    Expect,
    /// `dispersion`
    Dispersion,
    /// `correct`
    Correct,
    /// `navigation`
    Navigation,
}

keyword!(Statement, "statement",
    Statement::Use => "use", "use std/NAME or use \"file.relay\": import a module";
    Statement::Let => "let", "let NAME = VALUE: a named quantity";
    Statement::Set => "set", "set arc | tolerance | mu | max_iterations | gravity | j2 | zonal | body_radius | drag | ballistic | third_body | drift_plan | thruster | payload_isp | epoch | snapshot | catch | material VALUE";
    Statement::Station => "station", "station NAME { a: 8946.5 km, u: 45 deg, mass: 990 kg }: a relay station";
    Statement::Network => "network", "network NAME { spacing: dv | energy | radius, ... }: declares NAME1 .. NAMEn";
    Statement::Payload => "payload", "payload NAME { mass: 10 kg, at: S1 }: a payload, on a station at t = 0";
    Statement::Eject => "eject", "eject P to S2 after WAIT | at EPOCH tof TOF [revs N] [branch left|right] [arc prograde|short]; `hohmann` estimates wait and tof; eject P from T at perigee [N] | at TIME [top | bottom | phase ANGLE] tosses it from tether T's tip";
    Statement::Catch => "catch", "catch P with T at perigee [N] | at TIME [top | bottom | phase ANGLE]: a free payload caught at tether T's tip (at the bottom of its swing by default)";
    Statement::Traffic => "traffic", "traffic staggered | simultaneous { raise: N, descend: N, mass: M, from: S1, to: S5 [, vrel: 0.6 km/s] [, every: 4 day, cycles: 50] }; traffic repeat { every: 30 day, cycles: 12 } flies the mission's own payloads every cycle";
    Statement::Maintain => "maintain", "maintain { when: never | every_cycle | deviation, threshold: 5 km, stations: [S1, S2], burns: impulsive | finite }: restore a campaign's stations";
    Statement::Limit => "limit", "limit vrel 0.7 km/s | limit pickup 99 %: warn about faster throws and catches, or a mission less likely to be caught";
    Statement::Simulate => "simulate", "solve the mission";
    Statement::Report => "report", "report impact | stations | costs | convergence | events | drift | restore | ledger | campaign | pareto";
    Statement::Optimize => "optimize", "optimize energy | eccentricity | apsis | propellant [, time] { method: de | ga | cmaes, max_time: 80 h, ... }; optimize network { vary: [S2, S3], masses: [S2], ... } designs the stations";
    Statement::Expect => "expect", "expect cost energy < 1e-3 km^2/s^2 | expect station S1 a = 8946.37 km within 0.01 km | expect vrel <= 0.7 km/s | expect event P 2 time = 5000 s within 1 s: what the solved mission must show (`relay test`)";
    Statement::Dispersion => "dispersion", "dispersion { throw: 1 mm/s, release: 1 ms }: the 1-sigma errors of every throw; each catch's miss and pickup probability (`report dispersion`)";
    Statement::Correct => "correct", "correct { at: [50 %, 95 %], before: 300 s, aim: plan | station, error: 0.1 mm/s | { magnitude, fixed, pointing } }: correction burns by each payload in each flight, re-aimed from its estimated state at its catch (the planned point, or the tracked catcher)";
    Statement::Navigation => "navigation", "navigation { position: 0.5 m, velocity: 0.5 mm/s }: what every body knows of its state (1-sigma per R, S, W axis), drawn afresh at each correction";
);

keyword!(ArcRule, "arc rule",
    ArcRule::Prograde => "prograde", "the same sense of motion as the station the payload leaves";
    ArcRule::Short => "short", "the transfer angle at most 180 deg, retrograde if need be";
);

keyword!(Branch, "branch",
    Branch::Left => "left", "of a multi-revolution transfer: the longer-period solution";
    Branch::Right => "right", "of a multi-revolution transfer: the shorter-period solution";
);

keyword!(Method, "method",
    Method::Ga => "ga", "the thesis's genetic algorithm (625 evaluations at most)";
    Method::Cmaes => "cmaes", "CMA-ES with restarts of doubling population";
    Method::De => "de", "differential evolution, JADE (the default, 3000 evaluations)";
);

keyword!(Objective, "objective",
    Objective::Energy => "energy", "sqrt(sum dxi^2), the network's energy change";
    Objective::Eccentricity => "eccentricity", "sqrt(sum de^2)";
    Objective::Apsis => "apsis", "sqrt(sum drp^2 + dra^2)";
    Objective::Propellant => "propellant", "the stations' restore propellant after the mission, kg (report restore)";
);

keyword!(TrafficMode, "traffic mode",
    TrafficMode::Staggered => "staggered", "the next payload leaves once the previous one reached the far end";
    TrafficMode::Simultaneous => "simultaneous", "the next payload leaves once the previous one reached the second station";
    TrafficMode::Repeat => "repeat", "the mission's own payloads and plan, flown again every cycle (`every`, `cycles`)";
);

/// When `maintain` restores a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MaintainWhen {
    /// Never.
    Never,
    /// Every cycle.
    EveryCycle,
    /// When its deviation exceeds `threshold`.
    Deviation,
}

keyword!(MaintainWhen, "maintenance trigger",
    MaintainWhen::Never => "never", "no restores: the campaign shows the drift";
    MaintainWhen::EveryCycle => "every_cycle", "restore in every cycle's quiet window";
    MaintainWhen::Deviation => "deviation", "restore when a, rp or ra is off by more than `threshold`";
);

/// How `maintain` flies a restore's burns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BurnsWord {
    /// Two impulses.
    Impulsive,
    /// Thrust arcs.
    Finite,
}

keyword!(BurnsWord, "burn model",
    BurnsWord::Impulsive => "impulsive", "two impulses at the apses (the default)";
    BurnsWord::Finite => "finite", "thrust arcs at the thruster's thrust, centred on the apses and shot onto the design orbit";
);

/// What kind of thruster restores a station.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThrusterKind {
    /// Electric propulsion: thrust and specific impulse.
    Electric,
    /// An electrodynamic tether: power and efficiency, no propellant.
    Electrodynamic,
}

keyword!(ThrusterKind, "thruster kind", renamed ["tether" => ThrusterKind::Electrodynamic],
    ThrusterKind::Electric => "electric", "an electric thruster { isp, thrust }: propellant at F / (g0 isp)";
    ThrusterKind::Electrodynamic => "electrodynamic", "an electrodynamic tether { power, efficiency }: thrust = efficiency x power, no propellant";
);

/// The words of `set gravity` (and `set drift_plan`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GravityWord {
    /// `two_body`
    TwoBody,
    /// `j2`
    J2,
    /// `zonal N`
    Zonal,
}

keyword!(GravityWord, "gravity model",
    GravityWord::TwoBody => "two_body", "a point mass: exact Kepler motion";
    GravityWord::J2 => "j2", "a point mass plus J2, integrated";
    GravityWord::Zonal => "zonal", "zonal N: the zonal harmonics J2 to J_N (N from 2 to 8, EGM2008's J3 .. J8), integrated";
);

/// The words of `set drag`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragWord {
    /// `none`
    None,
    /// `exponential`
    Exponential,
}

keyword!(DragWord, "atmosphere",
    DragWord::None => "none", "no drag (the default)";
    DragWord::Exponential => "exponential", "Vallado's 28 exponential bands (0 to 1000 km), or one layer: exponential { rho0: 3.725e-12 kg/m^3, h0: 400 km, scale: 58.515 km }";
);

/// The words of `set third_body`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThirdBodyWord {
    /// `moon`
    Moon,
    /// `sun`
    Sun,
    /// `none`
    None,
}

keyword!(ThirdBodyWord, "third body",
    ThirdBodyWord::Moon => "moon", "the Moon's pull (ELP/MPP02), with `set epoch`";
    ThirdBodyWord::Sun => "sun", "the Sun's pull (VSOP2000, SOFA's epv00), with `set epoch`";
    ThirdBodyWord::None => "none", "neither (the default)";
);

keyword!(crate::optimize::sweep::Vary, "sweep variable",
    crate::optimize::sweep::Vary::Arc => "arc", "the transfer arc angle, as a fraction of 180 deg, by shifting the departure";
    crate::optimize::sweep::Vary::Tof => "tof", "the time of flight, as a fraction of the planned one";
    crate::optimize::sweep::Vary::Both => "both", "arc and time of flight by the same fraction";
);

/// The words of an `eject` after its keyword.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clause {
    /// `from STATION`
    From,
    /// `to STATION`
    To,
    /// `after WAIT`
    After,
    /// `at EPOCH`
    At,
    /// `tof TOF`
    Tof,
    /// `hohmann`
    Hohmann,
    /// `revs N`
    Revs,
    /// `branch left|right`
    Branch,
    /// `arc prograde|short`
    Arc,
    /// `vrel SPEED`
    Vrel,
    /// `vrel_tof shortest|longest`
    VrelTof,
    /// `with TETHER` (of a catch at a tip)
    With,
    /// `at perigee [N]` (of a catch or toss at a tip)
    Perigee,
    /// `phase ANGLE` (of a catch or toss at a tip)
    Phase,
    /// `release_phase ANGLE` (of a throw from a tether's tip)
    ReleasePhase,
    /// `catch_phase ANGLE` (of a throw to a tether's tip)
    CatchPhase,
    /// `correct_at [SHARES]` (this flight's own correction burns)
    CorrectAt,
}

keyword!(Clause, "eject clause",
    Clause::From => "from", "from STATION: the station the payload leaves (by default, the one it is on)";
    Clause::To => "to", "to STATION: the station that catches the payload";
    Clause::After => "after", "after WAIT: the wait from the payload's attachment (or `hohmann`: the phasing wait)";
    Clause::At => "at", "at EPOCH: an absolute departure time, with `set epoch`; of a catch or toss at a tip, at perigee [N], a time or an epoch";
    Clause::Tof => "tof", "tof TOF: the time of flight (or `hohmann`: the half ellipse)";
    Clause::Hohmann => "hohmann", "the Hohmann estimator: tof of the half ellipse, wait for the phase that meets the target";
    Clause::Revs => "revs", "revs N: whole revolutions of a multi-revolution transfer";
    Clause::Branch => "branch", "branch left | right: which multi-revolution solution";
    Clause::Arc => "arc", "arc prograde | short: the transfer's sense of motion, for this ejection";
    Clause::Vrel => "vrel", "vrel SPEED: solve the tof for this throw speed relative to the station";
    Clause::VrelTof => "vrel_tof", "vrel_tof shortest | longest: which tof hits the `vrel` (default shortest)";
    Clause::With => "with", "catch P with T: the tether station whose tip catches the payload";
    Clause::Perigee => "perigee", "at perigee [N]: the tether's N-th osculating perigee passage (the first when not written) after the payload's previous event";
    Clause::Phase => "phase", "phase ANGLE: where on its swing the tip is, from the top in the spin's sense (`top` is 0 deg, `bottom` 180 deg)";
    Clause::ReleasePhase => "release_phase", "release_phase ANGLE: of a throw from a tether's tip, the thrower's arm at the release (from the top in its spin's sense), where relay's solve of the hop starts (`--out` writes the solved one)";
    Clause::CatchPhase => "catch_phase", "catch_phase ANGLE: of a throw to a tether's tip, the catcher's arm at the catch, where the solve starts";
    Clause::CorrectAt => "correct_at", "correct_at [35 %, 95 %]: this flight's own correction burns, as shares of it, in place of the `correct` block's `at` and `before` (`--out` writes what `optimize corrections` chose)";
);

/// The options an `eject` takes after its timing: each `NAME VALUE`.
pub const EJECT_OPTIONS: &[Clause] = &[
    Clause::Revs,
    Clause::Branch,
    Clause::Arc,
    Clause::Vrel,
    Clause::VrelTof,
    Clause::ReleasePhase,
    Clause::CatchPhase,
    Clause::CorrectAt,
];

/// Which tof hits a prescribed v_rel when two do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrelTof {
    /// The shorter.
    Shortest,
    /// The longer.
    Longest,
}

keyword!(VrelTof, "vrel_tof",
    VrelTof::Shortest => "shortest", "of the tofs that hit the `vrel`, the shorter (the default)";
    VrelTof::Longest => "longest", "of the tofs that hit the `vrel`, the longer";
);

/// What `set` sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    /// `set arc`
    Arc,
    /// `set tolerance`
    Tolerance,
    /// `set mu`
    Mu,
    /// `set max_iterations`
    MaxIterations,
    /// `set gravity`
    Gravity,
    /// `set j2`
    J2,
    /// `set body_radius`
    BodyRadius,
    /// `set thruster`
    Thruster,
    /// `set payload_isp`
    PayloadIsp,
    /// `set epoch`
    Epoch,
    /// `set snapshot`
    Snapshot,
    /// `set catch`
    Catch,
    /// `set material`
    Material,
    /// `set zonal`
    Zonal,
    /// `set drag`
    Drag,
    /// `set ballistic`
    Ballistic,
    /// `set third_body`
    ThirdBody,
    /// `set drift_plan`
    DriftPlan,
}

keyword!(Setting, "setting", renamed ["golden" => Setting::Snapshot],
    Setting::Arc => "arc", "set arc prograde | short: the arc rule of every transfer (default prograde)";
    Setting::Tolerance => "tolerance", "set tolerance LENGTH: how close the event graph's positions must agree (default 1 mm)";
    Setting::Mu => "mu", "set mu 3.986e5 km^3/s^2: the central body's gravitational parameter";
    Setting::MaxIterations => "max_iterations", "set max_iterations N: the event graph's iteration budget (default 50)";
    Setting::Gravity => "gravity", "set gravity two_body | j2 | zonal N: the Earth's gravity (zonal N: J2 to J_N, N <= 8)";
    Setting::J2 => "j2", "set j2 1.08263e-3: the J2 coefficient, with `set gravity j2`";
    Setting::BodyRadius => "body_radius", "set body_radius 6378.137 km: the reference radius of J2";
    Setting::Thruster => "thruster", "set thruster { isp: 3000 s, thrust: 0.5 N, propellant: 200 kg } or { kind: electrodynamic, power: 10 kW, efficiency: 33.5 uN/W }: the stations' restore thruster";
    Setting::PayloadIsp => "payload_isp", "set payload_isp 300 s: what a payload's own engine would need, for the ledger";
    Setting::Epoch => "epoch", "set epoch 2031-03-20T12:00:00 UTC: the calendar time of t = 0";
    Setting::Snapshot => "snapshot", "set snapshot { rtol: 1e-9, atol: 0 }: how closely `relay test` compares this script's numbers with its snapshot";
    Setting::Catch => "catch", "set catch { radius: 10 m, speed: 0.5 m/s }: the stations' catch envelope, for `dispersion`";
    Setting::Material => "material", "set material { strength: 3.0 GPa, density: 970 kg/m^3, safety: 2 }: a tether's material, for `report sizing`";
    Setting::Zonal => "zonal", "set zonal { j3: -2.532e-6, j4: ... }: J3 to J8 in place of EGM2008's (std/earth names them j3_earth .. j8_earth)";
    Setting::Drag => "drag", "set drag none | exponential | exponential { rho0, h0, scale }: the atmosphere's drag on bodies with a `ballistic` coefficient";
    Setting::Ballistic => "ballistic", "set ballistic 0.01 m^2/kg: Cd A / m of every station and payload that gives none (default 0: no drag)";
    Setting::ThirdBody => "third_body", "set third_body moon, sun: the Moon's and Sun's pull (needs `set epoch`)";
    Setting::DriftPlan => "drift_plan", "set drift_plan two_body | j2 | zonal N: the plan `report drift` flies under the mission's model (default two_body)";
);

/// The reports a script asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReportKind {
    /// Per event impact table.
    Impact,
    /// Per station initial and final elements.
    Stations,
    /// The three costs.
    Costs,
    /// Iterations and residuals.
    Convergence,
    /// The timeline.
    Events,
    /// What each throw of the two-body plan would miss under J2.
    Drift,
    /// What it costs to put every station back on its design orbit.
    Restore,
    /// The network's propellant against the payloads' own.
    Ledger,
    /// A campaign, cycle by cycle.
    Campaign,
    /// The Pareto front of an `optimize OBJECTIVE, time`.
    Pareto,
    /// Each throw's miss, pickup probability and correction.
    Dispersion,
    /// The rotation radius each station's fastest exchange needs.
    Sizing,
    /// Each tether station's catches and tosses: its arm, tip, loads and phasing.
    Tether,
}

keyword!(ReportKind, "report",
    ReportKind::Impact => "impact", "each event's change of the station's orbit: a, e, rp, ra, energy";
    ReportKind::Stations => "stations", "each station's elements at t = 0 and after the mission";
    ReportKind::Costs => "costs", "the three costs: energy, eccentricity and apsis";
    ReportKind::Convergence => "convergence", "the event graph's iterations and residuals";
    ReportKind::Events => "events", "the timeline: every throw and catch with its time and v_rel";
    ReportKind::Drift => "drift", "what each throw of the two-body plan (or `set drift_plan`'s) would miss under the mission's model, or under J2 for a two-body mission";
    ReportKind::Restore => "restore", "the delta-v and propellant that put every station back on its design orbit";
    ReportKind::Ledger => "ledger", "the network's restore propellant against the payloads' own";
    ReportKind::Campaign => "campaign", "a campaign, cycle by cycle: deviations, restores, propellant";
    ReportKind::Pareto => "pareto", "the Pareto front of an `optimize OBJECTIVE, time`";
    ReportKind::Dispersion => "dispersion", "each catch's 1-sigma miss, pickup probability and correction cost (with `dispersion`)";
    ReportKind::Tether => "tether", "per tether station and event: the arm before and after, the tip's speed and g, the grapple's tension, the phase and its rephasing, the catch window, and the spin over time";
    ReportKind::Sizing => "sizing", "per station its fastest throw or catch, the rotation radius it needs at 4 g and 5 g (thesis eq. 10), and with `set material` the least tether mass and cross-section";
);

/// The words of a statement after its keyword that are not values: eject clauses,
/// setting names and `optimize`'s `time` and `network`.
pub fn clause_words() -> Vec<&'static str> {
    let mut w = Clause::words();
    w.extend(Setting::words());
    w.extend(["time", "network"]);
    w
}

mod fields;
pub use fields::{BLOCKS, FIELD_HELP, block_fields, field_help};

/// Every word a completion offers besides names and units: statements, clauses and the
/// values of every keyword set.
pub fn completion_words() -> Vec<&'static str> {
    let mut w = Statement::words();
    w.extend(clause_words());
    w.extend(VrelTof::words());
    w.extend(ArcRule::words());
    w.extend(Branch::words());
    w.extend(Method::words());
    w.extend(Objective::words());
    w.extend(TrafficMode::words());
    w.extend(GravityWord::words());
    w.extend(DragWord::words());
    w.extend(ThirdBodyWord::words());
    w.extend(MaintainWhen::words());
    w.extend(BurnsWord::words());
    w.extend(ThrusterKind::words());
    w.extend(Spacing::words());
    w.extend(Sense::words());
    w.extend(SwingPhase::words());
    w.sort_unstable();
    w.dedup();
    w
}

/// How a network's stations are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Equal steps in radius.
    Radius,
    /// Equal steps in energy.
    Energy,
    /// Equal departure delta-v.
    Dv,
}

keyword!(Spacing, "spacing",
    Spacing::Radius => "radius", "equal steps in radius from `first` to `last`";
    Spacing::Energy => "energy", "equal steps in energy from `first` to `last`";
    Spacing::Dv => "dv", "equal departure delta-v `dv` from `first`";
);

#[cfg(test)]
mod tests;

/// The VS Code grammar highlights every word of every keyword set.
#[cfg(test)]
mod editor_grammar;
