//! What a word of a script means where it stands: a name's object, a field, a setting, a
//! report, a unit, a keyword or a clause, or an ejection's Hohmann estimate.

use super::context::{Place, Token, is_word};
use crate::astro::Branch;
use crate::engine::{ArcRule, TrafficMode};
use crate::lang::check::{Checker, ReportKind};
use crate::lang::keyword::{
    self, Clause, Keyword, MaintainWhen, Setting, Spacing, Statement, VrelTof,
};
use crate::lang::keyword::{BurnsWord, DragWord, GravityWord, ThirdBodyWord, ThrusterKind};
use crate::lang::syntax::Span;
use crate::optimize::{Method, Objective};

/// What the word at byte `at` of `text` (the file `name`, checked by `c`) means, and the
/// word's span.
pub fn hover(text: &str, at: usize, name: &str, c: &Checker<'static>) -> Option<(String, Span)> {
    let span = word_span(text, at)?;
    if in_comment(text, span.start) {
        return None;
    }
    let word = &text[span.start..span.end];
    let place = Place::at(text, span.start);
    let rest = text[span.end..].trim_start_matches([' ', '\t']);
    if matches!(place.last(), Some(Token::Number)) && !is_clause(word) {
        // A unit, the whole of a compound one (`mm/s`, `km^3/s^2`).
        let unit = unit_span(text, span);
        let written = &text[unit.start..unit.end];
        if let Some(h) = crate::lang::units::unit_help(written) {
            return Some((format!("{h}\n"), unit));
        }
    }
    if let Some(h) = plain_word(&place, word) {
        return Some((h, span));
    }
    let shown = if word == "hohmann" {
        hohmann_estimate(name, c.clone(), at).or_else(|| help_of::<Clause>(word))
    } else if rest.starts_with(':') {
        // A field name.
        place
            .block()
            .and_then(|(block, _)| keyword::field_help(block, word))
            .map(|h| format!("{word}: {h}\n"))
    } else if matches!(place.last(), Some(Token::Number)) && !is_clause(word) {
        // A unit, or the time scale after an epoch.
        crate::lang::units::unit_help(word)
            .map(|h| format!("{h}\n"))
            .or_else(|| time_scale(word))
    } else {
        in_context(&place, word)
            .or_else(|| super::describe(&c.program, word))
            .or_else(|| time_scale(word))
            .or_else(|| anywhere(word))
    }?;
    Some((shown, span))
}

/// The span of the name at byte `at` (a word that is not a number), if any.
pub fn word_span(text: &str, at: usize) -> Option<Span> {
    let mut at = at.min(text.len());
    while at > 0 && !text.is_char_boundary(at) {
        at -= 1;
    }
    let start = text[..at]
        .char_indices()
        .rev()
        .take_while(|(_, c)| is_word(*c))
        .last()
        .map_or(at, |(i, _)| i);
    let end = text[at..]
        .char_indices()
        .find(|(_, c)| !is_word(*c))
        .map_or(text.len(), |(i, _)| at + i);
    let w = &text[start..end];
    (!w.is_empty() && !w.starts_with(|c: char| c.is_ascii_digit())).then_some(Span { start, end })
}

/// Whether byte `at` is within a comment: after a `#` on its line that no string holds.
fn in_comment(text: &str, at: usize) -> bool {
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let mut in_string = false;
    for c in text[line_start..at].chars() {
        match c {
            '"' => in_string = !in_string,
            '#' if !in_string => return true,
            _ => {}
        }
    }
    false
}

/// The whole unit that starts with the word `word` just after a number: its `/` and
/// `^n` parts too (`mm/s`, `km^3/s^2`).
fn unit_span(text: &str, word: Span) -> Span {
    let end = text[word.end..]
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_alphanumeric() || matches!(c, '/' | '^')))
        .map_or(text.len(), |(i, _)| word.end + i);
    Span {
        start: word.start,
        end,
    }
}

/// A time scale's meaning (after the script's own names: a station may be called `TT`).
fn time_scale(word: &str) -> Option<String> {
    let (scale, _) = crate::engine::epoch::SCALES
        .iter()
        .find(|(n, _)| *n == word)?;
    let what = match *scale {
        "UTC" => {
            "Coordinated Universal Time, with its leap seconds (an epoch written in UTC is shown in UTC)"
        }
        "TAI" => "International Atomic Time, relay's own scale",
        "TT" => "Terrestrial Time, TAI + 32.184 s",
        "TDB" | "ET" => "Barycentric Dynamical Time (ET: the same)",
        "GPST" | "GPS" => "GPS time, TAI - 19 s",
        _ => "a time scale of hifitime's",
    };
    Some(format!("{word} (time scale): {what}\n"))
}

