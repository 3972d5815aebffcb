//! When frames step and outputs fall: output k at exactly t_k = k·interval
//! (and the last at t = duration), reached by shortening the one frame that
//! would step past t_k.
//!
//! The plan is kept in `f64` from the last output time (`last + j·dt`, j the
//! frames since), not from the world's running time sum, so that rounding of
//! the `f32` time step never accumulates into a spurious short step: a scene
//! whose interval is a multiple of dt steps exactly as with a fixed dt. The
//! schedule is a pure function of (dt, interval, duration) and the frame
//! count, so a resumed run replays it up to the checkpoint's frame.

/// An output time closer than this to the planned time counts as reached, s:
/// no frame is ever shorter.
pub const TIME_TOLERANCE: f64 = 1e-6;

/// One frame of the plan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedFrame {
    /// Its time step, s: the scene's dt, or less for the frame that lands on an output time.
    pub dt: f32,
    /// Whether an output step (metrics row, exports) follows it.
    pub output: bool,
}

/// The frame and output plan of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    dt: f32,
    interval: f64,
    duration: f64,
    /// Index of the next output time (row 0 is t = 0).
    k: u64,
    /// Time of the last output, s.
    last: f64,
    /// Frames stepped since it.
    j: u64,
    /// Frames stepped.
    frame: u64,
    done: bool,
}

impl Schedule {
    /// The plan from t = 0 for time step `dt`, output `interval` and `duration` (s).
    pub fn new(dt: f32, interval: f64, duration: f64) -> Self {
        Schedule { dt, interval, duration, k: 1, last: 0.0, j: 0, frame: 0, done: duration <= TIME_TOLERANCE }
    }

    /// The plan as it stands after `frame` frames.
    pub fn after(dt: f32, interval: f64, duration: f64, frame: u64) -> Self {
        let mut s = Self::new(dt, interval, duration);
        while s.frame < frame && s.advance().is_some() {}
        s
    }

    /// The next output time, s.
    fn target(&self) -> f64 {
        let t = self.k as f64 * self.interval;
        if t >= self.duration - TIME_TOLERANCE {
            self.duration
        } else {
            t
        }
    }

    /// Planned time now, s.
    pub fn time(&self) -> f64 {
        self.last + self.j as f64 * self.dt as f64
    }

    /// Frames planned so far.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// The next frame, `None` once the last output (t = duration) is reached.
    pub fn peek(&self) -> Option<PlannedFrame> {
        if self.done {
            return None;
        }
        let dt = self.dt as f64;
        let rest = self.target() - self.time();
        Some(if rest > dt + TIME_TOLERANCE {
            PlannedFrame { dt: self.dt, output: false }
        } else if rest >= dt - TIME_TOLERANCE {
            PlannedFrame { dt: self.dt, output: true }
        } else {
            // rest > TIME_TOLERANCE: an output time closer than that was taken as reached.
            PlannedFrame { dt: rest as f32, output: true }
        })
    }

    /// Takes the next frame.
    pub fn advance(&mut self) -> Option<PlannedFrame> {
        let f = self.peek()?;
        self.frame += 1;
        if f.output {
            self.last = self.target();
            self.j = 0;
            if self.last >= self.duration - TIME_TOLERANCE {
                self.done = true;
            } else {
                self.k += 1;
            }
        } else {
            self.j += 1;
        }
        Some(f)
    }

    /// Frames in the whole plan, those already taken included.
    pub fn total_frames(&self) -> u64 {
        let mut s = self.clone();
        while s.advance().is_some() {}
        s.frame
    }

    /// The plan going on to `duration` from where it stands (a resumed run
    /// given another duration): a plan that had ended at its old duration
    /// continues from there to the next output time k·interval.
    pub fn with_duration(mut self, duration: f64) -> Self {
        self.duration = duration;
        let now = self.time();
        if now < duration - TIME_TOLERANCE {
            if self.done {
                self.done = false;
                self.last = now;
                self.j = 0;
                self.k = ((now + TIME_TOLERANCE) / self.interval).floor() as u64 + 1;
            }
        } else {
            self.done = true;
        }
        self
    }

    /// A plan standing at `time` after `frame` frames, going on to the next
    /// output time after it (a checkpoint written on another plan, e.g. by
    /// a treefire that snapped outputs to whole frames).
    pub fn at(dt: f32, interval: f64, duration: f64, frame: u64, time: f64) -> Self {
        let k = ((time + TIME_TOLERANCE) / interval).floor() as u64 + 1;
        let done = time >= duration - TIME_TOLERANCE;
        Schedule { dt, interval, duration, k, last: time, j: 0, frame, done }
    }

