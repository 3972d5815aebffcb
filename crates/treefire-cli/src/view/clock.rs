//! The fixed-step clock of the viewer: the simulation advances in steps of
//! its own dt, decoupled from drawing (an accumulator, as in Fiedler's "Fix
//! your timestep" and bevy's fixed timestep). At most `max_steps` steps run
//! per drawn frame; when the simulation is slower than real time the backlog
//! is dropped, so the view stays responsive and the simulation runs slow
//! rather than spiralling.

/// Real time owed to the simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimClock {
    /// Simulation step, s.
    pub dt: f32,
    /// Most steps per drawn frame.
    pub max_steps: u32,
    /// Real time not yet simulated, s (< dt after every `advance`).
    pub owed: f32,
}

impl SimClock {
    /// A clock for steps of `dt` seconds, at most `max_steps` per frame.
    pub fn new(dt: f32, max_steps: u32) -> Self {
        SimClock { dt, max_steps: max_steps.max(1), owed: 0.0 }
    }

    /// Adds `real_dt` seconds of wall time; returns how many steps to run now.
    pub fn advance(&mut self, real_dt: f32) -> u32 {
        if !(real_dt.is_finite() && real_dt > 0.0 && self.dt > 0.0) {
            return 0;
        }
        self.owed += real_dt;
        let due = (self.owed / self.dt).floor();
        let n = (due as u32).min(self.max_steps);
        self.owed -= n as f32 * self.dt;
        if n == self.max_steps {
            self.owed = self.owed.min(self.dt * 0.999);
        }
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_follow_real_time_at_the_fixed_dt() {
        let mut c = SimClock::new(0.03, 4);
        // 60 Hz drawing for one second → 33 steps of 30 ms (1 s / 0.03 s), whatever the frame rate.
        let steps: u32 = (0..60).map(|_| c.advance(1.0 / 60.0)).sum();
        assert!((32..=34).contains(&steps), "{steps}");
        let mut c = SimClock::new(0.03, 4);
        let steps: u32 = (0..240).map(|_| c.advance(1.0 / 240.0)).sum();
        assert!((32..=34).contains(&steps), "{steps}");
    }

    #[test]
    fn a_slow_frame_runs_at_most_max_steps_and_drops_the_backlog() {
        let mut c = SimClock::new(0.03, 3);
        assert_eq!(c.advance(2.0), 3);
        assert!(c.owed < 0.03);
        assert_eq!(c.advance(0.0), 0);
        assert_eq!(c.advance(f32::NAN), 0);
    }
}
