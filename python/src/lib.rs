//! The native core of the `relay` Python package: check, run, sample, sweep; the Python
//! layer (`python/relay/__init__.py`) turns its JSON into Python data and exceptions.
//!
//! Every call that solves releases the GIL, so threads and process pools scale.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use relay::driver::{RunOptions, Solved, read_script, run_script_keeping};
use relay::engine::{Scenario, Solution};
use relay::lang::diag::render;
use std::path::{Path, PathBuf};

/// The width diagnostics are rendered at for Python.
const WIDTH: usize = 100;

/// A script to work on: its text, the name diagnostics show, and its path (for `use`);
/// given a path alone, the file is read.
fn source(
    text: Option<String>,
    path: Option<String>,
) -> PyResult<(String, String, Option<PathBuf>)> {
    match (text, path) {
        (Some(t), None) => Ok((t, "<script>".into(), None)),
        (None, Some(p)) => {
            let pb = PathBuf::from(&p);
            let t = read_script(&pb).map_err(PyOSError::new_err)?;
            Ok((t, p, Some(pb)))
        }
        // The text of a script that stands at `path` (its `use` paths resolve from there).
        (Some(t), Some(p)) => Ok((t, p.clone(), Some(PathBuf::from(p)))),
        (None, None) => Err(PyValueError::new_err("give the script's text or its path")),
    }
}

/// A sample step of the exports: finite, at least a millisecond.
fn check_step(step_s: f64) -> PyResult<()> {
    let min = relay::export::MIN_STEP_S;
    if step_s.is_finite() && step_s >= min {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "the sample step is in seconds, at least {min}, not {step_s}"
        )))
    }
}

/// A solved mission: the resolved scenario and its solution.
#[pyclass(frozen, module = "relay._relay")]
struct Mission {
    scenario: Scenario,
    solution: Solution,
}

#[pymethods]
impl Mission {
    /// The names of the stations and payloads, stations first.
    fn bodies(&self) -> Vec<String> {
        relay::export::tracks(&self.scenario, &self.solution)
            .into_iter()
            .map(|t| t.name)
            .collect()
    }

    /// States of `body` at `times_s` (s from t = 0, within the mission), flattened
    /// [x, y, z, vx, vy, vz] per time, km and km/s.
    fn sample(&self, py: Python<'_>, body: &str, times_s: Vec<f64>) -> PyResult<Vec<f64>> {
        let tracks = relay::export::tracks(&self.scenario, &self.solution);
        let Some(track) = tracks.iter().find(|t| t.name == body) else {
            let names: Vec<&str> = tracks.iter().map(|t| t.name.as_str()).collect();
            return Err(PyValueError::new_err(format!(
                "no station or payload `{body}` (the bodies are: {})",
                names.join(", ")
            )));
        };
        let sol = &self.solution;
        let end = sol.mission_time_s;
        py.detach(|| {
            let mut out = Vec::with_capacity(6 * times_s.len());
            for &t in &times_s {
                let s = relay::export::state_at(sol, track, t).ok_or_else(|| {
                    format!("t = {t} s is outside {body}'s trajectory (the mission runs from 0 to {end} s)")
                })?;
                out.extend([s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z]);
            }
            Ok(out)
        })
        .map_err(|e: String| PyValueError::new_err(e))
    }

    /// The solved plan as a `.relay` script.
    fn script(&self) -> String {
        relay::lang::write::to_relay(&self.scenario)
    }

    /// The mission's duration, s.
    #[getter]
    fn mission_time_s(&self) -> f64 {
        self.solution.mission_time_s
    }

    /// Writes CCSDS OEM files into `dir`; returns their paths.
    fn write_oem(&self, py: Python<'_>, dir: String, step_s: f64) -> PyResult<Vec<String>> {
        check_step(step_s)?;
        py.detach(|| {
            relay::export::oem::write_oem(&self.scenario, &self.solution, Path::new(&dir), step_s)
        })
        .map(|v| v.into_iter().map(|p| p.display().to_string()).collect())
        .map_err(PyOSError::new_err)
    }

    /// Writes a CZML document to `path`.
    fn write_czml(&self, py: Python<'_>, path: String, step_s: f64) -> PyResult<()> {
        check_step(step_s)?;
        py.detach(|| {
            relay::export::czml::write_czml(
                &self.scenario,
                &self.solution,
                Path::new(&path),
                step_s,
            )
        })
        .map_err(PyOSError::new_err)
    }
}

