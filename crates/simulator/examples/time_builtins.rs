//! Time each built-in scenario once (`cargo run --release -p ladybug-simulator --example time_builtins`).
fn main() {
    for name in ladybug_simulator::BUILTIN_NAMES {
        let s = ladybug_simulator::builtin(name).expect("built-in");
        let t = std::time::Instant::now();
        let out = ladybug_simulator::run(&s.prepare().expect("valid"), &|_| {}).expect("runs");
        let last = out.records.last().expect("records");
        println!(
            "{name}: {:.2} s, H {:.4} -> {:.4}, |e| {:.2e}, V {:?}, explored {:.3}, pe {:?}",
            t.elapsed().as_secs_f64(),
            out.records[0].cost,
            last.cost,
            last.mean_true_error,
            last.lyapunov,
            last.min_explored_fraction,
            last.pe_robots
        );
    }
}
