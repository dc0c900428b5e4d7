//! The controller's own clock: the law runs every `period` steps and its
//! command acts `latency` steps after the state it was computed from.
//!
//! Between ticks the command is held (zero-order hold). A command computed
//! at step k acts from step k + latency; until the first one arrives the
//! agents are given the idle command (no turn asked, no drive). With the
//! defaults (period 1, latency 0) every step computes and applies its own
//! command: the first release's loop, bit for bit.
//!
//! [`CommandDelay`] holds the commands in flight in a fixed ring of rows,
//! one command per agent per tick, allocated once.

use crate::formation::{Command, LawCase, Saturation};

/// Period and latency of the controller, in physics steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ControlTiming {
    /// The law runs at steps 0, period, 2·period, … (≥ 1).
    pub period_steps: u64,
    /// Steps from a command's state to its first step acting (≥ 0).
    pub latency_steps: u64,
}

impl Default for ControlTiming {
    fn default() -> Self {
        Self { period_steps: 1, latency_steps: 0 }
    }
}

impl ControlTiming {
    /// Whether the law runs at `step`.
    #[must_use]
    pub fn is_tick(&self, step: u64) -> bool {
        step.is_multiple_of(self.period_steps.max(1))
    }
}

/// The idle command: no turn asked, no drive.
pub const IDLE: Command = Command { turn_rate: 0.0, accel: 0.0, case: LawCase::Regular, saturation: Saturation::NONE };

/// Commands in flight between the law and the actuators.
#[derive(Debug, Clone)]
pub struct CommandDelay {
    timing: ControlTiming,
    agents: usize,
    /// The command acting now, by agent.
    current: Vec<Command>,
    /// `capacity` commands per agent, agent by agent: a ring of rows.
    rows: Vec<Command>,
    /// The tick step of each row.
    ticks: Vec<u64>,
    capacity: usize,
    head: usize,
    len: usize,
}

impl CommandDelay {
    /// For `agents` agents, all idle.
    #[must_use]
    pub fn new(timing: ControlTiming, agents: usize) -> Self {
        let period = timing.period_steps.max(1);
        let capacity = Self::rows_in_flight(timing);
        Self {
            timing: ControlTiming { period_steps: period, ..timing },
            agents,
            current: vec![IDLE; agents],
            rows: vec![IDLE; capacity * agents],
            ticks: vec![0; capacity],
            capacity,
            head: 0,
            len: 0,
        }
    }

    /// Rows of commands in flight at most (0 without latency).
    #[must_use]
    pub fn rows_in_flight(timing: ControlTiming) -> usize {
        if timing.latency_steps == 0 { 0 } else { (timing.latency_steps / timing.period_steps.max(1)) as usize + 2 }
    }

    #[must_use]
    pub fn timing(&self) -> ControlTiming {
        self.timing
    }

    /// Adds an agent (idle, no commands in flight for it).
    pub fn add_agent(&mut self) {
        self.rows.extend(std::iter::repeat_n(IDLE, self.capacity));
        self.current.push(IDLE);
        self.agents += 1;
    }

    /// Makes the commands computed at ticks up to `step` − latency act: call
    /// once per step, before [`offer`](Self::offer) and [`acting`](Self::acting).
    pub fn release(&mut self, step: u64) {
        while self.len > 0 && self.ticks[self.head] + self.timing.latency_steps <= step {
            for (i, current) in self.current.iter_mut().enumerate() {
                *current = self.rows[i * self.capacity + self.head];
            }
            self.head = (self.head + 1) % self.capacity;
            self.len -= 1;
        }
    }

    /// Agent `i`'s command computed at tick `step`: acting now without
    /// latency, else queued for step + latency.
    #[inline]
    pub fn offer(&mut self, step: u64, i: usize, command: Command) {
        if self.timing.latency_steps == 0 {
            self.current[i] = command;
        } else {
            let row = (self.head + self.len) % self.capacity;
            self.rows[i * self.capacity + row] = command;
            self.ticks[row] = step;
        }
    }

    /// Closes the row of tick `step` once every agent has offered its command.
    pub fn close_tick(&mut self) {
        if self.timing.latency_steps > 0 && self.len < self.capacity {
            self.len += 1;
        }
    }

    /// Agent `i`'s command acting from this step.
    #[must_use]
    #[inline]
    pub fn acting(&self, i: usize) -> &Command {
        &self.current[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(w: f64) -> Command {
        Command { turn_rate: w, ..IDLE }
    }

    /// Drives one agent through `steps` steps: the command offered at tick k
    /// is k + 1 (idle is 0); returns the command acting at each step.
    fn acting(timing: ControlTiming, steps: u64) -> Vec<f64> {
        let mut delay = CommandDelay::new(timing, 1);
        (0..steps)
            .map(|s| {
                delay.release(s);
                if timing.is_tick(s) {
                    delay.offer(s, 0, cmd(s as f64 + 1.0));
                    delay.close_tick();
                }
                delay.release(s);
                delay.acting(0).turn_rate
            })
            .collect()
    }

    #[test]
    fn period_holds_and_latency_delays() {
        assert_eq!(acting(ControlTiming::default(), 5), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(acting(ControlTiming { period_steps: 3, latency_steps: 0 }, 7), [1.0, 1.0, 1.0, 4.0, 4.0, 4.0, 7.0]);
        // Latency 2: idle (0) for steps 0 and 1, then step 0's command (1), …
        let a = acting(ControlTiming { period_steps: 1, latency_steps: 2 }, 6);
        assert_eq!(a, [0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
        let a = acting(ControlTiming { period_steps: 2, latency_steps: 3 }, 9);
        assert_eq!(a, [0.0, 0.0, 0.0, 1.0, 1.0, 3.0, 3.0, 5.0, 5.0]);
    }
}
