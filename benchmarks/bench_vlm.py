"""Speed benchmarks of the unsteady vortex-lattice solver (vlm/).

Run from the repository root:

    python benchmarks/bench_vlm.py                 # full run (a few minutes on 2 cores)
    python benchmarks/bench_vlm.py --quick         # smaller sizes, fewer repeats (< 2 min)
    python benchmarks/bench_vlm.py --json out.json # also write every figure to a JSON file
    python benchmarks/bench_vlm.py --ptera-python /tmp/ptera-venv/bin/python
                                                   # add the PteraSoftware comparison

Sections (README.md beside this file says what each number means and what the targets are):

1. Biot-Savart kernel throughput: ``kernels.add_velocity`` (production, Scully core) against
   ``kernels.bare_loop`` (bare numba loop, singular law), ns per point-segment interaction on
   1 and 2 numba threads; and the size at which ``_velocity_parallel`` starts to beat
   ``_velocity_serial`` (compared with ``kernels.PARALLEL_THRESHOLD``).
2. Wall time of one ``UnsteadyVLM.step`` against wake size.
3. Wall time of ``vlm.simulate`` steady runs to steady state.
4. PteraSoftware (its own interpreter, run as a subprocess) against ours on the same
   attached-flow case, per step, at equal wake size.
5. A cProfile of ``UnsteadyVLM.step``: which phase of a step dominates.

Every figure is the median of several repeats after a JIT warm-up: the machine this runs on
is shared and noisy, so read single figures to +-20 %.  PteraSoftware is never a dependency
of this project: it is only ever imported by the interpreter given with --ptera-python.
"""

from __future__ import annotations

import argparse
import cProfile
import datetime
import json
import os
import platform
import pstats
import subprocess
import sys
import time
from math import radians

import numba
import numpy as np

try:  # the repository root, when run as ``python benchmarks/bench_vlm.py`` without an install
    import vlm
except ImportError:  # pragma: no cover
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    import vlm
from vlm import kernels
from vlm.kinematics import body_velocity
from vlm.solver import VLMDivergenceError

MAX_THREADS = numba.config.NUMBA_NUM_THREADS


# --------------------------------------------------------------------------- helpers
def median_times(fns, repeats: int, min_batch_s: float = 0.0) -> list[float]:
    """Median wall time of one call of each of ``fns`` (s), over ``repeats`` rounds.

    The rounds interleave the functions (f0, f1, ..., f0, f1, ...), so that a slow spell of
    a shared machine hits all of them alike.  In a round each function is called in a batch
    that lasts at least ``min_batch_s`` (at least once), so that very short calls are not
    dominated by the timer.
    """
    batch = []
    for fn in fns:
        t0 = time.perf_counter()
        fn()
        one = max(time.perf_counter() - t0, 1e-7)
        batch.append(max(1, int(min_batch_s / one)) if min_batch_s > 0 else 1)
    times = [[] for _ in fns]
    for _ in range(repeats):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            for _ in range(batch[i]):
                fn()
            times[i].append((time.perf_counter() - t0) / batch[i])
    return [float(np.median(t)) for t in times]


def cpu_busy_fraction(interval: float = 0.5) -> float:
    """Fraction of all CPUs busy over ``interval`` s (from /proc/stat; NaN elsewhere)."""

    def read():
        with open("/proc/stat") as f:
            v = [float(x) for x in f.readline().split()[1:]]
        return sum(v), v[3] + v[4]  # total, idle + iowait

    try:
        t0, i0 = read()
        time.sleep(interval)
        t1, i1 = read()
    except OSError:
        return float("nan")
    return 1.0 - (i1 - i0) / max(t1 - t0, 1e-9)


def random_segments(n_targets: int, n_segments: int, seed: int = 0):
    """Targets and short segments scattered over a wing-and-wake sized box (m)."""
    rng = np.random.default_rng(seed)
    box = np.array([3.0, 1.0, 0.5])
    targets = np.ascontiguousarray(rng.uniform(-0.5, 0.5, (n_targets, 3)) * box)
    a = np.ascontiguousarray(rng.uniform(-0.5, 0.5, (n_segments, 3)) * box)
    b = np.ascontiguousarray(a + 0.1 * rng.standard_normal((n_segments, 3)))
    gamma = rng.standard_normal(n_segments)
    return targets, a, b, gamma


def fmt_ms(s: float) -> str:
    return f"{1e3 * s:8.2f}"


def header(title: str):
    print()
    print(title)
    print("-" * len(title))


