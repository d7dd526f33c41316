//! The phases of a run, each a function: optimize, solve (with the diagnostics of a
//! failure), and write what the options ask for (recordings, exports, figures, scripts).

use super::{Failure, Run, RunOptions};
use crate::engine::dispersion::DispersionReport;
use crate::engine::{EngineError, Scenario, Solution, estimate};
use crate::lang::check::{Origin, Program};
use crate::lang::code::Code;
use crate::lang::diag::Problem;
use std::time::Instant;

/// What an optimization did, for the reports and the JSON.
pub struct Optimization {
    /// The search's result.
    pub outcome: crate::optimize::Search,
    /// What it minimized.
    pub objective: crate::optimize::Objective,
    /// Wall time of the search, s.
    pub elapsed_s: f64,
    /// Network design: each station's scripted a, km, and mass, kg.
    pub scripted: Option<Vec<(f64, f64)>>,
}

/// The scenario with every wait and tof in seconds, prescribed-v_rel tofs solved.
fn resolved(prog: &Program) -> Result<Scenario, Failure> {
    estimate(&prog.scenario)
        .and_then(|e| crate::engine::vrel::resolve_vrel(&e))
        .map_err(|e| Failure::Problems(vec![super::engine_problem(prog, &e)]))
}

/// Runs the program's `optimize`, if it has one: the program's scenario becomes the best
/// plan found (and its front, the Pareto front); returns the optimization and the plans
/// of the front.
pub(super) fn optimize(
    prog: &mut Program,
    o: &RunOptions,
) -> Result<Option<(Optimization, Vec<Scenario>)>, Failure> {
    let Some((spec, origin)) = prog.optimize.clone() else {
        return Ok(None);
    };
    // Prescribed-v_rel throws start from their solved tofs.
    let estimated = resolved(prog)?;
    let budget = spec
        .evaluations
        .unwrap_or(if spec.method == crate::optimize::Method::Ga {
            625
        } else {
            3000
        });
    let progress = o.progress.then(|| progress_bar(budget));
    let start = Instant::now();
    let searched = match &spec.network {
        Some(net) => crate::optimize::network::design(&prog.scenario, &prog.traffic, net, &spec),
        None => crate::optimize::optimize(&estimated, &spec, progress),
    };
    let (outcome, best) = searched.map_err(|e| {
        Failure::Problems(vec![
            Problem::error(
                Code::Optimize,
                &origin.src,
                origin.span,
                format!("cannot optimize: {e}"),
                "this optimization",
            )
            .with_help(match estimated.dispersion.as_ref().and_then(|d| d.pickup_limit) {
                _ if estimated.payloads.iter().any(|p| p.at_tips()) => {
                    "time the catches and tosses yourself (`at perigee N`, `at TIME`, `phase ANGLE`): the optimizer varies throws' waits and tofs, tip to tip too".into()
                }
                // The pickup is a constraint no plan may meet: what raises it is not in
                // the plan's times.
                Some(limit) => format!(
                    "a `limit pickup {} %` no plan meets is most often the cause: add or move corrections (`correct {{ at: [50 %, 90 %] }}`), widen the catch envelope (`set catch`), or lower the limit; otherwise widen `margin` or `tof_range`, raise `limit vrel`, or free other payloads",
                    100.0 * limit
                ),
                None => "widen `margin` or `tof_range`, raise `limit vrel`, or free other payloads".into(),
            }),
        ])
    })?;
    let scripted: Vec<(f64, f64)> = prog
        .scenario
        .stations
        .iter()
        .map(|s| (s.elements.a_km, s.mass_kg))
        .collect();
    prog.scenario = best;
    let mut plans = Vec::new();
    if spec.pareto_time {
        prog.front = outcome.front.clone();
        plans = crate::optimize::decode_front(&estimated, &spec, &prog.front)
            .map_err(|e| Failure::Plain(format!("cannot decode the front: {e}")))?;
    }
    let optimization = Optimization {
        outcome,
        objective: spec.objective,
        elapsed_s: start.elapsed().as_secs_f64(),
        scripted: spec.network.as_ref().map(|_| scripted),
    };
    Ok(Some((optimization, plans)))
}

