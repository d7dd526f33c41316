//! The native core of the `relay` Python package: check, run, sample, sweep; the Python
//! layer (`python/relay/__init__.py`) turns its JSON into Python data and exceptions.
//!
//! Every call that solves releases the GIL, so threads and process pools scale.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use relay::driver::present::{self, Style};
use relay::driver::{self, Failure, RunOptions, Source, SweepSpec, read_script};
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
    driver::mission::check_step(step_s).map_err(PyValueError::new_err)
}

/// A solved mission: the resolved scenario and its solution.
#[pyclass(frozen, module = "relay._relay")]
struct Mission(driver::Mission);

#[pymethods]
impl Mission {
    /// The names of the stations and payloads, stations first.
    fn bodies(&self) -> Vec<String> {
        self.0.bodies()
    }

    /// States of `body` at `times_s` (s from t = 0, within the mission), flattened
    /// [x, y, z, vx, vy, vz] per time, km and km/s.
    fn sample(&self, py: Python<'_>, body: &str, times_s: Vec<f64>) -> PyResult<Vec<f64>> {
        py.detach(|| self.0.sample(body, &times_s))
            .map_err(PyValueError::new_err)
    }

    /// The solved plan as a `.relay` script.
    fn script(&self) -> String {
        self.0.script()
    }

    /// The mission's duration, s.
    #[getter]
    fn mission_time_s(&self) -> f64 {
        self.0.solution.mission_time_s
    }

    /// Writes CCSDS OEM files into `dir`; returns their paths.
    fn write_oem(&self, py: Python<'_>, dir: String, step_s: f64) -> PyResult<Vec<String>> {
        check_step(step_s)?;
        py.detach(|| self.0.write_oem(Path::new(&dir), step_s))
            .map(|v| v.into_iter().map(|p| p.display().to_string()).collect())
            .map_err(PyOSError::new_err)
    }

    /// Writes a CZML document to `path`; a `step_s` of None is the default sampling (by
    /// each body's own orbit).
    #[pyo3(signature = (path, step_s=None))]
    fn write_czml(&self, py: Python<'_>, path: String, step_s: Option<f64>) -> PyResult<()> {
        py.detach(|| self.0.write_czml(Path::new(&path), step_s))
            .map_err(PyOSError::new_err)
    }
}

/// The driver's view of a script given to Python.
fn as_source<'a>(
    name: &'a str,
    text: &'a str,
    path: Option<&'a Path>,
    overrides: &'a [(String, String)],
) -> Source<'a> {
    Source {
        name,
        text,
        path,
        overrides,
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
        let src = as_source(&name, &text, pb.as_deref(), &overrides);
        let (problems, ok) = match driver::check(&src) {
            Ok(c) => (c.notes, true),
            Err(Failure::Problems(p)) => (p, false),
            Err(Failure::Plain(m) | Failure::Usage(m)) => {
                return ("[]".into(), format!("error: {m}\n"), false);
            }
        };
        let json = present::diagnostics_json(&problems);
        (json, render(&problems, false, WIDTH), ok)
    }))
}

/// Runs a script: (the run's JSON, rendered diagnostics, exit code, the solved mission);
/// `samples` flies a Monte Carlo of its `dispersion` (from `seed`, only `shard` (k, n)).
#[pyfunction]
#[pyo3(signature = (text=None, path=None, overrides=Vec::new(), samples=None, seed=1, shard=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    text: Option<String>,
    path: Option<String>,
    overrides: Vec<(String, String)>,
    samples: Option<usize>,
    seed: u64,
    shard: Option<(usize, usize)>,
) -> PyResult<(String, String, i32, Option<Mission>)> {
    let (text, name, pb) = source(text, path)?;
    if samples == Some(0) || samples.is_some_and(|n| n > MAX_SAMPLES) {
        return Err(PyValueError::new_err(format!(
            "samples must be from 1 to {MAX_SAMPLES}"
        )));
    }
    if let Some((k, n)) = shard
        && (k == 0 || k > n)
    {
        return Err(PyValueError::new_err(format!(
            "shard ({k}, {n}) is not one of (1, n) .. (n, n)"
        )));
    }
    let options = RunOptions {
        samples: samples.map(|samples| driver::SampleOptions {
            samples,
            seed,
            shard,
        }),
        ..RunOptions::default()
    };
    let style = Style {
        json: true,
        width: WIDTH,
        ..Style::default()
    };
    let (out, mission) = py.detach(|| {
        let src = as_source(&name, &text, pb.as_deref(), &overrides);
        let result = driver::run(&src, &options);
        let out = present::outcome(&result, style);
        let mission = result.ok().and_then(driver::Mission::of).map(Mission);
        (out, mission)
    });
    Ok((out.stdout, out.stderr, out.code, mission))
}

/// The largest Monte Carlo one run may fly.
const MAX_SAMPLES: usize = driver::MAX_SAMPLES;

/// Joins Monte Carlo shards (each a run's JSON text) as `relay merge` does.
#[pyfunction]
fn merge_monte_carlo(shards: Vec<String>) -> PyResult<String> {
    let named: Vec<(String, String)> = shards
        .into_iter()
        .enumerate()
        .map(|(k, t)| (format!("shard {}", k + 1), t))
        .collect();
    driver::merge_monte_carlo(&named)
        .map(|v| v.to_string())
        .map_err(PyValueError::new_err)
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
    use relay::driver::sweep::Vary;
    use relay::lang::keyword::Keyword;
    let (text, name, pb) = source(text, path)?;
    let vary = Vary::parse(&vary).ok_or_else(|| {
        PyValueError::new_err(format!(
            "vary is one of {}, not `{vary}`",
            Vary::words().join(", ")
        ))
    })?;
    let spec = SweepSpec {
        op,
        vary,
        from: start,
        to: stop,
        step,
        shard: (1, 1),
    };
    let result: Result<String, String> = py.detach(|| {
        let src = as_source(&name, &text, pb.as_deref(), &overrides);
        let sw = driver::sweep(&src, &spec).map_err(|f| f.render(false, WIDTH))?;
        let values: Vec<(usize, f64)> = sw.range.iter().collect();
        let rows = sw.rows(&values)?;
        serde_json::to_string(&rows).map_err(|e| e.to_string())
    });
    result.map_err(PyValueError::new_err)
}

/// Runs the mission tests under `paths` as `relay test` does: the results as JSON.
#[pyfunction]
#[pyo3(signature = (paths, bless=false, rtol=None, atol=None, filter=None, jobs=0))]
fn test(
    py: Python<'_>,
    paths: Vec<String>,
    bless: bool,
    rtol: Option<f64>,
    atol: Option<f64>,
    filter: Option<String>,
    jobs: usize,
) -> PyResult<String> {
    for (name, t) in [("rtol", rtol), ("atol", atol)] {
        if let Some(v) = t
            && !(v >= 0.0 && v.is_finite())
        {
            return Err(PyValueError::new_err(format!(
                "{name} is a number of zero or more, not {v}"
            )));
        }
    }
    let o = driver::TestOptions {
        rtol,
        atol,
        bless,
        filter,
        jobs,
    };
    let paths: Vec<PathBuf> = paths.into_iter().map(PathBuf::from).collect();
    let results = py
        .detach(|| driver::test(&paths, &o))
        .map_err(PyOSError::new_err)?;
    serde_json::to_string(&results).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The native module.
#[pymodule]
fn _relay(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Mission>()?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(test, m)?)?;
    m.add_function(wrap_pyfunction!(merge_monte_carlo, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
