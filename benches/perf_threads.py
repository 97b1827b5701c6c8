#!/usr/bin/env python3
"""What keeps a second thread waiting, from `perf script` output (issue 11).

  idle      which functions the busy worker runs while the other one idles: for each
            sample of the idler in the pool's keeper or the scheduler, the nearest sample
            (within 1 ms) of the other worker. Record with cpu-clock sampling:

              RAYON_NUM_THREADS=2 perf record -o perf.data -F 4000 -g \\
                target/release/ladybug run nonadaptive-ladybug --robots 1000 --dt 0.01 \\
                --duration 3.1 --quiet --out /tmp/out --figures none
              perf script -i perf.data -F comm,tid,time,ip,sym > perf.txt
              python3 benches/perf_threads.py idle perf.txt

  switches  where context switches happen, by thread and by the first frames of the
            workspace, rayon or the kernel's wait below them. Record every switch:

              RAYON_NUM_THREADS=2 perf record -o perf.data -e context-switches -c 1 \\
                --call-graph dwarf,16384 target/release/ladybug run adaptive-ladybug \\
                --robots 1000 --dt 0.01 --duration 1.1 --quiet --out /tmp/out --figures none
              perf script -i perf.data -F tid,ip,sym > perf.txt
              python3 benches/perf_threads.py switches perf.txt

  timeline  both workers' samples in time order over a window (START: where it begins,
            as a fraction of the recording; WINDOW in ms), the busy one's on the left, the
            other's indented: a step's phases and which thread ends each. Record densely,
            -F 20000 (50 us between one thread's samples) and without -g (unwinding at that
            rate distorts the run):

              RAYON_NUM_THREADS=2 perf record -o perf.data -F 20000 \\
                target/release/ladybug run nonadaptive-ladybug --robots 1000 --dt 0.01 \\
                --duration 1.1 --quiet --out /tmp/out --figures none
              perf script -i perf.data -F comm,tid,time,ip,sym > perf.txt
              python3 benches/perf_threads.py timeline perf.txt 0.5 3

The two workers are the two threads with the most samples. Prints counts, most first.
"""
import bisect
import collections
import re
import sys

IDLE = ("keep_awake", "sched_yield", "schedule")


def samples(path):
    """Each sample as (tid, time or None, [frames, innermost first])."""
    out, cur = [], None
    header = re.compile(r"^\s*(?:\S+\s+)?(\d+)\s+(?:([\d.]+):)?")
    for line in open(path, errors="replace"):
        if not line.strip():
            cur = None
            continue
        # perf indents a sample's call-chain frames with a tab; its header is the line
        # before them (padded with spaces, and without -g the one frame is on it).
        if not line.startswith("\t"):
            m = header.match(line)
            if m:
                t = float(m.group(2)) if m.group(2) else None
                cur = (int(m.group(1)), t, [])
                out.append(cur)
                # Recorded without -g, the one frame is on the header's line.
                rest = line[m.end():].strip().split(None, 1)
                if len(rest) == 2:
                    cur[2].append(rest[1])
        elif cur is not None:
            parts = line.strip().split(None, 1)
            cur[2].append(parts[1] if len(parts) > 1 else parts[0])
    return out


def short(frame):
    return re.sub(r"\+0x[0-9a-f]+$", "", frame)[:110]


def two_workers(path):
    """Each timed sample's (time, innermost frame) by thread, and the two threads with the
    most samples."""
    by = collections.defaultdict(list)
    for tid, t, frames in samples(path):
        if t is not None:
            by[tid].append((t, short(frames[0]) if frames else "?"))
    workers = sorted(by, key=lambda k: -len(by[k]))[:2]
    if len(workers) < 2:
        sys.exit("fewer than two threads with samples")
    return by, workers


def idle(path):
    by, workers = two_workers(path)
    for idler, busy in ((workers[0], workers[1]), (workers[1], workers[0])):
        times = [t for t, _ in by[busy]]
        seen, n = collections.Counter(), 0
        for t, top in by[idler]:
            if not any(k in top for k in IDLE):
                continue
            n += 1
            k = bisect.bisect_left(times, t)
            near = [j for j in (k - 1, k) if 0 <= j < len(times)]
            j = min(near, key=lambda j: abs(times[j] - t))
            if abs(times[j] - t) < 1e-3:
                seen[by[busy][j][1]] += 1
        share = 100.0 * n / max(1, len(by[idler]))
        print(f"thread {idler}: {n} of {len(by[idler])} samples idle ({share:.1f}%); thread {busy} meanwhile:")
        for top, c in seen.most_common(20):
            print(f"  {c:6d}  {top}")


def switches(path):
    keep = ("ladybug", "rayon")
    seen = collections.Counter()
    all_samples = samples(path)
    for tid, _, frames in all_samples:
        names = [re.sub(r"<.*", "", f)[:60] for f in frames]
        why = next((f for f in names if "futex_wait" in f or "sched_yield" in f), names[0] if names else "?")
        names = [f for f in names if any(k in f for k in keep) and "(inlined)" not in f]
        seen[f"{tid}  {why}: " + " <- ".join(list(dict.fromkeys(names))[:4])] += 1
    print(f"{len(all_samples)} context switches")
    for k, c in seen.most_common(15):
        print(f"  {c:6d}  {k[:300]}")


def timeline(path, start, window_ms):
    by, workers = two_workers(path)
    events = sorted((t, w, top) for w in workers for t, top in by[w])
    t0 = events[min(len(events) - 1, int(len(events) * float(start)))][0]
    for t, w, top in events:
        if t0 <= t < t0 + float(window_ms) * 1e-3:
            pad = "" if w == workers[0] else " " * 48
            print(f"{(t - t0) * 1e3:8.3f}  {pad}{top[:60]}")


if __name__ == "__main__":
    modes = {"idle": (idle, 3), "switches": (switches, 3), "timeline": (timeline, 5)}
    if len(sys.argv) < 2 or sys.argv[1] not in modes or len(sys.argv) != modes[sys.argv[1]][1]:
        sys.exit(__doc__)
    modes[sys.argv[1]][0](*sys.argv[2:])
