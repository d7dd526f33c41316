//! The VS Code grammar knows every word of the lexicon.

use super::*;

fn pattern(name: &str) -> regex::Regex {
    let grammar: serde_json::Value = serde_json::from_str(include_str!(
        "../../../editors/vscode/syntaxes/relay.tmLanguage.json"
    ))
    .unwrap();
    let m = grammar["repository"][name]["match"].as_str().unwrap();
    regex::Regex::new(m).unwrap()
}

/// Whether `re` takes the whole of `word` as one token.
fn whole(re: &regex::Regex, word: &str) -> bool {
    re.find(word).is_some_and(|m| m.as_str() == word)
}

#[test]
fn regress_the_editor_grammar_knows_every_word() {
    let statement = pattern("statement");
    for w in Statement::words() {
        assert!(whole(&statement, w), "statement `{w}`");
    }
    let clause = pattern("clause");
    for w in Clause::words().into_iter().chain(["within"]) {
        assert!(whole(&clause, w), "clause `{w}`");
    }
    let word = pattern("word");
    let mut values = Vec::new();
    values.extend(ArcRule::words());
    values.extend(Branch::words());
    values.extend(VrelTof::words());
    values.extend(Method::words());
    values.extend(Objective::words());
    values.extend(TrafficMode::words());
    values.extend(GravityWord::words());
    values.extend(DragWord::words());
    values.extend(ThirdBodyWord::words());
    values.extend(MaintainWhen::words());
    values.extend(BurnsWord::words());
    values.extend(ThrusterKind::words());
    values.extend(Spacing::words());
    values.extend(Sense::words());
    values.extend(SwingPhase::words());
    values.extend(crate::engine::uncertainty::Aim::words());
    values.extend(ReportKind::words());
    values.extend(
        Setting::words()
            .into_iter()
            .filter(|w| Clause::parse(w).is_none()),
    );
    values.extend(["time", "network"]);
    // The words of an `expect`'s quantity (`vrel` and `time` are clauses or words too).
    values.extend(
        Measure::words()
            .into_iter()
            .filter(|w| Clause::parse(w).is_none()),
    );
    values.extend(CostKind::words());
    values.extend(OrbitValue::words());
    values.extend(
        EventValue::words()
            .into_iter()
            .filter(|w| Clause::parse(w).is_none()),
    );
    values.extend(["initial", "final", "worst"]);
    for w in values {
        assert!(whole(&word, w), "word `{w}`");
    }
    // An epoch is one token, its time scale named.
    let epoch = pattern("epoch");
    for (scale, _) in crate::engine::epoch::SCALES {
        let text = format!("2031-03-20T12:00:00.5 {scale}");
        assert!(whole(&epoch, &text), "epoch `{text}`");
    }
    assert!(whole(&epoch, "2031-03-20T12:00"));
    let quantity = pattern("quantity");
    for u in crate::lang::units::unit_names() {
        let text = format!("12.5 {u}");
        let unit = quantity
            .captures(&text)
            .and_then(|c| c.get(2))
            .map(|m| m.as_str());
        assert_eq!(unit, Some(u), "unit `{u}`");
    }
}
