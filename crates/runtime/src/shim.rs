//! The seeded loss and delay shim between the transport and the controller (the kernel
//! here has no netem, and over TCP a dropped packet is a retransmission, not a loss).
//!
//! Every state message that reaches a robot, by subscription or as a re-query's reply,
//! passes through it: it is dropped with probability `drop` (a ChaCha8 stream seeded by
//! the run's seed and the receiving robot's index, so a run's losses are reproducible as
//! far as the arrival order is), otherwise delivered `delay` after its arrival.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// The shim of one robot.
#[derive(Debug, Clone)]
pub struct Shim<T> {
    drop: f64,
    delay: Duration,
    rng: ChaCha8Rng,
    queue: VecDeque<(Instant, T)>,
}

impl<T> Shim<T> {
    /// Drop with probability `drop` (in [0, 1)), delay by `delay`; seeded by
    /// `(seed, robot)`.
    pub fn new(drop: f64, delay: Duration, seed: u64, robot: usize) -> Self {
        let stream = seed ^ (robot as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        Self {
            drop,
            delay,
            rng: ChaCha8Rng::seed_from_u64(stream),
            queue: VecDeque::new(),
        }
    }

    /// A message arrived at `now`: returns false if the shim dropped it.
    pub fn arrive(&mut self, item: T, now: Instant) -> bool {
        if self.drop > 0.0 && self.rng.random::<f64>() < self.drop {
            return false;
        }
        self.queue.push_back((now + self.delay, item));
        true
    }

    /// The next message due at or before `now` (in arrival order: the delay is constant).
    pub fn due(&mut self, now: Instant) -> Option<T> {
        if self.queue.front().is_some_and(|(at, _)| *at <= now) {
            self.queue.pop_front().map(|(_, item)| item)
        } else {
            None
        }
    }

    /// When the next held message is due.
    pub fn next_due(&self) -> Option<Instant> {
        self.queue.front().map(|(at, _)| *at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_at_the_rate_and_delays_by_the_delay() {
        let t0 = Instant::now();
        let mut s = Shim::new(0.3, Duration::from_millis(30), 7, 2);
        let n = 20_000;
        let kept = (0..n).filter(|&k| s.arrive(k, t0)).count();
        // Binomial(20000, 0.7): standard deviation 65, so ±400 is over 6 sigma.
        assert!((kept as i64 - 14_000).abs() < 400, "{kept}");
        assert!(s.due(t0 + Duration::from_millis(29)).is_none());
        assert!(s.due(t0 + Duration::from_millis(30)).is_some());
        // The same seed and robot drop the same messages; another robot others.
        let pattern = |robot| {
            let mut s = Shim::new(0.5, Duration::ZERO, 7, robot);
            (0..64).map(|k| s.arrive(k, t0)).collect::<Vec<_>>()
        };
        assert_eq!(pattern(1), pattern(1));
        assert_ne!(pattern(1), pattern(2));
    }
}
