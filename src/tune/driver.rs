//! The cycle driver the optimizers share: the record of the initial state, then each cycle's
//! phases with the stop flag checked between them, and one record per cycle for the history and
//! the observer.

use std::sync::atomic::{AtomicBool, Ordering};

/// An optimizer's run, advancing in cycles of phases (the ABC's: employed, onlooker, scout),
/// as [`run_cycles`] drives it.
pub(crate) trait Cycles {
    /// What the history keeps of the state after a cycle.
    type Record;

    /// Number of phases of one cycle, >= 1.
    const PHASES: usize;

    /// Runs phase `phase` (`0..PHASES`, in order) of the current cycle.
    fn run_phase(&mut self, phase: usize);

    /// The record of the current state, after cycle `cycle` (0: the initial state).
    fn record(&self, cycle: usize) -> Self::Record;

    /// Whether the run has spent its budget of evaluations (default: never; the cycle count
    /// alone ends it). Checked before every phase, as the stop flag.
    fn exhausted(&self) -> bool {
        false
    }
}

/// The records of a run, and how it ended.
pub(crate) struct History<R> {
    /// One record per cycle, from cycle 0; an interrupted cycle's record is partial.
    pub(crate) records: Vec<R>,
    /// Whether the stop flag ended the run early.
    pub(crate) interrupted: bool,
}

/// Runs `cycles` cycles of `run` after its initial state (cycle 0), passing each record to
/// `on_cycle` as soon as it is complete.
///
/// The stop flag is checked before every phase. Once it is seen set, no further phase runs: the
/// cycle in progress gets a (partial) record if one of its phases ran, and the run ends
/// interrupted. A spent budget ([`Cycles::exhausted`]) ends the run the same way, not
/// interrupted; `cycles` may then be `usize::MAX`.
pub(crate) fn run_cycles<C: Cycles>(
    run: &mut C,
    cycles: usize,
    stop: &AtomicBool,
    on_cycle: &mut dyn FnMut(&C::Record),
) -> History<C::Record> {
    let mut records = Vec::with_capacity(cycles.min(4096) + 1);
    let mut record = |run: &C, cycle: usize| {
        let r = run.record(cycle);
        on_cycle(&r);
        records.push(r);
    };
    record(run, 0);
    let mut interrupted = false;
    'cycles: for cycle in 1..=cycles {
        for phase in 0..C::PHASES {
            let stopped = stop.load(Ordering::Relaxed);
            if stopped || run.exhausted() {
                interrupted = stopped;
                if phase > 0 {
                    record(run, cycle);
                }
                break 'cycles;
            }
            run.run_phase(phase);
        }
        record(run, cycle);
    }
    History {
        records,
        interrupted,
    }
}
