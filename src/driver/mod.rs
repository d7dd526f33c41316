//! The driver, the one API every front end uses: `check` a script, `run` it (optimize,
//! solve, analyse, write what was asked for) or prepare a `sweep`, each returning data;
//! `present` turns a run into text or JSON.
//!
//! ```
//! use relay::driver::{self, RunOptions, Source};
//!
//! let text = "station S1 { a: 8000 km, mass: 1000 kg }\n\
//!             station S2 { a: 9000 km, u: 60 deg, mass: 1000 kg }\n\
//!             payload P { mass: 10 kg, at: S1 }\n\
//!             eject P to S2 after hohmann tof hohmann\n\
//!             simulate\n";
//! let source = Source::text("mission.relay", text);
//! let checked = driver::check(&source).unwrap();
//! assert_eq!(checked.program.scenario.payloads.len(), 1);
//! let run = driver::run(&source, &RunOptions::default()).unwrap();
//! assert_eq!(run.solution.unwrap().events.len(), 2); // the throw and the catch
//! let shown = driver::present::outcome(&driver::run(&source, &RunOptions::default()), Default::default());
//! assert!(shown.stdout.contains("energy [km2/s2]"));
//! ```

use crate::engine::{Scenario, Solution};
use crate::lang::check::Program;
use crate::lang::diag::{Problem, render};
use std::path::{Path, PathBuf};

mod analyses;
mod expect;
mod merge;
/// A solved mission kept for later questions (the Python package's `Mission`): its bodies,
/// their states at any time of the mission, its script, and its exports.
pub mod mission;
mod outputs;
mod phases;
/// How a run is shown: its text reports, its JSON, the `ok:` line of a check, the script of a
/// solved plan, and the `Printout` (stdout, stderr, exit code) a front end prints.
pub mod present;
/// A sensitivity sweep of one operation, prepared once for every front end.
pub mod sweep;
/// `relay test`.
pub mod testing;
mod tether_warnings;
mod warnings;

/// Stopping long work (Ctrl-C in the REPL, an edit in the language server).
pub use crate::astro::interrupt;
pub use crate::engine::dispersion::monte_carlo::MAX_SAMPLES;
pub use crate::engine::dispersion::{MonteCarlo, SampleOptions};
pub use analyses::Analyses;
pub use expect::Measured;
pub use merge::merge_monte_carlo;
pub use mission::Mission;
pub use outputs::record;
pub use phases::{Optimization, solve_program};
pub use present::{Printout, render_report};
pub use sweep::{Sweep, SweepSpec, sweep};
pub use testing::{Blessed, Reason, ScriptResult, TestOptions, Verdict, test};
pub(crate) use warnings::{engine_problem, warnings};

/// A script to check or run: its name in diagnostics, its text, the file it came from
/// (for `use` of relative paths and so that outputs never overwrite it) and `let`
/// constants given other values.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    /// The name diagnostics show.
    pub name: &'a str,
    /// The script.
    pub text: &'a str,
    /// The file it was read from.
    pub path: Option<&'a Path>,
    /// `let` constants given other values: name and expression (`0.6 km/s`).
    pub overrides: &'a [(String, String)],
}

impl<'a> Source<'a> {
    /// A script that is not a file.
    pub fn text(name: &'a str, text: &'a str) -> Self {
        Self {
            name,
            text,
            path: None,
            overrides: &[],
        }
    }
}

/// Reads a script file with the limits every front end applies (size, text, no device).
pub fn read_script(path: &Path) -> Result<String, String> {
    crate::files::read_source(path).map_err(|e| e.to_string())
}

/// How a run runs, and what it writes besides its result.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Show a progress bar for long optimizations and a spinner for J2 solves.
    pub progress: bool,
    /// Write the solved (optimized) plan as a script here.
    pub out: Option<PathBuf>,
    /// Rerun recordings to make of the solution.
    pub rerun: Vec<RerunSink>,
    /// Write SVG figures of the solution into this folder.
    pub plot_dir: Option<PathBuf>,
    /// Write CCSDS OEM ephemerides into this folder.
    pub oem_dir: Option<PathBuf>,
    /// Write a CZML document here.
    pub czml: Option<PathBuf>,
    /// The sample step of the OEM and CZML, s (0: the default: 60 s for the OEM; for the
    /// CZML a spacing by each body's own orbit, see `export::czml::CZML_SAMPLES`).
    pub sample_step_s: f64,
    /// Fly a Monte Carlo of the script's `dispersion` with these samples.
    pub samples: Option<SampleOptions>,
    /// Write every sample's every catch here (Parquet or CSV).
    pub samples_out: Option<PathBuf>,
}

impl RunOptions {
    /// Whether the run writes anything that needs the solution.
    fn writes(&self) -> bool {
        self.out.is_some()
            || !self.rerun.is_empty()
            || self.plot_dir.is_some()
            || self.oem_dir.is_some()
            || self.czml.is_some()
    }
}

