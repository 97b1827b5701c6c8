//! The robot processes: spawned, signalled (SIGKILL for a death, SIGSTOP for a freeze) and
//! always ended: on drop, whether the swarm finished, failed or was interrupted, every
//! child is sent SIGCONT and SIGTERM, given a grace period, then SIGKILL, and reaped.
//! Children started with `--supervised PID` also ask the kernel for SIGKILL should the
//! supervisor die first (`PR_SET_PDEATHSIG`), so none outlives a killed swarm.

use crate::RuntimeError;
use rustix::process::{Pid, Signal, kill_process};
use std::process::{Child, Command, ExitStatus};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// SIGINT, SIGTERM and SIGHUP set the returned flag instead of ending the process, so
/// that the caller can end its children first.
///
/// # Errors
/// [`RuntimeError::Process`] if a handler cannot be installed.
pub fn install_signal_flags() -> Result<Arc<AtomicBool>, RuntimeError> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&flag))
            .map_err(|e| RuntimeError::Process(format!("cannot handle signal {sig}: {e}")))?;
    }
    Ok(flag)
}

/// Make this process die with SIGKILL when its parent `parent` does (Linux; elsewhere a
/// no-op). Returns false if the parent is already gone.
pub fn die_with_parent(parent: u32) -> bool {
    #[cfg(target_os = "linux")]
    {
        if rustix::process::set_parent_process_death_signal(Some(Signal::KILL)).is_err() {
            return true;
        }
        rustix::process::getppid().map(|p| p.as_raw_nonzero().get() as u32) == Some(parent)
    }
    #[cfg(not(target_os = "linux"))]
    {
        let _ = parent;
        true
    }
}

/// How a supervised child stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChildState {
    /// Running (or not yet reaped).
    Running,
    /// Sent SIGKILL by the swarm (a death).
    Killed,
    /// Sent SIGSTOP by the swarm (a freeze).
    Frozen,
    /// Ended by itself with this status code (`None`: by a signal).
    Exited(Option<i32>),
}

/// The supervised robot processes.
#[derive(Debug)]
pub struct Supervisor {
    children: Vec<(Child, ChildState)>,
    grace: Duration,
}

impl Supervisor {
    /// Start one process per command.
    ///
    /// # Errors
    /// [`RuntimeError::Process`] if one cannot be started (those already started are ended).
    pub fn spawn(commands: Vec<Command>) -> Result<Self, RuntimeError> {
        let mut s = Self {
            children: Vec::with_capacity(commands.len()),
            grace: Duration::from_secs(2),
        };
        for (i, mut c) in commands.into_iter().enumerate() {
            let child = c
                .spawn()
                .map_err(|e| RuntimeError::Process(format!("cannot start robot {i}: {e}")))?;
            s.children.push((child, ChildState::Running));
        }
        Ok(s)
    }

    /// Number of children.
    pub fn len(&self) -> usize {
        self.children.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.children.is_empty()
    }

    /// Child i's state.
    pub fn state(&self, i: usize) -> ChildState {
        self.children[i].1
    }

    /// Child i's process id.
    pub fn pid(&self, i: usize) -> u32 {
        self.children[i].0.id()
    }

    fn signal(&self, i: usize, sig: Signal) -> Result<(), RuntimeError> {
        let pid = Pid::from_child(&self.children[i].0);
        kill_process(pid, sig)
            .map_err(|e| RuntimeError::Process(format!("cannot signal robot {i}: {e}")))
    }

    /// SIGKILL child i (a death).
    ///
    /// # Errors
    /// [`RuntimeError::Process`].
    pub fn kill(&mut self, i: usize) -> Result<(), RuntimeError> {
        self.signal(i, Signal::KILL)?;
        self.children[i].1 = ChildState::Killed;
        Ok(())
    }

    /// SIGSTOP child i (a freeze).
    ///
    /// # Errors
    /// [`RuntimeError::Process`].
    pub fn freeze(&mut self, i: usize) -> Result<(), RuntimeError> {
        self.signal(i, Signal::STOP)?;
        self.children[i].1 = ChildState::Frozen;
        Ok(())
    }

    /// Children that ended by themselves since the last call: `(index, status)`.
    pub fn poll_exits(&mut self) -> Vec<(usize, Option<i32>)> {
        let mut out = Vec::new();
        for (i, (child, state)) in self.children.iter_mut().enumerate() {
            if *state != ChildState::Running {
                continue;
            }
            if let Ok(Some(status)) = child.try_wait() {
                *state = ChildState::Exited(status.code());
                out.push((i, status.code()));
            }
        }
        out
    }

    /// End every child: SIGCONT and SIGTERM, wait up to the grace period, SIGKILL the rest,
    /// reap all. Idempotent. Returns each child's exit status, if it could be reaped.
    pub fn shutdown(&mut self) -> Vec<Option<ExitStatus>> {
        for (child, _) in &mut self.children {
            if let Ok(None) = child.try_wait() {
                let pid = Pid::from_child(child);
                let _ = kill_process(pid, Signal::CONT);
                let _ = kill_process(pid, Signal::TERM);
            }
        }
        let deadline = Instant::now() + self.grace;
        let mut statuses = vec![None; self.children.len()];
        // Bounded: the grace period, polled every 10 ms.
        while Instant::now() < deadline {
            let mut all = true;
            for (k, (child, _)) in self.children.iter_mut().enumerate() {
                if statuses[k].is_none() {
                    match child.try_wait() {
                        Ok(Some(s)) => statuses[k] = Some(s),
                        Ok(None) => all = false,
                        Err(_) => {}
                    }
                }
            }
            if all {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        for (k, (child, _)) in self.children.iter_mut().enumerate() {
            if statuses[k].is_none() {
                let _ = child.kill();
                statuses[k] = child.wait().ok();
            }
        }
        statuses
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        self.shutdown();
    }
}