# --------------------------------------------------------------------------- 1. kernel
def bench_kernel(quick: bool) -> dict:
    header("1. Biot-Savart kernel throughput")
    P, M = (1000, 2000) if quick else (2000, 4000)
    repeats = 3 if quick else 5
    core = 0.1  # the production core for U dt = c / 5: core 0.5 * 0.2 m
    t, a, b, g = random_segments(P, M)
    out = np.zeros((P, 3))
    # JIT warm-up (also loads numba's on-disk cache) of every kernel timed here.
    kernels.add_velocity(t, a, b, g, core, out)
    kernels._velocity_serial(*kernels.soa_args(t[:3], a, b, g, core), out[:3])
    kernels._velocity_parallel(*kernels.soa_args(t[:3], a, b, g, core), out[:3])
    kernels.bare_loop(t[:3], a, b, g, out[:3])
    n_int = P * M
    rows = []
    calls = (
        ("add_velocity (production)", lambda: kernels.add_velocity(t, a, b, g, core, out)),
        ("_velocity_serial", lambda: kernels._velocity_serial(*kernels.soa_args(t, a, b, g, core), out)),
        ("_velocity_parallel", lambda: kernels._velocity_parallel(*kernels.soa_args(t, a, b, g, core), out)),
        ("bare_loop (reference)", lambda: kernels.bare_loop(t, a, b, g, out)),
    )
    # Kernels are interleaved within one thread count; thread counts are not (switching
    # numba's thread count between calls slows the next threaded call down).
    for threads in sorted({1, min(2, MAX_THREADS)}):
        numba.set_num_threads(threads)
        jobs = list(calls)
        jobs[0][1]()  # settle the thread pool at this width
        for (name, _), s in zip(jobs, median_times([j[1] for j in jobs], repeats)):
            rows.append(
                {
                    "kernel": name,
                    "threads": threads,
                    "time_s": s,
                    "ns_per_interaction": 1e9 * s / n_int,
                    "interactions_per_s": n_int / s,
                }
            )
    numba.set_num_threads(MAX_THREADS)
    print(f"{P} targets x {M} segments = {n_int:.2e} interactions, core {core} m, median of {repeats}")
    print(f"{'kernel':28s} {'threads':>7s} {'ms/call':>8s} {'ns/interaction':>15s} {'interactions/s':>15s}")
    for r in rows:
        print(
            f"{r['kernel']:28s} {r['threads']:7d} {fmt_ms(r['time_s'])} {r['ns_per_interaction']:15.2f} {r['interactions_per_s']:15.3e}"
        )

    def ns(kernel, threads):
        return next(r["ns_per_interaction"] for r in rows if r["kernel"] == kernel and r["threads"] == threads)

    top = min(2, MAX_THREADS)
    ratio_1 = ns("add_velocity (production)", 1) / ns("bare_loop (reference)", 1)
    ratio_top = ns("add_velocity (production)", top) / ns("bare_loop (reference)", 1)
    speedup = ns("_velocity_parallel", 1) / ns("_velocity_parallel", top)
    print(
        f"production / bare, both 1 thread:            {ratio_1:5.2f}  (target <= 2: {'met' if ratio_1 <= 2 else 'NOT met'})"
    )
    print(f"production ({top} threads) / bare (1 thread):    {ratio_top:5.2f}")
    print(f"_velocity_parallel speed-up, 1 -> {top} threads:   {speedup:5.2f}x")
    result = {
        "targets": P,
        "segments": M,
        "core_m": core,
        "repeats": repeats,
        "rows": rows,
        "production_over_bare_1_thread": ratio_1,
        "production_top_threads_over_bare_1_thread": ratio_top,
        "parallel_speedup": speedup,
        "top_threads": top,
    }
    result["crossover"] = bench_crossover(quick)
    return result