/// Words that are no keyword set's: `within`, `open_loop`, a standard library module.
fn plain_word(place: &Place<'_>, word: &str) -> Option<String> {
    match (place.statement(), word) {
        (Some(Statement::Expect), "within") => {
            Some("within: the tolerance of `=`: it holds when |got - value| <= within\n".into())
        }
        (Some(Statement::Expect), "open_loop") => {
            Some("open_loop: the pickup without the corrections (each catch open loop)\n".into())
        }
        (Some(Statement::Expect), "worst") => {
            Some("worst: the least likely catch's pickup, not the mission's\n".into())
        }
        (Some(Statement::Use), w) if crate::lang::check::std_names().contains(&w) => {
            let text = crate::lang::check::std_text(w)?;
            let first = text.lines().next()?.trim_start_matches('#').trim();
            Some(format!("{first}\n"))
        }
        _ => None,
    }
}

/// Whether the word continues a statement after a number (a clause, or a tip's phase),
/// rather than being its unit.
fn is_clause(word: &str) -> bool {
    Clause::parse(word).is_some() || crate::lang::keyword::SwingPhase::parse(word).is_some()
}

fn help_of<K: Keyword>(word: &str) -> Option<String> {
    K::parse(word).map(|k| format!("{word} ({}): {}\n", K::WHAT, k.help()))
}

/// The meaning the statement around the word gives it.
fn in_context(place: &Place<'_>, word: &str) -> Option<String> {
    if let Some(k) = Statement::parse(word)
        && place.before.is_empty()
    {
        return Some(format!("{}\n", k.help()));
    }
    if let Some(field) = place.field() {
        return match field {
            "method" => help_of::<Method>(word),
            "when" => help_of::<MaintainWhen>(word),
            "burns" => help_of::<BurnsWord>(word),
            "kind" => help_of::<ThrusterKind>(word),
            "spacing" => help_of::<Spacing>(word),
            "sense" => help_of::<crate::lang::keyword::Sense>(word),
            "objective" => help_of::<Objective>(word),
            _ => None,
        };
    }
    let n = place.before.len();
    match place.statement()? {
        Statement::Report => help_of::<ReportKind>(word),
        Statement::Set if n == 1 => help_of::<Setting>(word),
        Statement::Set => match place.last_word().and_then(Setting::parse) {
            Some(Setting::Arc) => help_of::<ArcRule>(word),
            Some(Setting::Gravity | Setting::DriftPlan) => help_of::<GravityWord>(word),
            Some(Setting::Drag) => help_of::<DragWord>(word),
            Some(Setting::ThirdBody) => help_of::<ThirdBodyWord>(word),
            _ => help_of::<ThirdBodyWord>(word),
        },
        Statement::Optimize => help_of::<Objective>(word),
        Statement::Traffic if n == 1 => help_of::<TrafficMode>(word),
        Statement::Eject => match place.last_word().and_then(Clause::parse) {
            Some(Clause::Branch) => help_of::<Branch>(word),
            Some(Clause::Arc) => help_of::<ArcRule>(word),
            Some(Clause::VrelTof) => help_of::<VrelTof>(word),
            _ => help_of::<Clause>(word)
                .or_else(|| help_of::<crate::lang::keyword::SwingPhase>(word)),
        },
        Statement::Catch => help_of::<Clause>(word)
            .or_else(|| help_of::<crate::lang::keyword::SwingPhase>(word)),
        Statement::Expect => {
            use crate::lang::keyword::{CostKind, EventValue, Measure, OrbitValue};
            match n {
                1 => help_of::<Measure>(word),
                _ => help_of::<CostKind>(word)
                    .or_else(|| help_of::<OrbitValue>(word))
                    .or_else(|| help_of::<EventValue>(word)),
            }
        }
        Statement::Limit if word == "vrel" => Some(
            "vrel: the fastest throw or catch relative to its station that is not warned about\n"
                .into(),
        ),
        Statement::Limit if word == "pickup" => Some(
            "pickup: the least probability that every catch succeeds (with its corrections), from the `dispersion` analysis; an `optimize` keeps to it\n"
                .into(),
        ),
        _ => None,
    }
}

