//! Parsing and checking a script of 10,000 statements.

use criterion::{Criterion, criterion_group, criterion_main};
use std::fmt::Write;
use std::hint::black_box;

fn big_script() -> String {
    let mut s = String::from("use std/earth\n");
    let n = 2000;
    for k in 0..n {
        let _ = writeln!(
            s,
            "station S{k} {{ a: {} km, u: 45 deg, mass: 1000 kg }}",
            8000 + k
        );
    }
    for k in 0..n {
        let _ = writeln!(s, "payload P{k} {{ mass: 10 kg, at: S{k} }}");
        let _ = writeln!(s, "let x{k} = {k} km + 2 m");
        let _ = writeln!(s, "eject P{k} to S{} after 100 s tof 2 h", (k + 1) % n);
        let _ = writeln!(s, "set tolerance 1 mm");
    }
    s
}

fn bench_parse(c: &mut Criterion) {
    let text = big_script();
    assert_eq!(text.lines().count(), 10_001);
    assert!(relay::lang::check::check_text("big.relay", &text, None).is_ok());
    c.bench_function("parse_and_check_10000_statements", |b| {
        b.iter(|| relay::lang::check::check_text("big.relay", black_box(&text), None).is_ok())
    });
}

criterion_group!(benches, bench_parse);
criterion_main!(benches);
