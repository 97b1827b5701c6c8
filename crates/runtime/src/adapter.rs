//! The one place that calls the lower crates' control APIs (the per-robot cell, the
//! laws, the updates), so that a change there is absorbed here.
//!
//! Each function mirrors, for one robot, what the centralised simulation does for every
//! robot in one step (`ladybug_control::NonAdaptiveSimulation::step`,
//! `ladybug_adaptation::AdaptiveSimulation::step`): the same evaluation position, law,
//! boundary rule, update arithmetic (operation by operation) and projection, so that a
//! lock-step swarm reproduces the centralised trajectories up to the rounding of the cell
//! (the per-robot cell [`voronoi_cell`] against the global partition's).

use crate::knowledge::{RobotKnowledge, RobotLaw};
use ladybug_adaptation::{
    AdaptiveContext, AdaptiveRobotInput, LearnerView, Neighbour, RobotWorkspace, packed_index,
    packed_len, robot_rates, robot_terms,
};
use ladybug_control::{ControlError, CoverageContext, RobotInput, StepBound, robot_control};
use ladybug_geometry::{
    ConvexPolygon, EdgeSource, GeometryError, Point, VoronoiCell, VoronoiPartition, voronoi_cell,
};
use nalgebra::SymmetricEigen;

/// Robot i's learner state: `â_i`, `Λ_i` (upper triangle packed, as
/// `ladybug_adaptation::packed_index`) and `λ_i` (eq. 19–20).
#[derive(Debug, Clone, PartialEq)]
pub struct Learner {
    /// `â_i`.
    pub a_hat: Vec<f64>,
    /// `Λ_i`, packed.
    pub big_lambda: Vec<f64>,
    /// `λ_i`.
    pub small_lambda: Vec<f64>,
}

impl Learner {
    /// The paper's initial condition: `â_i = a_min`, `Λ_i = 0`, `λ_i = 0`.
    pub fn initial(m: usize, a_min: f64) -> Self {
        Self {
            a_hat: vec![a_min; m],
            big_lambda: vec![0.0; packed_len(m)],
            small_lambda: vec![0.0; m],
        }
    }

    fn view(&self) -> LearnerView<'_> {
        LearnerView {
            a_hat: &self.a_hat,
            big_lambda: &self.big_lambda,
            small_lambda: &self.small_lambda,
        }
    }
}

/// The robot's position as the simulator evaluates it: inside Q, or its closest point of Q
/// (`ladybug_control::positions_in_region`).
pub fn evaluation_position(region: &ConvexPolygon, p: Point) -> Point {
    if region.contains(p) {
        p
    } else {
        region.closest_point(p)
    }
}

/// The per-robot certified cell from the candidates it holds (Cortés et al.'s form):
/// `Err(NotCertified)` when a robot not among the candidates may still cut it.
///
/// # Errors
/// As [`voronoi_cell`].
pub fn own_cell(
    region: &ConvexPolygon,
    robot: usize,
    position: Point,
    candidates: &[(usize, Point)],
    unseen_distance: f64,
) -> Result<VoronoiCell, GeometryError> {
    voronoi_cell(region, robot, position, candidates, unseen_distance)
}

/// The security radius in a `NotCertified` error (`None` for any other error).
pub fn uncertified_radius(e: &GeometryError) -> Option<f64> {
    match e {
        GeometryError::NotCertified {
            security_radius, ..
        } => Some(*security_radius),
        _ => None,
    }
}

/// `(j, l_ij)` for every Voronoi neighbour j of the cell: the length of the shared edge
/// (the consensus weight), summed over the cell's edges made by j's bisector.
pub fn shared_edges(cell: &VoronoiCell) -> Vec<(usize, f64)> {
    let v = cell.polygon().vertices();
    let sources = cell.edge_sources();
    cell.neighbors()
        .into_iter()
        .map(|j| {
            let l = sources
                .iter()
                .enumerate()
                .filter(|(_, s)| **s == EdgeSource::Generator(j))
                .map(|(k, _)| (v[(k + 1) % v.len()] - v[k]).norm())
                .sum();
            (j, l)
        })
        .collect()
}

