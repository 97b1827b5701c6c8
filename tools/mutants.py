#!/usr/bin/env python3
"""Mutation testing of the numerical crates on a seeded, stratified sample (issue 16).

cargo-mutants (v27.1, `cargo install cargo-mutants --locked`) changes the code in small
ways and counts the changes some test catches. The four numerical crates have ~4800
mutants, far too many for 2 cores, so this script draws a seeded sample, commits it
(tools/mutants-sample.txt) and runs exactly those mutants, in shards, with the tests
that matter: the mutated crate's own tests and the invariant suites of the
`ladybug-invariants` package (tests/). Not the CLI, swarm or Python suites.

    python3 tools/mutants.py sample [--seed S] [--per-crate N]   # draw, write the sample
    python3 tools/mutants.py sample --redraw-crate C             # redraw one crate's share
    python3 tools/mutants.py run [--crate C] [--shard K/N]       # run it (or one shard)
    python3 tools/mutants.py run --dry-run ...                   # print the commands only
    python3 tools/mutants.py run --names missed.txt              # rerun named ones (after new tests)
    python3 tools/mutants.py summary [DIR ...]                   # markdown table of results

Why `--test-package` five times: in cargo-mutants 27.1 `--test-package P` replaces the
mutated package by exactly the packages named (`cargo test --package=P ...`, see its
lab.rs `TestsForMutant::Explicit`); it does not add to it. So every run names the four
crates and `ladybug-invariants`. `--test-workspace true` would run every package's tests
(the CLI, swarm, simulator and runtime suites too), minutes per mutant.

cargo-mutants builds in a scratch copy of the tree (without target/); CARGO_TARGET_DIR
points its cargo at target/mutants-build/ (its own, never the checkout's builds), so
dependencies are compiled once for the `mutants` profile, not once per invocation; the
workspace crates are rebuilt in each fresh copy and after each mutation. Run output goes
to target/mutants-out/shard-<k>of<n>/mutants.out (ignored, never committed). One
cargo-mutants invocation per shard: each pays one baseline (a build of the workspace
crates in the fresh copy, then the tests).
Python 3 standard library only.
"""

import argparse
import json
import os
import random
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SAMPLE = ROOT / "tools" / "mutants-sample.txt"
OUT = ROOT / "target" / "mutants-out"
CRATES = ["ladybug-geometry", "ladybug-quadrature", "ladybug-control", "ladybug-adaptation"]
INVARIANTS = "ladybug-invariants"

# The hot paths: (crate, group, file regex, function-name regex or None, minimum drawn).
# Every group gets at least its minimum (or all its mutants if it has fewer); the rest
# of the crate's share is drawn uniformly from the crate's remaining mutants.
GROUPS = [
    # geometry: the Delaunay route (issue 15), every file of it, and the cells read off it.
    ("ladybug-geometry", "delaunay/exact", r"delaunay/exact\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/hilbert", r"delaunay/hilbert\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/insertion", r"delaunay/insertion\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/mod", r"delaunay/mod\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/predicates", r"delaunay/predicates\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/removal", r"delaunay/removal\.rs$", None, 4),
    ("ladybug-geometry", "delaunay/update", r"delaunay/update\.rs$", None, 4),
    ("ladybug-geometry", "voronoi/from_mesh (Delaunay route cells)", r"voronoi/from_mesh\.rs$", None, 5),
    # the predicates the boundary rule (eq. 10) and the projection onto Q use
    ("ladybug-geometry", "polygon boundary predicates", r"polygon\.rs$",
     r"::(on_boundary|contains|signed_distance|boundary_tolerance|closest_point|distance_to_boundary)$", 5),
    # quadrature: the batched kernels and the SIMD dispatch (issues 10, 11, 13).
    ("ladybug-quadrature", "batched", r"quadrature/src/batched\.rs$", None, 12),
    ("ladybug-quadrature", "simd", r"quadrature/src/simd\.rs$", None, 8),
    ("ladybug-quadrature", "auto", r"quadrature/src/auto\.rs$", None, 12),
    ("ladybug-quadrature", "floor", r"quadrature/src/floor\.rs$", None, 10),
    ("ladybug-quadrature", "evaluator", r"quadrature/src/evaluator\.rs$", None, 1),
    # control: the boundary rule f_i = 0 on ∂Q (eq. 10, and its discrete form), the laws.
    ("ladybug-control", "boundary rule (law.rs)", r"control/src/law\.rs$",
     r"^effective_exploration_gain$", 6),
    ("ladybug-control", "boundary rule (network.rs)", r"control/src/network\.rs$",
     r"(^robot_control|^positions_in_region|::after_step)$", 6),
    ("ladybug-control", "laws u = K e (eq. 7)", r"control/src/law\.rs$",
     r"^(?!effective_exploration_gain$)", 10),
    # adaptation: the semi-implicit step, the projection (eq. 23-24 and the discrete clamp).
    ("ladybug-adaptation", "semi-implicit step", r"network/semi_implicit\.rs$", None, 15),
    ("ladybug-adaptation", "projection (system.rs)", r"network/system\.rs$",
     r"::(after_step|evaluate|evaluate_projected)$", 10),
    ("ladybug-adaptation", "projected rates eq. 22-24 (robot.rs)", r"adaptation/src/robot\.rs$",
     r"^robot_terms_at$", 8),
]


