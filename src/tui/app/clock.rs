//! Time for the explorer: pause, the speed asked for, the steps owed since
//! the last tick, and the speed measured.

use std::time::Duration;

/// Simulation speeds the `+`/`-` keys step through, in time steps per second.
pub const SPEEDS: &[u32] = &[
    1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000,
    1_000_000,
];
/// Fastest speed that can be asked for (the `:speed` command's bound).
pub const MAX_SPEED: u32 = 1_000_000;
/// Speed at the start when the settings file gives none.
pub const DEFAULT_SPEED: u32 = 100;

#[derive(Debug, Clone)]
pub struct Clock {
    pub paused: bool,
    /// Steps per second asked for.
    pub rate: u32,
    /// The time of the last tick, as the event loop gave it.
    pub now: Duration,
    /// Measured speed, steps per second; `None` until half a second has
    /// run since the start or the last resume (no stale or zero figure).
    pub measured_rate: Option<f64>,
    /// Time and step count the speed is measured from; set at the first
    /// tick after the start or a resume (the paused time is not counted).
    rate_mark: Option<(Duration, u64)>,
    last_advance: Option<Duration>,
    due: f64,
    /// Steps run since the session started (all of them, any cause).
    pub total_steps: u64,
}

impl Default for Clock {
    fn default() -> Self {
        Clock {
            paused: false,
            rate: DEFAULT_SPEED,
            now: Duration::ZERO,
            measured_rate: None,
            rate_mark: None,
            last_advance: None,
            due: 0.0,
            total_steps: 0,
        }
    }
}

impl Clock {
    /// Steps owed at `now` by the speed setting since the last call, at most
    /// `cap`. Paused, nothing is owed and the paused time is never owed later.
    pub fn steps_due(&mut self, now: Duration, cap: u64) -> u64 {
        self.now = now;
        let last = self.last_advance.replace(now);
        if self.paused {
            self.due = 0.0;
            return 0;
        }
        let dt = last.map_or(0.0, |l| now.saturating_sub(l).as_secs_f64());
        self.due = (self.due + dt * self.rate as f64).min(cap as f64);
        let steps = self.due.floor() as u64;
        self.due -= steps as f64;
        steps
    }

    /// Counts `steps` run and updates the measured speed twice a second.
    pub fn ran(&mut self, steps: u64) {
        self.total_steps += steps;
        let Some((t0, s0)) = self.rate_mark else {
            self.rate_mark = Some((self.now, self.total_steps));
            return;
        };
        let dt = self.now.saturating_sub(t0).as_secs_f64();
        if dt >= 0.5 {
            self.measured_rate = Some((self.total_steps - s0) as f64 / dt);
            self.rate_mark = Some((self.now, self.total_steps));
        }
    }

    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
        // Resume from now: the paused time is not owed as steps.
        self.last_advance = None;
        self.rate_mark = None;
        self.measured_rate = None;
    }

    /// The next preset speed above (`dir` > 0) or below the current one.
    pub fn step_speed(&mut self, dir: i32) {
        self.rate = if dir > 0 {
            SPEEDS.iter().copied().find(|&s| s > self.rate)
        } else {
            SPEEDS.iter().rev().copied().find(|&s| s < self.rate)
        }
        .unwrap_or(self.rate);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owes_steps_by_the_rate_and_nothing_while_paused() {
        let mut c = Clock::default();
        let ms = Duration::from_millis;
        assert_eq!(c.steps_due(ms(0), 1000), 0);
        assert_eq!(c.steps_due(ms(250), 1000), 25);
        c.toggle_pause();
        assert_eq!(c.steps_due(ms(5000), 1000), 0);
        c.toggle_pause();
        assert_eq!(c.steps_due(ms(5010), 1000), 0, "resume owes nothing");
        assert_eq!(c.steps_due(ms(5110), 1000), 10);
        assert_eq!(c.steps_due(ms(60_000), 7), 7, "capped per tick");
    }

    #[test]
    fn no_speed_is_claimed_until_one_was_measured_after_a_resume() {
        let mut c = Clock::default();
        let ms = Duration::from_millis;
        let tick = |c: &mut Clock, t| {
            let n = c.steps_due(ms(t), 1000);
            c.ran(n);
        };
        tick(&mut c, 0);
        tick(&mut c, 600);
        assert_eq!(c.measured_rate, Some(100.0));
        c.toggle_pause();
        assert_eq!(c.measured_rate, None);
        // Paused for 10 s (no ticks), then resumed.
        c.now = ms(10_600);
        c.toggle_pause();
        tick(&mut c, 10_700);
        tick(&mut c, 10_800);
        assert_eq!(
            c.measured_rate, None,
            "0.1 s after resuming: not measured yet"
        );
        tick(&mut c, 11_200);
        assert_eq!(c.measured_rate, Some(100.0), "the pause is not counted");
    }

    #[test]
    fn speed_steps_through_the_presets_from_any_rate() {
        let mut c = Clock {
            rate: 333,
            ..Clock::default()
        };
        c.step_speed(1);
        assert_eq!(c.rate, 500);
        c.rate = 333;
        c.step_speed(-1);
        assert_eq!(c.rate, 200);
        c.rate = MAX_SPEED;
        c.step_speed(1);
        assert_eq!(c.rate, MAX_SPEED);
        c.rate = 1;
        c.step_speed(-1);
        assert_eq!(c.rate, 1);
    }
}
