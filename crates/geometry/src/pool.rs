//! Entering rayon's pool for a piece of work whose parallel passes alternate with serial
//! ones (a partition recompute, a simulation step, a whole run), with the other workers
//! kept awake until it ends.

use rayon::iter::{IndexedParallelIterator, MaxLen, MinLen};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Run `f` on a worker of rayon's current pool, its other workers kept awake until `f`
/// returns, and return its result; on the calling thread when that already is a worker.
///
/// Called from outside the pool, each parallel pass of `f` would queue its work, wake a
/// worker and sleep until the work is done: two cross-thread wake-ups per pass. Entered
/// once, the passes split among the workers directly, but a worker with nothing to do
/// between two passes (while `f` runs a serial part) goes to sleep after a few dozen
/// microseconds, and on a virtual machine waking it again takes tens of microseconds: a
/// 1000-robot step of `ladybug run` lost about 100 µs per step so, in its cell pass
/// alone (`step_phases 1000 200`: the first pass over the cells after the partition took
/// 0.42 µs per robot-step on two threads where a second pass over the same cells took
/// 0.32, `docs/performance.md`). So each other worker runs a keeper until `f` returns:
/// it takes whatever work the pool has ([`rayon::yield_now`]) and between pieces of work
/// spins (after a while yielding to the operating system on each round, so that a long
/// serial part does not starve other processes of the core).
///
/// Inside the pool (a step of a run that entered already) `f` just runs: the keepers of
/// the outer call are there, or the caller chose the pool's behaviour itself. On a pool
/// of one thread `f` runs on the calling thread (see [`min_items_per_task`]: handing it to
/// the one worker cost two context switches per call, some 7% of a 1000-robot step of
/// `nonadaptive_loop` on one thread). `f` computes the same bits wherever its passes run
/// (every parallel result of the workspace is combined in a fixed order). A panic in `f`
/// stops the keepers and is resumed on the calling thread.
///
/// # Example
/// ```
/// let sum: u64 = ladybug_geometry::on_pool_awake(|| (1..=10u64).sum());
/// assert_eq!(sum, 55);
/// ```
pub fn on_pool_awake<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    static COUNTS: Counts = Counts::new();
    on_pool_awake_counted(&COUNTS, f)
}

/// What the keepers of [`on_pool_awake`] count (for the tests).
struct Counts {
    /// Keepers running now.
    keepers: AtomicUsize,
    /// Idle rounds on which a keeper yielded to the operating system.
    os_yields: AtomicUsize,
}

impl Counts {
    const fn new() -> Self {
        Self {
            keepers: AtomicUsize::new(0),
            os_yields: AtomicUsize::new(0),
        }
    }
}

/// [`on_pool_awake`] with its keepers counting in `counts`.
fn on_pool_awake_counted<R: Send>(counts: &Counts, f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() || rayon::current_num_threads() == 1 {
        return f();
    }
    let done = &AtomicBool::new(false);
    rayon::scope(|s| {
        let home = rayon::current_thread_index();
        for _ in 1..rayon::current_num_threads() {
            s.spawn(move |_| keep_awake(done, home, counts));
        }
        let _stop = StopOnDrop(done);
        f()
    })
}

/// Sets the flag when `f` returns or unwinds, so that no keeper outlives it (and the
/// scope, which waits for its keepers, cannot hang on a panic).
struct StopOnDrop<'a>(&'a AtomicBool);

impl Drop for StopOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

/// Idle rounds (each some 64 spin-loop hints, a few microseconds) after which a keeper
/// also yields to the operating system on every idle round.
const SPIN_ROUNDS: usize = 256;

/// Keep this worker awake until `done`: run whatever work the pool has, spin when it has
/// none. Returns at once on the thread that entered (`home`: it may pick its own keeper
/// up while it waits for a stolen job, and must not spin on itself).
fn keep_awake(done: &AtomicBool, home: Option<usize>, counts: &Counts) {
    if rayon::current_thread_index() == home {
        return;
    }
    counts.keepers.fetch_add(1, Ordering::Relaxed);
    let mut idle = 0usize;
    while !done.load(Ordering::Acquire) {
        if rayon::yield_now() == Some(rayon::Yield::Executed) {
            idle = 0;
            continue;
        }
        idle += 1;
        if idle > SPIN_ROUNDS {
            counts.os_yields.fetch_add(1, Ordering::Relaxed);
            std::thread::yield_now();
        } else {
            for _ in 0..64 {
                std::hint::spin_loop();
            }
        }
    }
    counts.keepers.fetch_sub(1, Ordering::Relaxed);
}