/// Solves the program, with a spinner under J2 when `progress`.
pub(super) fn solve(
    prog: &mut Program,
    progress: bool,
) -> Result<(Solution, Vec<Problem>), Problem> {
    let spinner = (progress
        && prog.scenario.settings.gravity == crate::engine::scenario::GravityModel::J2)
        .then(|| solving_spinner(prog));
    let solved = solve_program(prog);
    if let Some(s) = spinner {
        s.finish_and_clear();
    }
    solved
}

/// Estimates and solves a checked program (its scenario becomes the resolved one);
/// returns the solution with its warnings, or the failure as a diagnostic.
pub fn solve_program(prog: &mut Program) -> Result<(Solution, Vec<Problem>), Problem> {
    if let Some((spec, origin)) = prog.campaign.clone() {
        let c = crate::engine::maintenance::cycles::run_campaign(&prog.scenario, &spec).map_err(
            |e| {
                // A failure of the maintenance points at the `maintain` statement, with the
                // traffic it maintains as a second place.
                let of_maintenance = matches!(
                    e.cause(),
                    EngineError::RunsDry { .. }
                        | EngineError::BurnTooLong { .. }
                        | EngineError::TooManyArcs { .. }
                        | EngineError::RestoreMissed { .. }
                );
                let at = prog
                    .maintain_origin
                    .clone()
                    .filter(|m| of_maintenance && m.src.name() == origin.src.name());
                campaign_problem(&e, &origin, at.as_ref())
            },
        )?;
        prog.scenario = c.scenario;
        prog.op_origins = prog
            .scenario
            .payloads
            .iter()
            .map(|p| vec![origin.clone(); p.ops.len()])
            .collect();
        let w = super::warnings(prog, &c.solution);
        return Ok((c.solution, w));
    }
    let solved = estimate(&prog.scenario)
        .and_then(|estimated| crate::engine::vrel::resolve_vrel(&estimated))
        .and_then(crate::engine::solve::solve_tips)
        .map(|(resolved, sol)| {
            prog.scenario = resolved;
            sol
        });
    match solved {
        Ok(sol) => {
            let w = super::warnings(prog, &sol);
            Ok((sol, w))
        }
        Err(e) => Err(super::engine_problem(prog, &e)),
    }
}

/// The diagnostic of a campaign that failed: at the traffic, or at `maintain` (with the
/// traffic as a second label) when the maintenance failed.
fn campaign_problem(e: &EngineError, traffic: &Origin, maintain: Option<&Origin>) -> Problem {
    let p = match maintain {
        Some(m) => Problem::error(
            Code::Mission,
            &m.src,
            m.span,
            format!("the campaign failed: {e}"),
            "this maintenance",
        )
        .with_label(traffic.span, "of this campaign"),
        None => Problem::error(
            Code::Mission,
            &traffic.src,
            traffic.span,
            format!("the campaign failed: {e}"),
            "this campaign",
        ),
    };
    p.with_help(match e.cause() {
        EngineError::CycleOverlap { .. } => {
            "make `every` longer than one cycle's traffic, or send fewer payloads per cycle"
        }
        EngineError::RunsDry { .. } => {
            "give the station more `propellant`, a thruster of higher isp, or restore it less often (a larger `threshold`)"
        }
        EngineError::BurnTooLong { .. } => {
            "give the station a stronger thruster, or make `every` longer"
        }
        EngineError::TooManyArcs { .. } => {
            "give the station a stronger thruster (or a larger `duty`), or restore it with impulsive burns (`burns: impulsive`)"
        }
        EngineError::RestoreMissed { .. } => {
            "loosen the aim (`threshold`), or give the thruster a larger `duty` so that its arcs are nearer impulses"
        }
        _ => "change the traffic, the period or the network so that every cycle solves",
    })
}

