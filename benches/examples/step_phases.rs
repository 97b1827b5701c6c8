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
//! of two passes, rough, and can come out slightly negative.
use ladybug_benches::{robots_and_steps, uniform_unit_square};
use ladybug_control::{
    CoverageNetwork, GaussianMixture, LadybugLaw, Loops, NonAdaptiveSimulation, on_thread_pool,
};
use ladybug_geometry::{ConvexPolygon, Point, VoronoiPartition};
use ladybug_quadrature::Rule;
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
    let (partition, evaluation) = on_thread_pool(Loops::Split, || {
        let mut v = VoronoiPartition::new(&q, &trajectory[0]).expect("partition");
        let t = Instant::now();
        for p in &trajectory[1..] {
            v.recompute(&q, p).expect("partition");
        }
        let partition = t.elapsed().as_secs_f64();
        let law = LadybugLaw::ladybug(1.0, 10.0, n, 1).expect("law");
        let mut net =
            CoverageNetwork::new(q.clone(), GaussianMixture::paper(), Rule::default(), law);
        net.set_step(Some(ladybug_control::DEFAULT_DT));
        net.evaluate(&trajectory[0]).expect("evaluate");
        let t = Instant::now();
        for p in &trajectory[1..] {
            net.evaluate(p).expect("evaluate");
        }
        (partition, t.elapsed().as_secs_f64())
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
}
