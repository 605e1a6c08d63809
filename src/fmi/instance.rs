//! One instance of an FMU: its variables' values, its phase, and the run it steps, in safe
//! Rust (the C API of the `susp-fmi` crate is a thin layer over it).
//!
//! The run reuses the pieces of [`crate::sim::run_lanes`]: [`crate::sim::sample`] (the
//! controller's update and the ideal actuator's hold), [`crate::sim::stage_roads`] and
//! [`crate::sim::advance`] (RK4 and the flush of decayed states), [`crate::sim::divergence`],
//! and the [`MetricsAccumulator`] observing every integration step, so a closed-loop FMU
//! stepped from 0 to the run's duration gives the bits of `susp simulate`.

use std::path::Path;
use std::sync::Arc;

use super::{CONFIG_FILE, Causality, Role, SPEC_FILE, Spec, UnitKind, ValueRef, Variable};
use crate::config::Config;
use crate::config::force_loop::GAIN_RULES;
use crate::control::gains::{GAINS, Gains};
use crate::control::{AnyController, ControllerDesign, ControllerKind};
use crate::metrics::{METRICS, MetricsAccumulator};
use crate::model::{Dynamics, QuarterCarDynamics, State, XS, XU};
use crate::road::{Road, RoadProfile};
use crate::sim::{
    Command, Controller, Limits, Observer, Sample, Timing, advance, divergence, stage_roads,
};

/// A call that failed: the FMI status it returns and the message the logger gets.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// `fmi2Error`: the call did nothing; the instance stays usable.
    Error(String),
    /// `fmi2Fatal`: the instance cannot go on.
    Fatal(String),
}

impl Failure {
    /// Its message.
    pub fn message(&self) -> &str {
        match self {
            Failure::Error(m) | Failure::Fatal(m) => m,
        }
    }
}

fn error<T>(message: impl Into<String>) -> Result<T, Failure> {
    Err(Failure::Error(message.into()))
}

/// Where an instance is in the FMI 2.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After fmi2Instantiate (or fmi2Reset): parameters may be set.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    Initialization,
    /// After initialization: fmi2DoStep.
    Stepping,
    /// After fmi2Terminate.
    Terminated,
    /// A step failed (the run diverged): values may be read, no further step.
    Failed,
}

/// The run an instance steps.
#[derive(Debug, Clone)]
struct Run {
    /// The controller (controller and closed-loop units).
    controller: Option<AnyController>,
    /// Its gains and design, which a tunable gain set during the run changes
    /// ([`AnyController::retuned`]).
    gains: Gains,
    design: ControllerDesign,
    /// The plant and its metrics (plant and closed-loop units).
    plant: QuarterCarDynamics<f64>,
    metrics: MetricsAccumulator,
    tyre_n_m: f64,
    road: Arc<RoadProfile>,
    road_input: bool,
    timing: Timing,
    limits: Limits,
    /// Plant state at the current point.
    x: State,
    /// Steps done: integration steps (plant, closed loop) or samples (controller).
    step: usize,
    /// Integration steps to the next controller sample (0: this point is a sample).
    until_sample: usize,
    /// The held command (closed loop).
    command: Command,
    /// Why the run stopped, once it has.
    diverged: Option<String>,
}

/// One FMU instance.
#[derive(Debug, Clone)]
pub struct Instance {
    /// What the FMU is.
    pub spec: Spec,
    config: Config,
    /// Its variables, by value reference.
    pub variables: Vec<Variable>,
    /// The current value of each input and parameter (outputs are computed when read).
    values: Vec<f64>,
    phase: Phase,
    run: Option<Run>,
    /// The outputs at the current point, once computed (cleared by every Set and step).
    outputs: Option<Vec<f64>>,
    /// fmi2SetupExperiment's startTime [s]: the FMU's time is the run's plus it.
    start_time_s: f64,
}

