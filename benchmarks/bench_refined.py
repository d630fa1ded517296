"""Cost of refined-lattice separated runs against rows, this tree beside another revision.

Run from the repository root:

    python benchmarks/bench_refined.py                       # rows 5, 10, 20 against HEAD~1
    python benchmarks/bench_refined.py --baseline 297a12f --rows 5 10 20 40 --plot cost.png
    python benchmarks/bench_refined.py --threads 1 --json out.json

The timed job is the refined-lattice question itself: ``vlm.simulate(vlm.delta_wing(rows=n),
vlm.Steady(20 deg), travel=10)`` with the default options, and in this tree also with
``precision="mixed"``, after a JIT warm-up.  The baseline
is checked out with ``git worktree`` into a temporary folder and timed by the same script in
its own interpreter; the two trees take turns at every size (current, baseline, current, ...)
so that a slow spell of a shared machine hits both.  Each figure is the median of
``--repeats`` runs.  The table gives both wall times, their ratio, the final CN of each (the
two trees should agree to the tolerance the change claims) and the slope of log(time)
against log(rows) over the sizes given.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Run by the child interpreters: time one steady separated run per size, print JSON.
_CHILD = r"""
import json, sys, time
import numpy as np
import vlm
sizes, repeats, options = json.loads(sys.argv[1]), int(sys.argv[2]), vlm.SolverOptions().replace(**json.loads(sys.argv[3]))
vlm.simulate(vlm.delta_wing(rows=5), vlm.Steady(np.radians(20)), travel=2, options=options)  # JIT warm-up
out = {}
for n in sizes:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = vlm.simulate(vlm.delta_wing(rows=n), vlm.Steady(np.radians(20)), travel=10, options=options)
        times.append(time.perf_counter() - t0)
    out[n] = {"time_s": float(np.median(times)), "CN": float(r.coefficients["CN"][-1])}
print(json.dumps(out))
"""


def time_tree(tree: str, rows: int, repeats: int, threads: int | None, options: dict | None = None) -> dict:
    """Median wall time and final CN of the 10-chord run on ``rows`` rows, code from ``tree``,
    with ``vlm.SolverOptions().replace(**options)``."""
    env = dict(os.environ, PYTHONPATH=tree)
    if threads:
        env["NUMBA_NUM_THREADS"] = str(threads)
    done = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps([rows]), str(repeats), json.dumps(options or {})],
        env=env,
        cwd=tree,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode:
        raise RuntimeError(f"timing in {tree} failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])[str(rows)]


def slope(rows, times) -> float:
    """Exponent k of time ~ rows^k, least squares in log-log."""
    return float(np.polyfit(np.log(rows), np.log(times), 1)[0]) if len(rows) > 1 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", default="HEAD~1", help="git revision to time beside this tree (default HEAD~1)")
    ap.add_argument("--rows", type=int, nargs="+", default=[5, 10, 20], help="lattice sizes (default 5 10 20)")
    ap.add_argument("--repeats", type=int, default=1, help="runs per size and tree; the median is kept (default 1)")
    ap.add_argument("--threads", type=int, default=None, help="numba threads in both trees (default: all)")
    ap.add_argument("--json", help="write the figures to this JSON file")
    ap.add_argument("--plot", help="write the cost-against-rows figure to this PNG file")
    args = ap.parse_args(argv)
    if any(n < 2 for n in args.rows):
        ap.error(f"--rows must be lattice sizes of at least 2, got {args.rows}")

    rev = subprocess.run(["git", "rev-parse", "--short", args.baseline], cwd=ROOT, capture_output=True, text=True)
    if rev.returncode:
        ap.error(f"--baseline {args.baseline!r} is not a git revision of {ROOT}")
    baseline = rev.stdout.strip()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so that the worktree is removed
    results = {"baseline": baseline, "threads": args.threads, "rows": args.rows, "current": {}, "mixed": {}, "base": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tree = os.path.join(tmp, "baseline")
        subprocess.run(
            ["git", "worktree", "add", "--detach", tree, baseline], cwd=ROOT, check=True, capture_output=True
        )
        try:
            print(
                f"10-chord steady separated run at 20 deg, this tree against {baseline}"
                f" ({args.threads or 'all'} numba threads, median of {args.repeats})"
            )
            print(
                f"{'rows':>5} {'baseline s':>11} {'current s':>10} {'x':>6} {'mixed s':>8} {'x':>6}"
                f" {'CN baseline':>12} {'CN current':>11} {'CN mixed':>10}"
            )
            for n in args.rows:
                t0 = time.perf_counter()
                cur = time_tree(ROOT, n, args.repeats, args.threads)
                mixed = time_tree(ROOT, n, args.repeats, args.threads, {"precision": "mixed"})
                base = time_tree(tree, n, args.repeats, args.threads)
                results["current"][n], results["mixed"][n], results["base"][n] = cur, mixed, base
                tb = base["time_s"]
                print(
                    f"{n:5d} {tb:11.2f} {cur['time_s']:10.2f} {tb / cur['time_s']:6.2f} {mixed['time_s']:8.2f}"
                    f" {tb / mixed['time_s']:6.2f} {base['CN']:12.6f} {cur['CN']:11.6f} {mixed['CN']:10.6f}"
                    f"   ({time.perf_counter() - t0:.0f} s)",
                    flush=True,
                )
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", tree], cwd=ROOT, capture_output=True)
    for key, name in (("base", "baseline"), ("current", "current"), ("mixed", "current, mixed precision")):
        k = slope(args.rows, [results[key][n]["time_s"] for n in args.rows])
        results[f"slope_{key}"] = k
        print(f"cost ~ rows^{k:.2f} ({name})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    if args.plot:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 4))
        for key, label in (("base", f"baseline {baseline}"), ("current", "this tree"), ("mixed", "this tree, mixed")):
            ax.loglog(
                args.rows,
                [results[key][n]["time_s"] for n in args.rows],
                "o-",
                label=f"{label} (slope {results[f'slope_{key}']:.2f})",
            )
        ax.set_xlabel("chordwise rows")
        ax.set_ylabel("wall time of a 10-chord run (s)")
        ax.set_title("Steady separated run, 20 deg")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"figure: {args.plot}")


if __name__ == "__main__":
    main()