def cargo_mutants_version():
    out = subprocess.run(["cargo", "mutants", "--version"], capture_output=True, text=True, check=True)
    return out.stdout.strip()


def list_mutants():
    """Every mutant of the four crates, as cargo-mutants lists them (JSON)."""
    cmd = ["cargo", "mutants", "--list", "--json"]
    for c in CRATES:
        cmd += ["-p", c]
    out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def function_name(m):
    return (m.get("function") or {}).get("function_name") or ""


def draw(mutants, rng, per_crate, crates=None):
    """The stratified sample: per crate, each group's minimum, then a uniform fill, from
    the generator `rng`: `random.Random(seed)` for all four crates in order (the original
    draw), or `random.Random("<seed>:<crate>")` for a redraw of one crate."""
    chosen, report = [], []
    for crate in crates or CRATES:
        pool = sorted((m["name"], m) for m in mutants if m["package"] == crate)
        names = [n for n, _ in pool]
        by_name = dict(pool)
        taken = set()
        for g_crate, group, file_re, fn_re, minimum in GROUPS:
            if g_crate != crate:
                continue
            members = [
                n for n in names
                if re.search(file_re, by_name[n]["file"])
                and (fn_re is None or re.search(fn_re, function_name(by_name[n])))
            ]
            free = [n for n in members if n not in taken]
            k = min(minimum, len(free))
            pick = rng.sample(free, k)
            taken.update(pick)
            report.append((crate, group, len(members), k))
        if per_crate < len(taken):
            sys.exit(f"--per-crate {per_crate} is below the hot-path minimums of {crate} ({len(taken)})")
        rest = [n for n in names if n not in taken]
        taken.update(rng.sample(rest, min(per_crate - len(taken), len(rest))))
        chosen += sorted(taken)
        report.append((crate, "total", len(names), len(taken)))
    return chosen, report


def git_head():
    out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


def redraw_crate(args):
    """Replace one crate's names in the committed sample by a fresh draw at this commit,
    with its own generator (`random.Random("<seed>:<crate>")`), leaving the other crates'
    names, and their results, as they are: for when only that crate's code changed."""
    crate = args.redraw_crate
    if crate not in CRATES:
        sys.exit(f"--redraw-crate {crate}: not one of {', '.join(CRATES)}")
    lines = Path(args.out).read_text().splitlines()
    header = [l for l in lines if l.startswith("#")]
    kept = [l for l in lines if l and not l.startswith("#") and package_of(l) != crate]
    seed = f"{args.seed}:{crate}"
    fresh, report = draw(list_mutants(), random.Random(seed), args.per_crate, [crate])
    header = [l for l in header if not l.startswith(f"#   {crate},")]
    header.append(
        f"# redrawn: {crate} at commit {git_head()} by `python3 tools/mutants.py sample"
        f" --redraw-crate {crate} --seed {args.seed} --per-crate {args.per_crate}`"
        f" (generator seeded \"{seed}\"); its strata:"
    )
    header += [f"#   {c}, {g}: {n} -> {k}" for c, g, n, k in report]
    names = sorted(kept + fresh, key=lambda n: (CRATES.index(package_of(n)), n))
    Path(args.out).write_text("\n".join(header + names) + "\n")
    for c, g, n, k in report:
        print(f"{c:20} {g:45} {n:5} -> {k}")
    print(f"{len(fresh)} mutants of {crate} redrawn in {args.out}")


