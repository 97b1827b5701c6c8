//! What a run produces: per-record metrics, trajectories and the final configuration.

use serde::Serialize;

/// The metrics of one recorded step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Record {
    /// Time t.
    pub time: f64,
    /// `H(P)` with the true φ (eq. 1).
    pub cost: f64,
    /// `V` (eq. 27), adaptive runs only.
    pub lyapunov: Option<f64>,
    /// Mean over robots of the true `‖e_i‖` (eq. 4).
    pub mean_true_error: f64,
    /// Mean of `‖ê_i‖` (eq. 17), adaptive runs only.
    pub mean_estimated_error: Option<f64>,
    /// `min_i mineig(Λ_i)` (eq. 34), adaptive runs only.
    pub min_pe_eigenvalue: Option<f64>,
    /// Robots with `mineig(Λ_i) > PE_THRESHOLD`, adaptive runs only.
    pub pe_robots: Option<usize>,
    /// Mean of `‖â_i − a‖`, adaptive runs only.
    pub mean_parameter_error: Option<f64>,
    /// `min_i` of the fraction of the 50 × 50 grid of Q robot i's path has visited.
    pub min_explored_fraction: f64,
}

/// One finished run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunOutput {
    /// Scenario name.
    pub scenario: String,
    /// Whether the robots learn φ (sec. IV) or know it (sec. III).
    pub adaptive: bool,
    /// Number of robots.
    pub robots: usize,
    /// Integration steps taken.
    pub steps: usize,
    /// Step size.
    pub dt: f64,
    /// Simulated time.
    pub duration: f64,
    /// The exploration gains `f_i` drawn per robot, in robot order.
    pub exploration_gains: Vec<f64>,
    /// The region's vertices (counter-clockwise).
    pub region: Vec<[f64; 2]>,
    /// Centres of the density's Gaussians that carry weight (for plots: the paper's red ×).
    pub gaussian_centres: Vec<[f64; 2]>,
    /// The metrics at every recorded step (the first at t = 0).
    pub records: Vec<Record>,
    /// The robots whose positions `trajectory` keeps (all, or a subset: `RunOptions::track`),
    /// in increasing order.
    pub tracked: Vec<usize>,
    /// Positions of the tracked robots at every recorded step: `trajectory[k][j]` is robot
    /// `tracked[j]` at `records[k].time`.
    pub trajectory: Vec<Vec<[f64; 2]>>,
    /// Every robot's final position.
    pub final_positions: Vec<[f64; 2]>,
    /// The final Voronoi cells, robot by robot (counter-clockwise vertices).
    pub final_cells: Vec<Vec<[f64; 2]>>,
}

/// The PE threshold for counting a robot's Λ_i as positive definite: `mineig(Λ_i) > 1e-10`
/// (about a million times the rounding level of Λ's entries, which are O(1e-4..1)).
pub const PE_THRESHOLD: f64 = 1e-10;
