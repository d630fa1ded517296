"""Speed of flightsim: one free-to-roll trajectory in table mode and in coupled mode.

The case (issue 4): the paper's AR 1 delta wing (1 m root chord) as the default free-flight
model (``flightsim.default_aircraft()``) on the free-to-roll rig at sigma = 25 deg in a
15 m/s tunnel, released from psi = 5 deg at rest, for 20 chords of travel (1.33 s of real
time).  Both modes start from the same state:

* table mode: Eq. (1) from tables of the same VLM (wing, lattice, separation) through
  :class:`flightsim.TableAero`, integrated by

  - compiled RK4 (``method="rk4"``, casadi jit) at the coupled mode's step (the same
    samples), and at a quarter of it (to show the step is converged);
  - ``solve_ivp`` (DOP853, rtol 1e-9, sampled at a quarter step) on the compiled
    right-hand side, the reference of the accuracy column;

* coupled mode: :class:`flightsim.CoupledVLMAero`, the VLM stepped with the rig at its own
  step (U dt = one row chord), with the explicit and the sub-iterated hand-off; the
  coupling strength mu (the VLM's discrete added inertia in roll over the rig's) says which
  one can work.

Reported: wall time of :func:`flightsim.simulate` (median of ``--repeat`` runs for the table
mode, after a warm-up that compiles; one run for the coupled mode), the real-time factor
(simulated time / wall time), the ratio coupled / table (against the first coupled scheme
that finished: explicit, else iterated), and how far the trajectories lie apart.  Build and
compile times are printed separately.  The tables are built once (VLM
runs cached in $HIALPHA_CACHE or ~/.cache/hialpha/runs).

Run: ``python benchmarks/bench_flightsim.py`` (separated flow, 5 rows: the tables take a
few minutes the first time, the coupled run ~1 s); ``--attached`` for attached flow;
``--json out.json`` to keep the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

import aero
import flightsim as fs
import vlm


def median_wall(fn, repeat):
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - t0)
    return float(np.median(walls)), out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--attached", action="store_true", help="attached flow (separation off)")
    p.add_argument(
        "--rows", type=int, default=5, help="chordwise rows of the lattice (default 5, the paper's 30 panels)"
    )
    p.add_argument("--travel", type=float, default=20.0, help="chords travelled (default 20)")
    p.add_argument("--speed", type=float, default=15.0, help="tunnel speed, m/s (default 15)")
    p.add_argument("--sigma-deg", type=float, default=25.0, help="sting angle, deg (default 25)")
    p.add_argument("--psi0-deg", type=float, default=5.0, help="release angle, deg (default 5)")
    p.add_argument("--inertia", type=float, default=None, help="roll inertia, kg m^2 (default: the model's Ixx)")
    p.add_argument("--repeat", type=int, default=21, help="repeats of the table-mode runs (median)")
    p.add_argument("--cache-dir", type=Path, default=None, help="VLM run cache for the tables")
    p.add_argument("--json", type=Path, default=None, help="write the figures to this JSON file")
    args = p.parse_args(argv)

    separation = not args.attached
    wing = vlm.delta_wing(rows=args.rows)
    ac = fs.default_aircraft()
    sigma, psi0 = np.radians(args.sigma_deg), np.radians(args.psi0_deg)
    rig = fs.free_to_roll(ac, sigma, args.speed, inertia=args.inertia)
    x0 = rig.initial_state(psi0, 0.0)
    T = args.travel * ac.chord / args.speed
    load = os.getloadavg()[0]
    print(
        f"flightsim benchmark: free-to-roll, sigma {args.sigma_deg:g} deg, released at psi {args.psi0_deg:g} deg, "
        f"U = {args.speed:g} m/s, {args.travel:g} chords = {T:.4g} s; {wing.name}, "
        f"{'separated' if separation else 'attached'} flow; roll inertia {rig.inertia:.4g} kg m^2; "
        f"load average {load:.2f} on {os.cpu_count()} cores"
    )

    t0 = time.perf_counter()
    tables = aero.build_tables(
        wing,
        np.radians([20.0, 25.0, 30.0]),
        np.radians([0.0, 5.0, 10.0]),
        aero.SerialExecutor(),
        separation=separation,
        cache_dir=args.cache_dir or aero.default_cache_dir(),
        progress=False,
    )
    build_tables_s = time.perf_counter() - t0
    table = fs.TableAero(tables, ac)
    cl_psi = (
        table.model.evaluate(sigma, 0.01, 0.0, 0.0, 0.0)["Cl"] - table.model.evaluate(sigma, -0.01, 0.0, 0.0, 0.0)["Cl"]
    ) / 0.02
    qsb = 0.5 * ac.density * args.speed**2 * ac.area * ac.span
    omega = np.sqrt(max(-cl_psi, 0.0) * qsb / rig.inertia)
    k = omega * ac.chord / (2 * args.speed)
    print(
        f"tables: {build_tables_s:.2f} s (cached runs are read back); Cl_psi = {cl_psi:.4g} /rad, "
        f"roll frequency {omega:.3g} rad/s, reduced frequency k = omega c / 2U = {k:.3g}"
    )

    # ------------------------------------------------------------------ coupled mode
    coupled_runs = {}
    for scheme in ("explicit", "iterated"):
        blk = fs.CoupledVLMAero(wing, ac, separation=separation, speed=args.speed)
        t0 = time.perf_counter()
        tr = fs.simulate(rig, blk, x0, travel=args.travel, coupling=fs.CouplingOptions(scheme=scheme))
        coupled_runs[scheme] = (time.perf_counter() - t0, tr)
    h = blk.dt
    print(f"\ncoupled mode, fixed step {h * 1e3:.3g} ms (U dt = {h * args.speed / ac.chord:.3g} c):")
    for scheme, (wall, tr) in coupled_runs.items():
        its = tr.info["iterations"]
        print(
            f"  {scheme:<9} {wall:7.3f} s for {len(tr)} steps ({wall / max(len(tr), 1) * 1e3:.2f} ms/step, "
            f"{its.mean() if its.size else 0:.2f} VLM steps per step); real-time factor {T / wall:.3g}; {tr.message}"
        )
    # the coupling strength: how much the VLM's rolling moment at the end of a step answers the
    # step's own roll rate, against the rig's inertia (explicit hand-offs need it well below 1)
    probe = fs.CoupledVLMAero(wing, ac, separation=separation, speed=args.speed)
    v_b = vlm.kinematics.body_velocity(args.speed, sigma, psi0)
    for n in range(round(5.0 / (h * args.speed / ac.chord))):
        probe.loads((n + 1) * h, v_b, np.zeros(3))
    t_next = probe.time + h
    dm_dp = (
        probe.trial(t_next, v_b, [0.1, 0.0, 0.0]).history_b[3] - probe.trial(t_next, v_b, np.zeros(3)).history_b[3]
    ) / 0.1
    mu = -dm_dp * h / rig.inertia
    print(
        f"  coupling strength mu = -(dM_x/dp) h / I = {mu:.3g} (after 5 chords of steady flight; the explicit "
        "hand-off with extrapolation needs mu < 1/3, holding the loads mu < 1)"
    )
    usable = [s for s in ("explicit", "iterated") if coupled_runs[s][1].success]
    if not usable:
        raise SystemExit("no coupled run finished")
    best = usable[0]
    wall_c, tr_c = coupled_runs[best]
    print(f"  compared below: {best}")

    # ------------------------------------------------------------------ table mode
    t0 = time.perf_counter()
    system = fs.FlightSystem(rig, table)
    build_s = time.perf_counter() - t0
    rk4 = fs.IntegrationOptions(method="rk4", dt=h)
    rk4_fine = fs.IntegrationOptions(method="rk4", dt=h / 4)
    ivp = fs.IntegrationOptions(rtol=1e-9, atol=1e-12, dt=h / 4)
    t0 = time.perf_counter()
    fs.simulate(system, x0=x0, travel=args.travel, options=rk4)
    fs.simulate(system, x0=x0, travel=args.travel, options=rk4_fine)
    compile_s = time.perf_counter() - t0
    results = {}
    for name, opts, repeat in (
        ("rk4 at the coupled step", rk4, args.repeat),
        ("rk4 at a quarter step", rk4_fine, args.repeat),
        ("solve_ivp DOP853", ivp, max(3, args.repeat // 5)),
    ):
        wall, tr = median_wall(lambda opts=opts: fs.simulate(system, x0=x0, travel=args.travel, options=opts), repeat)
        results[name] = (wall, tr)
    ref = results["solve_ivp DOP853"][1]
    print(f"\ntable mode (system built in {build_s * 1e3:.1f} ms, compiled in {compile_s:.2f} s, once):")
    print(f"{'integrator':<26} {'wall ms':>9} {'x real time':>12} {'coupled / table':>16} {'|dphi| max deg':>15}")
    figures = {}
    for name, (wall, tr) in results.items():
        dphi = np.max(np.abs(tr.state("phi_r") - np.interp(tr.time, ref.time, ref.state("phi_r"))))
        print(f"{name:<26} {wall * 1e3:9.3f} {T / wall:12.0f} {wall_c / wall:16.0f} {np.degrees(dphi):15.2e}")
        figures[name] = {
            "wall_s": wall,
            "realtime_factor": T / wall,
            "coupled_over_table": wall_c / wall,
            "max_dphi_deg_vs_solve_ivp": float(np.degrees(dphi)),
            "samples": len(tr),
            "integrate_s": tr.info.get("integrate_s"),
        }
    tt = results["rk4 at the coupled step"][1]
    n = min(len(tt) - 1, len(tr_c))
    diff = np.degrees(np.abs(tt.state("phi_r")[1 : n + 1] - tr_c.state("phi_r")[:n]))
    print(
        f"\ntable (rk4) against coupled, same samples: max |dphi| = {diff.max():.3g} deg, "
        f"over the last 5 chords {diff[-int(5 / (h * args.speed / ac.chord)) :].max():.3g} deg "
        f"(release amplitude {args.psi0_deg:g} deg)"
    )
    if args.json:
        out = {
            "case": vars(args) | {"cache_dir": str(args.cache_dir), "json": str(args.json)},
            "load_average": load,
            "duration_s": T,
            "tables_s": build_tables_s,
            "reduced_frequency": k,
            "coupled": {
                s: {
                    "wall_s": w,
                    "steps": len(t),
                    "message": t.message,
                    "vlm_steps_per_step": float(t.info["iterations"].mean()) if len(t) else 0.0,
                }
                for s, (w, t) in coupled_runs.items()
            }
            | {"h_s": h, "compared": best, "mu": float(mu)},
            "table": figures,
            "table_vs_coupled_max_dphi_deg": float(diff.max()),
        }
        args.json.write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