impl Instance {
    /// Reads the FMU of the resources folder `resources` and checks that it is the one of the
    /// model description with GUID `guid`.
    pub fn from_resources(resources: &Path, guid: &str) -> Result<Self, String> {
        let read = |name: &str| {
            let path = resources.join(name);
            std::fs::read_to_string(&path)
                .map_err(|e| format!("cannot read `{}`: {e}", path.display()))
        };
        let spec = Spec::from_toml(&read(SPEC_FILE)?)?;
        if spec.guid != guid {
            return Err(format!(
                "the GUID `{guid}` the importer passed is not this FMU's `{}` (modelDescription.xml and resources/ of different FMUs?)",
                spec.guid
            ));
        }
        let mut doc: toml::Table = read(CONFIG_FILE)?
            .parse()
            .map_err(|e| format!("{CONFIG_FILE}: {e}"))?;
        crate::config::road::resolve_profile_path(&mut doc, resources);
        let config = crate::config::from_document(doc, &format!("resources/{CONFIG_FILE}"), &[])
            .map_err(|e| e.to_string())?;
        if spec.unit == UnitKind::Controller && config.preview.time_s > 0.0 {
            return Err(format!(
                "preview.time_s = {} in resources/{CONFIG_FILE}: a controller FMU does not see the road ahead (the road ahead is no input of it; `susp fmu --closed-loop` evaluates it inside)",
                config.preview.time_s
            ));
        }
        Ok(Self::new(spec, config))
    }

    /// The instance of `spec` with the configuration `config` (gains included).
    pub fn new(spec: Spec, config: Config) -> Self {
        let variables = super::variables(&spec, &config);
        let values = variables.iter().map(|v| v.start).collect();
        Self {
            spec,
            config,
            variables,
            values,
            phase: Phase::Instantiated,
            run: None,
            outputs: None,
            start_time_s: 0.0,
        }
    }

    /// Where it is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The time of the current communication point [s]: the start time (fmi2SetupExperiment)
    /// plus the run's time.
    pub fn time_s(&self) -> f64 {
        match &self.run {
            None => self.start_time_s,
            Some(run) => self.start_time_s + run.step as f64 * self.step_unit_s(),
        }
    }

    /// The step `fmi2DoStep` counts in: Ts for the controller, dt otherwise [s].
    pub fn step_unit_s(&self) -> f64 {
        match self.spec.unit {
            UnitKind::Controller => self
                .value_of(Role::SamplePeriod)
                .unwrap_or(self.config.timing.ts_s),
            _ => self.config.timing.dt_s,
        }
    }

    /// The configured run's timing (the default experiment's stop time is its duration).
    pub fn timing(&self) -> Timing {
        self.config.timing_for(self.config.road)
    }

    fn value_of(&self, role: Role) -> Option<f64> {
        self.variables
            .iter()
            .position(|v| v.role == role && v.causality != Causality::Output)
            .map(|i| self.values[i])
    }

    fn variable(&self, vr: ValueRef) -> Result<&Variable, Failure> {
        match self.variables.get(vr as usize) {
            Some(v) => Ok(v),
            None => error(format!(
                "unknown value reference {vr} (this FMU has 0..{})",
                self.variables.len().saturating_sub(1)
            )),
        }
    }

