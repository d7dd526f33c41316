//! What may be typed at a place: the words that fit there first, in the order given.

use super::context::{Place, Token};
use crate::astro::Branch;
use crate::engine::{ArcRule, TrafficMode};
use crate::lang::check::{Checker, ReportKind, block_fields, std_names};
use crate::lang::keyword::{
    self, Clause, EJECT_OPTIONS, Keyword, MaintainWhen, Setting, Spacing, Statement, VrelTof,
};
use crate::lang::keyword::{BurnsWord, DragWord, GravityWord, ThirdBodyWord, ThrusterKind};
use crate::lang::units::unit_names;
use crate::optimize::{Method, Objective};

/// What a completion is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompletionKind {
    /// A statement keyword or a clause word.
    Keyword,
    /// A field of the enclosing block.
    Field,
    /// A word of a keyword set (`short`, `de`, a report name).
    Value,
    /// A unit.
    Unit,
    /// A station, payload or binding of the script.
    Name,
}

/// One word that may be typed, with what it means.
#[derive(Debug, Clone, PartialEq)]
pub struct Completion {
    /// The word.
    pub label: String,
    /// What it is.
    pub kind: CompletionKind,
    /// What it means, where known.
    pub detail: Option<String>,
    /// Its rank: the list is in the order a user wants (the words that fit the place
    /// first); editors sort by this.
    pub rank: usize,
}

/// The completions at byte `at` of `text`, checked by `c` (for its names), best first.
pub fn complete(text: &str, at: usize, c: &Checker<'_>) -> Vec<Completion> {
    let place = Place::at(text, at);
    let mut out = Vec::new();
    let fitting = fitting(&place, c);
    let specific = !fitting.is_empty();
    out.extend(fitting);
    if !specific {
        // Nothing in particular fits. A field's value with no words of its own: a
        // quantity, so the script's names (its `let`s) and the units.
        if place.field().is_some() {
            out.extend(names(c, Names::All));
            out.extend(units());
            return ranked(out, &place);
        }
        // Else the block's fields, then every word.
        if let Some((block, false)) = place.block()
            && let fields = block_fields(block)
            && !fields.is_empty()
        {
            out.extend(fields.iter().map(|f| {
                item(
                    f,
                    CompletionKind::Field,
                    keyword::field_help(block, f).map(String::from),
                )
            }));
        } else if place.before.is_empty() {
            // A statement starts with its word: nothing else fits there.
            out.extend(keywords::<Statement>(CompletionKind::Keyword));
            return ranked(out, &place);
        }
        out.extend(
            keyword::completion_words()
                .into_iter()
                .map(|w| item(w, CompletionKind::Keyword, None)),
        );
        out.extend(keywords::<ReportKind>(CompletionKind::Value));
        out.extend(names(c, Names::All));
        out.extend(units());
    }
    ranked(out, &place)
}

/// The completions without repeats, what starts with the word being typed first.
fn ranked(mut out: Vec<Completion>, place: &Place<'_>) -> Vec<Completion> {
    let mut seen = std::collections::HashSet::new();
    out.retain(|x| seen.insert(x.label.clone()));
    // What starts with the word being typed goes first (editors filter on it too).
    out.sort_by_key(|x| !x.label.starts_with(place.partial));
    for (rank, x) in out.iter_mut().enumerate() {
        x.rank = rank;
    }
    out
}

