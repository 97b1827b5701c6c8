"""Ctrl-C interrupts a long run; a Simulation shared by two threads stays consistent.
(The GIL's release is measured, not timed here: examples/python/gil_threads.py.)"""

import signal
import subprocess
import sys
import threading
import time

import numpy as np

import ladybug_coverage as lc

LONG_RUN = """
import ladybug_coverage as lc
sim = lc.Simulation("adaptive-ladybug", duration=10000.0)
print("ready", flush=True)
sim.run()
print("finished", flush=True)
"""


def test_ctrl_c_interrupts_a_long_run():
    # 10^6 steps would take about an hour: only the interrupt can end it within the bound.
    proc = subprocess.Popen(
        [sys.executable, "-c", LONG_RUN],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        start = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
        assert time.monotonic() - start < 60
        assert "finished" not in out
        assert "KeyboardInterrupt" in err and proc.returncode != 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_one_simulation_stepped_from_two_threads():
    # Steps taken from two threads at once: the state is behind a lock, so the result is
    # the same as taking them all from one thread.
    shared = lc.Simulation("nonadaptive-ladybug", robots=50)
    alone = lc.Simulation("nonadaptive-ladybug", robots=50)
    threads = [threading.Thread(target=shared.step, args=(20,)) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads)
    alone.step(40)
    assert shared.steps == 40
    np.testing.assert_array_equal(shared.positions, alone.positions)