    /// fmi2SetupExperiment: the run starts at rest at `start_time_s`, its time axis offset by
    /// it: the FMU's time `t` is the run's time `t - start_time_s`, at which the road, the
    /// samples and the metrics are those of a run from 0 (so a run from any start time gives
    /// the bits of `susp simulate`).
    pub fn setup_experiment(&mut self, start_time_s: f64) -> Result<(), Failure> {
        if self.phase != Phase::Instantiated {
            return error("fmi2SetupExperiment called after fmi2EnterInitializationMode");
        }
        if !start_time_s.is_finite() {
            return error(format!("start time {start_time_s} s is not finite"));
        }
        self.start_time_s = start_time_s;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self) -> Result<(), Failure> {
        if self.phase != Phase::Instantiated {
            return error(format!(
                "fmi2EnterInitializationMode called in phase {:?}",
                self.phase
            ));
        }
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// fmi2ExitInitializationMode: the run starts from the parameters set.
    pub fn exit_initialization(&mut self) -> Result<(), Failure> {
        if self.phase != Phase::Initialization {
            return error(format!(
                "fmi2ExitInitializationMode called in phase {:?}, not after fmi2EnterInitializationMode",
                self.phase
            ));
        }
        self.ensure_run()?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), Failure> {
        match self.phase {
            Phase::Stepping | Phase::Failed => {
                self.phase = Phase::Terminated;
                Ok(())
            }
            p => error(format!("fmi2Terminate called in phase {p:?}")),
        }
    }

    /// fmi2Reset: back to the state after instantiation, start values again.
    pub fn reset(&mut self) {
        *self = Self::new(self.spec.clone(), self.config.clone());
    }

    /// fmi2SetReal of one variable.
    pub fn set_real(&mut self, vr: ValueRef, value: f64) -> Result<(), Failure> {
        let v = self.variable(vr)?;
        if v.is_boolean() {
            return error(format!(
                "`{}` (value reference {vr}) is a Boolean, not a Real",
                v.name
            ));
        }
        let name = v.name.clone();
        match (v.causality, v.role) {
            (Causality::Output, _) => {
                return error(format!(
                    "`{name}` (value reference {vr}) is an output and cannot be set"
                ));
            }
            (Causality::Parameter, role @ (Role::Gain(_) | Role::LoopGain(_))) => {
                // tunable: before initialization the run is built with it; during the run the
                // controller is retuned, its memory kept, and the next sample uses it
                let tunable = matches!(self.phase, Phase::Stepping | Phase::Failed);
                if !tunable {
                    self.check_parameter_phase(&name)?;
                }
                match role {
                    Role::Gain(i) => super::check_gain(i, value),
                    Role::LoopGain(j) => super::check_loop_gain(j, value),
                    _ => unreachable!("a gain"),
                }
                .map_err(Failure::Error)?;
                if tunable {
                    self.retune(role, value);
                } else {
                    self.run = None;
                }
            }
            (Causality::Parameter, role) => {
                self.check_parameter_phase(&name)?;
                if role == Role::SamplePeriod {
                    self.check_sample_period(value)?;
                }
                self.run = None;
            }
            (Causality::Input, _) => {
                if matches!(self.phase, Phase::Terminated) {
                    return error(format!("`{name}` set after fmi2Terminate"));
                }
                if !value.is_finite() {
                    return error(format!("input `{name}` = {value} is not finite"));
                }
            }
        }
        self.values[vr as usize] = value;
        self.outputs = None;
        Ok(())
    }

    /// fmi2SetBoolean of one variable.
    pub fn set_boolean(&mut self, vr: ValueRef, value: bool) -> Result<(), Failure> {
        let v = self.variable(vr)?;
        if !v.is_boolean() {
            return error(format!(
                "`{}` (value reference {vr}) is a Real, not a Boolean",
                v.name
            ));
        }
        let name = v.name.clone();
        self.check_parameter_phase(&name)?;
        if value && v.role == Role::RoadInput {
            self.check_road_input_without_preview()?;
        }
        self.values[vr as usize] = if value { 1.0 } else { 0.0 };
        self.run = None;
        self.outputs = None;
        Ok(())
    }

    fn check_parameter_phase(&self, name: &str) -> Result<(), Failure> {
        match self.phase {
            Phase::Instantiated | Phase::Initialization => Ok(()),
            Phase::Terminated => error(format!("parameter `{name}` set after fmi2Terminate")),
            _ => error(format!(
                "parameter `{name}` is fixed: it can be set only before fmi2ExitInitializationMode"
            )),
        }
    }

    /// With road preview the controller reads the configured road ahead, which an input held
    /// over each step cannot give: `road_input = true` is refused.
    fn check_road_input_without_preview(&self) -> Result<(), Failure> {
        let time_s = self.config.preview.time_s;
        if self.spec.has_controller() && self.spec.controller.is_active() && time_s > 0.0 {
            return error(format!(
                "road_input = true with preview.time_s = {time_s}: the controller previews the configured road ahead, which the input xr_in (the road under the tyre now) does not give; use road_input = false"
            ));
        }
        Ok(())
    }

    /// The gain of `role` (of [`GAINS`] or of the model force loop) is `value` from the next
    /// sample on: the running controller is built again with it and takes over its memory
    /// ([`AnyController::retuned`]).
    fn retune(&mut self, role: Role, value: f64) {
        let kind = self.spec.controller;
        if let Some(run) = &mut self.run {
            match role {
                Role::Gain(i) => (GAINS[i].set)(&mut run.gains, value),
                Role::LoopGain(j) => (GAIN_RULES[j].3)(&mut run.design.force_loop, value),
                _ => return,
            }
            if let Some(controller) = &mut run.controller {
                *controller = controller.retuned(kind, &run.gains, &run.design);
            }
        }
    }

    fn check_sample_period(&self, ts_s: f64) -> Result<(), Failure> {
        if !(ts_s.is_finite() && ts_s > 0.0) {
            return error(format!(
                "parameter `ts` = {ts_s} is out of its range: > 0 and finite"
            ));
        }
        if self.spec.unit == UnitKind::ClosedLoop {
            let dt = self.config.timing.dt_s;
            let ratio = ts_s / dt;
            if (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) || ratio.round() < 1.0 {
                return error(format!(
                    "parameter `ts` = {ts_s} is out of its range: a whole multiple of dt = {dt} s"
                ));
            }
        }
        Ok(())
    }

    /// fmi2GetReal of one variable.
    pub fn get_real(&mut self, vr: ValueRef) -> Result<f64, Failure> {
        let v = self.variable(vr)?;
        if v.is_boolean() {
            return error(format!(
                "`{}` (value reference {vr}) is a Boolean, not a Real",
                v.name
            ));
        }
        if v.causality != Causality::Output {
            return Ok(self.values[vr as usize]);
        }
        if self.outputs.is_none() {
            self.outputs = Some(self.compute_outputs()?);
        }
        Ok(self.outputs.as_ref().expect("computed")[vr as usize])
    }

    /// fmi2GetBoolean of one variable.
    pub fn get_boolean(&self, vr: ValueRef) -> Result<bool, Failure> {
        let v = self.variable(vr)?;
        if !v.is_boolean() {
            return error(format!(
                "`{}` (value reference {vr}) is a Real, not a Boolean",
                v.name
            ));
        }
        Ok(self.values[vr as usize] != 0.0)
    }

    /// The run of the parameters set, built when first needed.
    fn ensure_run(&mut self) -> Result<(), Failure> {
        if self.run.is_some() {
            return Ok(());
        }
        let mut config = self.config.clone();
        for (v, &value) in self.variables.iter().zip(&self.values) {
            match v.role {
                Role::Gain(i) if v.causality == Causality::Parameter => {
                    (GAINS[i].set)(&mut config.gains, value)
                }
                Role::LoopGain(j) => (GAIN_RULES[j].3)(&mut config.force_loop, value),
                Role::SamplePeriod => config.timing.ts_s = value,
                _ => {}
            }
        }
        let road_input = self.value_of(Role::RoadInput).is_some_and(|v| v != 0.0);
        if road_input {
            self.check_road_input_without_preview()?;
        }
        let kind = self.spec.controller;
        // the plant unit's car has its actuator whichever controller drives it
        let plant_kind = if self.spec.unit == UnitKind::Plant {
            ControllerKind::Fstsmc
        } else {
            kind
        };
        let scenario = config
            .scenario(config.road, plant_kind)
            .map_err(|e| Failure::Fatal(format!("the road cannot be built: {e}")))?;
        let controller = self
            .spec
            .has_controller()
            .then(|| config.controller(kind, &config.gains));
        self.run = Some(Run {
            controller,
            gains: config.gains,
            design: config.controller_design(),
            plant: QuarterCarDynamics::of(&scenario.plant, scenario.actuator_kind),
            metrics: scenario.metrics_accumulator(),
            tyre_n_m: scenario.plant.vehicle.tyre_n_m,
            road: scenario.road.clone(),
            road_input,
            timing: scenario.timing,
            limits: scenario.limits,
            x: [0.0; 6],
            step: 0,
            until_sample: 0,
            command: Command::default(),
            diverged: None,
        });
        Ok(())
    }

    fn input(&self, role: Role) -> f64 {
        self.variables
            .iter()
            .position(|v| v.role == role && v.causality == Causality::Input)
            .map_or(0.0, |i| self.values[i])
    }

    fn state_inputs(&self) -> State {
        std::array::from_fn(|i| self.input(Role::State(i)))
    }

    /// The road height at the current point: the input with `road_input`, else the road's.
    fn road_now(&self, run: &Run) -> f64 {
        if run.road_input {
            self.input(Role::Road)
        } else {
            run.road.height(run.step as f64 * run.timing.dt_s)
        }
    }

    /// The plant's actuator input (valve command) and the command recorded in the metrics.
    fn plant_command(&self) -> Command {
        let valve_v = self.input(Role::Valve);
        Command {
            desired_force_n: self.input(Role::DesiredForce),
            // as the plant takes it ([`Dynamics::valve_taken`]: 0 on the ideal actuator)
            valve_v: self
                .run
                .as_ref()
                .map_or(valve_v, |run| run.plant.valve_taken(valve_v)),
        }
    }

    /// Every output at the current point (a pure function of the inputs and the state).
    fn compute_outputs(&mut self) -> Result<Vec<f64>, Failure> {
        self.ensure_run()?;
        let run = self.run.as_ref().expect("built");
        let mut out = vec![0.0; self.variables.len()];
        let (x, road_m, command) = match self.spec.unit {
            UnitKind::Controller => {
                let mut controller = run.controller.clone().expect("a controller unit");
                let x = self.state_inputs();
                let command = controller.update_on_road(&x, self.input(Role::Road));
                (x, 0.0, command)
            }
            UnitKind::Plant => {
                let road_m = self.road_now(run);
                let mut held = run.x;
                let command = self.plant_command();
                if run.until_sample == 0 {
                    hold_at_sample(run, &mut held, command);
                }
                let mut metrics = run.metrics.clone();
                metrics.observe(&sample_at(run, road_m, &held, command));
                write_metrics(&self.variables, &mut out, &metrics);
                (run.x, road_m, command)
            }
            UnitKind::ClosedLoop => {
                let road_m = self.road_now(run);
                let mut x = run.x;
                let command = if run.until_sample == 0 {
                    let mut controller = run.controller.clone().expect("a closed loop");
                    closed_loop_sample(run, &mut controller, &mut x, road_m)
                } else {
                    run.command
                };
                let mut metrics = run.metrics.clone();
                metrics.observe(&sample_at(run, road_m, &x, command));
                write_metrics(&self.variables, &mut out, &metrics);
                (x, road_m, command)
            }
        };
        for (v, o) in self.variables.iter().zip(out.iter_mut()) {
            if v.causality != Causality::Output {
                continue;
            }
            *o = match v.role {
                Role::State(i) => x[i],
                Role::Road => road_m,
                Role::Valve => command.valve_v,
                Role::DesiredForce => command.desired_force_n,
                Role::BodyAccel => run.plant.body_accel_m_s2(&x),
                Role::SuspDefl => x[XS] - x[XU],
                Role::TyreDefl => x[XU] - road_m,
                Role::TyreLoad => run.tyre_n_m * (x[XU] - road_m),
                Role::Metric(_) => *o,
                Role::Gain(_) | Role::LoopGain(_) | Role::SamplePeriod | Role::RoadInput => *o,
            };
        }
        Ok(out)
    }

    /// fmi2DoStep from `t_s` over `h_s`.
    pub fn do_step(&mut self, t_s: f64, h_s: f64) -> Result<(), Failure> {
        match self.phase {
            Phase::Stepping => {}
            Phase::Failed => {
                let why = self.run.as_ref().and_then(|r| r.diverged.clone());
                return error(format!(
                    "fmi2DoStep after a failed step: {}",
                    why.unwrap_or_default()
                ));
            }
            p => {
                return error(format!(
                    "fmi2DoStep called in phase {p:?}: initialize first (fmi2EnterInitializationMode, fmi2ExitInitializationMode)"
                ));
            }
        }
        if !(h_s.is_finite() && h_s >= 0.0) {
            return error(format!(
                "communication step size h = {h_s} s is negative or not finite"
            ));
        }
        let unit = self.step_unit_s();
        let now = self.time_s();
        if (t_s - now).abs() > 1e-6 * unit {
            return error(format!(
                "currentCommunicationPoint = {t_s} s is not this FMU's time {now} s (steps must follow each other)"
            ));
        }
        let ratio = h_s / unit;
        let n = ratio.round();
        if (ratio - n).abs() > 1e-6 {
            let what = if self.spec.unit == UnitKind::Controller {
                "the sample period Ts"
            } else {
                "the integration step dt"
            };
            return error(format!(
                "communication step size h = {h_s} s is not a whole multiple of {what} = {unit} s"
            ));
        }
        self.ensure_run()?;
        self.outputs = None;
        let n = n as usize;
        match self.spec.unit {
            UnitKind::Controller => {
                let x = self.state_inputs();
                let road_m = self.input(Role::Road);
                let run = self.run.as_mut().expect("built");
                let controller = run.controller.as_mut().expect("a controller unit");
                for _ in 0..n {
                    controller.update_on_road(&x, road_m);
                    run.step += 1;
                }
                Ok(())
            }
            UnitKind::Plant | UnitKind::ClosedLoop => self.step_plant(n),
        }
    }

    /// `n` integration steps of the plant (and of the controller in the closed loop), as
    /// [`crate::sim::run_lanes`] takes them.
    fn step_plant(&mut self, n: usize) -> Result<(), Failure> {
        let held_road_m = self.input(Role::Road);
        let plant_command = self.plant_command();
        let closed = self.spec.unit == UnitKind::ClosedLoop;
        let mut road_m = self.road_now(self.run.as_ref().expect("built"));
        let run = self.run.as_mut().expect("built");
        let dt = run.timing.dt_s;
        let per_sample = run.timing.steps_per_sample();
        for _ in 0..n {
            let step = run.step;
            let command = if closed {
                if run.until_sample == 0 {
                    let mut controller = run.controller.take().expect("a closed loop");
                    let mut x = run.x;
                    run.command = closed_loop_sample(run, &mut controller, &mut x, road_m);
                    run.x = x;
                    run.controller = Some(controller);
                }
                run.command
            } else {
                if run.until_sample == 0 {
                    let mut x = run.x;
                    hold_at_sample(run, &mut x, plant_command);
                    run.x = x;
                }
                plant_command
            };
            if run.until_sample == 0 {
                run.until_sample = per_sample;
            }
            run.until_sample -= 1;
            let sample = sample_at(run, road_m, &run.x, command);
            run.metrics.observe(&sample);
            let road_at = if run.road_input {
                [held_road_m; 3]
            } else {
                stage_roads(&*run.road, step, dt, road_m)
            };
            advance(&run.plant, &mut run.x, dt, command.valve_v, road_at);
            road_m = road_at[2];
            run.step += 1;
            let t_s = run.step as f64 * dt;
            if let Some(d) =
                divergence::<QuarterCarDynamics<f64>>(&run.limits, &run.x, road_m, run.step, t_s)
            {
                run.diverged = Some(d.to_string());
                self.phase = Phase::Failed;
                return error(d.to_string());
            }
        }
        Ok(())
    }
}

/// A controller sample of the closed loop at the run's current step, as
/// [`crate::sim::run_lanes`] takes it: the controller sees the configured road ahead (a
/// preview law; the others ignore it), samples at `x` on the road height `road_m`, the plant
/// holds the command ([`crate::sim::sample`]) and, at t = 0, starts under it.
fn closed_loop_sample(
    run: &Run,
    controller: &mut AnyController,
    x: &mut State,
    road_m: f64,
) -> Command {
    let t_s = run.step as f64 * run.timing.dt_s;
    let road = &run.road;
    controller.see_road(t_s, &|t| road.height(t));
    let command = crate::sim::sample::<f64, _, _>(&run.plant, controller, x, road_m);
    if run.step == 0 {
        run.plant.start(x, command.valve_v);
    }
    command
}

/// The plant unit's sample with the command `command` set as inputs: the plant holds it (the
/// ideal actuator's Fa = Fd) and, at t = 0, starts under it (the semi-active damper's
/// coefficient at the first command), as in [`crate::sim::run_lanes`].
fn hold_at_sample(run: &Run, x: &mut State, command: Command) {
    run.plant.hold(x, command.desired_force_n);
    if run.step == 0 {
        run.plant.start(x, command.valve_v);
    }
}

/// The sample the metrics observe at the run's current step.
fn sample_at(run: &Run, road_m: f64, x: &State, command: Command) -> Sample {
    Sample {
        step: run.step,
        t_s: run.step as f64 * run.timing.dt_s,
        road_m,
        x: *x,
        command,
        body_accel_m_s2: run.plant.body_accel_m_s2(x),
    }
}

fn write_metrics(variables: &[Variable], out: &mut [f64], metrics: &MetricsAccumulator) {
    let m = metrics.finish();
    for (v, o) in variables.iter().zip(out.iter_mut()) {
        if let Role::Metric(i) = v.role {
            *o = (METRICS[i].get)(&m);
        }
    }
}
