//! The one walk over a mission's timeline: throws, catches and maintenance burns as
//! steps, which the solver, the linear analysis and the Monte Carlo each drive with their
//! own state (a solution, tangents, a sample).

use super::error::EngineError;
use super::plan::{Event, EventKind};
use super::scenario::Scenario;
use super::solution::{EventRecord, Solution};
use crate::astro::AstroError;

/// One step of a mission: an event (by its index) or a campaign's maintenance burn (by
/// the burn's index).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// A payload leaves a station.
    Throw(usize),
    /// A payload is caught by a station.
    Catch(usize),
    /// A maintenance burn.
    Burn(usize),
    /// A payload's correction burn: the throw's index (in [`Throws`]) and the burn's.
    Correct {
        /// The throw.
        throw: usize,
        /// Its burn, in time order.
        burn: usize,
    },
}

impl Step {
    /// The step of event `e`.
    pub fn event(e: usize, ev: &Event) -> Self {
        match ev.kind {
            EventKind::Ejection => Step::Throw(e),
            EventKind::Attachment => Step::Catch(e),
        }
    }
}

/// What a walk does at each step, with its own state.
pub trait Walk {
    /// Event `e`, a throw.
    fn throw(&mut self, e: usize) -> Result<(), EngineError>;
    /// Event `e`, a catch.
    fn catch(&mut self, e: usize) -> Result<(), EngineError>;
    /// Maintenance burn `k`.
    fn burn(&mut self, k: usize) -> Result<(), EngineError>;
    /// Correction burn `burn` of throw `throw` (only the dispersion's walks have them).
    fn correct(&mut self, _throw: usize, _burn: usize) -> Result<(), EngineError> {
        Ok(())
    }
}

/// Drives `w` through `steps`, in their order; the first error ends the walk.
pub fn walk<W: Walk + ?Sized>(
    w: &mut W,
    steps: impl IntoIterator<Item = Step>,
) -> Result<(), EngineError> {
    for step in steps {
        match step {
            Step::Throw(e) => w.throw(e)?,
            Step::Catch(e) => w.catch(e)?,
            Step::Burn(k) => w.burn(k)?,
            Step::Correct { throw, burn } => w.correct(throw, burn)?,
        }
    }
    Ok(())
}

/// A solution's events and maintenance burns in time order; an event and a burn at the
/// same time keep the event first.
pub fn timeline(sol: &Solution) -> Vec<Step> {
    timeline_with(sol, [])
}

/// [`timeline`] with more steps at their times (correction burns); a step at the time of
/// an event comes after it.
pub fn timeline_with(sol: &Solution, more: impl IntoIterator<Item = (f64, Step)>) -> Vec<Step> {
    let mut steps: Vec<(f64, Step)> = sol
        .events
        .iter()
        .enumerate()
        .map(|(e, r)| (r.event.time_s, Step::event(e, &r.event)))
        .collect();
    steps.extend(
        sol.burns
            .iter()
            .enumerate()
            .map(|(k, b)| (b.time_s, Step::Burn(k))),
    );
    steps.extend(more);
    steps.sort_by(|a, b| a.0.total_cmp(&b.0));
    steps.into_iter().map(|(_, s)| s).collect()
}

/// The throws of a solution that have their catch, in time order of the throws, and the
/// throw each event belongs to: the one index of (payload, operation) to throw. A toss
/// from a tether's tip that no catch ends comes after them, as a throw with no catch: its
/// errors still move the tether that tossed it.
pub struct Throws<'a> {
    /// (ejection, catch) of each throw.
    pub pairs: Vec<(&'a EventRecord, &'a EventRecord)>,
    /// The tosses from a tip that no catch ends, in time order.
    pub tosses: Vec<&'a EventRecord>,
    of_event: Vec<Option<usize>>,
    toss_of_event: Vec<Option<usize>>,
}

impl<'a> Throws<'a> {
    /// The throws of `sol`: each ejection with the catch that ends it (its partner).
    pub fn of(sol: &'a Solution) -> Self {
        let n = sol.events.len();
        let mut pairs = Vec::new();
        let mut tosses = Vec::new();
        let mut of_event = vec![None; n];
        let mut toss_of_event = vec![None; n];
        for (e, r) in sol.events.iter().enumerate() {
            if r.event.kind != EventKind::Ejection {
                continue;
            }
            let c = r.event.partner;
            match sol.events.get(c) {
                Some(catch) if catch.event.kind == EventKind::Attachment => {
                    of_event[e] = Some(pairs.len());
                    of_event[c] = Some(pairs.len());
                    pairs.push((r, catch));
                }
                _ if r.event.tip.is_some() => {
                    toss_of_event[e] = Some(tosses.len());
                    tosses.push(r);
                }
                _ => {}
            }
        }
        Self {
            pairs,
            tosses,
            of_event,
            toss_of_event,
        }
    }

    /// The throw event `e` (its ejection or its catch) belongs to, if it has its catch.
    pub fn index(&self, e: usize) -> Option<usize> {
        self.of_event.get(e).copied().flatten()
    }

    /// The errors' index of ejection `e`: its throw's, or after every throw with a catch,
    /// its place among the tosses no catch ends.
    pub fn errors_index(&self, e: usize) -> Option<usize> {
        self.index(e).or_else(|| {
            let k = self.toss_of_event.get(e).copied().flatten()?;
            Some(self.pairs.len() + k)
        })
    }

    /// How many throws have their catch.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether none has.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// How many throws have errors of their own: those with a catch and the tosses.
    pub fn with_errors(&self) -> usize {
        self.pairs.len() + self.tosses.len()
    }
}

/// The error of a throw (or its catch) that cannot be flown, at its operation.
pub fn transfer_error(scn: &Scenario, ev: &Event, source: AstroError) -> EngineError {
    EngineError::Transfer {
        payload: scn.payloads[ev.payload].name.clone(),
        index: Some(ev.payload),
        op: ev.op + 1,
        time_s: ev.time_s,
        source,
    }
}

/// The error of a maintenance burn that cannot be flown.
pub fn burn_error(source: AstroError) -> EngineError {
    EngineError::Settings(format!("a restore burn cannot be flown: {source}"))
}