def bench_crossover(quick: bool) -> dict:
    """Serial against threaded kernel over sizes of 1e3 .. 1e7 interactions."""
    threads = MAX_THREADS
    numba.set_num_threads(threads)
    sizes = [1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6, 3e6] + ([] if quick else [1e7])
    repeats = 5 if quick else 7
    core = 0.1
    families = {
        # square: free-wake convection (wake nodes x wake segments)
        "square (P = M)": lambda n: (max(1, int(round(np.sqrt(n)))),) * 2,
        # thin: the solve's right-hand side (30 collocation points x all segments)
        "thin (P = 30)": lambda n: (30, max(1, int(round(n / 30)))),
    }
    print()
    print(f"serial vs threaded kernel ({threads} threads), median of {repeats}, per call:")
    print(f"{'shape':16s} {'P':>6s} {'M':>8s} {'P*M':>9s} {'serial us':>10s} {'parallel us':>12s} {'par/ser':>8s}")
    table = []
    for fam, shape in families.items():
        for n in sizes:
            P, M = shape(n)
            t, a, b, g = random_segments(P, M, seed=1)
            out = np.zeros((P, 3))
            kernels._velocity_serial(*kernels.soa_args(t, a, b, g, core), out)
            kernels._velocity_parallel(*kernels.soa_args(t, a, b, g, core), out)
            batch = 0.005 if quick else 0.01
            s, p = median_times(
                [
                    lambda: kernels._velocity_serial(*kernels.soa_args(t, a, b, g, core), out),
                    lambda: kernels._velocity_parallel(*kernels.soa_args(t, a, b, g, core), out),
                ],
                repeats,
                batch,
            )
            table.append(
                {
                    "shape": fam,
                    "targets": P,
                    "segments": M,
                    "interactions": P * M,
                    "serial_s": s,
                    "parallel_s": p,
                    "parallel_over_serial": p / s,
                }
            )
            print(f"{fam:16s} {P:6d} {M:8d} {P * M:9.1e} {1e6 * s:10.1f} {1e6 * p:12.1f} {p / s:8.2f}")
    crossover = {}
    for fam in families:
        rows = [r for r in table if r["shape"] == fam]
        # First size from which the threaded kernel wins at this and every larger size.
        first = None
        for i in range(len(rows)):
            if all(r["parallel_over_serial"] < 1.0 for r in rows[i:]):
                first = i
                break
        if first is None:
            crossover[fam] = None
        elif first == 0:
            crossover[fam] = float(rows[0]["interactions"])
        else:  # geometric mean of the last losing and the first winning size
            crossover[fam] = float(np.sqrt(rows[first - 1]["interactions"] * rows[first]["interactions"]))
    thr = kernels.PARALLEL_THRESHOLD
    print(f"kernels.PARALLEL_THRESHOLD = {thr:,}")
    verdicts = {}
    for fam, x in crossover.items():
        if x is None:
            v = "the threaded kernel never wins here (threads busy: rerun on an idle machine before changing anything)"
        elif thr / 3 <= x <= 3 * thr:
            v = "within a factor 3 of the threshold: keep it"
        else:
            v = f"the threshold should move to about {x:,.0f}"
        verdicts[fam] = v
        xs = "none" if x is None else f"{x:,.0f} interactions"
        print(f"crossover, {fam}: {xs}: {v}")
    in_solver = bench_threshold_in_solver(quick)
    return {
        "threads": threads,
        "repeats": repeats,
        "table": table,
        "crossover_interactions": crossover,
        "parallel_threshold": thr,
        "verdict": verdicts,
        "in_solver": in_solver,
    }


def bench_threshold_in_solver(quick: bool) -> dict:
    """The same question inside the solver: whole runs with PARALLEL_THRESHOLD patched.

    Isolated back-to-back calls flatter the threaded kernel (its threads are still awake);
    in a step the kernel calls alternate with numpy work.  ``add_velocity`` reads the module
    attribute at every call, so setting it here changes the dispatch without editing code.
    """
    repeats = 3 if quick else 5
    n_steps = 30
    wing = vlm.delta_wing(rows=5)
    v_b = body_velocity(1.0, radians(25.0), 0.0)
    saved = kernels.PARALLEL_THRESHOLD
    thresholds = [0, 2_000, 20_000, saved, 10**15]
    times = {thr: [] for thr in thresholds}
    try:
        for _ in range(repeats):
            for thr in thresholds:  # interleaved, so that slow spells of a busy machine hit all alike
                kernels.PARALLEL_THRESHOLD = thr
                s = vlm.UnsteadyVLM(wing, separation=True, options=vlm.PAPER)
                t0 = time.perf_counter()
                for _ in range(n_steps):
                    s.step(v_b, np.zeros(3))
                times[thr].append(time.perf_counter() - t0)
    finally:
        kernels.PARALLEL_THRESHOLD = saved
    med = {thr: float(np.median(v)) for thr, v in times.items()}
    print(
        f"\nin the solver: {n_steps} steps of delta_wing(rows=5), separation, 25 deg (wake grows to 20 rows), "
        f"median of {repeats}, with PARALLEL_THRESHOLD set to:"
    )
    for thr in thresholds:
        name = "never threaded" if thr >= 10**15 else f"{thr:,}" + (" (current)" if thr == saved else "")
        print(f"  {name:22s} {med[thr]:7.3f} s  ({med[thr] / med[saved]:.2f} of current)")
    return {"steps": n_steps, "repeats": repeats, "time_s": {str(k): v for k, v in med.items()}}


