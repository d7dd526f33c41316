//! Keyword sets: each one enum, with its spelling, the list of all its values and the
//! help of each. The checker's choices, the diagnostics' help, the writer and the
//! completion lists all come from here.

use crate::astro::Branch;
use crate::engine::scenario::GravityModel;
use crate::engine::{ArcRule, TrafficMode};
use crate::optimize::{Method, Objective};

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

    /// The value spelled `w`.
    fn parse(w: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.word() == w)
    }

    /// Every word, in order.
    fn words() -> Vec<&'static str> {
        Self::ALL.iter().map(|k| k.word()).collect()
    }
}

macro_rules! keyword {
    ($ty:ty, $what:literal, $($v:expr => $w:literal, $h:literal;)*) => {
        impl Keyword for $ty {
            const WHAT: &'static str = $what;
            const ALL: &'static [Self] = &[$($v),*];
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
}

keyword!(Statement, "statement",
    Statement::Use => "use", "use std/NAME or use \"file.relay\": import a module";
    Statement::Let => "let", "let NAME = VALUE: a named quantity";
    Statement::Set => "set", "set arc | tolerance | mu | max_iterations | gravity | j2 | body_radius | thruster | payload_isp | epoch VALUE";
    Statement::Station => "station", "station NAME { a: 8946.5 km, u: 45 deg, mass: 990 kg }: a relay station";
    Statement::Network => "network", "network NAME { spacing: dv | energy | radius, ... }: declares NAME1 .. NAMEn";
    Statement::Payload => "payload", "payload NAME { mass: 10 kg, at: S1 }: a payload, on a station at t = 0";
    Statement::Eject => "eject", "eject P to S2 after WAIT | at EPOCH tof TOF [revs N] [branch left|right] [arc prograde|short]; `hohmann` estimates wait and tof";
    Statement::Traffic => "traffic", "traffic staggered | simultaneous { raise: N, descend: N, mass: M, from: S1, to: S5 [, vrel: 0.6 km/s] [, every: 4 day, cycles: 50] }";
    Statement::Maintain => "maintain", "maintain { when: never | every_cycle | deviation, threshold: 5 km, stations: [S1, S2] }: restore a campaign's stations";
    Statement::Limit => "limit", "limit vrel 0.7 km/s: warn about faster throws and catches";
    Statement::Simulate => "simulate", "solve the mission";
    Statement::Report => "report", "report impact | stations | costs | convergence | events | drift | restore | ledger | campaign | pareto";
    Statement::Optimize => "optimize", "optimize energy | eccentricity | apsis | propellant [, time] { method: de | ga | cmaes, max_time: 80 h, ... }; optimize network { vary: [S2, S3], masses: [S2], ... } designs the stations";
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

keyword!(GravityModel, "gravity model",
    GravityModel::TwoBody => "two_body", "a point mass: exact Kepler motion";
    GravityModel::J2 => "j2", "a point mass plus J2, integrated";
);

/// The words of a statement after its keyword: clauses of `eject`, setting names.
pub const CLAUSE_WORDS: &[&str] = &[
    "to",
    "from",
    "after",
    "at",
    "tof",
    "hohmann",
    "revs",
    "branch",
    "arc",
    "vrel",
    "tolerance",
    "mu",
    "max_iterations",
    "gravity",
    "j2",
    "body_radius",
    "thruster",
    "payload_isp",
    "epoch",
    "time",
];

/// Every word a completion offers besides names and units: statements, clauses and the
/// values of every keyword set.
pub fn completion_words() -> Vec<&'static str> {
    let mut w = Statement::words();
    w.extend_from_slice(CLAUSE_WORDS);
    w.extend(ArcRule::words());
    w.extend(Branch::words());
    w.extend(Method::words());
    w.extend(Objective::words());
    w.extend(TrafficMode::words());
    w.extend(GravityModel::words());
    w.extend(MaintainWhen::words());
    w.extend(Spacing::words());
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
mod tests {
    use super::*;

    fn round_trip<K: Keyword + std::fmt::Debug>() {
        let mut seen = std::collections::HashSet::new();
        for k in K::ALL {
            assert_eq!(K::parse(k.word()), Some(*k));
            assert!(seen.insert(k.word()), "{} twice", k.word());
            assert!(!k.help().is_empty());
        }
    }

    #[test]
    fn regress_every_keyword_set_round_trips() {
        round_trip::<Statement>();
        round_trip::<ArcRule>();
        round_trip::<Branch>();
        round_trip::<Method>();
        round_trip::<Objective>();
        round_trip::<TrafficMode>();
        round_trip::<GravityModel>();
        round_trip::<MaintainWhen>();
        round_trip::<Spacing>();
        // The engine's own names of methods and objectives are these words.
        for m in Method::ALL {
            assert_eq!(m.word(), m.name());
        }
        for o in Objective::ALL {
            assert_eq!(o.word(), o.name());
        }
        assert_eq!(
            Statement::words(),
            crate::lang::syntax::STATEMENT_KEYWORDS,
            "the grammar's statement words"
        );
    }
}
