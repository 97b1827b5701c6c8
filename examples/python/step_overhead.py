"""The Python side of the step-overhead measurement (docs/python.md): the median time of
one Simulation.step() of a built-in scenario with n robots, after 10 warm-up steps; the
same steps as the Rust example session_steps.

    python examples/python/step_overhead.py [scenario] [n] [steps]
"""

import sys
import time

import ladybug_coverage as lc

name = sys.argv[1] if len(sys.argv) > 1 else "nonadaptive-ladybug"
n = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 200
sim = lc.Simulation(name, robots=n)
sim.step(10)
times = []
for _ in range(steps):
    t = time.perf_counter()
    sim.step()
    times.append(time.perf_counter() - t)
times.sort()
print(f"python {name} n={n}: median step {1e6 * times[steps // 2]:.1f} us over {steps} steps (t = {sim.time:.3f})")