# --------------------------------------------------------------------------- 2. step vs wake
def step_series(rows: int, options, separation: bool, n_steps: int, sigma_deg: float = 25.0, repeats: int = 3):
    """Per-step wall times of a fresh UnsteadyVLM, median over ``repeats`` runs, with wake sizes."""
    wing = vlm.delta_wing(rows=rows)
    v_b = body_velocity(1.0, radians(sigma_deg), 0.0)
    w_b = np.zeros(3)
    all_times, info, error = [], None, None
    for _ in range(repeats):
        s = vlm.UnsteadyVLM(wing, separation=separation, options=options)
        lat = s.lattice
        n_sep, n_q, n_bound = lat.sep_parent.size, lat.sep_nodes.size, lat.seg_nodes.shape[0]
        times, sizes = [], []
        for _ in range(n_steps):
            t0 = time.perf_counter()
            try:
                s.step(v_b, w_b)
            except VLMDivergenceError as exc:
                error = f"diverged at step {exc.step} ({exc})"
                break
            times.append(time.perf_counter() - t0)
            r = s.n_rows
            sizes.append(
                {"wake_rows": r, "free_nodes": r * n_q, "wake_segments": r * (n_sep + n_q), "bound_segments": n_bound}
            )
        all_times.append(times)
        if info is None or len(sizes) > len(info):
            info = sizes
    n = min(len(t) for t in all_times)
    med = np.median(np.array([t[:n] for t in all_times]), axis=0)
    return {
        "rows": rows,
        "separation": separation,
        "sigma_deg": sigma_deg,
        "n_rings": lat.n_rings,
        "max_wake_rows": s.max_rows,
        "time_step_chords": options.chords_per_step(wing),
        "steps": [dict(info[i], step=i + 1, time_s=float(med[i])) for i in range(n)],
        "error": error,
        "repeats": repeats,
    }


def bench_steps(quick: bool) -> dict:
    header("2. Wall time per UnsteadyVLM.step against wake size (sigma = 25 deg, omega = 0)")
    repeats = 2 if quick else 3
    cases = [
        ("rows=5, PAPER", 5, vlm.PAPER, True, 25 if quick else 30),
        ("rows=5, SolverOptions()", 5, vlm.SolverOptions(), True, 25 if quick else 30),
        ("rows=10, SolverOptions()", 10, vlm.SolverOptions(), True, 42 if quick else 48),
    ]
    # Warm-up: JIT of every kernel the step uses, on both lattices.
    for r in (5, 10):
        step_series(r, vlm.SolverOptions(), True, 3, repeats=1)
    out = {}
    for label, rows, opt, sep, n_steps in cases:
        res = step_series(rows, opt, sep, n_steps, repeats=repeats)
        out[label] = res
        steps = res["steps"]
        full = [st["time_s"] for st in steps if st["wake_rows"] == res["max_wake_rows"]]
        res["full_wake_time_s"] = float(np.median(full)) if full else None
        print(
            f"\n{label}: {res['n_rings']} rings, U dt = {res['time_step_chords']:g} c, wake kept "
            f"{res['max_wake_rows']} rows, separation on, median of {repeats} runs"
            + (f"; {res['error']}" if res["error"] else "")
        )
        print(f"  {'step':>4s} {'wake rows':>9s} {'free nodes':>10s} {'segments':>9s} {'ms/step':>8s}")
        wanted = {1, 2, 5, 10, 15, 20, 30, 40, res["max_wake_rows"]}
        shown = set()
        for st in steps:
            if st["wake_rows"] in wanted and st["wake_rows"] not in shown:
                shown.add(st["wake_rows"])
                print(
                    f"  {st['step']:4d} {st['wake_rows']:9d} {st['free_nodes']:10d} "
                    f"{st['wake_segments'] + st['bound_segments']:9d} {fmt_ms(st['time_s'])}"
                )
        if full:
            print(
                f"  full wake ({res['max_wake_rows']} rows, {len(full)} steps): {fmt_ms(res['full_wake_time_s'])} ms/step"
            )
    return out


# --------------------------------------------------------------------------- 3. steady runs
def bench_steady(quick: bool) -> dict:
    header("3. vlm.simulate to steady state, delta_wing(rows=5), Steady(25 deg), travel=None")
    repeats = 2 if quick else 3
    wing = vlm.delta_wing(rows=5)
    motion = vlm.Steady(radians(25))
    cases = [
        ("PAPER, separation", vlm.PAPER, True),
        ("SolverOptions(), separation", vlm.SolverOptions(), True),
        ("PAPER, separation=False", vlm.PAPER, False),
        ("SolverOptions(), separation=False", vlm.SolverOptions(), False),
    ]
    try:  # warm-up
        vlm.simulate(wing, motion, travel=1.0, options=vlm.PAPER)
        vlm.simulate(wing, motion, travel=1.0, options=vlm.PAPER, separation=False)
    except VLMDivergenceError:
        pass
    out = {}
    print(f"median of {repeats}; target: well under 1 s")
    print(f"{'case':36s} {'s':>7s} {'steps':>6s} {'travel':>7s} {'steady':>7s}  note")
    for label, opt, sep in cases:
        times, res, err = [], None, None
        for _ in range(repeats):
            t0 = time.perf_counter()
            try:
                res = vlm.simulate(wing, motion, options=opt, separation=sep)
            except VLMDivergenceError as exc:
                err = exc
            times.append(time.perf_counter() - t0)
        s = float(np.median(times))
        if err is not None:
            per = opt.chords_per_step(wing)
            row = {"time_s": s, "steps": err.step, "travel": err.step * per, "steady": None, "error": str(err)}
            note = f"VLMDivergenceError: {err}"
        else:
            row = {
                "time_s": s,
                "steps": int(res.travel.size),
                "travel": float(res.travel[-1]),
                "steady": res.steady,
                "CN": float(res.coefficients["CN"][-1]),
                "error": None,
            }
            note = f"CN = {row['CN']:.4f}"
        row["target_met"] = err is None and bool(res.steady) and s < 1.0
        out[label] = row
        print(f"{label:36s} {s:7.3f} {row['steps']:6d} {row['travel']:7.2f} {str(row['steady']):>7s}  {note}")
    return out


