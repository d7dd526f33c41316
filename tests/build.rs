//! The test build reuses what the run build built: every crate the two share has the same
//! features in both, so `cargo test --release` after `cargo run --release` compiles only
//! relay's tests and their own dependencies, not the Rerun stack again. A dev-dependency
//! that turns on a feature of a shared crate must have that feature named in
//! `[dependencies]` (Cargo.toml says which and why).

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// Every package of `package`'s tree with the given edge kinds, and its features.
fn features_of(package: &str, edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args([
            // Not offline: on a fresh clone the Python package's crates (a workspace
            // member the run build does not fetch) are fetched here.
            "tree", "--locked", "-p", package, "--prefix", "none",
        ])
        .args(["-e", edges, "-f", "{p}|{f}"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run cargo tree");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let Some((pkg, feats)) = line.split_once('|') else {
            continue;
        };
        let pkg = pkg.trim_end_matches(" (*)").trim().to_string();
        let set = map.entry(pkg).or_default();
        set.extend(
            feats
                .trim_end_matches(" (*)")
                .split(',')
                .filter(|f| !f.trim().is_empty())
                .map(|f| f.trim().to_string()),
        );
    }
    map
}

/// [`features_of`] relay.
fn features(edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    features_of("relay", edges)
}

/// The crates of `other` that `run` also has, with features other than in `run`.
fn changed(
    run: &BTreeMap<String, BTreeSet<String>>,
    other: &BTreeMap<String, BTreeSet<String>>,
) -> Vec<String> {
    run.iter()
        .filter_map(|(pkg, f)| {
            let t = other.get(pkg)?;
            (t != f).then(|| format!("{pkg}: {:?}", t.symmetric_difference(f).collect::<Vec<_>>()))
        })
        .collect()
}

/// The Python package (built by maturin after `cargo test --release`, README "Python")
/// reuses the run build too: it depends on relay with its default features, and pyo3's
/// and numpy's features of shared crates are named in `[dependencies]`.
#[test]
fn regress_the_python_build_changes_no_feature_of_a_shared_crate() {
    let run = features("normal,build");
    let python = features_of("relay-python", "normal,build");
    let changed = changed(&run, &python);
    assert!(
        changed.is_empty(),
        "the Python build would rebuild these crates (and all that depend on them); name their features in [dependencies]:\n{}",
        changed.join("\n")
    );
}

#[test]
fn regress_dev_dependencies_change_no_feature_of_a_shared_crate() {
    let run = features("normal,build");
    let test = features("normal,build,dev");
    let changed: Vec<String> = run
        .iter()
        .filter_map(|(pkg, f)| {
            let t = test.get(pkg)?;
            (t != f).then(|| format!("{pkg}: {:?}", t.difference(f).collect::<Vec<_>>()))
        })
        .collect();
    assert!(
        changed.is_empty(),
        "the test build would rebuild these crates (and all that depend on them) with more features; name them in [dependencies]:\n{}",
        changed.join("\n")
    );
}
