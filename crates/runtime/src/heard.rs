//! What a robot has heard over the transport: the other robots' states by round and
//! whether they are alive, and from that the candidates and the certificate of its cell.
//!
//! # The certificate with stale or missing states
//! Robot i's cell is final once every robot nearer than its security radius `2 R_i` has been
//! used ([`ladybug_geometry::voronoi_cell`]). For a robot j whose state at the wanted time is
//! not used, i needs a lower bound on j's distance then. Every robot moves at most
//! `s = dt ‖K‖ diam(Q)` per step ([`crate::RobotKnowledge::max_step`]), so a state of j from a
//! round `a` rounds away puts j at a distance of at least `d − a s`, where d is its distance
//! in that state; a state beyond the communication range R says only "at least R", so
//! `R − a s`. The unseen distance passed to the certificate is the least such bound; a robot
//! never heard from (and not known gone) bounds it by 0.

use crate::payload::StateMsg;
use ladybug_geometry::Point;
use std::collections::BTreeMap;

/// Whether a robot is alive, as liveliness says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Liveness {
    /// No token seen yet (startup).
    Unknown,
    /// Its liveliness token is present.
    Alive,
    /// Its token was deleted: dead or frozen past the lease. Never revived.
    Gone,
}

/// Which states the cell uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gather {
    /// Lock-step: exactly the round-t states.
    Exact,
    /// Asynchronous: each robot's latest state, if at most `max_age` rounds old.
    Latest {
        /// The oldest state still used as a candidate, in rounds.
        max_age: u64,
    },
}

/// The candidates of a cell and its certificate's unseen distance.
#[derive(Debug, Clone, Default)]
pub struct Gathered {
    /// `(j, p_j)` used for the cell.
    pub candidates: Vec<(usize, Point)>,
    /// `(j, â_j)` of the candidates (learned density; for consensus).
    pub a_hats: Vec<(usize, Vec<f64>)>,
    /// The least lower bound on the distance of a robot not among the candidates.
    pub unseen_distance: f64,
    /// `(j, bound)` for every robot not among the candidates (and not gone).
    pub missing: Vec<(usize, f64)>,
    /// Every robot not gone has a state for exactly the wanted round (used or out of
    /// range): waiting longer cannot make the cell certifiable.
    pub complete: bool,
}

/// The states robot `me` holds of the others.
#[derive(Debug, Clone)]
pub struct Heard {
    me: usize,
    range: Option<f64>,
    liveness: Vec<Liveness>,
    rounds: Vec<BTreeMap<u64, StateMsg>>,
}

impl Heard {
    /// Nothing heard yet from any of `robots` robots.
    pub fn new(me: usize, robots: usize, range: Option<f64>) -> Self {
        Self {
            me,
            range,
            liveness: vec![Liveness::Unknown; robots],
            rounds: vec![BTreeMap::new(); robots],
        }
    }

    /// Store a state (duplicates and states of unknown robots are ignored). Returns whether
    /// it was new.
    pub fn store(&mut self, msg: StateMsg) -> bool {
        let j = msg.robot;
        if j == self.me || j >= self.rounds.len() || self.liveness[j] == Liveness::Gone {
            return false;
        }
        if self.rounds[j].contains_key(&msg.round) {
            return false;
        }
        self.rounds[j].insert(msg.round, msg);
        true
    }

    /// Set j's liveness to `now` ([`Liveness::Alive`] or [`Liveness::Gone`];
    /// [`Liveness::Unknown`] changes nothing); returns the previous value.
    pub fn set_liveness(&mut self, j: usize, now: Liveness) -> Option<Liveness> {
        if j == self.me || j >= self.liveness.len() {
            return None;
        }
        let before = self.liveness[j];
        if before == Liveness::Gone {
            return Some(before);
        }
        match now {
            Liveness::Alive => self.liveness[j] = Liveness::Alive,
            Liveness::Gone => {
                self.rounds[j].clear();
                self.liveness[j] = Liveness::Gone;
            }
            Liveness::Unknown => {}
        }
        Some(before)
    }

    /// j's liveness.
    pub fn liveness(&self, j: usize) -> Liveness {
        self.liveness[j]
    }

    /// Whether every other robot's token has been seen (or is gone).
    pub fn all_known(&self) -> bool {
        self.liveness
            .iter()
            .enumerate()
            .all(|(j, l)| j == self.me || *l != Liveness::Unknown)
    }

    /// Mark the robots never seen as gone (after the startup wait).
    pub fn give_up_on_unknown(&mut self) -> Vec<usize> {
        let mut out = Vec::new();
        for j in 0..self.liveness.len() {
            if j != self.me && self.liveness[j] == Liveness::Unknown {
                self.liveness[j] = Liveness::Gone;
                self.rounds[j].clear();
                out.push(j);
            }
        }
        out
    }

    /// Robots not gone, other than me.
    pub fn alive_others(&self) -> usize {
        self.liveness
            .iter()
            .enumerate()
            .filter(|(j, l)| *j != self.me && **l != Liveness::Gone)
            .count()
    }

    /// Forget states older than round `keep_from`, keeping each robot's newest older one
    /// (still useful for a bound).
    pub fn prune(&mut self, keep_from: u64) {
        for r in &mut self.rounds {
            let older: Vec<u64> = r.range(..keep_from).map(|(k, _)| *k).collect();
            if let Some((_, rest)) = older.split_last() {
                for k in rest {
                    r.remove(k);
                }
            }
        }
    }