/// Every meaning the word has in any keyword set.
fn anywhere(word: &str) -> Option<String> {
    let all = [
        help_of::<Statement>(word),
        help_of::<Clause>(word),
        help_of::<Setting>(word),
        help_of::<ReportKind>(word),
        help_of::<ArcRule>(word),
        help_of::<Branch>(word),
        help_of::<VrelTof>(word),
        help_of::<Method>(word),
        help_of::<Objective>(word),
        help_of::<TrafficMode>(word),
        help_of::<GravityWord>(word),
        help_of::<DragWord>(word),
        help_of::<ThirdBodyWord>(word),
        help_of::<MaintainWhen>(word),
        help_of::<BurnsWord>(word),
        help_of::<ThrusterKind>(word),
        help_of::<Spacing>(word),
        help_of::<crate::lang::keyword::Sense>(word),
        help_of::<crate::lang::keyword::SwingPhase>(word),
    ];
    let found: String = all.into_iter().flatten().collect();
    (!found.is_empty()).then_some(found)
}

/// The estimated wait and tof of the `eject` (in file `name`) at byte `at`.
fn hohmann_estimate(name: &str, c: Checker<'static>, at: usize) -> Option<String> {
    let (prog, _) = c.finish().ok()?;
    let resolved = crate::engine::estimate(&prog.scenario).ok()?;
    for (p, origins) in prog.op_origins.iter().enumerate() {
        for (k, o) in origins.iter().enumerate() {
            if o.src.name() == name && o.span.start <= at && at <= o.span.end {
                let pl = &resolved.payloads[p];
                let op = pl.ops.get(k)?;
                let (w, t) = (op.wait.seconds()?, op.tof.seconds()?);
                return Some(format!(
                    "{}, operation {}: Hohmann estimate\n  wait {:.2} s (from its attachment), tof {:.2} s\n",
                    pl.name,
                    k + 1,
                    w,
                    t
                ));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lang::check::FsLoader;

    const TEXT: &str = "set arc short\nset gravity j2\nstation S1 { a: 8946.5 km, mass: 990 kg, thruster: { isp: 3000 s } }\n\
station S2 { a: 17913 km, mass: 990 kg }\npayload A { mass: 10 kg, at: S1 }\n\
eject A to S2 after 100 s tof 2 h branch left vrel_tof longest\nreport impact, drift\n\
optimize energy { method: de }\nmaintain { when: deviation }\nlimit vrel 0.7 km/s\n";

    fn shown(word: &str, nth: usize) -> String {
        let at = TEXT.match_indices(word).nth(nth).expect(word).0;
        let mut c = Checker::new(&FsLoader);
        c.check_file("t.relay", TEXT, None);
        hover(TEXT, at, "t.relay", &c).map_or(String::new(), |h| h.0)
    }

    #[test]
    fn plain_words_units_and_comments() {
        let text = "use std/earth\nset epoch 2031-03-20T12:00:00 UTC\nstation S1 { a: 8000 km, mass: 1 kg }  # a station S1 mass\ndispersion { throw: 1 mm/s }\nexpect miss = 1 m within 1 mm\nexpect pickup open_loop > 50 %\n";
        let mut c = Checker::new(&FsLoader);
        c.check_file("t.relay", text, None);
        let at = |w: &str, nth: usize| {
            let i = text.match_indices(w).nth(nth).expect(w).0;
            hover(text, i, "t.relay", &c)
        };
        let shown = |w: &str, nth: usize| at(w, nth).map_or(String::new(), |h| h.0);
        assert!(
            shown("earth", 0).starts_with("std/earth: the Earth"),
            "{}",
            shown("earth", 0)
        );
        assert!(
            shown("UTC", 0).contains("time scale"),
            "{}",
            shown("UTC", 0)
        );
        assert!(shown("within", 0).starts_with("within: the tolerance"));
        let tip = "station T { a: 9000 km, e: 0.1, mass: 1 t, tether: { length: 10 km, mass: 1 t, centroid: 5 km, grapple: 1 kg, spin: 0.01 rad/s, sense: retrograde, g_limit: 2 g } }\npayload P { mass: 1 kg, orbit: { a: 8990 km } }\ncatch P with T at perigee 2 bottom\n";
        let mut t = Checker::new(&FsLoader);
        t.check_file("t.relay", tip, None);
        let on = |w: &str| {
            let i = tip.find(w).expect(w);
            hover(tip, i, "t.relay", &t).map_or(String::new(), |h| h.0)
        };
        assert!(on("tether").contains("rotating tether"), "{}", on("tether"));
        assert!(on("centroid").contains("centroid"), "{}", on("centroid"));
        assert!(
            on("retrograde").contains("against the orbit"),
            "{}",
            on("retrograde")
        );
        assert!(
            on("catch P").starts_with("catch P with T"),
            "{}",
            on("catch P")
        );
        assert!(on("with T").starts_with("with"), "{}", on("with T"));
        assert!(
            on("perigee 2").starts_with("perigee"),
            "{}",
            on("perigee 2")
        );
        assert!(on("bottom").starts_with("bottom"), "{}", on("bottom"));
        let g = tip.find("2 g").unwrap() + 2;
        let unit = hover(tip, g, "t.relay", &t).map_or(String::new(), |h| h.0);
        assert!(unit.contains("standard gravity"), "{unit}");
        assert!(shown("open_loop", 0).starts_with("open_loop:"));
        // A compound unit is one: its whole span and its own help.
        let (h, span) = at("mm/s", 0).unwrap();
        assert!(h.starts_with("mm/s: millimetre per second"), "{h}");
        assert_eq!(&text[span.start..span.end], "mm/s");
        // A station named like a time scale is the station.
        let named = "station TT { a: 8000 km, mass: 1 kg }\npayload A { mass: 1 kg, at: TT }\n";
        let mut c2 = Checker::new(&FsLoader);
        c2.check_file("t.relay", named, None);
        let i = named.rfind("TT").unwrap();
        let h = hover(named, i, "t.relay", &c2).map_or(String::new(), |h| h.0);
        assert!(!h.is_empty() && !h.contains("time scale"), "{h}");
        // In a comment a word is only a word.
        assert_eq!(at("mass", 1), None);
        assert!(at("mass", 0).is_some());
    }

    #[test]
    fn the_words_of_an_expectation_have_their_meaning() {
        let text = "station S1 { a: 8000 km, mass: 1 kg }\nexpect cost apsis < 1 km\nexpect station S1 rp > 1 km\nexpect mission_time < 1 h\n";
        let mut c = Checker::new(&FsLoader);
        c.check_file("t.relay", text, None);
        let at = |w: &str| {
            let i = text.find(w).expect(w);
            hover(text, i, "t.relay", &c).map_or(String::new(), |h| h.0)
        };
        assert!(
            at("cost").contains("a cost of the mission"),
            "{}",
            at("cost")
        );
        assert!(at("apsis").contains("sqrt(sum drp^2"), "{}", at("apsis"));
        assert!(at("rp ").contains("periapsis radius"), "{}", at("rp "));
        assert!(
            at("mission_time").contains("last event"),
            "{}",
            at("mission_time")
        );
    }

    #[test]
    fn every_word_has_its_meaning() {
        assert!(shown("arc", 0).contains("arc rule of every transfer"));
        assert!(shown("short", 0).contains("at most 180 deg"));
        assert!(shown("j2", 0).contains("J2, integrated"));
        assert!(shown("mass", 0).contains("own mass"));
        assert!(shown("isp", 0).contains("specific impulse"));
        assert!(shown("km", 0).contains("kilometre"));
        assert!(shown(" s ", 0).is_empty(), "a blank is nothing");
        assert!(shown("to", 0).contains("catches"));
        assert!(shown("tof", 0).contains("time of flight"));
        assert!(shown("h ", 0).contains("hour"));
        assert!(shown("left", 0).contains("longer-period"));
        assert!(shown("longest", 0).contains("the longer"));
        assert!(shown("drift", 0).contains("under J2"));
        assert!(shown("energy", 0).contains("energy change"));
        assert!(shown("de ", 0).contains("JADE"));
        assert!(shown("deviation", 0).contains("threshold"));
        assert!(shown("vrel", 1).contains("not warned"));
        assert!(shown("S2", 1).starts_with("station S2"));
        assert!(shown("station", 0).contains("a relay station"));
    }
}