/// The least number of items per task to give a parallel loop that would take `min`: `min`
/// itself, or on a pool of one thread more than any loop has, so that the loop never
/// splits. A loop that splits from outside the pool hands its work to a worker and sleeps
/// until it is done (two context switches), even when that worker is the pool's only
/// thread; one that does not split runs on the calling thread. [`on_pool_awake`] leaves a
/// one-thread pool alone, so every loop it may run uses this in `with_min_len`.
///
/// ```
/// let n = ladybug_geometry::min_items_per_task(64);
/// assert!(n == 64 || (rayon::current_num_threads() == 1 && n == usize::MAX));
/// ```
pub fn min_items_per_task(min: usize) -> usize {
    if rayon::current_num_threads() == 1 {
        usize::MAX
    } else {
        min
    }
}

/// A parallel loop split into tasks of a fixed size, for loops over robots.
///
/// ```
/// use ladybug_geometry::TasksOf;
/// use rayon::prelude::*;
/// let squares: Vec<usize> = (0..1000usize).into_par_iter().tasks_of(64).map(|i| i * i).collect();
/// assert_eq!(squares[999], 998_001);
/// ```
pub trait TasksOf: IndexedParallelIterator {
    /// Tasks of `items` to `2 · items` items: no smaller, so that a task is worth handing
    /// over, and no larger, so that the thread that runs out of work first waits at most
    /// one task for the other's last (rayon alone splits a loop into as few pieces as
    /// keep the threads busy, about a quarter of a 1000-robot loop each on two threads,
    /// and the cells' costs vary). The measured product time did not change beyond the
    /// noise, and a waiting thread still often falls asleep in the join
    /// (`docs/performance.md`, twelfth session). On a pool of one thread, no split
    /// ([`min_items_per_task`]).
    fn tasks_of(self, items: usize) -> MaxLen<MinLen<Self>> {
        self.with_min_len(min_items_per_task(items))
            .with_max_len(items)
    }

    /// Tasks of `items` to `2 · items` items as [`TasksOf::tasks_of`], for a loop whose
    /// items are costly (a robot's cell integrals, microseconds each), but split only from
    /// `2 · split_from` items (below, one task on the calling thread): the loop splits
    /// where it did with tasks of `split_from` (where its step entered the pool), and the
    /// small tasks bound what the thread that finishes first waits for the other's last.
    /// With tasks of 64 robots a 1000-robot loop ended on one thread for up to a task of
    /// about 0.2 ms while the other slept (`docs/performance.md`, fourteenth session).
    fn small_tasks_of(self, items: usize, split_from: usize) -> MaxLen<MinLen<Self>> {
        let items = if self.len() >= 2 * split_from {
            items
        } else {
            usize::MAX
        };
        self.tasks_of(items)
    }
}

impl<I: IndexedParallelIterator> TasksOf for I {}

/// Every item of `items` through `f`, on all of the pool's threads, each thread taking
/// the next item (under one lock) as soon as it is free: a loop of costly items whose
/// threads finish within one item of each other and never wait inside a join. A
/// `par_iter` loop splits by nested joins, and a thread whose half is done waits in the
/// join for the other's; after some tens of microseconds rayon puts it to sleep, and
/// waking it (a futex, on this machine's virtual CPUs 50–100 µs) was a chain of two
/// sleeps at the end of every 1000-robot step (`docs/performance.md`, fourteenth
/// session). Here the other threads take the items in one job each (the keepers of
/// [`on_pool_awake`] pick them up at once), and the calling thread waits at the end,
/// spinning, for at most the item each is still running. Outside the pool the loop
/// enters it ([`on_pool_awake`]); on one thread it runs in order. What `f` does to an item must
/// not depend on the thread (the workspace's loops write each item's own result).
///
/// ```
/// use std::sync::atomic::{AtomicU64, Ordering};
/// let sum = AtomicU64::new(0);
/// ladybug_geometry::for_each_dynamic(1..=100u64, |k| {
///     sum.fetch_add(k, Ordering::Relaxed);
/// });
/// assert_eq!(sum.into_inner(), 5050);
/// ```
pub fn for_each_dynamic<I>(items: I, f: impl Fn(I::Item) + Sync)
where
    I: Iterator + Send,
    I::Item: Send,
{
    if rayon::current_num_threads() == 1 {
        items.for_each(f);
    } else {
        // Inside the pool `on_pool_awake` just runs the loop here.
        let f = &f;
        on_pool_awake(move || on_all_threads(items, f));
    }
}

