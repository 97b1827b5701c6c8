//! CPU clocks, to set the controller's cost against the transport's.

use rustix::time::{ClockId, clock_gettime};

fn ns(id: ClockId) -> u64 {
    let t = clock_gettime(id);
    (t.tv_sec as u64)
        .saturating_mul(1_000_000_000)
        .saturating_add(t.tv_nsec as u64)
}

/// CPU time of the calling thread, ns.
pub fn thread_ns() -> u64 {
    ns(ClockId::ThreadCPUTime)
}

/// CPU time of the whole process (every thread), ns.
pub fn process_ns() -> u64 {
    ns(ClockId::ProcessCPUTime)
}

/// Wall clock, ns since the Unix epoch (0 if the clock is before it).
pub fn wall_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}
