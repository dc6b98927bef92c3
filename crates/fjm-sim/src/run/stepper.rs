//! [`Stepper`]: the closed loop one control sample at a time, for `fjm bench SCENARIO`.

use super::{Clock, Divergence, Loop, SampleSink};

/// One control sample at a time ([`Simulation::stepper`]).
pub struct Stepper<'a> {
    pub(super) lp: Loop<'a>,
    pub(super) x0: Vec<f64>,
    pub(super) k: usize,
}

impl Stepper<'_> {
    /// One whole sample k: reference, controller, sink, internal update, the held plant steps of
    /// the scenario's integrator (with the disturbances); after the last interval the next call starts again at x(0).
    /// Does not allocate (besides what the sink does).
    ///
    /// # Errors
    /// A non-finite input, internal state or plant state (the stepper then starts again).
    pub fn step(&mut self, sink: &mut dyn SampleSink) -> Result<(), Divergence> {
        let r = self.step_inner(sink);
        if r.is_err() || self.k == self.lp.clock.intervals {
            self.restart();
        }
        r
    }

    fn step_inner(&mut self, sink: &mut dyn SampleSink) -> Result<(), Divergence> {
        let (lp, k) = (&mut self.lp, self.k);
        let t = lp.clock.time(k);
        lp.sample_reference(t);
        lp.control(t)?;
        lp.record(k, t, sink);
        lp.advance_internal(k)?;
        lp.integrate_held(k)?;
        self.k += 1;
        Ok(())
    }

    fn restart(&mut self) {
        self.k = 0;
        self.lp.x.copy_from_slice(&self.x0);
        let _ = self.lp.init();
    }

    /// The plant part of sample k alone: the held plant steps from `x` with the applied input
    /// `u` (and the disturbances); the result is [`Stepper::x`]. Does not allocate.
    ///
    /// # Errors
    /// A non-finite plant state.
    pub fn plant_step(&mut self, k: usize, x: &[f64], u: &[f64]) -> Result<(), Divergence> {
        self.lp.x.copy_from_slice(x);
        self.lp.u_applied.copy_from_slice(u);
        self.lp.integrate_held(k)
    }

    /// The current plant state.
    pub fn x(&self) -> &[f64] {
        &self.lp.x
    }

    /// The sampling.
    pub fn clock(&self) -> Clock {
        self.lp.clock
    }
}
