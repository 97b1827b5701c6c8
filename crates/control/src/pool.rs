//! Where a step runs: on a worker of rayon's pool, entered once per call.

/// The fewest robots for which a step's parallel loops split their work: the adaptive
/// robots go 32 per task (two tasks from 64), the non-adaptive cells 64 (from 128), the
/// partition's phases later still. Below it every loop runs on the calling thread
/// anyway, and [`on_thread_pool`] leaves the step there.
pub const POOL_MIN_ROBOTS: usize = 64;

/// Run `f`, a step (or a run) of `robots` robots, on a worker thread of rayon's current
/// pool (on the calling thread when it already is one, or when `robots <`
/// [`POOL_MIN_ROBOTS`]) and return its result.
///
/// A step runs a dozen parallel loops (the partition's phases, the cells, the update).
/// Each one called from a thread outside the pool enters it by itself: it queues its
/// work, wakes a worker and sleeps until the work is done, two cross-thread wake-ups
/// per loop. Inside the pool a loop's work is split among the workers directly. So a
/// step enters the pool once, here: `adaptive_loop 1000 200` on one thread spent 23% of
/// its time in those hand-overs (2.58 → 1.98 µs per robot-step, `docs/performance.md`).
/// A loop too short to split runs on the calling thread without entering the pool, so a
/// step of fewer than [`POOL_MIN_ROBOTS`] robots stays where it is: entering would be
/// one hand-over for nothing (the 10-robot library step took 151 µs instead of 76 when
/// it did). What `f` computes does not depend on the thread it runs on (every parallel
/// result is combined in a fixed order), so the bits are those of a call from outside.
///
/// A panic in `f` is resumed on the calling thread.
///
/// # Example
/// ```
/// let sum: u64 = ladybug_control::on_thread_pool(1000, || (1..=10u64).sum());
/// assert_eq!(sum, 55);
/// ```
pub fn on_thread_pool<R: Send>(robots: usize, f: impl FnOnce() -> R + Send) -> R {
    if robots < POOL_MIN_ROBOTS {
        f()
    } else {
        rayon::scope(|_| f())
    }
}
