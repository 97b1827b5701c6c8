//! Where a step runs: on a worker of rayon's pool, entered once per call.

/// Run `f` on a worker thread of rayon's current pool (on the calling thread when it
/// already is one) and return its result.
///
/// A step runs a dozen parallel loops (the partition's phases, the cells, the update).
/// Each one called from a thread outside the pool enters it by itself: it queues its
/// work, wakes a worker and sleeps until the work is done, two cross-thread wake-ups
/// per loop. Inside the pool a loop's work is split among the workers directly. So a
/// step enters the pool once, here: `adaptive_loop 1000 200` on one thread spent 23% of
/// its time in those hand-overs (2.58 → 1.98 µs per robot-step, `docs/performance.md`).
/// What `f` computes does not depend on the thread it runs on (every parallel result is
/// combined in a fixed order), so the bits are those of a call from outside.
///
/// A panic in `f` is resumed on the calling thread.
///
/// # Example
/// ```
/// let sum: u64 = ladybug_control::on_thread_pool(|| (1..=10u64).sum());
/// assert_eq!(sum, 55);
/// ```
pub fn on_thread_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}
