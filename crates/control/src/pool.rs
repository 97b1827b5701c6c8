//! Where a step runs: on a worker of rayon's pool, entered once per call.

/// Whether some parallel loop of a piece of work (a step, a run) splits it among threads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loops {
    /// Some loop splits: entering the pool once saves a hand-over per such loop.
    Split,
    /// Every loop runs on the calling thread: entering would be a hand-over for nothing.
    Inline,
}

impl Loops {
    /// For `items` items (robots) in loops of at least `min_per_task` items per task: a
    /// loop splits from `2 · min_per_task` items.
    pub fn of(items: usize, min_per_task: usize) -> Self {
        if items >= 2 * min_per_task {
            Loops::Split
        } else {
            Loops::Inline
        }
    }
}

/// Run `f` on a worker thread of rayon's current pool when its `loops` split (on the
/// calling thread when it already is one, or when they do not) and return its result. A
/// caller knows its loops' smallest task: a step of n robots whose loops take at least
/// `MIN_ROBOTS_PER_TASK` robots per task splits from `n = 2 · MIN_ROBOTS_PER_TASK`
/// ([`Loops::of`]).
///
/// A step runs a dozen parallel loops (the partition's phases, the cells, the update).
/// Each one that splits, called from a thread outside the pool, enters it by itself: it
/// queues its work, wakes a worker and sleeps until the work is done, two cross-thread
/// wake-ups per loop. Inside the pool a loop's work is split among the workers directly.
/// So a step enters the pool once, here: `adaptive_loop 1000 200` on one thread spent 23%
/// of its time in those hand-overs (2.58 → 1.98 µs per robot-step, `docs/performance.md`).
/// It enters through [`ladybug_geometry::on_pool_awake`], which also keeps the other
/// workers awake until the step ends: a worker left idle by a serial part (the
/// partition's mesh update) would otherwise fall asleep and wake late for the next pass.
/// On a pool of one thread `f` stays on the calling thread too, and no loop splits there
/// ([`ladybug_geometry::min_items_per_task`]): handing the step to the only worker cost
/// two context switches per step, some 7% of `nonadaptive_loop 1000` on one thread.
/// A loop too short to split runs on the calling thread without entering the pool, so a
/// step none of whose loops split is left there: entering would be one hand-over for
/// nothing (it doubled the 10-robot library step, 76 → 151 µs, and made the 64-robot
/// non-adaptive step 2.8× slower, when it did). What `f` computes does not depend on the
/// thread it runs on (every parallel result is combined in a fixed order), so the bits
/// are those of a call from outside.
///
/// A panic in `f` is resumed on the calling thread.
///
/// # Example
/// ```
/// use ladybug_control::{Loops, on_thread_pool};
/// let sum: u64 = on_thread_pool(Loops::of(1000, 64), || (1..=10u64).sum());
/// assert_eq!(sum, 55);
/// assert_eq!(Loops::of(127, 64), Loops::Inline);
/// ```
pub fn on_thread_pool<R: Send>(loops: Loops, f: impl FnOnce() -> R + Send) -> R {
    match loops {
        Loops::Split => ladybug_geometry::on_pool_awake(f),
        Loops::Inline => f(),
    }
}
