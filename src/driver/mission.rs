//! A solved mission kept for later questions (the Python package's `Mission`): its bodies,
//! their states at any time of the mission, its script, and its exports.

use super::Run;
use crate::engine::{Scenario, Solution};
use std::path::{Path, PathBuf};

/// The resolved scenario of a run and its solution.
#[derive(Debug, Clone)]
pub struct Mission {
    /// The scenario as solved.
    pub scenario: Scenario,
    /// Its solution.
    pub solution: Solution,
}

impl Mission {
    /// The mission of a run that solved one.
    pub fn of(run: Run) -> Option<Self> {
        Some(Self {
            solution: run.solution?,
            scenario: run.program.scenario,
        })
    }

    /// The names of the stations and payloads, stations first.
    pub fn bodies(&self) -> Vec<String> {
        crate::export::tracks(&self.scenario, &self.solution)
            .into_iter()
            .map(|t| t.name)
            .collect()
    }

    /// The states of `body` at `times_s` (s from t = 0, within the mission), flattened
    /// `[x, y, z, vx, vy, vz]` per time, km and km/s.
    pub fn sample(&self, body: &str, times_s: &[f64]) -> Result<Vec<f64>, String> {
        let tracks = crate::export::tracks(&self.scenario, &self.solution);
        let Some(track) = tracks.iter().find(|t| t.name == body) else {
            let names: Vec<&str> = tracks.iter().map(|t| t.name.as_str()).collect();
            return Err(format!(
                "no station or payload `{body}` (the bodies are: {})",
                names.join(", ")
            ));
        };
        let end = self.solution.mission_time_s;
        let mut out = Vec::with_capacity(6 * times_s.len());
        for &t in times_s {
            let s = crate::export::state_at(&self.solution, track, t).ok_or_else(|| {
                format!(
                    "t = {t} s is outside {body}'s trajectory (the mission runs from 0 to {end} s)"
                )
            })?;
            out.extend([
                s.r_km.x, s.r_km.y, s.r_km.z, s.v_km_s.x, s.v_km_s.y, s.v_km_s.z,
            ]);
        }
        Ok(out)
    }

    /// The solved plan as a `.relay` script.
    pub fn script(&self) -> String {
        crate::lang::write::to_relay(&self.scenario)
    }

    /// Writes CCSDS OEM files into `dir`, sampled every `step_s`; returns their paths.
    pub fn write_oem(&self, dir: &Path, step_s: f64) -> Result<Vec<PathBuf>, String> {
        check_step(step_s)?;
        crate::export::oem::write_oem(&self.scenario, &self.solution, dir, step_s, &[])
    }

    /// Writes a CZML document to `path`, sampled every `step_s` (None: by each body's own
    /// orbit, within the document's size budget).
    pub fn write_czml(&self, path: &Path, step_s: Option<f64>) -> Result<(), String> {
        if let Some(step_s) = step_s {
            check_step(step_s)?;
        }
        let step_s = step_s.unwrap_or(0.0);
        crate::export::czml::write_czml(&self.scenario, &self.solution, path, step_s)
    }
}

/// A sample step of the exports: finite, at least a millisecond.
pub fn check_step(step_s: f64) -> Result<(), String> {
    let min = crate::export::MIN_STEP_S;
    if step_s.is_finite() && step_s >= min {
        Ok(())
    } else {
        Err(format!(
            "the sample step is in seconds, at least {min}, not {step_s}"
        ))
    }
}
