//! No heap allocation inside the step loop (SPEC section 8). A counting global allocator is
//! installed for this binary only (a `#[global_allocator]` is per binary, hence this file is
//! not a module of `tests/suite`). Counts are per thread, so tests running in parallel on
//! other threads do not disturb each other.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use susp::config::{self, Config};
use susp::control::{ControllerKind, Gains};
use susp::road::RoadKind;
use susp::robust::RoadScenarios;
use susp::scenario::{run, simulate};
use susp::sim::{Nothing, Observer, Sample};
use susp::tune::cost::{CostTerms, run_terms};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with`: the thread-local may already be gone while a thread exits
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting only touches a
// const-initialized thread-local `Cell`, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract, passed on as is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: as for `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: as for `alloc`; `ptr` came from this allocator, i.e. from `System`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as for `realloc`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by this thread so far.
fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// Allocations made by this thread while `f` runs, and its result.
fn counting<T>(f: impl FnOnce() -> T) -> (u64, T) {
    let before = allocations();
    let value = f();
    (allocations() - before, value)
}

/// An observer that notes the allocation count at the first and the last step it sees: the
/// difference is what the step loop allocated, whatever its caller builds before and after.
#[derive(Default)]
struct LoopAllocations {
    first: Option<u64>,
    last: u64,
    steps: usize,
}

impl Observer for LoopAllocations {
    fn observe(&mut self, _sample: &Sample) {
        let now = allocations();
        self.first.get_or_insert(now);
        self.last = now;
        self.steps += 1;
    }
}

impl LoopAllocations {
    fn during_loop(&self) -> u64 {
        self.last - self.first.expect("the run saw at least one step")
    }
}

fn setup(road: RoadKind) -> (Config, RoadScenarios) {
    let config = config::from_str("").expect("the built-in configuration is valid");
    // the random road is generated here, before anything is counted
    let scenarios = config.road_scenarios(road).expect("a valid road");
    (config, scenarios)
}

const ROADS: [RoadKind; 3] = [RoadKind::Bump, RoadKind::TwoBumps, RoadKind::Random];

#[test]
fn a_tuning_run_allocates_nothing() {
    for road in ROADS {
        let (config, scenarios) = setup(road);
        let design = config.controller_design();
        for kind in [ControllerKind::Fstsmc, ControllerKind::Passive] {
            // run_terms builds its controller and cost terms on the stack, then runs: the
            // whole call, not only its loop, must be allocation-free
            let scenario = scenarios.for_controller(kind);
            let (n, terms) = counting(|| run_terms(scenario, &design, kind, &Gains::paper()));
            let terms = terms.expect("the paper's cases settle");
            assert!(terms.iter().all(|t| t.is_finite()));
            assert_eq!(n, 0, "run_terms({road}, {kind}) allocated {n} times");
        }
    }
}

#[test]
fn simulate_with_metrics_allocates_nothing_in_the_loop() {
    for road in ROADS {
        let (config, scenarios) = setup(road);
        let kind = ControllerKind::Fstsmc;
        let scenario = scenarios.for_controller(kind);
        let mut controller = config.controller(kind, &Gains::paper());
        let mut metrics = scenario.metrics_accumulator();
        let mut terms = CostTerms::default();
        let mut observers = (&mut metrics, &mut terms, Nothing);
        let (n, result) = counting(|| simulate(scenario, &mut controller, &mut observers));
        result.expect("the paper's cases settle");
        assert_eq!(n, 0, "simulate on {road} allocated {n} times");
        assert!(metrics.finish().rms_body_disp_m > 0.0);
    }
}

#[test]
fn run_allocates_nothing_in_the_step_loop() {
    for road in ROADS {
        let (config, scenarios) = setup(road);
        let mut probe = LoopAllocations::default();
        let kind = ControllerKind::Fstsmc;
        let mut controller = config.controller(kind, &Gains::paper());
        let metrics = run(scenarios.for_controller(kind), &mut controller, &mut probe)
            .expect("the paper's cases settle");
        assert_eq!(probe.steps, config.timing_for(road).steps() + 1);
        assert!(metrics.rms_body_disp_m > 0.0);
        assert_eq!(
            probe.during_loop(),
            0,
            "the step loop of run on {road} allocated"
        );
    }
}

#[test]
fn the_counter_counts() {
    // guards the tests above against a counter that never moves
    let (n, v) = counting(|| vec![1u8; 100]);
    assert_eq!(v.len(), 100);
    assert!(n >= 1, "a Vec allocation was not counted");
}