/// The bounded Voronoi partition of the robot and the candidates within its security
/// radius (all of them present, by the certificate), if its cell there is the certified
/// cell (the same vertices to 1e-12 of Q's size, in the same cyclic order).
///
/// Why: the cell integrals fan-triangulate the cell from its first vertex, and on a
/// large cell the rule's error (1e-8 relative for degree 20 on the paper's start) depends
/// on which vertex that is. The global partition starts a cell where its route (a fan of
/// circumcentres, clipping) leaves it; the partition of the robot's neighbourhood takes
/// the same route for the same local configuration, so the robot integrates the same
/// triangles as the centralised run. The geometry is the certified cell's either way.
fn local_partition(
    region: &ConvexPolygon,
    p: Point,
    cell: &VoronoiCell,
    candidates: &[(usize, Point)],
) -> Option<VoronoiPartition> {
    let reach = LOCAL_REACH * cell.security_radius();
    let mut sites = vec![p];
    sites.extend(
        candidates
            .iter()
            .filter(|(_, q)| (q - p).norm() < reach)
            .map(|(_, q)| *q),
    );
    let part = VoronoiPartition::new(region, &sites).ok()?;
    let (a, b) = (part.cell(0).vertices(), cell.polygon().vertices());
    let tol = 1e-12 * region.scale();
    let same = a.len() == b.len()
        && (0..b.len()).any(|r| {
            a.iter()
                .enumerate()
                .all(|(k, x)| (x - b[(k + r) % b.len()]).norm() <= tol)
        });
    same.then_some(part)
}

/// The neighbourhood of [`local_partition`], in security radii.
const LOCAL_REACH: f64 = 1.0;

/// The result of one robot's step.
#[derive(Debug, Clone)]
pub struct Stepped {
    /// `p_i` after the step.
    pub position: Point,
    /// The learner after the step (learned density).
    pub learner: Option<Learner>,
    /// `‖e_i‖` or `‖ê_i‖` of this step's evaluation.
    pub error_norm: f64,
}

/// What robot i steps from this round: its own state, its cell and what it heard.
#[derive(Debug, Clone, Copy)]
pub struct StepInput<'a> {
    /// t.
    pub time: f64,
    /// `p_i`.
    pub position: Point,
    /// The learner (learned density; `None` for a known one).
    pub learner: Option<&'a Learner>,
    /// Robot i's certified Voronoi cell.
    pub cell: &'a VoronoiCell,
    /// The heard robots `(j, p_j)` the cell was built from.
    pub candidates: &'a [(usize, Point)],
    /// `(j, â_j)` for the consensus term (ignored when ζ = 0 and for a known density).
    pub neighbours: &'a [(usize, &'a [f64])],
}