/// The words that fit the place in particular, or none.
fn fitting(place: &Place<'_>, c: &Checker<'_>) -> Vec<Completion> {
    let v = CompletionKind::Value;
    // After a number a unit, except after the event number of `expect event P N`.
    let event_number = place.statement() == Some(Statement::Expect)
        && matches!(place.before.get(1), Some(Token::Word("event")))
        && place.before.len() == 4;
    if matches!(place.last(), Some(Token::Number)) && !event_number {
        return units();
    }
    if let Some((block, in_list)) = place.block() {
        return match place.field() {
            Some("at" | "from" | "to") => names(c, Names::Stations),
            Some("via" | "up" | "down" | "stations" | "vary" | "masses") if in_list => {
                names(c, Names::Stations)
            }
            Some("method") => keywords::<Method>(v),
            Some("when") => keywords::<MaintainWhen>(v),
            Some("burns") => keywords::<BurnsWord>(v),
            Some("kind") => keywords::<ThrusterKind>(v),
            Some("spacing") => keywords::<Spacing>(v),
            Some("objective") => keywords::<Objective>(v),
            Some("refine") => ["true", "false"].iter().map(|w| item(w, v, None)).collect(),
            Some(_) => vec![],
            None if matches!(place.last(), Some(Token::Mark('{' | ','))) => {
                Some(block_fields(block))
                    .map(|fields| {
                        fields
                            .iter()
                            .map(|f| {
                                item(
                                    f,
                                    CompletionKind::Field,
                                    keyword::field_help(block, f).map(String::from),
                                )
                            })
                            .collect()
                    })
                    .unwrap_or_default()
            }
            None => vec![],
        };
    }
    let Some(statement) = place.statement() else {
        return if place.before.is_empty() {
            keywords::<Statement>(CompletionKind::Keyword)
        } else {
            vec![]
        };
    };
    let n = place.before.len();
    let last = place.last_word();
    let after_comma = matches!(place.last(), Some(Token::Mark(',')));
    match statement {
        Statement::Report if n == 1 || after_comma => keywords::<ReportKind>(v),
        Statement::Set if n == 1 => keywords::<Setting>(CompletionKind::Keyword),
        Statement::Set if n == 2 => match last.and_then(Setting::parse) {
            Some(Setting::Arc) => keywords::<ArcRule>(v),
            Some(Setting::Gravity | Setting::DriftPlan) => keywords::<GravityWord>(v),
            Some(Setting::Drag) => keywords::<DragWord>(v),
            Some(Setting::ThirdBody) => keywords::<ThirdBodyWord>(v),
            _ => vec![],
        },
        // `set gravity zonal N`: the degrees relay has.
        Statement::Set
            if n == 3
                && matches!(place.before.get(1), Some(Token::Word("gravity" | "drift_plan")))
                && last == Some("zonal") =>
        {
            (2..=crate::astro::force::zonal::MAX_DEGREE)
                .map(|d| {
                    item(
                        &d.to_string(),
                        v,
                        Some(format!("the zonal harmonics J2 to J{d}")),
                    )
                })
                .collect()
        }
        Statement::Set
            if after_comma && matches!(place.before.get(1), Some(Token::Word("third_body"))) =>
        {
            keywords::<ThirdBodyWord>(v)
        }
        Statement::Optimize if n == 1 || after_comma => {
            let mut o = keywords::<Objective>(v);
            o.push(item(
                "time",
                v,
                Some("with an objective: the Pareto front of cost and mission time".into()),
            ));
            o.push(item(
                "network",
                v,
                Some("design the stations: vary their orbits and masses".into()),
            ));
            o
        }
        Statement::Traffic if n == 1 => keywords::<TrafficMode>(v),
        Statement::Limit if n == 1 => vec![
            item(
                "vrel",
                CompletionKind::Keyword,
                Some("limit vrel SPEED: warn about faster throws and catches".into()),
            ),
            item(
                "pickup",
                CompletionKind::Keyword,
                Some("limit pickup SHARE: warn about (and optimize away from) a mission less likely to be caught, with `dispersion`".into()),
            ),
        ],
        Statement::Use if n == 1 => std_names()
            .into_iter()
            .map(|m| item(&format!("std/{m}"), v, None))
            .collect(),
        Statement::Eject => eject(place, c),
        Statement::Catch => catch(place, c),
        Statement::Expect => expect(place, c),
        _ => vec![],
    }
}