# --------------------------------------------------------------------------- 4. PteraSoftware
PTERA_SCRIPT = r"""
import json, sys, time
args = json.loads(sys.argv[1])
out = {"ok": False}
try:
    from importlib.metadata import version
    out["version"] = version("pterasoftware")
    import numpy as np
    import numba
    import pterasoftware as ps
    from pterasoftware import unsteady_ring_vortex_lattice_method as urvlm
    if int(out["version"].split(".")[0]) < 5:
        raise RuntimeError("this driver is written for the PteraSoftware 5.x API, found " + out["version"])
    if args.get("threads"):
        numba.set_num_threads(int(args["threads"]))

    def problem(n_steps, nc, ns, tip_chord, dt, alpha):
        # Flat delta wing, AR 1: root chord 1 m at y = 0, tip chord ~0 at y = 0.25 m whose
        # leading edge is 1 m aft (swept leading edge, straight trailing edge); mirrored
        # about y = 0 (symmetric wing meshed as one).  NACA 0012: the solver keeps only the
        # (flat) mean camber line.
        airfoil = lambda: ps.geometry.airfoil.Airfoil(name="naca0012")
        wcs = ps.geometry.wing_cross_section.WingCrossSection
        wing = ps.geometry.wing.Wing(
            wing_cross_sections=[
                wcs(airfoil=airfoil(), num_spanwise_panels=ns, chord=1.0, spanwise_spacing="uniform",
                    control_surface_symmetry_type="symmetric"),
                wcs(airfoil=airfoil(), num_spanwise_panels=None, chord=tip_chord,
                    Lp_Wcsp_Lpp=(1.0 - tip_chord, 0.25, 0.0), control_surface_symmetry_type="symmetric"),
            ],
            name="delta AR 1", symmetric=True, symmetryNormal_G=(0.0, 1.0, 0.0), symmetryPoint_G_Cg=(0.0, 0.0, 0.0),
            num_chordwise_panels=nc, chordwise_spacing="uniform")
        airplane = ps.geometry.airplane.Airplane(wings=[wing], name="delta")
        op = ps.operating_point.OperatingPoint(rho=1.0, vCg__E=1.0, alpha=alpha, beta=0.0)
        mv = ps.movements
        wcsm = [mv.wing_cross_section_movement.WingCrossSectionMovement(base_wing_cross_section=w)
                for w in airplane.wings[0].wing_cross_sections]
        wm = mv.wing_movement.WingMovement(base_wing=airplane.wings[0], wing_cross_section_movements=wcsm)
        am = mv.airplane_movement.AirplaneMovement(base_airplane=airplane, wing_movements=[wm])
        opm = mv.operating_point_movement.OperatingPointMovement(base_operating_point=op)
        movement = mv.movement.Movement(airplane_movements=[am], operating_point_movement=opm,
                                        delta_time=dt, num_steps=n_steps)
        return ps.problems.UnsteadyProblem(movement=movement)

    class Timed(urvlm.UnsteadyRingVortexLatticeMethodSolver):
        # Step k's time: from the end of _initialize_step_vortices(k) (step 0's call builds
        # every step's bound vortices: set-up, excluded) to the start of step k + 1
        # (or of _finalize_loads after the last step).
        def _initialize_step_vortices(self, step):
            super()._initialize_step_vortices(step)
            self._marks.append(time.perf_counter())

        def _finalize_loads(self):
            self._marks.append(time.perf_counter())
            super()._finalize_loads()

    def run(n_steps):
        t0 = time.perf_counter()
        prob = problem(n_steps, args["nc"], args["ns"], args["tip_chord"], args["dt"], args["alpha"])
        solver = Timed(unsteady_problem=prob)
        solver._marks = []
        setup = time.perf_counter() - t0
        t0 = time.perf_counter()
        solver.run(prescribed_wake=False, calculate_streamlines=False, show_progress=False)
        total = time.perf_counter() - t0
        steps = [float(x) for x in np.diff(solver._marks)]
        cl = None
        try:
            cl = float(-np.asarray(prob.finalForceCoefficients_W).ravel()[2])
        except Exception:
            pass
        return {"n_steps": n_steps, "setup_s": setup, "run_s": total, "step_s": steps,
                "wake_rings": [int(x) for x in solver.list_num_wake_vortices], "panels": int(solver.num_panels), "CL": cl}

    run(5)  # warm-up: JIT (or numba cache load) of every kernel
    out["runs"] = {}
    for n in args["steps"]:
        reps = [run(n) for _ in range(args["repeats"])]
        best = reps[0]
        best["step_s"] = [float(x) for x in np.median(np.array([r["step_s"] for r in reps]), axis=0)]
        best["run_s"] = float(np.median([r["run_s"] for r in reps]))
        best["setup_s"] = float(np.median([r["setup_s"] for r in reps]))
        out["runs"][str(n)] = best
    out["numba_threads"] = numba.get_num_threads()
    try:
        from pterasoftware import _aerodynamics_functions as af
        out["kernel_thread_ceiling"] = int(af._ceiling())
    except Exception:
        pass
    out["ok"] = True
except Exception as exc:
    import traceback
    out["error"] = f"{type(exc).__name__}: {exc}"
    out["traceback"] = traceback.format_exc()[-3000:]
print("@@JSON@@" + json.dumps(out))
"""


