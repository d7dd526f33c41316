//! The files and streams a run writes: Rerun recordings, the scripts of a Pareto front,
//! and the check of every output path before any work.

use super::{RerunSink, RunOptions};
use crate::engine::Solution;
use crate::engine::dispersion::{DispersionReport, MonteCarlo};
use crate::lang::check::Program;
use std::path::{Path, PathBuf};

/// A run's dispersion analysis and its Monte Carlo, for the figures and recordings.
pub type DispersionOf<'a> = Option<(&'a DispersionReport, Option<&'a MonteCarlo>)>;

/// Sends the solution (with its Monte Carlo's cloud, if any) to the Rerun sinks.
pub fn record(
    sinks: &[RerunSink],
    prog: &Program,
    sol: &Solution,
    dispersion: DispersionOf,
) -> Result<(), String> {
    #[cfg(feature = "rerun")]
    {
        use crate::viz::recording::{Sink, log, log_cloud, open};
        let cloud = dispersion.and_then(|(d, mc)| Some((d, mc?)));
        for s in sinks {
            // Rerun writes its own file: into a scratch file, then placed by our rules.
            let (sink, place) = match s {
                RerunSink::File(p) => {
                    let scratch = crate::files::scratch_for(p);
                    (Sink::File(scratch.clone()), Some((scratch, p)))
                }
                RerunSink::Spawn => (Sink::Spawn, None),
                RerunSink::Connect(u) => (Sink::Connect(u.clone()), None),
            };
            let logged = open(&prog.scenario, sol, &sink, cloud.is_some()).and_then(|rec| {
                if let Some((d, mc)) = cloud {
                    log_cloud(&rec, &prog.scenario, sol, d, mc)?;
                }
                log(
                    &rec,
                    &prog.scenario,
                    sol,
                    &crate::report::convergence(&prog.scenario, sol, false),
                )
            });
            if let Some((scratch, target)) = place {
                if let Err(e) = logged {
                    let _ = std::fs::remove_file(&scratch);
                    return Err(e);
                }
                crate::files::place(&scratch, target)
                    .map_err(|e| format!("cannot write `{}`: {e}", target.display()))?;
            } else {
                logged?;
            }
        }
        Ok(())
    }
    #[cfg(not(feature = "rerun"))]
    {
        let _ = (prog, sol, dispersion);
        if sinks.is_empty() {
            Ok(())
        } else {
            Err("this relay was built without the `rerun` feature".into())
        }
    }
}

fn write_figure(dir: &Path, name: &str, svg: &str) -> Result<PathBuf, String> {
    let path = dir.join(name);
    crate::files::write_whole(&path, svg)
        .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    Ok(path)
}

/// Checks every output path of a run before any work: writable, not a folder, not an input.
pub(super) fn check_outputs(
    o: &RunOptions,
    inputs: &[PathBuf],
    front: bool,
    scn: &crate::engine::Scenario,
) -> Result<(), String> {
    if let Some(out) = &o.out {
        if front {
            check_front_dir(out, inputs)?;
        } else {
            crate::files::check_output(out, inputs)?;
        }
    }
    if let Some(dir) = &o.oem_dir {
        let names = crate::export::oem::file_names(scn);
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        crate::files::check_output_dir(dir, &names, inputs)?;
    }
    if let Some(p) = &o.czml {
        crate::files::check_output(p, inputs)?;
    }
    if let Some(p) = &o.samples_out {
        crate::export::samples::check_format(p)?;
        crate::files::check_output(p, inputs)?;
    }
    for sink in &o.rerun {
        if let RerunSink::File(p) = sink {
            crate::files::check_output(p, inputs)?;
        }
    }
    if let Some(dir) = &o.plot_dir {
        crate::files::check_output_dir(
            dir,
            &["trajectory.svg", "vrel.svg", "campaign.svg", "tether.svg"],
            inputs,
        )?;
        for i in inputs {
            if crate::files::identity(i).parent() == Some(crate::files::identity(dir).as_path())
                && i.extension().is_some_and(|e| e == "svg")
            {
                return Err(format!(
                    "refusing to write figures into `{}`: it holds `{}`, an input of this run",
                    dir.display(),
                    i.display()
                ));
            }
        }
    }
    Ok(())
}