/// [`for_each_dynamic`] on a worker of a pool of several threads.
fn on_all_threads<I>(items: I, f: &(impl Fn(I::Item) + Sync))
where
    I: Iterator + Send,
    I::Item: Send,
{
    let queue = std::sync::Mutex::new(items);
    let work = || {
        loop {
            // (A panic in `f` leaves the lock unpoisoned: it is not held while `f` runs.)
            let next = queue
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .next();
            match next {
                Some(item) => f(item),
                None => break,
            }
        }
    };
    let helpers = rayon::current_num_threads() - 1;
    let running = AtomicUsize::new(helpers);
    // Counted down even when `f` panics on a helper, so that the wait below ends.
    struct Done<'a>(&'a AtomicUsize);
    impl Drop for Done<'_> {
        fn drop(&mut self) {
            self.0.fetch_sub(1, Ordering::Release);
        }
    }
    let helper = || {
        let _done = Done(&running);
        work();
    };
    // The helpers through `join` (its jobs live on the stack: no allocation per loop).
    rayon::join(
        || {
            work();
            // The helpers' last items, waited for here, spinning: rayon's own wait in the
            // join would sleep after some tens of microseconds. Helpers no other thread
            // has taken yet are run here (`yield_now` takes this thread's own jobs
            // first), and find the queue empty.
            while running.load(Ordering::Acquire) > 0 {
                if rayon::yield_now() != Some(rayon::Yield::Executed) {
                    std::hint::spin_loop();
                }
            }
        },
        || spread(helpers, &helper),
    );
}