/// One step of robot i from its cell: `p ← p + dt u` (explicit Euler on eq. 6), with the
/// law of its density, then the projections (`â ≥ a_min`, `p ∈ Q`).
///
/// # Errors
/// [`ControlError::Quadrature`] (the cell integrals), [`ControlError::AdaptationStiff`]
/// (explicit adaptive step over its bound).
pub fn step(know: &RobotKnowledge, input: &StepInput<'_>) -> Result<Stepped, ControlError> {
    let &StepInput {
        time,
        position,
        learner,
        cell,
        candidates,
        neighbours,
    } = input;
    let i = know.index;
    let region = &know.region;
    let dt = know.dt;
    let p = evaluation_position(region, position);
    let project = |q: Point| {
        if region.contains(q) {
            q
        } else {
            region.closest_point(q)
        }
    };
    let quad = |source| ControlError::Quadrature { robot: i, source };
    let local = local_partition(region, p, cell, candidates);
    let view = local.as_ref().map_or(cell.polygon(), |part| part.cell(0));
    match &know.law {
        RobotLaw::Known { phi } => {
            let input = RobotInput {
                position: p,
                exploration_gain: know.exploration_gain,
                cell: view,
            };
            let ctx = CoverageContext {
                region,
                phi,
                k: know.k,
                rule: &know.rule,
                dt: Some(dt),
            };
            let u = robot_control(&ctx, input).map_err(quad)?;
            // `x += dt * u` per coordinate, as `Stepper::step` (Euler), then `after_step`.
            let moved = Point::new(
                position.x + dt * u.velocity.x,
                position.y + dt * u.velocity.y,
            );
            Ok(Stepped {
                position: project(moved),
                learner: None,
                error_norm: u.coverage.error.norm(),
            })
        }
        RobotLaw::Learned {
            basis,
            gains,
            sensor,
            semi_implicit,
            step_bound,
        } => {
            let l = learner.expect("a learned-density robot has a learner");
            let m = basis.len();
            let ctx = AdaptiveContext {
                region,
                basis,
                gains,
                k: know.k,
                rule: &know.rule,
                dt: Some(dt),
            };
            let consensus_on = gains.consensus() > 0.0;
            let edges = if consensus_on {
                shared_edges(cell)
            } else {
                Vec::new()
            };
            let nb: Vec<Neighbour<'_>> = edges
                .iter()
                .filter_map(|&(j, len)| {
                    neighbours
                        .iter()
                        .find(|(k, _)| *k == j)
                        .map(|(_, a)| Neighbour {
                            index: j,
                            a_hat: a,
                            shared_edge: len,
                        })
                })
                .collect();
            let input = AdaptiveRobotInput {
                time,
                position: p,
                exploration_gain: know.exploration_gain,
                cell: view,
                learner: l.view(),
                measurement: sensor.measure(p),
                neighbours: &nb,
            };
            let mut ws = RobotWorkspace::default();
            let mut next = l.clone();
            let mut pos = position;
            let est = if *semi_implicit {
                let est = robot_terms(&ctx, &input, &mut ws).map_err(quad)?;
                semi_implicit_update(
                    know,
                    gains,
                    &mut pos,
                    &mut next,
                    est.velocity,
                    &ws,
                    input.measurement,
                );
                est
            } else {
                if *step_bound == StepBound::Checked {
                    check_stiffness(i, gains, l, dt)?;
                }
                let mut rates = vec![0.0; ladybug_adaptation::block_len(m)];
                let est = robot_rates(&ctx, &input, &mut ws, &mut rates).map_err(quad)?;
                // `x += dt * rate` on the whole block [p | â | Λ | λ].
                pos = Point::new(pos.x + dt * rates[0], pos.y + dt * rates[1]);
                let (a_rate, rest) = rates[2..].split_at(m);
                let (big_rate, small_rate) = rest.split_at(packed_len(m));
                for (x, r) in next.a_hat.iter_mut().zip(a_rate) {
                    *x += dt * r;
                }
                for (x, r) in next.big_lambda.iter_mut().zip(big_rate) {
                    *x += dt * r;
                }
                for (x, r) in next.small_lambda.iter_mut().zip(small_rate) {
                    *x += dt * r;
                }
                est
            };
            // `after_step`: the discrete projection (eq. 23–24) and p ∈ Q.
            for a in &mut next.a_hat {
                if *a < gains.a_min() {
                    *a = gains.a_min();
                }
            }
            Ok(Stepped {
                position: project(pos),
                learner: Some(next),
                error_norm: est.error_hat.norm(),
            })
        }
    }
}