    /// The candidates for robot `me` at `position` for round `target`, and the certificate's
    /// unseen distance, with `step` the largest move per round.
    pub fn gather(&self, target: u64, position: Point, how: Gather, step: f64) -> Gathered {
        let range = self.range.unwrap_or(f64::INFINITY);
        let mut g = Gathered {
            unseen_distance: f64::INFINITY,
            complete: true,
            ..Gathered::default()
        };
        for (j, states) in self.rounds.iter().enumerate() {
            if j == self.me || self.liveness[j] == Liveness::Gone {
                continue;
            }
            let (used, bound) = match how {
                Gather::Exact => match states.get(&target) {
                    Some(s) => {
                        let d = (s.position - position).norm();
                        if d <= range {
                            (Some(s), 0.0)
                        } else {
                            (None, range)
                        }
                    }
                    None => {
                        g.complete = false;
                        // The nearest held round on either side.
                        let before = states.range(..target).next_back();
                        let after = states.range(target + 1..).next();
                        let b = [before, after]
                            .into_iter()
                            .flatten()
                            .map(|(r, s)| bound_from(s, *r, target, position, range, step))
                            .fold(0.0, f64::max);
                        (None, b)
                    }
                },
                Gather::Latest { max_age } => match states.iter().next_back() {
                    Some((r, s)) => {
                        let age = r.abs_diff(target);
                        let d = (s.position - position).norm();
                        if age <= max_age && d <= range {
                            (Some(s), 0.0)
                        } else {
                            // One more round: j's clock may be a round ahead of ours.
                            (None, bound_from(s, *r, target + 1, position, range, step))
                        }
                    }
                    None => {
                        g.complete = false;
                        (None, 0.0)
                    }
                },
            };
            match used {
                Some(s) => {
                    g.candidates.push((j, s.position));
                    if !s.a_hat.is_empty() {
                        g.a_hats.push((j, s.a_hat.clone()));
                    }
                }
                None => {
                    g.unseen_distance = g.unseen_distance.min(bound);
                    g.missing.push((j, bound));
                }
            }
        }
        g
    }
}

/// A lower bound on j's distance at round `target` from its state at round `r`.
fn bound_from(s: &StateMsg, r: u64, target: u64, position: Point, range: f64, step: f64) -> f64 {
    let d = (s.position - position).norm().min(range);
    (d - step * r.abs_diff(target) as f64).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(robot: usize, round: u64, x: f64, y: f64) -> StateMsg {
        StateMsg {
            robot,
            round,
            time: round as f64 * 0.01,
            position: Point::new(x, y),
            a_hat: vec![],
        }
    }

    #[test]
    // The bounds compared exactly are 0 and R themselves (no arithmetic on them).
    #[allow(clippy::float_cmp)]
    fn exact_gather_uses_only_the_round_and_bounds_the_rest() {
        let mut h = Heard::new(0, 4, None);
        for j in 1..4 {
            h.set_liveness(j, Liveness::Alive);
        }
        h.store(state(1, 5, 0.6, 0.5));
        h.store(state(2, 4, 0.9, 0.5)); // one round old: at least 0.4 - 0.01 away
        let g = h.gather(5, Point::new(0.5, 0.5), Gather::Exact, 0.01);
        assert_eq!(g.candidates, vec![(1, Point::new(0.6, 0.5))]);
        assert!(!g.complete);
        // Robot 3 was never heard from: bound 0.
        assert_eq!(g.unseen_distance, 0.0);
        h.set_liveness(3, Liveness::Gone);
        let g = h.gather(5, Point::new(0.5, 0.5), Gather::Exact, 0.01);
        assert!((g.unseen_distance - 0.39).abs() < 1e-15);
        assert_eq!(g.missing.len(), 1);
        // Out of range: bound R, and complete once every round-5 state is in.
        let mut h = Heard::new(0, 3, Some(0.3));
        h.store(state(1, 5, 0.6, 0.5));
        h.store(state(2, 5, 0.95, 0.5));
        let g = h.gather(5, Point::new(0.5, 0.5), Gather::Exact, 0.01);
        assert!(g.complete);
        assert_eq!(g.candidates.len(), 1);
        assert_eq!(g.unseen_distance, 0.3);
    }

    #[test]
    fn latest_gather_ages_states() {
        let mut h = Heard::new(0, 2, None);
        h.set_liveness(1, Liveness::Alive);
        h.store(state(1, 2, 0.9, 0.5));
        let fresh = h.gather(4, Point::new(0.5, 0.5), Gather::Latest { max_age: 2 }, 0.01);
        assert_eq!(fresh.candidates.len(), 1);
        let old = h.gather(
            10,
            Point::new(0.5, 0.5),
            Gather::Latest { max_age: 2 },
            0.01,
        );
        assert!(old.candidates.is_empty());
        // 0.4 away 9 rounds before round 11 (one round of clock slack).
        assert!((old.unseen_distance - (0.4 - 0.09)).abs() < 1e-12);
    }

    #[test]
    fn prune_keeps_the_newest_older_state() {
        let mut h = Heard::new(0, 2, None);
        for r in 0..10 {
            h.store(state(1, r, 0.5, 0.1 + 0.01 * r as f64));
        }
        h.prune(8);
        let kept: Vec<u64> = h.rounds[1].keys().copied().collect();
        assert_eq!(kept, vec![7, 8, 9]);
    }
}