/// `f` `k` times, split by `join` among whichever threads are free.
fn spread(k: usize, f: &(impl Fn() + Sync)) {
    match k {
        0 => {}
        1 => f(),
        _ => {
            rayon::join(|| spread(k / 2, f), || spread(k - k / 2, f));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Counts, SPIN_ROUNDS, on_pool_awake_counted};
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::{Duration, Instant};

    /// The two tests one at a time: each waits inside `f` for its keepers, and run at
    /// once on the same pool, one test's `f` can be taken up by the other's keeper (as
    /// any pool work can), which then cannot return to keep its own test's `f` company.
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

    /// Wait (at most 10 s) until the count satisfies `ok`; whether it does.
    fn wait_for(count: &AtomicUsize, ok: impl Fn(usize) -> bool) -> bool {
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(10) {
            if ok(count.load(Ordering::Relaxed)) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        ok(count.load(Ordering::Relaxed))
    }

    #[test]
    fn keepers_run_while_f_runs_and_stop_after_it_even_on_a_panic() {
        let _one = ONE_AT_A_TIME
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        // One keeper per other worker of the global pool (none on a one-core machine,
        // which the first assertion then checks).
        let counts = Counts::new();
        let keepers = &counts.keepers;
        let others = rayon::current_num_threads() - 1;
        let seen = on_pool_awake_counted(&counts, || {
            assert!(
                rayon::current_thread_index().is_some() || others == 0,
                "f runs on a worker (on the calling thread with one)"
            );
            // Nested: runs on this worker and spawns no keepers of its own.
            let inner = on_pool_awake_counted(&counts, rayon::current_thread_index);
            assert_eq!(inner, rayon::current_thread_index());
            wait_for(keepers, |k| k >= others);
            // Work split while the keepers run is done (by them or here).
            let total: u64 = rayon::join(|| (1..=100u64).sum::<u64>(), || 1u64).0;
            assert_eq!(total, 5050);
            keepers.load(Ordering::Relaxed)
        });
        assert_eq!(seen, others, "one keeper per other worker while f runs");
        assert!(wait_for(keepers, |k| k == 0), "keepers stop after f");
        let caught = std::panic::catch_unwind(|| {
            on_pool_awake_counted(&counts, || {
                wait_for(keepers, |k| k >= others);
                panic!("inside f")
            })
        });
        assert!(caught.is_err(), "the panic reaches the caller");
        assert!(wait_for(keepers, |k| k == 0), "keepers stop after a panic");
    }

    /// A keeper with nothing to do spins for `SPIN_ROUNDS` rounds and then yields to the
    /// operating system on every idle round (so that a long serial part does not starve
    /// other processes): over a serial part of `f`, the yields run into the thousands,
    /// where the spin phase alone would allow at most `SPIN_ROUNDS` per keeper.
    #[test]
    fn an_idle_keeper_yields_to_the_operating_system() {
        let others = rayon::current_num_threads() - 1;
        if others == 0 {
            return; // no keepers on a pool of one thread (the test above checks that)
        }
        let _one = ONE_AT_A_TIME
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let counts = Counts::new();
        let yields = on_pool_awake_counted(&counts, || {
            wait_for(&counts.keepers, |k| k >= others);
            wait_for(&counts.os_yields, |y| y > 4 * SPIN_ROUNDS * others);
            counts.os_yields.load(Ordering::Relaxed)
        });
        assert!(yields > 4 * SPIN_ROUNDS * others, "{yields} yields");
    }

    /// One thread: no loop splits (it would hand its work over from outside the pool);
    /// more: the loop's own minimum.
    #[test]
    fn loops_do_not_split_on_a_pool_of_one_thread() {
        for (threads, want) in [(1, usize::MAX), (2, 64), (3, 64)] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            assert_eq!(pool.install(|| super::min_items_per_task(64)), want);
        }
    }

    /// `small_tasks_of(items, from)`: no split below `2 · from` items, tasks of `items` to
    /// `2 · items` items from there (on two threads), none on one thread. Counted as
    /// rayon's leaves: `fold` starts one accumulator per task.
    #[test]
    fn small_tasks_split_only_where_the_larger_ones_did() {
        use super::TasksOf;
        use rayon::prelude::*;
        let tasks = |threads: usize, len: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            let sizes: Vec<usize> = pool.install(|| {
                (0..len)
                    .into_par_iter()
                    .small_tasks_of(16, 64)
                    .fold(|| 0usize, |k, _| k + 1)
                    .collect()
            });
            assert_eq!(sizes.iter().sum::<usize>(), len, "every item once");
            sizes
        };
        assert_eq!(tasks(2, 127), vec![127], "below 2 · 64: one task");
        let sizes = tasks(2, 1000);
        assert!(sizes.iter().all(|&k| (16..32).contains(&k)), "{sizes:?}");
        assert_eq!(tasks(1, 1000), vec![1000], "one thread: no split");
    }

    /// `for_each_dynamic`: every item exactly once, on one thread, on two from inside
    /// the pool and from outside it; on two threads both take items (the first item
    /// waits, at most 10 s, until a thread other than its own has run one, which only a
    /// second taker can do); a panic in `f` reaches the caller and leaves the pool usable.
    #[test]
    fn dynamic_loops_run_every_item_once_on_every_thread() {
        use super::for_each_dynamic;
        // (Outside a pool it enters the global one with keepers, as the tests above do.)
        let _one = ONE_AT_A_TIME
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let once = |threads: usize, inside: bool| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a pool");
            let seen: Vec<AtomicUsize> = (0..500).map(|_| AtomicUsize::new(0)).collect();
            let first_thread = AtomicUsize::new(usize::MAX);
            let others = AtomicUsize::new(0);
            let run = || {
                for_each_dynamic(0..500usize, |k| {
                    let me = rayon::current_thread_index().unwrap_or(usize::MAX - 1);
                    if k == 0 {
                        first_thread.store(me, Ordering::SeqCst);
                        if threads > 1 {
                            wait_for(&others, |o| o > 0);
                        }
                    } else if first_thread.load(Ordering::SeqCst) != me {
                        others.fetch_add(1, Ordering::SeqCst);
                    }
                    seen[k].fetch_add(1, Ordering::Relaxed);
                });
            };
            if inside {
                pool.install(run);
            } else {
                // Outside any pool: the loop enters the global one.
                run();
            }
            assert!(seen.iter().all(|c| c.load(Ordering::Relaxed) == 1));
            others.load(Ordering::SeqCst)
        };
        assert_eq!(once(1, true), 0, "one thread: all in order on it");
        assert!(once(2, true) > 0, "a second thread took items");
        assert!(once(3, true) > 0, "two helpers (a join of two) took items");
        once(rayon::current_num_threads(), false);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool");
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| for_each_dynamic(0..100usize, |k| assert!(k != 50, "item 50")));
        }));
        assert!(caught.is_err(), "the panic reaches the caller");
        let sum = AtomicUsize::new(0);
        pool.install(|| {
            for_each_dynamic(1..=10usize, |k| {
                sum.fetch_add(k, Ordering::Relaxed);
            })
        });
        assert_eq!(sum.into_inner(), 55);
    }

    /// Inside the pool `f` just runs, on the calling worker, with no keepers of its own
    /// (the outer call's, if any, are there already).
    #[test]
    fn inside_the_pool_f_runs_on_the_caller_without_keepers() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool");
        let counts = Counts::new();
        let (caller, ran_on, keepers) = pool.install(|| {
            let caller = rayon::current_thread_index();
            let (ran_on, keepers) = on_pool_awake_counted(&counts, || {
                // Long enough for a keeper, had one been spawned, to start on the idle
                // second worker.
                std::thread::sleep(Duration::from_millis(50));
                (
                    rayon::current_thread_index(),
                    counts.keepers.load(Ordering::Relaxed),
                )
            });
            (caller, ran_on, keepers)
        });
        assert!(caller.is_some());
        assert_eq!(ran_on, caller);
        assert_eq!(keepers, 0);
    }
}
