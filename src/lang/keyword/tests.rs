//! Every keyword set round-trips, and every block's fields are declared once.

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
    round_trip::<GravityWord>();
    round_trip::<DragWord>();
    round_trip::<ThirdBodyWord>();
    round_trip::<MaintainWhen>();
    round_trip::<BurnsWord>();
    round_trip::<ThrusterKind>();
    round_trip::<Spacing>();
    round_trip::<Clause>();
    round_trip::<VrelTof>();
    round_trip::<Setting>();
    round_trip::<ReportKind>();
    // The fields are declared once, with their meanings: every block has some, and
    // every field is of a block, once.
    for block in BLOCKS {
        assert!(!block_fields(block).is_empty(), "{block} has no fields");
    }
    for (k, (block, field, _)) in FIELD_HELP.iter().enumerate() {
        assert!(BLOCKS.contains(block), "{block}.{field}: no such block");
        assert!(
            !FIELD_HELP[..k]
                .iter()
                .any(|(b, f, _)| b == block && f == field),
            "{block}.{field} declared twice"
        );
    }
    // The engine's own names of methods and objectives are these words.
    for m in Method::ALL {
        assert_eq!(m.word(), m.name());
    }
    for o in Objective::ALL {
        assert_eq!(o.word(), o.name());
    }
}
