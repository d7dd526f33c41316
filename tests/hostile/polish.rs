//! What a user meets first: diagnostics that do not cascade and name the place in
//! characters, counts in words that agree with them.

use super::{relay_in, scratch, write};

/// CLI diagnostics give columns in characters, as the LSP does: `é😀` (6 bytes, 2
/// characters) before the fault does not move the column.
#[test]
fn hostile_diagnostic_columns_count_characters() {
    let d = scratch("columns");
    write(
        &d,
        "u.relay",
        "let x = 1 km\nlet s = \"é😀\" let y = 1 qq\n",
    );
    let r = relay_in(&d, &["check", "u.relay"], None);
    assert!(!r.ok());
    // `qq` is the 24th character of line 2 (its 28th byte).
    assert!(r.stderr.contains("u.relay:2:24]"), "{}", r.stderr);
    assert!(!r.stderr.contains("u.relay:2:28]"), "{}", r.stderr);
}

/// One of a thing is not "1 payloads".
#[test]
fn regress_check_counts_agree_with_their_nouns() {
    let d = scratch("counts");
    write(
        &d,
        "one.relay",
        "station S1 { a: 8946.5 km, mass: 990 kg }\nstation S2 { a: 17913 km, mass: 990 kg }\n\
         payload A { mass: 10 kg, at: S1 }\neject A to S2 hohmann\n",
    );
    let r = relay_in(&d, &["check", "one.relay"], None);
    assert_eq!(
        r.stdout, "ok: 2 stations, 1 payload, 1 operation\n",
        "{}",
        r.stderr
    );
}

/// A stray word after a statement, and every prefix of a keyword typed after one, is
/// the only error: the statement before it stands, so its name is known later.
#[test]
fn hostile_half_typed_words_do_not_unmake_the_statement_before() {
    let d = scratch("stray");
    let head = "station S1 { a: 8946.5 km, mass: 990 kg }\nstation S2 { a: 17913 km, mass: 990 kg }\n\
                payload B { mass: 10 kg, at: S2 }\n";
    let tail = "eject B to S1 after 100 s tof 20000 s\n";
    for typed in [
        "s",
        "st",
        "sta",
        "stat",
        "foo",
        "station S3 { a: 30000 km, mass: 990 kg } x",
    ] {
        write(&d, "t.relay", &format!("{head}{typed}\n{tail}"));
        let r = relay_in(&d, &["check", "t.relay"], None);
        assert!(!r.ok());
        assert_eq!(
            r.stderr.matches("relay::").count(),
            1,
            "{typed}: {}",
            r.stderr
        );
        assert!(!r.stderr.contains("unknown"), "{typed}: {}", r.stderr);
    }
}

/// One mistake, one diagnostic: a statement with a bad field still defines its name, so
/// its uses are silent; the did-you-mean never points elsewhere when the exact name was
/// declared with an error; a payload refused as too heavy is not then "unknown".
#[test]
fn hostile_one_mistake_gives_one_diagnostic() {
    let d = scratch("one_mistake");
    let coupled = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/coupled.relay"),
    )
    .unwrap();
    let broken = coupled.replace("a: 17913 km", "a: 17913");
    assert_ne!(broken, coupled);
    write(&d, "coupled.relay", &broken);
    let r = relay_in(&d, &["check", "coupled.relay"], None);
    assert_eq!(r.stderr.matches("relay::").count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("needs a length"), "{}", r.stderr);
    // 1000 stations, S5 broken: its uses say nothing, and nothing suggests S59.
    let mut text = String::new();
    for k in 1..=1000 {
        let unit = if k == 5 { "" } else { " km" };
        text.push_str(&format!(
            "station S{k} {{ a: {}{unit}, mass: 990 kg }}\n",
            8000 + 10 * k
        ));
    }
    text.push_str("payload A { mass: 10 kg, at: S5 }\neject A to S6 after 1 s tof 2000 s\n");
    write(&d, "many.relay", &text);
    let r = relay_in(&d, &["check", "many.relay"], None);
    assert_eq!(r.stderr.matches("relay::").count(), 1, "{}", r.stderr);
    assert!(!r.stderr.contains("S59"), "{}", r.stderr);
    write(
        &d,
        "heavy.relay",
        "station S1 { a: 8946.5 km, mass: 990 kg }\nstation S2 { a: 17913 km, mass: 990 kg }\n\
         payload A { mass: 1000 kg, at: S1 }\neject A to S2 after 1 s tof 2000 s\n",
    );
    let r = relay_in(&d, &["check", "heavy.relay"], None);
    assert_eq!(r.stderr.matches("relay::").count(), 1, "{}", r.stderr);
    assert!(!r.stderr.contains("unknown payload"), "{}", r.stderr);
}
