//! Where a non-adaptive step's time goes, on the pool's threads, for the 2-thread
//! speed-up (issue 11):
//! `RAYON_NUM_THREADS=T cargo run --release -p ladybug-benches --example step_phases -- N STEPS`.
//!
//! Records the positions of `nonadaptive_loop`'s run (the paper's sec. III-B law, seeded
//! uniform starts), then replays them, each phase timed alone over the same positions
//! and inside one pool entry (`on_thread_pool`, as a step runs): the partition's
//! recompute (carried from the previous positions) and the whole evaluation (the
//! partition and every robot's cell integrals and law). Prints each total over the steps
//! divided by n × steps, µs per robot-step, with the step's own, timed in the recording
//! pass (which also copies the positions out): the "rest of the step" is the difference
//! of two passes, rough, and can come out slightly negative. Then the cells and law
//! alone (`robot_control` per robot, split as `CoverageNetwork::evaluate` splits it),
//! twice after each partition: a first pass reading cells the partition has just written,
//! on either thread, and a second reading them again (whether cross-core reads cost).
use ladybug_benches::{EVALUATE_ROBOTS_PER_TASK, robots_and_steps, uniform_unit_square};

use ladybug_control::{
    CoverageContext, CoverageNetwork, GaussianMixture, LadybugLaw, Loops, NonAdaptiveSimulation,
    RobotInput, on_thread_pool, robot_control,
};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::Rule;
use rayon::prelude::*;
use std::time::Instant;

fn main() {
    let (n, steps) = robots_and_steps(10_000, 50);
    let start = uniform_unit_square(n, 3);
    let mut sim = NonAdaptiveSimulation::builder(&start)
        .ladybug(10.0, 1)
        .build()
        .expect("valid");
    let mut trajectory: Vec<Vec<Point>> = vec![sim.positions()];
    let t = Instant::now();
    for _ in 0..steps {
        sim.step().expect("step");
        trajectory.push(sim.positions());
    }
    let step = t.elapsed().as_secs_f64();
    let q = ConvexPolygon::unit_square();
    let (partition, evaluation, first, again) = on_thread_pool(Loops::Split, || {
        let mut v = VoronoiPartition::new(&q, &trajectory[0]).expect("partition");
        let t = Instant::now();
        for p in &trajectory[1..] {
            v.recompute(&q, p).expect("partition");
        }
        let partition = t.elapsed().as_secs_f64();
        let law = LadybugLaw::ladybug(1.0, 10.0, n, 1).expect("law");
        let mut net = CoverageNetwork::new(
            q.clone(),
            GaussianMixture::paper(),
            Rule::default(),
            law.clone(),
        );
        net.set_step(Some(ladybug_control::DEFAULT_DT));
        net.evaluate(&trajectory[0]).expect("evaluate");
        let t = Instant::now();
        for p in &trajectory[1..] {
            net.evaluate(p).expect("evaluate");
        }
        let evaluation = t.elapsed().as_secs_f64();
        // The cells and law alone, twice per partition: the first pass reads cells the
        // partition has just written (on either thread), the second the same cells again
        // (now in this pass's caches), both split as `evaluate` splits them.
        let ctx = CoverageContext {
            region: &q,
            phi: &GaussianMixture::paper(),
            k: 1.0,
            rule: &Rule::default(),
            dt: Some(ladybug_control::DEFAULT_DT),
        };
        let gains = law.exploration_gains();
        let mut updates = vec![None; n];
        let (mut first, mut again) = (0.0, 0.0);
        for p in &trajectory[1..] {
            v.recompute(&q, p).expect("partition");
            for pass in [&mut first, &mut again] {
                let t = Instant::now();
                updates
                    .par_iter_mut()
                    .enumerate()
                    .with_min_len(EVALUATE_ROBOTS_PER_TASK)
                    .for_each(|(i, u)| {
                        let input = RobotInput {
                            position: p[i],
                            exploration_gain: gains[i],
                            cell: v.cell(i),
                        };
                        *u = robot_control(&ctx, input).ok();
                    });
                *pass += t.elapsed().as_secs_f64();
            }
        }
        (partition, evaluation, first, again)
    });
    let per = |s: f64| s / (steps * n) as f64 * 1e6;
    println!(
        "n = {n}, {} threads: step {:.3}, evaluation {:.3} (partition {:.3}, cells and law {:.3}), rest of the step {:.3} us per robot-step",
        rayon::current_num_threads(),
        per(step),
        per(evaluation),
        per(partition),
        per(evaluation - partition),
        per(step - evaluation)
    );
    println!(
        "  cells and law alone, after each partition: first pass {:.3}, the same cells again {:.3} us per robot-step",
        per(first),
        per(again)
    );
}