def cmd_sample(args):
    if args.redraw_crate:
        return redraw_crate(args)
    mutants = list_mutants()
    chosen, report = draw(mutants, random.Random(args.seed), args.per_crate)
    lines = [
        "# The mutation sample of issue 16, drawn by `python3 tools/mutants.py sample"
        f" --seed {args.seed} --per-crate {args.per_crate}`.",
        "# Names exactly as `cargo mutants --list` prints them (with line:col), so they belong",
        "# to the commit below; after the code changes, draw again with the same seed.",
        f"# seed: {args.seed}",
        f"# per-crate: {args.per_crate}",
        f"# commit: {git_head()}",
        f"# tool: {cargo_mutants_version()}",
        "# strata (crate, group: listed -> drawn):",
    ]
    lines += [f"#   {c}, {g}: {n} -> {k}" for c, g, n, k in report]
    lines += chosen
    Path(args.out).write_text("\n".join(lines) + "\n")
    for c, g, n, k in report:
        print(f"{c:20} {g:45} {n:5} -> {k}")
    print(f"{len(chosen)} mutants written to {args.out}")


def read_sample(path):
    names = [l for l in Path(path).read_text().splitlines() if l and not l.startswith("#")]
    return names


def rust_regex_escape(s):
    # The meta characters of the Rust `regex` crate; everything else stands for itself.
    return "".join("\\" + ch if ch in "\\.+*?()|[]{}^$#&-~" else ch for ch in s)


def package_of(name):
    crate_dir = name.split("/")[1]  # crates/<dir>/src/...
    return "ladybug-" + crate_dir


def parse_shard(s):
    k, n = (int(x) for x in s.split("/"))
    if not 0 <= k < n:
        sys.exit(f"--shard {s}: want k/n with 0 <= k < n (as cargo-mutants' --shard)")
    return k, n


def mutants_command(crates, names, out_dir, test_timeout, args):
    cmd = ["cargo", "mutants", "--no-shuffle", "--jobs", str(args.jobs)]
    for c in crates:
        cmd += ["--package", c]
    # The tests of all four crates and the invariant suites, for every mutant: a crate's
    # tests do not depend on the crates after it, so for a mutant there those binaries
    # are not rebuilt and cost well under a second to run.
    for c in CRATES + [INVARIANTS]:
        cmd += ["--test-package", c]
    cmd += [
        "--profile", args.profile,
        # The baseline of cargo-mutants 27.1 tests only the mutated packages, whatever
        # --test-package says (its lab.rs `run_baseline`), so it neither checks that the
        # invariant suites pass unmutated nor times them: `baseline_tests` does both
        # before the run, and the timeouts are explicit.
        "--baseline", "skip",
        "--timeout", f"{test_timeout:.0f}",
        "--build-timeout", f"{args.build_timeout:.0f}",
        "--output", str(out_dir),
        "--caught", "--unviable",
        # Unit and integration tests, not the doc tests (rustdoc compiles those for about
        # a minute per crate, for examples that assert little).
        "--cargo-test-arg=--tests",
    ]
    for n in names:
        cmd += ["-F", "^" + rust_regex_escape(n) + "$"]
    return cmd


def test_command():
    cmd = ["cargo", "test", "--profile", "mutants", "--locked", "--tests"]
    for c in CRATES + [INVARIANTS]:
        cmd += ["--package", c]
    return cmd


def baseline_tests():
    """The unmutated tests of every run, in this checkout, in the `mutants` profile the
    mutants are built in (Cargo.toml), in a target directory of their own
    (target/mutants-baseline: cargo-mutants' target/mutants-build must not be shared with
    a checkout, see CARGO_TARGET_DIR below): they must pass, and their time sets the
    per-mutant test timeout. Returns the wall time of the test run, in seconds."""
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target" / "mutants-baseline"))
    cmd = test_command()
    print("== baseline (unmutated): " + " ".join(cmd), flush=True)
    if subprocess.run(cmd + ["--no-run"], cwd=ROOT, env=env).returncode != 0:
        sys.exit("the unmutated tree does not build: no mutant tested")
    start = time.monotonic()
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    seconds = time.monotonic() - start
    if done.returncode != 0:
        sys.stderr.write(done.stdout[-4000:] + done.stderr[-4000:])
        sys.exit("the unmutated tests fail: no mutant tested (every mutant would count as caught)")
    print(f"   unmutated tests pass in {seconds:.1f} s", flush=True)
    return seconds