/// Where a Rerun recording goes (also without the `rerun` feature, to report it).
#[derive(Debug, Clone)]
pub enum RerunSink {
    /// An .rrd file.
    File(PathBuf),
    /// A viewer started now.
    Spawn,
    /// A running viewer.
    Connect(String),
}

/// Why a check or a run failed.
#[derive(Debug, Clone)]
pub enum Failure {
    /// Diagnostics at places in the script (with the warnings found before them).
    Problems(Vec<Problem>),
    /// A failure that is not about a place in the script (an output path, a viewer).
    Plain(String),
    /// Command-line options that cannot work with this script (exit code 2).
    Usage(String),
}

impl Failure {
    /// The failure as a terminal shows it.
    pub fn render(&self, color: bool, width: usize) -> String {
        match self {
            Failure::Problems(p) => render(p, color, width),
            Failure::Plain(m) | Failure::Usage(m) => format!("error: {m}\n"),
        }
    }
}

/// A checked script.
pub struct Checked {
    /// The program.
    pub program: Program,
    /// Its warnings.
    pub notes: Vec<Problem>,
}

/// What one run did: the program (its scenario the resolved, optimized one), the
/// solution, the analyses of it (each computed once, when first asked for), the
/// optimization, the notes and what was written.
pub struct Run {
    /// The checked program; after a solve its scenario is the one solved.
    pub program: Program,
    /// Warnings, in the order found.
    pub notes: Vec<Problem>,
    /// The solution; `None` when the script asks for nothing (no `simulate`, report,
    /// optimization or output).
    pub solution: Option<Solution>,
    /// The optimization, when the script has one.
    pub optimization: Option<Optimization>,
    /// The plans of a Pareto front, in the front's order.
    pub front_plans: Vec<Scenario>,
    /// Drift, restore and ledger of the solution.
    pub analyses: Analyses,
    /// What the run wrote: one line each ("wrote ...").
    pub wrote: Vec<String>,
    /// The figures `plot_dir` received (with a note when not every station has one).
    pub figures: Option<(Vec<PathBuf>, Option<String>)>,
    /// The Monte Carlo of the `dispersion`, when `RunOptions::samples` asked for one.
    pub monte_carlo: Option<MonteCarlo>,
    /// What `optimize corrections` chose (its schedule is the dispersion's from then on).
    pub correction_search: Option<crate::engine::dispersion::search::SearchResult>,
}

/// Checks a script.
pub fn check(src: &Source) -> Result<Checked, Failure> {
    crate::lang::check::check_text_with(src.name, src.text, src.path, src.overrides)
        .map(|(program, notes)| Checked { program, notes })
        .map_err(Failure::Problems)
}

/// Checks, optimizes (when the script says so), solves and analyses a script, and writes
/// what `o` asks for.
pub fn run(src: &Source, o: &RunOptions) -> Result<Run, Failure> {
    let Checked { program, notes } = check(src)?;
    run_checked(program, notes, src.path, o)
}

/// [`run`] of a program already checked (the REPL's session); `path` is the script's
/// file, which no output may overwrite.
pub fn run_checked(
    program: Program,
    mut notes: Vec<Problem>,
    path: Option<&Path>,
    o: &RunOptions,
) -> Result<Run, Failure> {
    let mut inputs = program.inputs.clone();
    inputs.extend(path.map(Path::to_path_buf));
    let front = program.optimize.as_ref().is_some_and(|x| x.0.pareto_time);
    outputs::check_outputs(o, &inputs, front, &program.scenario).map_err(Failure::Plain)?;
    let mut run = Run {
        program,
        notes: Vec::new(),
        solution: None,
        optimization: None,
        front_plans: Vec::new(),
        analyses: Analyses::default(),
        wrote: Vec::new(),
        figures: None,
        monte_carlo: None,
        correction_search: None,
    };
    let p = &run.program;
    if !p.simulate && !o.writes() && p.reports.is_empty() && p.optimize.is_none() {
        run.notes = notes;
        return Ok(run);
    }
    if let Some(opt) = phases::optimize(&mut run.program, o)? {
        run.front_plans = opt.1;
        run.optimization = Some(opt.0);
    }
    let (solution, found) = phases::solve(&mut run.program, o.progress).map_err(|p| {
        notes.push(p);
        Failure::Problems(std::mem::take(&mut notes))
    })?;
    notes.extend(found);
    run.notes = notes;
    run.solution = Some(solution);
    phases::search_corrections(&mut run)?;
    if let Some(samples) = &o.samples {
        let out = o.samples_out.as_deref();
        run.monte_carlo = Some(phases::monte_carlo(&run, samples, out, o.progress)?);
    }
    run.notes.extend(warnings::pickup(&run));
    run.notes.extend(warnings::release(&run));
    run.notes.extend(warnings::linear_disagrees(&run));
    phases::write(&mut run, o)?;
    let failed = expect::failures(&run);
    run.notes.extend(failed);
    run.notes.extend(expect::unchecked(&run));
    Ok(run)
}