/// What fits in an `expect`'s quantity, by its first word and the place.
fn expect(place: &Place<'_>, c: &Checker<'_>) -> Vec<Completion> {
    use crate::lang::keyword::{CostKind, EventValue, Measure, OrbitValue};
    let v = CompletionKind::Value;
    let first = match place.before.get(1) {
        Some(Token::Word(w)) => Measure::parse(w),
        _ => None,
    };
    match (place.before.len(), first) {
        (1, _) => keywords::<Measure>(v),
        (2, Some(Measure::Cost)) => keywords::<CostKind>(v),
        (2, Some(Measure::Station)) => names(c, Names::Stations),
        (3, Some(Measure::Station)) => keywords::<OrbitValue>(v),
        (2, Some(Measure::Event)) => names(c, Names::Payloads),
        (4, Some(Measure::Event)) => keywords::<EventValue>(v),
        // After a quantity, how it compares (and a pickup's `open_loop`).
        (2, Some(Measure::Pickup)) => {
            let mut out = vec![
                item("open_loop", v, Some("without the corrections".into())),
                item("worst", v, Some("the least likely catch's".into())),
            ];
            out.extend(comparisons());
            out
        }
        (3, Some(Measure::Pickup)) if matches!(place.last_word(), Some("open_loop" | "worst")) => {
            comparisons()
        }
        (
            2,
            Some(
                Measure::Miss
                | Measure::Vrel
                | Measure::MissionTime
                | Measure::Delivered
                | Measure::Propellant
                | Measure::Drift
                | Measure::Correction,
            ),
        ) => comparisons(),
        (3, Some(Measure::Cost)) => comparisons(),
        _ => vec![],
    }
}

/// The comparisons of an `expect`.
fn comparisons() -> Vec<Completion> {
    [
        ("<", "less than"),
        ("<=", "at most"),
        (">", "more than"),
        (">=", "at least"),
        ("=", "equal, `within` a tolerance"),
    ]
    .iter()
    .map(|(w, d)| item(w, CompletionKind::Value, Some((*d).into())))
    .collect()
}

/// What follows `at` of a catch or toss at a tip, or the time after it: `perigee`, then
/// the phases.
fn tip_when(place: &Place<'_>) -> Option<Vec<Completion>> {
    let clause = |k: Clause| item(k.word(), CompletionKind::Keyword, Some(k.help().into()));
    let words: Vec<&str> = place
        .before
        .iter()
        .filter_map(|t| match t {
            Token::Word(w) => Some(*w),
            _ => None,
        })
        .collect();
    let at = words.iter().rposition(|w| *w == "at")?;
    if words.contains(&"to") {
        return None;
    }
    if at + 1 == words.len() && matches!(place.last(), Some(Token::Word(_))) {
        return Some(vec![clause(Clause::Perigee)]);
    }
    let mut out = keywords::<crate::lang::keyword::SwingPhase>(CompletionKind::Value);
    out.push(clause(Clause::Phase));
    Some(out)
}

/// What fits in a `catch P with T at ...`.
fn catch(place: &Place<'_>, c: &Checker<'_>) -> Vec<Completion> {
    let clause = |k: Clause| item(k.word(), CompletionKind::Keyword, Some(k.help().into()));
    match place.before.len() {
        1 => names(c, Names::Payloads),
        2 => vec![clause(Clause::With)],
        3 => names(c, Names::Stations),
        4 => vec![clause(Clause::At)],
        _ => tip_when(place).unwrap_or_default(),
    }
}

/// What fits in an `eject`, by the word before the place.
fn eject(place: &Place<'_>, c: &Checker<'_>) -> Vec<Completion> {
    let v = CompletionKind::Value;
    let n = place.before.len();
    if let Some(tip) = tip_when(place) {
        return tip;
    }
    match place.last_word().and_then(Clause::parse) {
        _ if n == 1 => names(c, Names::Payloads),
        Some(Clause::To | Clause::From) if matches!(place.last(), Some(Token::Word(_))) => {
            names(c, Names::Stations)
        }
        Some(Clause::After | Clause::Tof) if matches!(place.last(), Some(Token::Word(_))) => {
            vec![item(
                "hohmann",
                CompletionKind::Keyword,
                Some(Clause::Hohmann.help().into()),
            )]
        }
        Some(Clause::Branch) => keywords::<Branch>(v),
        Some(Clause::Arc) => keywords::<ArcRule>(v),
        Some(Clause::VrelTof) => keywords::<VrelTof>(v),
        _ => {
            // The clauses not written yet, in the order they are written.
            let written: Vec<&str> = place
                .before
                .iter()
                .filter_map(|t| match t {
                    Token::Word(w) => Some(*w),
                    _ => None,
                })
                .collect();
            let has = |c: Clause| written.contains(&c.word());
            let mut next: Vec<Clause> = Vec::new();
            if !has(Clause::To) {
                if !has(Clause::From) {
                    next.push(Clause::From);
                }
                next.push(Clause::To);
                // A toss from a tether's tip: `eject P from T at perigee`.
                next.push(Clause::At);
            } else {
                for c in [Clause::After, Clause::At, Clause::Tof, Clause::Hohmann] {
                    if !has(c) {
                        next.push(c);
                    }
                }
                next.extend(EJECT_OPTIONS.iter().copied().filter(|c| !has(*c)));
            }
            next.into_iter()
                .map(|k| item(k.word(), CompletionKind::Keyword, Some(k.help().into())))
                .collect()
        }
    }
}

