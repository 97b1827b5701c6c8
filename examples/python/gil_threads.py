"""Is the GIL released? With RAYON_NUM_THREADS=1 (one core per simulation), time one
Simulation.run() alone, then two in two Python threads at once (each its own simulation):
with the GIL released the two take about as long as one (on a machine with 2 free cores).
As a control of what the machine allows, also two processes at once (no GIL shared): the
threads' ratio should match the processes' ratio; a GIL held throughout would make it ~2.

    RAYON_NUM_THREADS=1 python examples/python/gil_threads.py [scenario] [duration] [repeats]
"""

import multiprocessing
import statistics
import sys
import threading
import time

import ladybug_coverage as lc

ROBOTS = 200


def one(name, duration):
    lc.Simulation(name, duration=duration, robots=ROBOTS).run()


def together(kind, args):
    workers = [kind(target=one, args=args) for _ in range(2)]
    t = time.perf_counter()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    return time.perf_counter() - t


def main():
    name = sys.argv[1] if len(sys.argv) > 1 else "nonadaptive-ladybug"
    duration = float(sys.argv[2]) if len(sys.argv) > 2 else 5.0
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    args = (name, duration)
    # "spawn": a forked child would inherit a rayon pool without its threads.
    spawn = multiprocessing.get_context("spawn").Process
    ratios, controls = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        one(*args)
        single = time.perf_counter() - t
        threads = together(threading.Thread, args)
        procs = together(spawn, args)
        ratios.append(threads / single)
        controls.append(procs / single)
        print(
            f"one {single:.3f} s, two threads {threads:.3f} s (ratio {threads / single:.3f}),"
            f" two processes {procs:.3f} s (ratio {procs / single:.3f})",
            flush=True,
        )
    print(
        f"median over {repeats}: two threads / one {statistics.median(ratios):.3f},"
        f" two processes / one {statistics.median(controls):.3f}"
    )


if __name__ == "__main__":
    main()
