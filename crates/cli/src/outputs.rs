//! Writing output files whole or not at all, and the per-run CSV and JSON.

use crate::error::{CliError, InternalError};
use crate::figures::Figure;
use ladybug_simulator::RunOutput;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
///
/// # Errors
/// [`CliError::CreateDir`] or [`CliError::Write`] (exit status 1).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|source| CliError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let write = |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(write)?;
    tmp.write_all(bytes).map_err(write)?;
    tmp.persist(path).map_err(|e| write(e.error))?;
    Ok(())
}

/// Write a figure as `<stem>.svg` and `<stem>.png`.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_figure(dir: &Path, stem: &str, fig: &Figure) -> Result<(), CliError> {
    write_atomic(&dir.join(format!("{stem}.svg")), fig.svg.as_bytes())?;
    write_atomic(&dir.join(format!("{stem}.png")), &fig.png)
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

/// `metrics.csv`: one row per recorded step.
pub fn metrics_csv(run: &RunOutput) -> String {
    let mut s = String::from(
        "time,cost,lyapunov,mean_true_error,mean_estimated_error,min_pe_eigenvalue,pe_robots,mean_parameter_error,min_explored_fraction\n",
    );
    for r in &run.records {
        s.push_str(&format!(
            "{},{:e},{},{:e},{},{},{},{},{}\n",
            r.time,
            r.cost,
            opt(r.lyapunov),
            r.mean_true_error,
            opt(r.mean_estimated_error),
            opt(r.min_pe_eigenvalue),
            r.pe_robots.map_or(String::new(), |n| n.to_string()),
            opt(r.mean_parameter_error),
            r.min_explored_fraction
        ));
    }
    s
}

/// `trajectories.csv`: time, robot, x, y at every recorded step.
pub fn trajectories_csv(run: &RunOutput) -> String {
    let mut s = String::from("time,robot,x,y\n");
    for (r, ps) in run.records.iter().zip(&run.trajectory) {
        for (i, p) in ps.iter().enumerate() {
            s.push_str(&format!("{},{},{},{}\n", r.time, i, p[0], p[1]));
        }
    }
    s
}

/// The final metrics of one run, as in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Robots.
    pub robots: usize,
    /// Steps.
    pub steps: usize,
    /// Step size.
    pub dt: f64,
    /// Simulated time.
    pub duration: f64,
    /// f_i per robot.
    pub exploration_gains: Vec<f64>,
    /// Final H.
    pub final_cost: f64,
    /// Final mean ‖e_i‖.
    pub final_mean_true_error: f64,
    /// Final min over robots of the explored fraction.
    pub min_explored_fraction: f64,
    /// Final V (adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_lyapunov: Option<f64>,
    /// Final mean ‖ê_i‖ (adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_mean_estimated_error: Option<f64>,
    /// Final mean ‖ã_i‖ (adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_parameter_error: Option<f64>,
    /// Final min over robots of mineig Λ_i (adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_pe_eigenvalue: Option<f64>,
    /// Final number of robots with mineig Λ_i > 1e-10 (adaptive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pe_robots: Option<f64>,
}

impl RunSummary {
    /// The summary of a run.
    pub fn of(run: &RunOutput) -> Self {
        let last = run.records.last().expect("a run records t = 0 at least");
        Self {
            robots: run.robots,
            steps: run.steps,
            dt: run.dt,
            duration: run.duration,
            exploration_gains: run.exploration_gains.clone(),
            final_cost: last.cost,
            final_mean_true_error: last.mean_true_error,
            min_explored_fraction: last.min_explored_fraction,
            final_lyapunov: last.lyapunov,
            final_mean_estimated_error: last.mean_estimated_error,
            final_parameter_error: last.mean_parameter_error,
            min_pe_eigenvalue: last.min_pe_eigenvalue,
            pe_robots: last.pe_robots.map(|n| n as f64),
        }
    }
}

/// Serialize to pretty JSON (every number is finite: runs reject non-finite metrics, so a
/// failure here is a bug).
///
/// # Errors
/// [`InternalError::Serialize`].
pub fn to_json<T: Serialize>(v: &T) -> Result<String, CliError> {
    serde_json::to_string_pretty(v).map_err(|e| InternalError::Serialize(e).into())
}
