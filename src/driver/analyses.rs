//! The analyses of a solved run (drift, restore, ledger): each computed once, when a
//! report or the JSON first asks for it, and kept in the `Run`.

use super::Run;
use crate::engine::dispersion::{DispersionReport, analyse};
use crate::engine::drift::{DriftRow, drift};
use crate::engine::maintenance::restore::{Ledger, Restore, ledger, restore};
use std::sync::OnceLock;

/// The analyses of a run's solution, computed at most once each.
#[derive(Debug, Default)]
pub struct Analyses {
    drift: OnceLock<Result<Vec<DriftRow>, String>>,
    restore: OnceLock<Result<Restore, String>>,
    ledger: OnceLock<Result<Ledger, String>>,
    dispersion: OnceLock<Result<DispersionReport, String>>,
}

impl Run {
    /// The drift of the plan's throws (the plan solved under `set drift_plan`'s model,
    /// two-body by default, then flown under the mission's, or J2 for a two-body mission);
    /// `None` for a campaign, whose drift is what its cycles show.
    pub fn drift(&self) -> Option<&Result<Vec<DriftRow>, String>> {
        if self.program.campaign.is_some() {
            return None;
        }
        Some(self.analyses.drift.get_or_init(|| {
            drift(&self.program.scenario, self.program.drift_plan).map_err(|e| e.to_string())
        }))
    }

    /// What restoring every station after the mission costs; `None` without a solution.
    pub fn restore(&self) -> Option<&Result<Restore, String>> {
        let sol = self.solution.as_ref()?;
        Some(
            self.analyses
                .restore
                .get_or_init(|| restore(&self.program.scenario, sol).map_err(|e| e.to_string())),
        )
    }

    /// The linear analysis of the throws' errors; `None` without a solution or without a
    /// `dispersion` in the script.
    pub fn dispersion(&self) -> Option<&Result<DispersionReport, String>> {
        let sol = self.solution.as_ref()?;
        let spec = self.program.scenario.dispersion.as_ref()?;
        Some(
            self.analyses.dispersion.get_or_init(|| {
                analyse(&self.program.scenario, sol, spec).map_err(|e| e.to_string())
            }),
        )
    }

    /// The network's propellant against the payloads' own; `None` without a solution.
    pub fn ledger(&self) -> Option<&Result<Ledger, String>> {
        let sol = self.solution.as_ref()?;
        let rest = self.restore()?;
        Some(self.analyses.ledger.get_or_init(|| {
            rest.as_ref().map_err(Clone::clone).map(|r| {
                let maintenance = crate::engine::maintenance::campaign::maintenance_totals(sol);
                let mut l = ledger(&self.program.scenario, sol, r, maintenance);
                if let Some(Ok(d)) = self.dispersion() {
                    crate::engine::maintenance::restore::add_corrections(
                        &mut l,
                        &self.program.scenario,
                        d,
                    );
                }
                l
            })
        }))
    }
}
