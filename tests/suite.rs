//! relay's integration tests as one binary (linked once, not once per file): each module
//! is a file of this folder, run with `cargo test --release`; one module alone with
//! `cargo test --release --test suite MODULE::` (`golden::`, `viz::`, ...). The real
//! binary is run through one builder, `builder::Relay`; tests/README.md says how.

#[path = "common/builder.rs"]
mod builder;
#[path = "common/mod.rs"]
mod common;
#[path = "common/kepler.rs"]
mod kepler;

#[path = "astro.rs"]
mod astro;
#[path = "book.rs"]
mod book;
#[path = "build.rs"]
mod build;
#[path = "dispersion.rs"]
mod dispersion;
#[path = "engine.rs"]
mod engine;
#[path = "export.rs"]
mod export;
#[path = "finite.rs"]
mod finite;
#[path = "fmt.rs"]
mod fmt;
#[path = "forces.rs"]
mod forces;
#[path = "fuzz.rs"]
mod fuzz;
#[path = "golden.rs"]
mod golden;
#[path = "hostile.rs"]
mod hostile;
#[path = "j2.rs"]
mod j2;
#[path = "layout.rs"]
mod layout;
#[path = "lsp.rs"]
mod lsp;
#[path = "maintenance.rs"]
mod maintenance;
#[path = "mission_tests.rs"]
mod mission_tests;
#[path = "network.rs"]
mod network;
#[path = "optimize.rs"]
mod optimize;
#[path = "readme.rs"]
mod readme;
#[path = "repl.rs"]
mod repl;
#[path = "sizing.rs"]
mod sizing;
#[path = "sweep.rs"]
mod sweep;
/// The Tether Boost Facility against sums written in the test.
#[path = "tether.rs"]
mod tether;
#[path = "tether_dispersion.rs"]
mod tether_dispersion;
#[path = "tether_network.rs"]
mod tether_network;
#[path = "viz.rs"]
mod viz;
#[path = "vrel.rs"]
mod vrel;
