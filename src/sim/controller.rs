//! What the run loop asks of a controller: a command per sample, held until the next one. The
//! controllers themselves are in [`crate::control`].

use crate::model::N_STATES;
use crate::numeric::Lane;

/// What a controller outputs at a sample, held until the next one: per actuator input `I` of
/// the plant (`L`, the lanes of one actuator, for the quarter car).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command<I = f64> {
    /// Desired actuator force Fd [N] (0 for passive).
    pub desired_force_n: I,
    /// Servo-valve command u [V], after the saturation.
    pub valve_v: I,
}

/// A sampled controller of a plant with state `S`, actuator inputs `I` and road heights `W`
/// under its tyres (`L`, one tyre, for the quarter car), for `L::WIDTH` runs at once
/// (`L = f64`: one run).
pub trait Controller<L: Lane = f64, S = [L; N_STATES], I = L, W = L> {
    /// Reads the plant state at a sample and returns the command to hold until the next one.
    /// Internal integrators advance by the sample period Ts here, once per call.
    fn update(&mut self, x: &S) -> Command<I>;
    /// [`Self::update`] with the road height `road_m` [m] under the tyre (each tyre) at the
    /// sample, which the run loop calls. A controller that reads the tyre deflection
    /// `xu - xr` (LQR) overrides it; every other one ignores the road.
    #[inline(always)]
    fn update_on_road(&mut self, x: &S, road_m: W) -> Command<I> {
        let _ = road_m;
        self.update(x)
    }
    /// Called at each sample before [`Self::update_on_road`] with the sample's time and the
    /// road (heights by time), for a controller that sees the road ahead
    /// ([`crate::control::preview`]); every other one ignores it.
    #[inline(always)]
    fn see_road(&mut self, t_s: f64, road: &dyn Fn(f64) -> f64) {
        let _ = (t_s, road);
    }
    /// [`Self::see_road`] with the left and right tracks' heights by time at the front axle
    /// (the one track twice for a plant with one), which the run loop calls; by default the
    /// left track goes to [`Self::see_road`]. A car's law that previews both tracks overrides
    /// it.
    #[inline(always)]
    fn see_tracks(&mut self, t_s: f64, road: &dyn Fn(f64) -> [f64; 2]) {
        self.see_road(t_s, &|t| road(t)[0]);
    }
    /// Back to the initial internal state (integrators and memories at 0).
    fn reset(&mut self);
    /// Lane `lane`'s run diverged and its state is parked at rest: put its integrators at 0
    /// too, so its values stay finite. Nothing to do for one run, which then stops.
    #[inline(always)]
    fn park_lane(&mut self, lane: usize) {
        let _ = lane;
    }
}