/// Checks a script: (diagnostics as JSON, rendered diagnostics, ok).
#[pyfunction]
#[pyo3(signature = (text=None, path=None, overrides=Vec::new()))]
fn check(
    py: Python<'_>,
    text: Option<String>,
    path: Option<String>,
    overrides: Vec<(String, String)>,
) -> PyResult<(String, String, bool)> {
    let (text, name, pb) = source(text, path)?;
    Ok(py.detach(|| {
        let (problems, ok) =
            match relay::lang::check::check_text_with(&name, &text, pb.as_deref(), &overrides) {
                Ok((_, warnings)) => (warnings, true),
                Err(problems) => (problems, false),
            };
        let json = serde_json::to_string(&relay::json::diagnostics(&problems))
            .unwrap_or_else(|_| "[]".into());
        (json, render(&problems, false, WIDTH), ok)
    }))
}

/// Runs a script: (the run's JSON, rendered diagnostics, exit code, the solved mission).
#[pyfunction]
#[pyo3(signature = (text=None, path=None, overrides=Vec::new()))]
fn run(
    py: Python<'_>,
    text: Option<String>,
    path: Option<String>,
    overrides: Vec<(String, String)>,
) -> PyResult<(String, String, i32, Option<Mission>)> {
    let (text, name, pb) = source(text, path)?;
    let o = RunOptions {
        execute: true,
        json: true,
        width: WIDTH,
        overrides,
        ..RunOptions::default()
    };
    let (out, kept) = py.detach(|| {
        let mut keep: Option<Solved> = None;
        let out = run_script_keeping(&name, &text, pb.as_deref(), &o, &mut keep);
        (out, keep)
    });
    let mission = kept.map(|s| Mission {
        scenario: s.program.scenario,
        solution: s.solution,
    });
    Ok((out.stdout, out.stderr, out.code, mission))
}

/// Sweeps one operation as `relay sweep` does: the rows as JSON.
#[pyfunction]
#[pyo3(signature = (op, vary, start, stop, step, text=None, path=None, overrides=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    op: String,
    vary: String,
    start: f64,
    stop: f64,
    step: f64,
    text: Option<String>,
    path: Option<String>,
    overrides: Vec<(String, String)>,
) -> PyResult<String> {
    use relay::optimize::sweep::{Sweeper, Vary, value_range};
    let (text, name, pb) = source(text, path)?;
    let vary = match vary.as_str() {
        "arc" => Vary::Arc,
        "tof" => Vary::Tof,
        "both" => Vary::Both,
        other => {
            return Err(PyValueError::new_err(format!(
                "vary is `arc`, `tof` or `both`, not `{other}`"
            )));
        }
    };
    let result: Result<String, String> = py.detach(|| {
        let (prog, _) =
            relay::lang::check::check_text_with(&name, &text, pb.as_deref(), &overrides)
                .map_err(|p| render(&p, false, WIDTH))?;
        if prog.campaign.is_some() {
            return Err("a sweep varies one operation of one mission, not a campaign".into());
        }
        let scn = &prog.scenario;
        let (pname, n) = match op.split_once(':') {
            Some((p, n)) => (
                p,
                n.parse::<usize>()
                    .map_err(|_| format!("op `{op}`: `{n}` is not an operation number"))?,
            ),
            None => (op.as_str(), 1),
        };
        let p = scn
            .payloads
            .iter()
            .position(|x| x.name == pname)
            .ok_or_else(|| format!("no payload `{pname}` in the script"))?;
        let count = scn.payloads[p].ops.len();
        if n == 0 || n > count {
            return Err(format!(
                "op `{op}`: payload {pname} has operations 1 to {count}"
            ));
        }
        let range = value_range(start, stop, step, (1, 1))?;
        let estimated = relay::engine::estimate(scn)
            .and_then(|e| relay::engine::vrel::resolve_vrel(&e))
            .map_err(|e| e.to_string())?;
        let sweeper = Sweeper::new(&estimated, p, n - 1, vary).map_err(|e| e.to_string())?;
        let values: Vec<(usize, f64)> = range.iter().collect();
        let rows = sweeper.rows(&values).map_err(|e| e.to_string())?;
        serde_json::to_string(&rows).map_err(|e| e.to_string())
    });
    result.map_err(PyValueError::new_err)
}

/// The native module.
#[pymodule]
fn _relay(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Mission>()?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