def ours_series(n_steps: int, threads: int, repeats: int):
    """Our per-step times on the PteraSoftware case (attached flow, 5 deg, U dt = c/5, wake never cut)."""
    numba.set_num_threads(threads)
    opt = vlm.SolverOptions(time_step=0.2, wake_length=999.0)
    wing = vlm.delta_wing(rows=5)
    v_b = body_velocity(1.0, radians(5.0), 0.0)
    runs = []
    for _ in range(repeats):
        s = vlm.UnsteadyVLM(wing, separation=False, options=opt)
        times = []
        for _ in range(n_steps):
            t0 = time.perf_counter()
            s.step(v_b, np.zeros(3))
            times.append(time.perf_counter() - t0)
        runs.append(times)
    # The requested whole-run figure: simulate(..., travel) wall time / steps.
    travel = n_steps * 0.2
    sim = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = vlm.simulate(wing, vlm.Steady(radians(5.0)), travel=travel, separation=False, options=opt)
        sim.append(time.perf_counter() - t0)
    numba.set_num_threads(MAX_THREADS)
    return {
        "step_s": [float(x) for x in np.median(np.array(runs), axis=0)],
        "simulate_s": float(np.median(sim)),
        "simulate_steps": int(res.travel.size),
        "CN": float(res.coefficients["CN"][-1]),
        "CL": float(
            res.coefficients["CN"][-1] * np.cos(radians(5.0)) - res.coefficients["CX"][-1] * np.sin(radians(5.0))
        ),
        "n_rings": s.lattice.n_rings,
        "wake_columns": int(s.lattice.sep_parent.size),
    }


