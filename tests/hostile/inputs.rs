//! Hostile inputs: invalid UTF-8 to the REPL, diamond imports, merged and imported files
//! checked value by value, physically invalid results, named limits, syntax positions,
//! traffic mistakes, JSON and the environment.

use super::*;

// 7. Piped REPL and invalid UTF-8.

#[test]
fn hostile_piped_repl_reports_invalid_utf8() {
    let d = scratch("repl_utf8");
    let r = relay_in(
        &d,
        &[],
        Some(b"let a = 1 km\nlet b = 2 km\nlet c\xe9 = 3 km\nlet d = 4 km\n"),
    );
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("line 3"), "{}", r.stderr);
    // A `{` open for 100,000 lines is read in one pass.
    let mut s = String::from("station S1 {\n");
    for _ in 0..100_000 {
        s.push_str("  # still inside\n");
    }
    s.push_str("a: 8946.5 km, mass: 1000 kg }\nS1\n");
    let r = relay_in(&d, &[], Some(s.as_bytes()));
    assert!(r.ok(), "{}", r.stderr);
    assert!(r.stdout.contains("station S1"), "{}", r.stdout);
    let r = relay_in(&d, &[], Some(b":help nonsense\n"));
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("no help topic `nonsense`"),
        "{}",
        r.stderr
    );
}

// 8. A module used twice is loaded once.

