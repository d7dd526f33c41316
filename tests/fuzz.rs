//! Robustness: random and mutated scripts never make parse or check panic.

use proptest::prelude::*;

const SEEDS: &[&str] = &[
    include_str!("../examples/coupled.relay"),
    include_str!("../examples/base_case.relay"),
    include_str!("../examples/spacing_dv.relay"),
];

fn check(text: &str) {
    let _ = relay::lang::check::check_text("fuzz.relay", text, None);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn regress_random_text_never_panics(s in "[a-zA-Z0-9_ {}:,\\[\\]()+*/\\-.#\"%^\n]{0,200}") {
        check(&s);
    }

    #[test]
    fn regress_mutated_examples_never_panic(seed in 0..SEEDS.len(), cuts in prop::collection::vec((0usize..4000, 0usize..40, "[a-z0-9 {}:,.\\-]{0,6}"), 1..6)) {
        let mut text = SEEDS[seed].to_string();
        for (at, len, insert) in cuts {
            let at = at % (text.len() + 1);
            let end = (at + len).min(text.len());
            if text.is_char_boundary(at) && text.is_char_boundary(end) {
                text.replace_range(at..end, &insert);
            }
        }
        check(&text);
    }
}