def bench_ptera(ptera_python: str | None, quick: bool) -> dict:
    header("4. PteraSoftware comparison: attached flow, delta wing AR 1, alpha 5 deg, U dt = c/5, free wake")
    if not ptera_python:
        print(
            "skipped: pass --ptera-python PATH (an interpreter with pterasoftware installed, e.g. /tmp/ptera-venv/bin/python)"
        )
        return {"skipped": "no --ptera-python"}
    steps = [50] if quick else [50, 150]
    repeats = 1 if quick else 2
    args = {"nc": 5, "ns": 5, "tip_chord": 1e-3, "dt": 0.2, "alpha": 5.0, "steps": steps, "repeats": repeats}
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(
            [ptera_python, "-c", PTERA_SCRIPT, json.dumps(args)], capture_output=True, text=True, timeout=600
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        print(f"PteraSoftware run failed: {exc}")
        return {"error": str(exc)}
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("@@JSON@@")]
    if not line:
        print(f"PteraSoftware run failed (exit {proc.returncode}):\n{proc.stderr[-3000:]}")
        return {"error": proc.stderr[-3000:]}
    ptera = json.loads(line[-1][len("@@JSON@@") :])
    if not ptera.get("ok"):
        print(f"PteraSoftware {ptera.get('version', '?')} failed: {ptera.get('error')}\n{ptera.get('traceback', '')}")
        return {"error": ptera.get("error"), "version": ptera.get("version")}
    print(
        f"PteraSoftware {ptera['version']} (its numba threads: {ptera.get('numba_threads')}, kernel launches use at most "
        f"{ptera.get('kernel_thread_ceiling')}), subprocess {time.perf_counter() - t0:.1f} s in all"
    )
    # Warm-up of ours on this case.
    ours_series(3, MAX_THREADS, 1)
    out = {"ptera_version": ptera["version"], "args": args, "cases": {}}
    for n in steps:
        p = ptera["runs"][str(n)]
        p_steps = np.array(p["step_s"])
        res = {"ptera": p, "ours": {}}
        cl = f", CL = {p['CL']:.4f}" if p.get("CL") is not None else ""
        print(
            f"\n{n} steps: PteraSoftware {p['panels']} panels (5 chordwise x 10 spanwise), wake "
            f"{p['wake_rings'][-1]} rings at its last step; set-up {p['setup_s']:.2f} s (excluded){cl}"
        )
        print(
            f"  {'solver':28s} {'median ms/step':>14s} {'last 10 ms/step':>15s} {'run s':>7s} {'Ptera/ours (median of per-step ratios)':>40s}"
        )
        print(
            f"  {'PteraSoftware':28s} {fmt_ms(np.median(p_steps)):>14s} {fmt_ms(np.median(p_steps[-11:-1])):>15s} {p['run_s']:7.2f}"
        )
        for threads in sorted({1, min(2, MAX_THREADS)}):
            o = ours_series(n, threads, repeats)
            o_steps = np.array(o["step_s"])
            m = min(len(o_steps), len(p_steps))
            # Ptera's step k (0-based) solves with k wake rows and then sheds; our step k + 1
            # sheds first and solves with k + 1 rows: the work of both grows with the same k.
            ratio = p_steps[:m] / o_steps[:m]
            # Their last step does no wake convection: leave it out of the large-wake ratio.
            o["ratio_median"] = float(np.median(ratio))
            o["ratio_last10"] = float(np.median(p_steps[m - 11 : m - 1]) / np.median(o_steps[m - 11 : m - 1]))
            o["ratio_of_medians"] = float(np.median(p_steps) / np.median(o_steps))
            o["simulate_ms_per_step"] = 1e3 * o["simulate_s"] / o["simulate_steps"]
            res["ours"][threads] = o
            label = f"ours, {threads} thread{'s' if threads > 1 else ''}"
            print(
                f"  {label:28s} {fmt_ms(np.median(o_steps)):>14s} {fmt_ms(np.median(o_steps[m - 11 : m - 1])):>15s} "
                f"{o['simulate_s']:7.2f} {o['ratio_median']:10.2f} (last 10 steps {o['ratio_last10']:.2f})"
            )
        o = res["ours"][min(2, MAX_THREADS)]
        print(
            f"  ours: {o['n_rings']} rings, {o['wake_columns']} wake columns (same wake width as Ptera's 10); "
            f"simulate(travel={n * 0.2:g}) {o['simulate_ms_per_step']:.2f} ms/step, CN = {o['CN']:.4f}, CL = {o['CL']:.4f}"
        )
        best = max(r["ratio_median"] for r in res["ours"].values())
        print(
            f"  target (ours >= 10x faster at equal wake size): {'met' if best >= 10 else 'NOT met'} (best {best:.2f}x)"
        )
        res["target_met"] = best >= 10
        out["cases"][n] = res
    return out


# --------------------------------------------------------------------------- 5. profile
def profile_step(rows: int, options, separation: bool, sigma_deg: float, warm_steps: int, steps: int) -> dict:
    wing = vlm.delta_wing(rows=rows)
    s = vlm.UnsteadyVLM(wing, separation=separation, options=options)
    v_b = body_velocity(1.0, radians(sigma_deg), 0.0)
    for _ in range(warm_steps):
        s.step(v_b, np.zeros(3))
    pr = cProfile.Profile()
    pr.enable()
    for _ in range(steps):
        s.step(v_b, np.zeros(3))
    pr.disable()
    st = pstats.Stats(pr)

    def cum(func, file_part="vlm"):
        tot = 0.0
        for (fname, _line, name), (_cc, _nc, _tt, ct, _callers) in st.stats.items():
            if name == func and file_part in fname:
                tot += ct
        return tot

    def callers_cum(func, caller, file_part="vlm"):
        """Cumulative time of ``func`` when called from ``caller``."""
        tot = 0.0
        for (fname, _line, name), (_cc, _nc, _tt, _ct, callers) in st.stats.items():
            if name == func and file_part in fname:
                for (cf, _cl, cn), val in callers.items():
                    if cn == caller:
                        tot += val[3]
        return tot

    total = cum("step", "solver")
    conv = cum("_free_velocity")
    conv_kernel = callers_cum("add_velocity", "_free_velocity")
    solve_rhs_kernel = callers_cum("add_velocity", "step")
    implicit = cum("_implicit_columns")
    lu = cum("solve", "scipy")
    loads = cum("_loads")
    pack = cum("_wake_segments")
    rest = total - conv - solve_rhs_kernel - implicit - lu - loads
    phases = {
        "convection (_free_velocity)": conv,
        "  its Biot-Savart kernel": conv_kernel,
        "solve: wake velocity at collocation points": solve_rhs_kernel,
        "solve: _implicit_columns": implicit,
        "solve: scipy.linalg.solve": lu,
        "loads (_loads)": loads,
        "other (shedding, packing in step, checks)": rest,
        "  _wake_segments packing (inside the above)": pack,
    }
    return {
        "rows": rows,
        "separation": separation,
        "sigma_deg": sigma_deg,
        "wake_rows": s.n_rows,
        "ms_per_step": 1e3 * total / steps,
        "phases_s_per_step": {k: v / steps for k, v in phases.items()},
        "phases_fraction": {k: (v / total if total else 0.0) for k, v in phases.items()},
    }