/// A spinner on stderr while a mission is solved under J2 (long arcs of many revolutions
/// are integrated for minutes), with the time it has taken.
fn solving_spinner(prog: &Program) -> indicatif::ProgressBar {
    let ops = prog.scenario.operations();
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} solving {msg} under J2 ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.set_message(match &prog.campaign {
        Some((spec, _)) => format!("{} cycles", spec.cycles),
        None if ops == 1 => "1 throw".to_string(),
        None => format!("{ops} throws"),
    });
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// A progress bar on stderr that appears once a search has run for a second.
fn progress_bar(budget: usize) -> Box<dyn FnMut(usize, f64) + Send> {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(budget as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} evaluations, best {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let start = Instant::now();
    let mut shown = false;
    Box::new(move |done, best| {
        if !shown && start.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_position(done as u64);
        bar.set_message(format!("{best:.5e}"));
        if done >= budget {
            bar.finish_and_clear();
        }
    })
}

/// Writes what the options ask for, in order: recordings, OEM and CZML, figures, and the
/// solved plan as a script (or a front's plans as scripts).
pub(super) fn write(run: &mut Run, o: &RunOptions) -> Result<(), Failure> {
    let dispersion = run.dispersion().and_then(|d| d.as_ref().ok()).cloned();
    let (prog, Some(sol)) = (&run.program, &run.solution) else {
        return Ok(());
    };
    let dispersion = dispersion.as_ref().map(|d| (d, run.monte_carlo.as_ref()));
    super::record(&o.rerun, prog, sol, dispersion)
        .map_err(|e| Failure::Plain(format!("rerun: {e}")))?;
    run.wrote = export(o, prog, sol, dispersion.map(|d| d.0)).map_err(Failure::Plain)?;
    if let Some(dir) = &o.plot_dir {
        let files = super::outputs::figures(prog, sol, dispersion, dir)
            .map_err(|e| Failure::Plain(format!("plot: {e}")))?;
        let stations = prog.scenario.stations.len();
        let note = (stations > crate::viz::plot::MAX_STATION_FIGURES).then(|| {
            format!(
                "note: per-station figures for the first {} of {stations} stations; the trajectory and v_rel figures show them all",
                crate::viz::plot::MAX_STATION_FIGURES,
            )
        });
        run.figures = Some((files, note));
        return Ok(());
    }
    match &o.out {
        Some(dir) if !run.front_plans.is_empty() => {
            super::outputs::write_front(dir, prog, &run.front_plans).map_err(Failure::Plain)
        }
        Some(out) => {
            let script = super::present::solved_script(run);
            crate::files::write_whole(out, &script)
                .map_err(|e| Failure::Plain(format!("cannot write `{}`: {e}", out.display())))
        }
        None => Ok(()),
    }
}

/// Writes the OEM and CZML a run asks for; returns what it wrote, a line each.
fn export(
    o: &RunOptions,
    prog: &Program,
    sol: &Solution,
    dispersion: Option<&DispersionReport>,
) -> Result<Vec<String>, String> {
    let oem_step_s = if o.sample_step_s > 0.0 {
        o.sample_step_s
    } else {
        crate::export::DEFAULT_STEP_S
    };
    let mut wrote = Vec::new();
    if let Some(dir) = &o.oem_dir {
        let covariances = dispersion.map_or_else(Vec::new, |d| {
            crate::export::oem::flight_covariances(&prog.scenario, d)
        });
        let files =
            crate::export::oem::write_oem(&prog.scenario, sol, dir, oem_step_s, &covariances)
                .map_err(|e| format!("oem: {e}"))?;
        wrote.push(format!(
            "wrote {} CCSDS OEM files into {}",
            files.len(),
            dir.display()
        ));
    }
    if let Some(path) = &o.czml {
        crate::export::czml::write_czml(&prog.scenario, sol, path, o.sample_step_s)
            .map_err(|e| format!("czml: {e}"))?;
        wrote.push(format!("wrote {}", path.display()));
    }
    Ok(wrote)
}

/// The Monte Carlo of the run's `dispersion` (a progress bar on a terminal).
pub(super) fn monte_carlo(
    run: &Run,
    samples: &crate::engine::dispersion::SampleOptions,
    samples_out: Option<&std::path::Path>,
    progress: bool,
) -> Result<crate::engine::dispersion::MonteCarlo, Failure> {
    let prog = &run.program;
    let Some(spec) = &prog.scenario.dispersion else {
        return Err(Failure::Plain(
            "--samples flies a Monte Carlo of the throws' errors, and this script has none: add `dispersion { throw: 1 mm/s, release: 1 ms }`".into(),
        ));
    };
    if let Some((k, n)) = samples.shard
        && n > samples.samples
    {
        return Err(Failure::Usage(format!(
            "--shard {k}/{n} splits {} samples into more shards than samples",
            samples.samples
        )));
    }
    let Some(sol) = &run.solution else {
        return Err(Failure::Plain(
            "the Monte Carlo needs a solved mission".into(),
        ));
    };
    // Over the sampled catches relay keeps (8 bytes each, for the percentiles): a usage
    // error, named before any sample is flown.
    let catches = sol
        .events
        .iter()
        .filter(|e| e.event.kind == crate::engine::EventKind::Attachment)
        .count();
    let flown = samples.indices().len();
    if flown.saturating_mul(catches) > crate::engine::dispersion::monte_carlo::MAX_CATCH_SAMPLES {
        return Err(Failure::Usage(format!(
            "--samples {}: {flown} samples of {catches} catches are {} sampled catches, over relay's limit of {}: fly fewer, or split them with --shard K/N",
            samples.samples,
            flown * catches,
            crate::engine::dispersion::monte_carlo::MAX_CATCH_SAMPLES
        )));
    }
    let bar = progress.then(|| {
        let bar = indicatif::ProgressBar::new(samples.indices().len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} samples ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let tick = || {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let mut table = match samples_out {
        Some(path) => Some(
            crate::export::samples::SamplesTable::create(path, samples.seed, catch_names(run))
                .map_err(Failure::Plain)?,
        ),
        None => None,
    };
    let mut sink =
        |i: usize, c: Result<&[Option<crate::engine::dispersion::CatchSample>], &str>| {
            table.as_mut().map_or(Ok(()), |t| t.add(i, c))
        };
    let mc = crate::engine::dispersion::monte_carlo_with(
        &prog.scenario,
        sol,
        spec,
        samples,
        &tick,
        &mut sink,
    )
    .map_err(|e| Failure::Problems(vec![super::engine_problem(prog, &e)]));
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let mc = mc?;
    if let (Some(t), Some(path)) = (table, samples_out) {
        t.finish()
            .map_err(|e| Failure::Plain(format!("cannot write {}: {e}", path.display())))?;
    }
    Ok(mc)
}

/// Each catch of the plan's throws, in their order: payload, operation (from 1) and the
/// catching station, for the samples' table.
fn catch_names(run: &Run) -> crate::export::samples::CatchNames {
    let scn = &run.program.scenario;
    let Some(sol) = &run.solution else {
        return Vec::new();
    };
    crate::engine::walk::Throws::of(sol)
        .pairs
        .iter()
        .map(|(t, c)| {
            (
                scn.payloads[t.event.payload].name.clone(),
                t.event.op as u32 + 1,
                scn.stations[c.event.station].name.clone(),
            )
        })
        .collect()
}

/// `optimize corrections`: chooses every flight's correction times by the linear
/// analysis, and makes them the dispersion's (so the analysis, the Monte Carlo and the
/// outputs fly them).
pub(super) fn search_corrections(run: &mut Run) -> Result<(), Failure> {
    let prog = &run.program;
    let (Some((goal, _)), Some(spec), Some(sol)) = (
        &prog.correction_search,
        &prog.scenario.dispersion,
        &run.solution,
    ) else {
        return Ok(());
    };
    let found = crate::engine::dispersion::search::search(&prog.scenario, sol, spec, goal)
        .map_err(|e| Failure::Problems(vec![super::engine_problem(prog, &e)]))?;
    if let Some(c) = run
        .program
        .scenario
        .dispersion
        .as_mut()
        .and_then(|d| d.correction.as_mut())
    {
        c.per_throw = Some(found.flights.iter().map(|f| f.at.clone()).collect());
    }
    // Each flight's schedule on its own operation too, so that `--out` writes it.
    for f in &found.flights {
        let (p, k) = (f.throw.payload, f.throw.op);
        if let Some(op) = run
            .program
            .scenario
            .payloads
            .get_mut(p)
            .and_then(|p| p.ops.get_mut(k))
        {
            op.correct_at = Some(f.at.clone());
        }
    }
    run.correction_search = Some(found);
    Ok(())
}