    /// Whether the plan stands at an output step (or at t = 0).
    pub fn at_output(&self) -> bool {
        self.j == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(dt: f32, interval: f64, duration: f64) -> Vec<(f64, PlannedFrame)> {
        let mut s = Schedule::new(dt, interval, duration);
        let mut v = Vec::new();
        while let Some(f) = s.advance() {
            v.push((s.time(), f));
        }
        v
    }

    #[test]
    fn a_multiple_of_dt_never_shortens_a_frame() {
        let p = plan(0.03, 0.3, 300.0);
        assert_eq!(p.len(), 10_000);
        assert!(p.iter().all(|(_, f)| f.dt == 0.03));
        assert_eq!(p.iter().filter(|(_, f)| f.output).count(), 1000);
        assert!(p.iter().enumerate().all(|(i, (_, f))| f.output == ((i + 1) % 10 == 0)));
        assert_eq!(Schedule::new(0.025, 0.5, 10.0).total_frames(), 400);
    }

    #[test]
    fn outputs_land_on_exact_times() {
        // dt 0.03, interval 0.5: 16 frames of 0.03 (0.48 s), one of 0.02, …
        let p = plan(0.03, 0.5, 2.0);
        let outs: Vec<f64> = p.iter().filter(|(_, f)| f.output).map(|(t, _)| *t).collect();
        assert_eq!(outs, [0.5, 1.0, 1.5, 2.0]);
        assert_eq!(p[16].1.dt, (0.5 - 16.0 * 0.03f32 as f64) as f32);
        assert!(p[16].1.dt > 0.0199 && p[16].1.dt < 0.0201);
        assert_eq!(p[17].1.dt, 0.03);
        // 24 fps: every output time k/24.
        let p = plan(0.03, 1.0 / 24.0, 1.0);
        let outs: Vec<f64> = p.iter().filter(|(_, f)| f.output).map(|(t, _)| *t).collect();
        assert_eq!(outs.len(), 24);
        assert!(outs.iter().enumerate().all(|(k, &t)| (t - (k + 1) as f64 / 24.0).abs() < 1e-12));
    }

    #[test]
    fn duration_is_the_last_output_and_tiny_rests_are_reached() {
        let p = plan(0.03, 0.5, 0.7);
        assert_eq!(p.last().unwrap().0, 0.7);
        assert!(p.last().unwrap().1.output);
        // 2 µs past an output: one short frame, never one under the tolerance.
        let p = plan(0.03, 0.5, 0.500002);
        let short = p.last().unwrap().1.dt as f64;
        assert!(short > TIME_TOLERANCE && short < 3e-6, "{short}");
        let p = plan(0.03, 0.5, 0.5000005);
        assert_eq!(p.last().unwrap().0, 0.5000005);
        assert!(p.iter().all(|(_, f)| f.dt as f64 > TIME_TOLERANCE));
    }

    #[test]
    fn replay_equals_the_plan() {
        let mut s = Schedule::new(0.03, 0.5, 5.0);
        for _ in 0..37 {
            s.advance();
        }
        assert_eq!(Schedule::after(0.03, 0.5, 5.0, 37), s);
        assert_eq!(s.total_frames(), Schedule::new(0.03, 0.5, 5.0).total_frames());
    }

    #[test]
    fn an_ended_plan_goes_on_to_a_longer_duration() {
        // 3.99 s = 133 frames, off the 0.3 s grid: continued to 4.5 s it
        // steps as the 4.5 s plan does.
        let cut = Schedule::after(0.03, 0.3, 3.99, 200).with_duration(4.5);
        let mut whole = Schedule::after(0.03, 0.3, 4.5, 133);
        assert_eq!(cut.frame(), 133);
        assert!(cut.at_output() && !whole.at_output());
        let mut cut = cut;
        while let Some(f) = whole.advance() {
            assert_eq!(cut.advance(), Some(f));
        }
        assert_eq!(cut.advance(), None);
        // A checkpoint from another plan (outputs every 17 frames of 0.03 s): on to 1.0 s.
        let mut odd = Schedule::at(0.03, 0.5, 2.0, 17, 17.0 * 0.03f32 as f64);
        let mut t = odd.time();
        while let Some(f) = odd.advance() {
            t += f.dt as f64;
            if f.output {
                break;
            }
        }
        assert!((t - 1.0).abs() < 1e-6, "{t}");
    }
}