#[test]
fn hostile_diamond_imports_load_once() {
    let d = scratch("diamond");
    write(&d, "a.relay", "use std/earth\nlet ra = 8946.5 km\n");
    write(
        &d,
        "b.relay",
        "use std/earth\nuse \"a.relay\"\nlet rb = 12239 km\n",
    );
    write(
        &d,
        "main.relay",
        "use \"a.relay\"\nuse \"b.relay\"\nstation S1 { a: ra, mass: 1 t }\nstation S2 { a: rb, mass: 1 t }\n",
    );
    let r = relay_in(&d, &["check", "main.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    // A real redefinition through two imports points at both `use` lines.
    write(&d, "c.relay", "let r = 1 km\n");
    write(&d, "e.relay", "let r = 2 km\n");
    write(&d, "two.relay", "use \"c.relay\"\nuse \"e.relay\"\n");
    let r = relay_in(&d, &["check", "two.relay"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("two imports define it"), "{}", r.stderr);
    assert!(r.stderr.contains("two.relay:2:1"), "{}", r.stderr);
    assert!(
        r.stderr.contains("imports the first definition"),
        "{}",
        r.stderr
    );
}

// 9. merge validates what it joins.

#[test]
fn hostile_merge_checks_headers_identity_and_completeness() {
    let d = scratch("merge");
    write(&d, "x.relay", BASE);
    let sweep = |extra: &[&str], csv: &str| {
        let mut a = vec![
            "sweep", "x.relay", "--op", "A", "--step", "0.1", "--csv", csv,
        ];
        a.extend_from_slice(extra);
        let r = relay_in(&d, &a, None);
        assert!(r.ok(), "{}", r.stderr);
    };
    sweep(&["--vary", "tof", "--shard", "1/2"], "t1.csv");
    sweep(&["--vary", "tof", "--shard", "2/2"], "t2.csv");
    sweep(&["--vary", "arc", "--shard", "2/2"], "a2.csv");
    assert!(relay_in(&d, &["merge", "t1.csv", "t2.csv"], None).ok());
    // Shards of different sweeps.
    let r = relay_in(&d, &["merge", "t1.csv", "a2.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("another sweep"), "{}", r.stderr);
    // A missing shard.
    let r = relay_in(&d, &["merge", "t1.csv"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("incomplete") && r.stderr.contains("2/2"),
        "{}",
        r.stderr
    );
    // A truncated row.
    let text = std::fs::read_to_string(d.join("t2.csv")).unwrap();
    let cut = text.lines().take(3).collect::<Vec<_>>().join("\n");
    let cut = format!(
        "{}\n",
        &cut[..cut.len() - 40]
            .split(',')
            .take(3)
            .collect::<Vec<_>>()
            .join(",")
    );
    let lines: Vec<&str> = text.lines().collect();
    write(&d, "cut.csv", &format!("{}\n{}\n{cut}", lines[0], lines[1]));
    let r = relay_in(&d, &["merge", "t1.csv", "cut.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("fields, not 14"), "{}", r.stderr);
    // Not a sweep file at all.
    write(&d, "junk.csv", "hello\n");
    let r = relay_in(&d, &["merge", "junk.csv"], None);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("not a relay sweep CSV"), "{}", r.stderr);
}

// 10. import validates every value.

#[test]
fn hostile_import_validates_with_lines() {
    let d = scratch("import");
    let legacy = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/legacy");
    let stations = std::fs::read_to_string(legacy.join("RelayStationsInput.txt")).unwrap();
    let mission = std::fs::read_to_string(legacy.join("MissionInputFile.txt")).unwrap();
    let replace_nth = |text: &str, old: &str, new: &str, nth: usize| -> String {
        let mut seen = 0;
        text.lines()
            .map(|l| {
                if l.trim() == old {
                    seen += 1;
                    if seen == nth + 1 {
                        return new.to_string();
                    }
                }
                l.to_string()
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    let bad = replace_nth(&replace_nth(&stations, "8946.5", "NaN", 0), "1000", "-5", 1);
    write(&d, "st.txt", &bad);
    write(&d, "good_st.txt", &stations);
    write(
        &d,
        "mi.txt",
        &replace_nth(&replace_nth(&mission, "1", "-3", 0), "2", "1.5", 0),
    );
    write(&d, "mi2.txt", &replace_nth(&mission, "2", "1.5", 0));
    let r = relay_in(&d, &["import", "st.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("st.txt:") && r.stderr.contains("NaN"),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("is -5"), "{}", r.stderr);
    assert!(r.stdout.is_empty());
    let r = relay_in(&d, &["import", "good_st.txt", "mi.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("mi.txt:3") && r.stderr.contains("is -3"),
        "{}",
        r.stderr
    );
    let r = relay_in(&d, &["import", "good_st.txt", "mi2.txt"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("mi2.txt:") && r.stderr.contains("1.5"),
        "{}",
        r.stderr
    );
    assert!(
        !r.stderr.contains("good_st.txt"),
        "blames the wrong file: {}",
        r.stderr
    );
}

// 11. Physically invalid results are never silent.

#[test]
fn hostile_invalid_physics_is_reported() {
    let d = scratch("physics");
    let check = |name: &str, text: &str| -> Ran {
        write(&d, name, text);
        relay_in(&d, &["run", name], None)
    };
    // A heavy payload throws its light station onto an orbit through the Earth.
    let r = check(
        "low.relay",
        "station S1 { a: 6700 km, u: 0 deg, mass: 100 kg }\nstation S2 { a: 40000 km, u: 180 deg, mass: 1000 kg }\npayload A { mass: 20 kg, at: S1 }\neject A to S2 after 0 s tof 30000 s\nsimulate\n",
    );
    assert!(
        r.stderr.contains("relay::station_below_surface"),
        "{}",
        r.stderr
    );
    let r = check(
        "escape.relay",
        "station S1 { a: 7000 km, u: 0 deg, mass: 100 kg }\nstation S2 { a: 7100 km, u: 90 deg, mass: 1000 kg }\npayload A { mass: 99 kg, at: S1 }\neject A to S2 after 0 s tof 600 s\nsimulate\n",
    );
    assert!(r.stderr.contains("relay::station_escape"), "{}", r.stderr);
    let r = check("big.relay", "let x = 1e308 km * 10\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("overflows"), "{}", r.stderr);
    let r = check("days.relay", "let x = 1e308 day\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("overflows"), "{}", r.stderr);
    let r = check("mu.relay", "set mu 1e300 km^3/s^2\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("over relay's limit"), "{}", r.stderr);
    let r = check("a.relay", "station S1 { a: 1e308 km, mass: 1 t }\n");
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("beyond relay's limit"), "{}", r.stderr);
    assert!(!r.stderr.contains("NaN"), "{}", r.stderr);
}

// 12. Limits are named.

#[test]
fn hostile_limits_are_named() {
    let d = scratch("limits");
    write(&d, "x.relay", BASE);
    for (text, what) in [
        (
            "network V { spacing: dv, first: 7000 km, dv: 0.1 km/s, count: 2000000, u: 0 deg, mass: 1 t }\n",
            "count",
        ),
        ("set max_iterations 1e7\n", "max_iterations"),
        (
            &format!("{BASE}optimize energy {{ evaluations: 1e9 }}\n"),
            "evaluations",
        ),
    ] {
        write(&d, "l.relay", text);
        let r = relay_in(&d, &["check", "l.relay"], None);
        assert_eq!(r.code, 1, "{text}");
        assert!(
            r.stderr.contains(&format!("{what} is")) && r.stderr.contains("limit of 1000000"),
            "{}",
            r.stderr
        );
    }
    // A seed may be large.
    write(
        &d,
        "seed.relay",
        &format!("{BASE}optimize energy {{ seed: 123456789012, evaluations: 10 }}\n"),
    );
    assert!(relay_in(&d, &["check", "seed.relay"], None).ok());
    let r = relay_in(
        &d,
        &[
            "sweep",
            "x.relay",
            "--vary",
            "tof",
            "--op",
            "A:99999999999999999999",
        ],
        None,
    );
    assert_eq!(r.code, 1);
    assert!(!r.stderr.contains("counts from 1"), "{}", r.stderr);
    for bad in [
        ["--step", "0"],
        ["--step", "nan"],
        ["--shard", "3/2"],
        ["--shard", "a/b"],
    ] {
        let r = relay_in(
            &d,
            &[
                "sweep", "x.relay", "--vary", "tof", "--op", "A", bad[0], bad[1],
            ],
            None,
        );
        assert_eq!(r.code, 2, "{bad:?}: usage errors exit 2");
    }
}

// 13. Syntax positions and unit suggestions.

#[test]
fn hostile_syntax_errors_point_at_the_fault() {
    let d = scratch("syntax");
    let check = |text: &str| -> Ran {
        write(&d, "s.relay", text);
        relay_in(&d, &["check", "s.relay"], None)
    };
    let r = check("let x 1 km\n");
    assert!(
        r.stderr.contains("s.relay:1:7") && r.stderr.contains("expected `=`"),
        "{}",
        r.stderr
    );
    let r = check("let café = 1 km\n");
    assert!(
        r.stderr.contains("s.relay:1:8") && r.stderr.contains("ASCII"),
        "{}",
        r.stderr
    );
    let r = check("limit vrel 0.7 km / s\n");
    assert!(r.stderr.contains("`0.7 km/s`"), "{}", r.stderr);
    let r = check("let s = 2 s\nlimit vrel 0.7 km / s\n");
    assert!(r.ok());
    assert!(r.stderr.contains("relay::spaced_unit"), "{}", r.stderr);
    let r = check("station S1 { a: 8946.5 kms, mass: 1 t }\n");
    assert!(r.stderr.contains("did you mean `km`?"), "{}", r.stderr);
    assert!(!r.stderr.contains("km/s"), "{}", r.stderr);
    let r = check(&format!(
        "{}eject A to S2 after 20268 s speed 0.52 km/s\n",
        BASE.replace("eject A to S2 hohmann\n", "")
    ));
    assert!(
        r.stderr.contains("unexpected `speed`") && !r.stderr.contains("kw_"),
        "{}",
        r.stderr
    );
    // `vrel` is a clause of its own (a prescribed v_rel), not a unit.
    let r = check(&format!(
        "{}eject A to S2 after 20268 s vrel 0.52 km/s\n",
        BASE.replace("eject A to S2 hohmann\n", "")
    ));
    assert!(r.ok(), "{}", r.stderr);
}

// 14. Traffic plans that make no sense are reported.

#[test]
fn hostile_traffic_mistakes_are_reported() {
    let d = scratch("traffic");
    let net = "use std/earth\nnetwork V { spacing: radius, first: 8946.5 km, last: 49653 km, count: 4, u: 45 deg, mass: 1000 kg }\n";
    let check = |line: &str| -> Ran {
        write(&d, "t.relay", &format!("{net}{line}\n"));
        relay_in(&d, &["check", "t.relay"], None)
    };
    let r = check(
        "traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: V1, to: V4, via: [V2, V2] }",
    );
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("lists V2 twice"), "{}", r.stderr);
    let r = check("traffic staggered { raise: 1, descend: 1, mass: 10 kg, from: V4, to: V1 }");
    assert!(
        r.stderr.contains("the `raise` payloads descend"),
        "{}",
        r.stderr
    );
    let r = check("traffic staggered { raise: 1, descend: 1, mass: 2000 kg, from: V1, to: V4 }");
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("not lighter than station"),
        "{}",
        r.stderr
    );
    write(
        &d,
        "p.relay",
        "station S1 { a: 8946.5 km, mass: 10 kg }\npayload A { mass: 20 kg, at: S1 }\n",
    );
    let r = relay_in(&d, &["check", "p.relay"], None);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("not lighter than its station"),
        "{}",
        r.stderr
    );
}

// 15. Smaller things.

#[test]
fn hostile_json_and_environment() {
    let d = scratch("json");
    write(&d, "bad.relay", "station S1 { a: 10 km, mass: 1 t }\n");
    let r = relay_in(&d, &["run", "bad.relay", "--json"], None);
    assert_eq!(r.code, 1);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on failure");
    assert_eq!(j["status"], "error");
    assert_eq!(j["diagnostics"][0]["code"], "relay::range");
    assert_eq!(j["diagnostics"][0]["line"], 1);
    // Warnings are in the JSON of a solved mission.
    write(
        &d,
        "warn.relay",
        &BASE.replace("simulate", "limit vrel 0.1 km/s\nsimulate"),
    );
    let r = relay_in(&d, &["run", "warn.relay", "--json"], None);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "ok");
    assert_eq!(j["diagnostics"][0]["code"], "relay::vrel_limit");
    // Without `simulate`, --json says so like the text output does.
    write(
        &d,
        "nosim.relay",
        "station S1 { a: 8946.5 km, mass: 1 t }\n",
    );
    let r = relay_in(&d, &["run", "nosim.relay", "--json"], None);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["status"], "checked");
    let text = relay_in(&d, &["run", "nosim.relay"], None);
    assert!(text.stdout.starts_with("nothing to do"));
    // A wrong RELAY_STDLIB is an error, not silently ignored.
    write(&d, "std.relay", "use std/earth\n");
    Relay::new()
        .current_dir(&d)
        .env("RELAY_STDLIB", d.join("no_such_folder").to_str().unwrap())
        .args(&["check", "std.relay"])
        .code(1)
        .stderr_has("RELAY_STDLIB")
        .run();
    // Times in messages are rounded.
    write(
        &d,
        "revs.relay",
        &BASE.replace(
            "eject A to S2 hohmann",
            "eject A to S2 after 10.123456789 s tof 100 s revs 4",
        ),
    );
    let r = relay_in(&d, &["run", "revs.relay"], None);
    assert!(r.stderr.contains("t = 10.123 s"), "{}", r.stderr);
}

#[cfg(feature = "rerun")]
#[test]
fn hostile_recordings_write_through_symlinks() {
    let d = scratch("rrd");
    write(&d, "x.relay", BASE);
    write(&d, "real.rrd", "");
    std::os::unix::fs::symlink("real.rrd", d.join("rec.rrd")).unwrap();
    let r = relay_in(&d, &["run", "x.relay", "--rrd", "rec.rrd"], None);
    assert!(r.ok(), "{}", r.stderr);
    assert!(
        std::fs::symlink_metadata(d.join("rec.rrd"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(std::fs::metadata(d.join("real.rrd")).unwrap().len() > 1000);
    // No scratch file is left behind.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn hostile_thousands_of_alike_warnings_are_grouped_in_the_text_and_whole_in_json() {
    // The delta-v network with 1024 payloads each way wrecks its stations: thousands of
    // v_rel and below-surface warnings.
    let d = scratch("grouped");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/spacing_dv.relay"))
        .unwrap()
        .replace("raise: 1, descend: 1", "raise: 1024, descend: 1024");
    write(&d, "big.relay", &text);
    let r = relay_in(&d, &["run", "big.relay"], None);
    assert!(r.ok(), "{}", r.stderr);
    let shown = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("  \u{26a0}"))
        .count();
    assert!(shown <= 10, "{shown} warnings shown");
    assert!(
        r.stderr
            .contains("more warnings like the ones above, by transfer")
    );
    let j = relay_in(&d, &["run", "big.relay", "--json"], None);
    let v: serde_json::Value = serde_json::from_str(&j.stdout).unwrap();
    let all = v["diagnostics"].as_array().unwrap().len();
    assert!(all > 1000, "--json lists every warning: {all}");
}