/// Which of the script's names.
#[derive(Clone, Copy)]
enum Names {
    Stations,
    Payloads,
    All,
}

fn names(c: &Checker<'_>, which: Names) -> Vec<Completion> {
    let scn = &c.program.scenario;
    let station = |n: &str| item(n, CompletionKind::Name, Some("station".into()));
    match which {
        Names::Stations => scn.stations.iter().map(|s| station(&s.name)).collect(),
        Names::Payloads => scn
            .payloads
            .iter()
            .map(|p| item(&p.name, CompletionKind::Name, Some("payload".into())))
            .collect(),
        Names::All => c
            .defined_names()
            .iter()
            .map(|n| item(n, CompletionKind::Name, None))
            .collect(),
    }
}

fn keywords<K: Keyword>(kind: CompletionKind) -> Vec<Completion> {
    K::ALL
        .iter()
        .map(|k| item(k.word(), kind, Some(k.help().into())))
        .collect()
}

fn units() -> Vec<Completion> {
    unit_names()
        .into_iter()
        .map(|u| item(u, CompletionKind::Unit, crate::lang::units::unit_help(u)))
        .collect()
}

fn item(label: &str, kind: CompletionKind, detail: Option<String>) -> Completion {
    Completion {
        label: label.to_string(),
        kind,
        detail,
        rank: 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::check::FsLoader;

    fn labels(text: &str) -> Vec<String> {
        let mut c = Checker::new(&FsLoader);
        c.check_file("t.relay", text, None);
        complete(text, text.len(), &c)
            .into_iter()
            .map(|x| x.label)
            .collect()
    }

    const NET: &str = "station S1 { a: 8946.5 km, mass: 990 kg }\nstation S2 { a: 17913 km, mass: 990 kg }\npayload A { mass: 10 kg, at: S1 }\n";

    #[test]
    fn completions_at_a_tip() {
        assert_eq!(labels(&format!("{NET}catch ")), ["A"]);
        assert_eq!(labels(&format!("{NET}catch A ")), ["with"]);
        assert_eq!(labels(&format!("{NET}catch A with "))[..2], ["S1", "S2"]);
        assert_eq!(labels(&format!("{NET}catch A with S2 ")), ["at"]);
        assert_eq!(labels(&format!("{NET}catch A with S2 at ")), ["perigee"]);
        assert_eq!(
            labels(&format!("{NET}catch A with S2 at perigee ")),
            ["top", "bottom", "phase"]
        );
        assert_eq!(labels(&format!("{NET}eject A from S1 at ")), ["perigee"]);
        assert!(labels(&format!("{NET}eject A from S1 ")).contains(&"at".to_string()));
        assert_eq!(
            labels(&format!(
                "{NET}station T {{ a: 9000 km, mass: 1 t, tether: {{ "
            ))[..3],
            ["length", "mass", "centroid"]
        );
    }

    #[test]
    fn completions_fit_the_place() {
        assert_eq!(labels(&format!("{NET}eject A to "))[..2], ["S1", "S2"]);
        assert_eq!(labels(&format!("{NET}eject "))[0], "A");
        let after_to = labels(&format!("{NET}eject A to S2 after 1 s tof 2 s "));
        assert!(after_to.contains(&"vrel_tof".to_string()), "{after_to:?}");
        assert!(!after_to.contains(&"to".to_string()));
        assert_eq!(
            labels(&format!(
                "{NET}eject A to S2 after 1 s vrel 0.5 km/s vrel_tof "
            )),
            ["shortest", "longest"]
        );
        assert_eq!(labels("report ")[0], "impact");
        // At a statement's start only statements; in a quantity field's value the names
        // and units, not every word relay knows.
        let start = labels("");
        assert_eq!(start.len(), Statement::ALL.len(), "{start:?}");
        assert_eq!(labels("sta")[0], "station");
        let value = labels(&format!("{NET}station S3 {{ a: 8000 km, ballistic: "));
        assert!(value.contains(&"m^2/kg".to_string()) && value.contains(&"S1".to_string()));
        assert!(!value.contains(&"simultaneous".to_string()), "{value:?}");
        assert_eq!(labels("report impact, ").len(), ReportKind::ALL.len());
        assert_eq!(labels("set ")[0], "arc");
        assert_eq!(labels("limit "), ["vrel", "pickup"]);
        assert_eq!(
            labels("dispersion { "),
            ["throw", "release", "spin", "phase", "arm"]
        );
        assert_eq!(
            labels("correct { at: 50 %, "),
            ["at", "before", "aim", "error"]
        );
        assert_eq!(labels("navigation { "), ["position", "velocity"]);
        assert_eq!(labels("set catch { "), ["radius", "speed"]);
        assert_eq!(labels("set arc "), ["prograde", "short"]);
        assert_eq!(labels("station S1 { a: 8946.5 ")[0], "mm");
        assert_eq!(labels("station S1 { a: 8946.5 km, ")[0], "a");
        assert_eq!(
            labels(&format!("{NET}payload B {{ at: "))[..2],
            ["S1", "S2"]
        );
        assert_eq!(labels("set thruster { ")[..2], ["kind", "isp"]);
        assert_eq!(
            labels("set thruster { kind: "),
            ["electric", "electrodynamic"]
        );
        assert_eq!(
            labels("maintain { when: deviation, burns: "),
            ["impulsive", "finite"]
        );
        assert_eq!(labels("expect ")[0], "cost");
        assert_eq!(labels("expect cost "), ["energy", "eccentricity", "apsis"]);
        assert_eq!(labels(&format!("{NET}expect station "))[..2], ["S1", "S2"]);
        assert_eq!(labels(&format!("{NET}expect station S1 "))[0], "a");
        assert_eq!(labels(&format!("{NET}expect event "))[0], "A");
        assert_eq!(labels(&format!("{NET}expect event A 2 "))[0], "time");
        assert_eq!(
            labels("expect pickup "),
            ["open_loop", "worst", "<", "<=", ">", ">=", "="]
        );
        assert_eq!(labels("expect pickup open_loop ")[0], "<");
        assert_eq!(labels("expect miss ").len(), 5);
        // Anywhere else: the block's fields first, then every word.
        let other = labels("station S1 { a: 8946.5 km, mass: 990 kg }\n");
        assert!(other.len() > 50, "{other:?}");
        assert!(other.contains(&"S1".to_string()), "{other:?}");
    }

    #[test]
    fn the_force_models_words_are_offered() {
        assert_eq!(labels("set gravity "), ["two_body", "j2", "zonal"]);
        let degrees = labels("set gravity zonal ");
        assert_eq!(
            degrees.first().map(String::as_str),
            Some("2"),
            "{degrees:?}"
        );
        assert_eq!(degrees.len(), crate::astro::force::zonal::MAX_DEGREE - 1);
        assert_eq!(labels("set drag "), ["none", "exponential"]);
        assert_eq!(labels("set third_body "), ["moon", "sun", "none"]);
        assert_eq!(labels("set third_body moon, "), ["moon", "sun", "none"]);
        assert!(labels("set ").contains(&"drift_plan".to_string()));
        let station = labels("station S1 { a: 7000 km, ");
        assert!(station.contains(&"ballistic".to_string()), "{station:?}");
    }
}