def cmd_run(args):
    sample = read_sample(args.sample)
    k, n = parse_shard(args.shard)
    crates = [args.crate] if args.crate else CRATES
    for c in crates:
        if c not in CRATES:
            sys.exit(f"--crate {c}: not one of {', '.join(CRATES)}")
    if not args.dry_run:
        listed = {m["name"] for m in list_mutants()}
        stale = [s for s in sample if s not in listed]
        if stale:
            sys.exit(
                f"{len(stale)} sampled mutants are not listed at this commit (first: {stale[0]});"
                " the code changed since the sample was drawn: run `tools/mutants.py sample`"
                " with the same seed and commit the new sample"
            )
    # Shard k of n: every n-th mutant of each crate's list from the k-th, so that every
    # shard has all four crates and the hot paths spread over the shards.
    mine = []
    for c in crates:
        of_c = [s for s in sample if package_of(s) == c]
        mine += [s for i, s in enumerate(of_c) if i % n == k]
    tag = f"shard-{k}of{n}" + (f"-{args.crate.removeprefix('ladybug-')}" if args.crate else "")
    if args.names:
        # A rerun of named sampled mutants (e.g. the missed ones, after new tests): its
        # results replace theirs in `summary`, which reads the runs oldest first.
        wanted = [l.strip().strip("`- ") for l in Path(args.names).read_text().splitlines()]
        wanted = [w for w in wanted if w and not w.startswith("#")]
        unknown = [w for w in wanted if w not in sample]
        if unknown:
            sys.exit(f"--names: {len(unknown)} names are not in the sample (first: {unknown[0]})")
        mine = [s for s in mine if s in set(wanted)]
        tag = "rerun-" + time.strftime("%Y%m%d-%H%M%S")
    out_dir = OUT / tag
    # cargo-mutants' scratch copies build in target/mutants-build, which nothing else
    # uses: the unit hashes of workspace crates do not depend on the tree's path and
    # cargo's dep-info paths are relative, so a checkout sharing that directory would
    # take the last mutant's artifacts as fresh (seen: the unmutated quadrature suite
    # failed on a leftover floor.rs mutant). Each copy has new mtimes, so it rebuilds the
    # workspace crates and reuses only the dependencies.
    env = dict(os.environ, CARGO_TARGET_DIR=str(ROOT / "target" / "mutants-build"))
    test_timeout = args.timeout or 0.0
    if not args.dry_run and not args.timeout:
        test_timeout = max(args.minimum_test_timeout, args.timeout_multiplier * baseline_tests())
    cmd = mutants_command(crates, mine, out_dir, test_timeout, args)
    shown = " ".join(cmd[: cmd.index("-F")]) + f" -F ... ({len(mine)} exact names)"
    print(f"== {len(mine)} mutants -> {out_dir}/mutants.out\n   CARGO_TARGET_DIR={env['CARGO_TARGET_DIR']} {shown}", flush=True)
    if args.dry_run:
        return 0
    # What the filters select, checked before any build. cargo-mutants 27.1 applies
    # -F/-E to every genre but struct-field deletions (sourcefrog/cargo-mutants#632):
    # those are always selected, run as extras, and left out of the summary.
    list_cmd = ["cargo", "mutants", "--list"] + [a for c in crates for a in ("--package", c)]
    listed = subprocess.run(
        list_cmd + cmd[cmd.index("-F"):], cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout.splitlines()
    missing = set(mine) - set(listed)
    if missing:
        sys.exit(f"the filters do not select {len(missing)} sampled mutants (first: {sorted(missing)[0]})")
    for extra in sorted(set(listed) - set(mine)):
        print(f"   extra (cargo-mutants#632, not counted): {extra}", flush=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    # cargo-mutants exits 2 when mutants were missed, 3 on timeouts: results, not errors.
    rc = subprocess.run(cmd, cwd=ROOT, env=env).returncode
    if rc not in (0, 2, 3):
        print(f"cargo mutants exited {rc}", file=sys.stderr)
        return rc
    return 0


OUTCOME_COLUMN = {
    "CaughtMutant": "caught",
    "MissedMutant": "missed",
    "Unviable": "unviable",
    "Timeout": "timeouts",
}


def cmd_summary(args):
    # Oldest first, so that a later run (a rerun after new tests) replaces a mutant's result.
    dirs = [Path(d) for d in args.dirs] or sorted(
        OUT.glob("*/mutants.out"), key=lambda d: (d / "outcomes.json").stat().st_mtime
    )
    sample = set(read_sample(args.sample))
    results, baselines = {}, []  # name -> (package, outcome, seconds); a rerun replaces
    cost = []  # per run: (run, {package: [mutants, seconds]}), every mutant the run tested
    for d in dirs:
        f = d / "outcomes.json" if d.name == "mutants.out" else d / "mutants.out" / "outcomes.json"
        data = json.loads(f.read_text())
        run_cost = {}
        for o in data["outcomes"]:
            scenario = o["scenario"]
            if scenario == "Baseline":
                baselines.append((f.parent.parent.name, o["phase_results"]))
                continue
            m = scenario["Mutant"]
            seconds = sum(p["duration"] for p in o.get("phase_results", []))
            results[m["name"]] = (m["package"], o["summary"], seconds)
            c = run_cost.setdefault(m["package"], [0, 0.0])
            c[0] += 1
            c[1] += seconds
        cost.append((f.parent.parent.name, run_cost))
    empty = dict(mutants=0, caught=0, missed=0, unviable=0, timeouts=0, other=0)
    rows = {c: dict(empty) for c in CRATES}
    missed, per_mutant, extras = [], [], []
    for name, (package, outcome, seconds) in results.items():
        if name not in sample:
            extras.append((name, outcome))
            continue
        row = rows.setdefault(package, dict(empty))
        row["mutants"] += 1
        row[OUTCOME_COLUMN.get(outcome, "other")] += 1
        if outcome == "MissedMutant":
            missed.append(name)
        per_mutant.append(seconds)
    cols = ["mutants", "caught", "missed", "unviable", "timeouts"]
    print("| crate | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    total = {c: 0 for c in cols}
    for crate, row in rows.items():
        if row["mutants"] == 0:
            continue
        print(f"| {crate} | " + " | ".join(str(row[c]) for c in cols) + " |")
        for c in cols:
            total[c] += row[c]
    print("| total | " + " | ".join(str(total[c]) for c in cols) + " |")
    others = sum(r["other"] for r in rows.values())
    if others:
        print(f"\n{others} mutants had another outcome (a failure of cargo-mutants itself): see the logs.")
    if extras:
        print(f"\nRun but not in the sample, so not counted ({len(extras)}: cargo-mutants#632 extras, or names of an earlier draw):\n")
        for name, outcome in sorted(set(extras)):
            print(f"- `{name}`: {outcome}")
    print(f"\nMissed ({len(missed)}):\n")
    for name in sorted(missed):
        print(f"- `{name}`")
    if per_mutant:
        print(
            f"\nWall time per mutant (build + test): median {statistics.median(per_mutant):.1f} s,"
            f" min {min(per_mutant):.1f} s, max {max(per_mutant):.1f} s over {len(per_mutant)} mutants."
        )
    print("\nMutant time per run and crate (build + test, summed; every mutant the run tested):\n")
    print("| run | " + " | ".join(c.removeprefix("ladybug-") for c in CRATES) + " |")
    print("|---|" + "---:|" * len(CRATES))
    for run, run_cost in cost:
        cells = [
            f"{run_cost[c][0]} in {run_cost[c][1] / 60:.1f} min" if c in run_cost else "" for c in CRATES
        ]
        print(f"| {run} | " + " | ".join(cells) + " |")
    for name, phases in baselines:
        parts = ", ".join(f"{p['phase'].lower()} {p['duration']:.1f} s" for p in phases)
        print(f"Baseline of {name}: {parts}.")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sample", help="draw the seeded, stratified sample and write it")
    s.add_argument("--seed", type=int, default=16)
    s.add_argument("--per-crate", type=int, default=100)
    s.add_argument("--out", default=str(SAMPLE))
    s.add_argument("--redraw-crate", help="redraw only this crate's names in the committed sample (its code changed)")
    r = sub.add_parser("run", help="run the sample (or one crate, or one shard of it)")
    r.add_argument("--sample", default=str(SAMPLE))
    r.add_argument("--crate", help="one of " + ", ".join(CRATES))
    r.add_argument("--shard", default="0/1", help="k/n, 0-based as cargo-mutants': every n-th mutant of each crate from the k-th")
    r.add_argument("--jobs", type=int, default=1)
    r.add_argument("--profile", default="mutants")
    r.add_argument("--timeout", type=float, help="per-mutant test timeout in seconds (default: from the unmutated run)")
    r.add_argument("--timeout-multiplier", type=float, default=3.0, help="test timeout = this x the unmutated test time ...")
    r.add_argument("--minimum-test-timeout", type=float, default=120.0, help="... but at least this many seconds")
    r.add_argument("--build-timeout", type=float, default=1800.0, help="per-mutant build timeout in seconds")
    r.add_argument("--names", help="a file of sampled mutant names (one per line, as `summary` lists them): run only those of the shard")
    r.add_argument("--dry-run", action="store_true")
    m = sub.add_parser("summary", help="markdown table from mutants.out/outcomes.json")
    m.add_argument("--sample", default=str(SAMPLE))
    m.add_argument("dirs", nargs="*", help="mutants.out directories (default: target/mutants-out/*/mutants.out)")
    args = p.parse_args()
    if args.command == "sample":
        cmd_sample(args)
    elif args.command == "run":
        sys.exit(cmd_run(args))
    else:
        cmd_summary(args)


if __name__ == "__main__":
    main()