/// The semi-implicit Euler step of `AdaptiveSimulation` for one robot, operation for
/// operation: explicit Euler for p, Λ and λ from the compact rates, then
/// `(Γ⁻¹ + dt γ Λ⁺) â⁺ = Γ⁻¹ â + dt (−F â + γ λ⁺ − ζ Σ_j l_ij (â − â_j))` by Cholesky; â keeps
/// its value if a pivot is not positive.
// Index loops on purpose: the adaptation crate's arithmetic, operation for operation.
#[allow(clippy::needless_range_loop)]
fn semi_implicit_update(
    know: &RobotKnowledge,
    g: &ladybug_adaptation::AdaptationGains,
    pos: &mut Point,
    l: &mut Learner,
    u: ladybug_geometry::Vector,
    ws: &RobotWorkspace,
    phi: f64,
) {
    let m = l.a_hat.len();
    let dt = know.dt;
    pos.x += dt * u.x;
    pos.y += dt * u.y;
    let (wk, kp) = (&ws.weighted_basis, &ws.basis_at_position);
    for j in 0..m {
        for c in j..m {
            l.big_lambda[packed_index(m, j, c)] += dt * (wk[j] * kp[c]);
        }
        l.small_lambda[j] += dt * (wk[j] * phi);
    }
    let mut lhs = vec![0.0; m * m];
    let mut rhs = vec![0.0; m];
    for j in 0..m {
        let gi = 1.0 / g.gain()[j];
        for c in 0..=j {
            lhs[j * m + c] = dt * g.gamma() * l.big_lambda[packed_index(m, c, j)];
        }
        lhs[j * m + j] += gi;
        rhs[j] = gi * l.a_hat[j]
            + dt * (-ws.f_times_a[j] + g.gamma() * l.small_lambda[j]
                - g.consensus() * ws.consensus[j]);
    }
    if cholesky_solve(&mut lhs, &mut rhs, m) {
        l.a_hat.copy_from_slice(&rhs);
    }
}

/// `A x = r` for a symmetric positive definite A (lower triangle read), by Cholesky with
/// reciprocal pivots: the arithmetic of the adaptation crate's semi-implicit step.
fn cholesky_solve(a: &mut [f64], r: &mut [f64], m: usize) -> bool {
    for j in 0..m {
        let mut d = a[j * m + j];
        for k in 0..j {
            d -= a[j * m + k] * a[j * m + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let inv = 1.0 / d.sqrt();
        a[j * m + j] = inv;
        for i in j + 1..m {
            let mut s = a[i * m + j];
            for k in 0..j {
                s -= a[i * m + k] * a[j * m + k];
            }
            a[i * m + j] = s * inv;
        }
    }
    for i in 0..m {
        let mut s = r[i];
        for k in 0..i {
            s -= a[i * m + k] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    for i in (0..m).rev() {
        let mut s = r[i];
        for k in i + 1..m {
            s -= a[k * m + i] * r[k];
        }
        r[i] = s * a[i * m + i];
    }
    true
}

/// The explicit adaptive step's bound `dt < 2 / (γ λ_max(Γ) λ_max(Λ_i))`, as the
/// simulation checks it (Gershgorin first, the eigenvalue if needed).
fn check_stiffness(
    robot: usize,
    g: &ladybug_adaptation::AdaptationGains,
    l: &Learner,
    dt: f64,
) -> Result<(), ControlError> {
    let m = l.a_hat.len();
    let view = l.view();
    let gmax = g.gain().iter().copied().fold(0.0, f64::max);
    let gersh = (0..m)
        .map(|j| (0..m).map(|c| view.lambda(j, c).abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if dt < 2.0 / (g.gamma() * gmax * gersh) {
        return Ok(());
    }
    let lmax = SymmetricEigen::new(view.lambda_matrix()).eigenvalues.max();
    let bound = 2.0 / (g.gamma() * gmax * lmax);
    if dt >= bound {
        return Err(ControlError::AdaptationStiff { robot, dt, bound });
    }
    Ok(())
}

/// `mineig(Λ_i)` (eq. 34) from a packed `Λ_i`.
pub fn min_eigenvalue(m: usize, packed: &[f64]) -> f64 {
    let view = LearnerView {
        a_hat: &vec![0.0; m],
        big_lambda: packed,
        small_lambda: &vec![0.0; m],
    };
    SymmetricEigen::new(view.lambda_matrix()).eigenvalues.min()
}