def bench_profile(quick: bool) -> dict:
    header("5. cProfile of UnsteadyVLM.step: share of step time by phase")
    n = 10 if quick else 20
    cases = [
        ("rows=5, separation, 25 deg, full wake (20 rows)", 5, vlm.SolverOptions(), True, 25.0, 22),
        ("rows=10, separation, 25 deg, full wake (40 rows)", 10, vlm.SolverOptions(), True, 25.0, 42),
        (
            "rows=5, attached, 5 deg, 100-row wake",
            5,
            vlm.SolverOptions(time_step=0.2, wake_length=999.0),
            False,
            5.0,
            100,
        ),
    ]
    out = {}
    for label, rows, opt, sep, sig, warm in cases:
        try:
            r = profile_step(rows, opt, sep, sig, warm, n)
        except VLMDivergenceError as exc:
            print(f"{label}: {exc}")
            out[label] = {"error": str(exc)}
            continue
        out[label] = r
        print(f"\n{label}: {r['ms_per_step']:.2f} ms/step under cProfile ({n} steps, wake {r['wake_rows']} rows)")
        for k, v in r["phases_s_per_step"].items():
            print(f"  {k:46s} {1e3 * v:8.2f} ms  {100 * r['phases_fraction'][k]:5.1f} %")
    return out


# --------------------------------------------------------------------------- main
def source_hashes() -> dict:
    """Short SHA-256 of the solver sources timed (the figures belong to that code)."""
    import hashlib

    root = os.path.dirname(os.path.abspath(vlm.__file__))
    out = {}
    for name in ("kernels.py", "solver.py", "lattice.py", "simulate.py", "geometry.py"):
        try:
            with open(os.path.join(root, name), "rb") as f:
                out[name] = hashlib.sha256(f.read()).hexdigest()[:12]
        except OSError:
            pass
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats (under ~2 minutes)")
    ap.add_argument("--json", metavar="OUT", help="write every figure to this JSON file")
    ap.add_argument("--ptera-python", metavar="PATH", help="interpreter with pterasoftware installed (section 4)")
    ap.add_argument(
        "--only",
        metavar="N",
        action="append",
        type=int,
        choices=[1, 2, 3, 4, 5],
        help="run only these sections (repeatable)",
    )
    args = ap.parse_args(argv)
    sections = set(args.only or [1, 2, 3, 4, 5])

    t_start = time.perf_counter()
    meta = {
        "date": datetime.date.today().isoformat(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "numba_threads": MAX_THREADS,
        "cpu_count": os.cpu_count(),
        "load_average_at_start": os.getloadavg(),
        "cpu_busy_before_start": cpu_busy_fraction(),
        "quick": args.quick,
        "vlm_sources_sha256_12": source_hashes(),
    }
    print(
        f"vlm benchmarks, {meta['date']}, Python {meta['python']}, numpy {meta['numpy']}, numba {meta['numba']} "
        f"({MAX_THREADS} threads, threading layer chosen on first parallel call), {meta['cpu_count']} CPUs, "
        f"load average {meta['load_average_at_start'][0]:.2f}" + (", --quick" if args.quick else "")
    )
    print("sources: " + ", ".join(f"{k} {v}" for k, v in meta["vlm_sources_sha256_12"].items()))
    busy = meta["cpu_busy_before_start"]
    print(f"CPUs busy before the start (other processes): {100 * busy:.0f} %")
    if busy > 0.1:
        print(
            "note: something else is using the CPUs: expect slow, noisy figures, especially on 2 threads "
            "(a threaded kernel call then waits for a descheduled thread, several ms)"
        )
    results = {"meta": meta}
    if 1 in sections:
        results["kernel"] = bench_kernel(args.quick)
        try:
            meta["threading_layer"] = numba.threading_layer()
        except ValueError:
            pass
    if 2 in sections:
        results["step_vs_wake"] = bench_steps(args.quick)
    if 3 in sections:
        results["steady"] = bench_steady(args.quick)
    if 4 in sections:
        results["ptera"] = bench_ptera(args.ptera_python, args.quick)
    if 5 in sections:
        results["profile"] = bench_profile(args.quick)
    meta["wall_s"] = time.perf_counter() - t_start
    meta["load_average_at_end"] = os.getloadavg()
    print(f"\ntotal {meta['wall_s']:.0f} s; load average at the end {meta['load_average_at_end'][0]:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1, default=lambda o: o.item() if hasattr(o, "item") else str(o))
        print(f"wrote {args.json}")
    return results


if __name__ == "__main__":
    main()