/// Whether `name` is one of the files a Pareto front's `--out DIR` holds.
fn is_front_file(name: &str) -> bool {
    name.strip_prefix("point_")
        .and_then(|r| r.strip_suffix(".relay"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// The files of an earlier front in `dir`; an error if it holds anything else.
fn front_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(out);
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if !is_front_file(&name) {
            return Err(format!(
                "refusing to write a Pareto front into `{}`: it holds `{name}`, which is not a point of a front; choose an empty folder or one an earlier front was written to",
                dir.display()
            ));
        }
        out.push(e.path());
    }
    out.sort();
    Ok(out)
}

/// Checks a Pareto front's folder: creatable, holding nothing but an earlier front's
/// points, none of them an input of this run.
fn check_front_dir(dir: &Path, inputs: &[PathBuf]) -> Result<(), String> {
    crate::files::check_output_dir(dir, &[], inputs)?;
    for p in front_files(dir)? {
        crate::files::check_output(&p, inputs)?;
    }
    Ok(())
}

/// Writes one script per plan of a Pareto front into `dir` (`point_01.relay`, ...); the
/// points of an earlier front that this one does not have are removed, so the folder
/// holds this front only.
pub(super) fn write_front(
    dir: &Path,
    prog: &Program,
    plans: &[crate::engine::Scenario],
) -> Result<(), String> {
    crate::files::make_output_dir(dir)?;
    let stale = front_files(dir)?;
    let width = plans.len().to_string().len().max(2);
    let mut written = Vec::with_capacity(plans.len());
    for (k, (plan, p)) in plans.iter().zip(&prog.front).enumerate() {
        let path = dir.join(format!("point_{:0width$}.relay", k + 1));
        written.push(path.clone());
        let script = format!(
            "# Point {} of {} of the Pareto front: mission time {:.2} s, cost {:.6e}.\n{}\nsimulate\nreport costs, stations\n",
            k + 1,
            plans.len(),
            p.mission_time_s,
            p.cost,
            crate::lang::write::to_relay(plan)
        );
        crate::files::write_whole(&path, &script)
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
    }
    for old in stale.iter().filter(|p| !written.contains(p)) {
        std::fs::remove_file(old)
            .map_err(|e| format!("cannot remove the earlier point `{}`: {e}", old.display()))?;
    }
    Ok(())
}

/// Writes the SVG figures of a solution into `dir`: a maintained campaign is drawn beside
/// the same campaign left alone, and a Pareto front as `pareto.svg`.
pub(super) fn figures(
    prog: &Program,
    sol: &Solution,
    dispersion: DispersionOf,
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    use crate::engine::maintenance::campaign::{CampaignSpec, Trigger};
    use crate::engine::maintenance::cycles::run_campaign;
    let unmaintained = match &prog.campaign {
        Some((spec, _))
            if spec
                .maintain
                .as_ref()
                .is_some_and(|m| m.trigger != Trigger::Never) =>
        {
            let bare = CampaignSpec {
                maintain: None,
                ..spec.clone()
            };
            run_campaign(&prog.scenario, &bare).ok().map(|c| c.solution)
        }
        _ => None,
    };
    let mut files = crate::viz::plot::write_all(&prog.scenario, sol, unmaintained.as_ref(), dir)?;
    if !prog.front.is_empty() {
        let what = prog
            .optimize
            .as_ref()
            .map_or("energy", |x| x.0.objective.name());
        let svg = crate::viz::pareto_plot::pareto_svg(&prog.front, what)?;
        files.push(write_figure(dir, "pareto.svg", &svg)?);
    }
    if let Some((d, mc)) = dispersion {
        // With navigation errors, the corrected ellipses as they would be with every state
        // known exactly, beside them.
        let known = match &prog.scenario.dispersion {
            Some(spec) if spec.has_navigation() && spec.correction.is_some() => {
                let exact = crate::engine::dispersion::DispersionSpec {
                    navigation: None,
                    station_navigation: Vec::new(),
                    payload_navigation: Vec::new(),
                    ..spec.clone()
                };
                crate::engine::dispersion::analyse(&prog.scenario, sol, &exact).ok()
            }
            _ => None,
        };
        let svg = crate::viz::dispersion_plot::ellipses_svg(&prog.scenario, d, known.as_ref())?;
        files.push(write_figure(dir, "dispersion.svg", &svg)?);
        if let Some(mc) = mc {
            let svg = crate::viz::dispersion_plot::histograms_svg(&prog.scenario, d, mc)?;
            files.push(write_figure(dir, "dispersion_samples.svg", &svg)?);
        }
    }
    Ok(files)
}
