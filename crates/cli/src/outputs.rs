//! Writing output files whole or not at all, and the per-run CSV and JSON.

use crate::error::{CliError, InternalError};
use crate::figures::{Figure, Formats};
use ladybug_geometry::{Point, TasksOf};
use ladybug_simulator::{Record, RunOutput};
use rayon::prelude::*;
use serde::Serialize;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// A temporary file in `dir` (created if missing) with the mode of any new file: `0666`
/// less the umask (`0644` under the usual umask 022), not the `0600` of a temporary file,
/// which a rename would keep.
fn temporary_in(dir: &Path, path: &Path) -> Result<NamedTempFile, CliError> {
    std::fs::create_dir_all(dir).map_err(|source| CliError::CreateDir {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(".ladybug-");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir).map_err(|source| CliError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// The directory a file goes in (`.` for a bare name).
fn parent(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename.
///
/// # Errors
/// [`CliError::CreateDir`] or [`CliError::Write`] (exit status 1).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let write = |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = temporary_in(parent(path), path)?;
    tmp.write_all(bytes).map_err(write)?;
    tmp.persist(path).map_err(|e| write(e.error))?;
    Ok(())
}

/// Write a figure as `<stem>.svg` and `<stem>.png`, those of them `formats` asks for.
///
/// # Errors
/// As [`write_atomic`].
pub fn write_figure(
    dir: &Path,
    stem: &str,
    fig: &Figure,
    formats: Formats,
) -> Result<(), CliError> {
    if formats.svg() {
        write_atomic(&dir.join(format!("{stem}.svg")), fig.svg.as_bytes())?;
    }
    if formats.png() {
        write_atomic(&dir.join(format!("{stem}.png")), &fig.png)?;
    }
    Ok(())
}

/// `trajectories.csv` written as a run goes (every robot, every record; the run itself
/// keeps only the robots its figures draw): a temporary file, renamed into place by
/// [`TrajectoryWriter::finish`], removed if the run fails.
pub struct TrajectoryWriter {
    path: PathBuf,
    file: BufWriter<NamedTempFile>,
    /// The first write error, reported by `finish` (the run's callback cannot fail).
    error: Option<std::io::Error>,
    /// One record's rows, formatted a run of [`ROWS_PER_TASK`] per buffer.
    buffers: Vec<Run>,
}

/// One run's formatted rows. Aligned to 128 bytes (two cache lines) so that two tasks
/// appending to neighbouring buffers do not share the line their lengths are in (false
/// sharing, as measured on the partition's cell blocks, `voronoi/block.rs`).
#[derive(Default)]
#[repr(align(128))]
struct Run(Vec<u8>);

/// Rows of `trajectories.csv` formatted per parallel task (some 100 ns each).
const ROWS_PER_TASK: usize = 256;

impl TrajectoryWriter {
    /// A writer for `path`, with the header written.
    ///
    /// # Errors
    /// [`CliError::CreateDir`], [`CliError::Write`].
    pub fn create(path: &Path) -> Result<Self, CliError> {
        let tmp = temporary_in(parent(path), path)?;
        let mut w = Self {
            path: path.to_path_buf(),
            file: BufWriter::with_capacity(1 << 16, tmp),
            error: None,
            buffers: Vec::new(),
        };
        w.keep(|f| f.write_all(b"time,robot,x,y\n"));
        Ok(w)
    }

    fn keep(&mut self, f: impl FnOnce(&mut BufWriter<NamedTempFile>) -> std::io::Result<()>) {
        if self.error.is_none()
            && let Err(e) = f(&mut self.file)
        {
            self.error = Some(e);
        }
    }

    /// One record's lines: `time, robot, x, y` for every robot. The record's time is
    /// formatted once; from twice [`ROWS_PER_TASK`] robots on, runs of that many rows are
    /// formatted in parallel (each into its own reused buffer) and written in robot order,
    /// the same bytes: one row after another, the formatting (`f64`'s shortest
    /// round-trip digits) ran on one thread while the other idled, 1–2% of a 2-thread
    /// `ladybug run nonadaptive-ladybug --robots 1000` (`perf record`).
    pub fn record(&mut self, record: &Record, positions: &[Point]) {
        let time = record.time.to_string();
        let rows = |first: usize, ps: &[Point], out: &mut Vec<u8>| -> std::io::Result<()> {
            for (k, p) in ps.iter().enumerate() {
                writeln!(out, "{time},{},{},{}", first + k, p.x, p.y)?;
            }
            Ok(())
        };
        if positions.len() < 2 * ROWS_PER_TASK {
            if self.buffers.is_empty() {
                self.buffers.push(Run::default());
            }
            let mut out = std::mem::take(&mut self.buffers[0]);
            out.0.clear();
            let written = rows(0, positions, &mut out.0);
            self.keep(|f| written.and_then(|()| f.write_all(&out.0)));
            self.buffers[0] = out;
            return;
        }
        let runs = positions.len().div_ceil(ROWS_PER_TASK);
        self.buffers.resize_with(runs, Run::default);
        let written: std::io::Result<()> = self.buffers[..runs]
            .par_iter_mut()
            .zip(positions.par_chunks(ROWS_PER_TASK))
            .enumerate()
            .tasks_of(1)
            .try_for_each(|(c, (out, ps))| {
                out.0.clear();
                rows(c * ROWS_PER_TASK, ps, &mut out.0)
            });
        let buffers = std::mem::take(&mut self.buffers);
        self.keep(|f| {
            written?;
            buffers[..runs].iter().try_for_each(|b| f.write_all(&b.0))
        });
        self.buffers = buffers;
    }

    /// Flush and rename into place.
    ///
    /// # Errors
    /// [`CliError::Write`] with the first error met.
    pub fn finish(mut self) -> Result<(), CliError> {
        let write = |source| CliError::Write {
            path: self.path.clone(),
            source,
        };
        if let Some(e) = self.error.take() {
            return Err(write(e));
        }
        let tmp = self.file.into_inner().map_err(|e| write(e.into_error()))?;
        tmp.persist(&self.path).map_err(|e| write(e.error))?;
        Ok(())
    }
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

#[cfg(test)]
mod tests {
    use super::{ROWS_PER_TASK, TrajectoryWriter};
    use ladybug_geometry::Point;
    use ladybug_simulator::Record;

    fn record(time: f64) -> Record {
        Record {
            time,
            cost: 1.0,
            lyapunov: None,
            mean_true_error: 0.0,
            mean_estimated_error: None,
            min_pe_eigenvalue: None,
            pe_robots: None,
            mean_parameter_error: None,
            min_explored_fraction: 0.0,
        }
    }

    /// The file against its definition, row by row (`time,robot,x,y`, `f64`'s `Display`):
    /// records of a few robots (one buffer), of exactly two runs and of a ragged count
    /// past them (runs formatted on two threads), times and coordinates with many digits,
    /// exponents' worth of smallness and negative zero.
    #[test]
    fn trajectories_are_the_rows_one_by_one() {
        let dir = tempfile::tempdir().expect("a temporary directory");
        let path = dir.path().join("trajectories.csv");
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a pool");
        let mut want = String::from("time,robot,x,y\n");
        let mut w = TrajectoryWriter::create(&path).expect("created");
        for (k, n) in [3, 2 * ROWS_PER_TASK, 5 * ROWS_PER_TASK + 17, 7]
            .into_iter()
            .enumerate()
        {
            let time = 0.1 * k as f64 + 1e-17;
            let at: Vec<Point> = (0..n)
                .map(|i| {
                    let i = i as f64;
                    Point::new(
                        (i * 0.618_033_988_749_894_9).fract(),
                        if i == 0.0 { -0.0 } else { 1e-300 * i },
                    )
                })
                .collect();
            pool.install(|| w.record(&record(time), &at));
            for (i, p) in at.iter().enumerate() {
                want.push_str(&format!("{},{},{},{}\n", time, i, p.x, p.y));
            }
        }
        w.finish().expect("finished");
        let got = std::fs::read_to_string(&path).expect("read back");
        assert_eq!(got, want);
    }
}
