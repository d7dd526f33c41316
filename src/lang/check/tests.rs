//! Unit tests of the checker: what a script becomes (units to km, s, kg, rad; lets;
//! traffic; reports; settings), and that every bad value is a diagnostic with its code,
//! all of them in one run.

use super::*;
use crate::lang::code::Code;
use std::f64::consts::PI;

fn ok(text: &str) -> Program {
    match check_text("t.relay", text, None) {
        Ok((p, _)) => p,
        Err(problems) => panic!("{text}\n{problems:?}"),
    }
}

fn errors(text: &str) -> Vec<Problem> {
    match check_text("t.relay", text, None) {
        Ok(_) => panic!("no error in\n{text}"),
        Err(p) => p.into_iter().filter(Problem::is_error).collect(),
    }
}

const TWO: &str = "station S1 { a: 8000 km, mass: 1000 kg }\nstation S2 { a: 9000 km, u: 90 deg, mass: 1000 kg }\n";

#[test]
fn units_become_km_kg_and_rad() {
    let p = ok("station S1 { a: 8946500 m, u: 45 deg, i: 0.5 rad, mass: 1 t }\n");
    let st = &p.scenario.stations[0];
    assert_eq!(st.elements.a_km, 8946.5);
    assert_eq!(st.mass_kg, 1000.0);
    assert_eq!(st.elements.i_rad, 0.5);
    // A circular orbit's argument of latitude is its position: 45 deg = pi/4.
    let u = st.elements.argp_rad + st.elements.nu_rad;
    assert!((u - PI / 4.0).abs() < 1e-15, "{u}");
}

#[test]
fn lets_are_quantities_with_units() {
    let p = ok(&format!("let v = 5 km / 2 s\nlimit vrel v\n{TWO}"));
    assert_eq!(p.scenario.settings.vrel_limit_km_s, Some(2.5));
    let p = ok("let half = 0.5\nlet a = 18000 km * half\nstation S1 { a: a, mass: 1 kg }\n");
    assert_eq!(p.scenario.stations[0].elements.a_km, 9000.0);
}

#[test]
fn ejections_keep_their_timing_for_the_estimator() {
    let p = ok(&format!(
        "{TWO}payload P {{ mass: 10 kg, at: S1 }}\neject P to S2 after 10 min tof hohmann\nsimulate\n"
    ));
    let op = &p.scenario.payloads[0].ops[0];
    assert_eq!(op.target, 1);
    assert_eq!(op.wait, crate::engine::Timing::Seconds(600.0));
    assert_eq!(op.tof, crate::engine::Timing::Hohmann);
    assert!(p.simulate);
    assert_eq!(p.op_origins[0].len(), 1);
}

#[test]
fn traffic_makes_its_payloads_along_the_chain() {
    let p = ok("station S1 { a: 8000 km, mass: 1000 kg }\n\
                station S2 { a: 9000 km, mass: 1000 kg }\n\
                station S3 { a: 10000 km, mass: 1000 kg }\n\
                traffic staggered { raise: 2, descend: 1, mass: 10 kg, from: S1, to: S3 }\n");
    let names: Vec<&str> = p
        .scenario
        .payloads
        .iter()
        .map(|x| x.name.as_str())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
    // Two hops each way: S1 -> S2 -> S3, and back.
    for pl in &p.scenario.payloads {
        assert_eq!(pl.ops.len(), 2, "{}", pl.name);
    }
    assert_eq!(p.scenario.payloads[0].at, 0);
    assert_eq!(p.scenario.payloads[2].at, 2);
}

#[test]
fn reports_are_the_words_of_the_report_set() {
    let p = ok(&format!("{TWO}report costs, drift\n"));
    assert_eq!(p.reports, vec![ReportKind::Costs, ReportKind::Drift]);
    let e = errors(&format!("{TWO}report cost\n"));
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].code, Code::UnknownName);
    assert!(
        e[0].help.as_deref().unwrap_or("").contains("costs"),
        "{:?}",
        e[0].help
    );
}

#[test]
fn every_problem_of_a_script_in_one_run() {
    let e = errors(
        "station S1 { a: 8000 qq, mass: 1000 kg }\n\
         station S2 { a: 9000 km, mass: -1 kg }\n\
         payload P { mass: 10 kg, at: Nowhere }\n",
    );
    assert_eq!(e.len(), 3, "{e:#?}");
    assert!(e.iter().all(|p| p.help.is_some()), "every problem has help");
    assert!(e.iter().any(|p| p.code == Code::UnknownName));
}

#[test]
fn a_name_defined_twice_points_at_both() {
    let e =
        errors("station S1 { a: 8000 km, mass: 1 kg }\nstation S1 { a: 9000 km, mass: 1 kg }\n");
    assert_eq!(e.len(), 1);
    assert_eq!(e[0].code, Code::Duplicate);
    assert!(
        !e[0].extra().is_empty(),
        "the first definition is a second label"
    );
}

#[test]
fn a_misspelt_name_is_suggested() {
    let e = errors(&format!(
        "{TWO}payload Alpha {{ mass: 10 kg, at: S1 }}\neject Alhpa to S2 after 1 s tof 100 s\n"
    ));
    assert_eq!(e.len(), 1);
    assert!(
        e[0].help.as_deref().unwrap_or("").contains("Alpha"),
        "{:?}",
        e[0].help
    );
}

#[test]
fn a_value_of_the_wrong_dimension_is_refused() {
    let e = errors("station S1 { a: 5 s, mass: 1 kg }\n");
    assert_eq!(e.len(), 1);
    assert!(
        matches!(e[0].code, Code::Dimension | Code::Unit),
        "{:?}",
        e[0].code
    );
}

#[test]
fn settings_are_range_checked() {
    for bad in [
        "set tolerance -1 mm\n",
        "set max_iterations 0\n",
        "set mu -1 km^3/s^2\n",
    ] {
        let e = errors(&format!("{bad}{TWO}"));
        assert_eq!(e.len(), 1, "{bad}: {e:#?}");
        assert!(e[0].help.is_some(), "{bad}");
    }
    let p = ok(&format!("set tolerance 2 mm\nset gravity j2\n{TWO}"));
    assert_eq!(p.scenario.settings.tolerance_km, 2e-6);
    assert_eq!(
        p.scenario.settings.gravity,
        crate::engine::scenario::GravityModel::J2
    );
}

#[test]
fn overrides_keep_the_constants_unit_and_must_name_a_constant() {
    let text = "let r = 8000 km\nstation S1 { a: r, mass: 1 kg }\n";
    let run = |o: &[(&str, &str)]| {
        let o: Vec<(String, String)> = o
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect();
        check_text_with("t.relay", text, None, &o)
    };
    let (p, _) = run(&[("r", "8500 km")]).unwrap();
    assert_eq!(p.scenario.stations[0].elements.a_km, 8500.0);
    assert!(run(&[("r", "3 s")]).is_err(), "a time for a length");
    assert!(run(&[("nothing", "1 km")]).is_err(), "no such constant");
}
