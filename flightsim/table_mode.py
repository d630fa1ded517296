"""Table mode of :func:`flightsim.simulate`: a stateless aero block (the Eq. (1) tables, or
none) integrated with ``scipy.integrate.solve_ivp`` and located terminal events, or with
classical fixed-step Runge-Kutta compiled to machine code (events at the step resolution).
The entry point, the options and the limits are in :mod:`flightsim.integrate`.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np
from scipy.integrate import solve_ivp

from .integrate import _divergence_margin, _divergence_message, _trajectory
from .system import OUTPUTS
from .trajectory import EVENT, FAILED, FINISHED


# ---------------------------------------------------------------------------- table mode
class _Cached:
    """Outputs of the last state seen (the events of one step all ask about the same state)."""

    def __init__(self, system, u_of_t):
        self.system, self.u_of_t = system, u_of_t
        self.key = None
        self.value = None

    def __call__(self, t, y):
        key = (t, y.tobytes())
        if key != self.key:
            self.key, self.value = key, self.system.outputs(y, self.u_of_t(t))
        return self.value


def _events(system, u_of_t, limits, speed0):
    """solve_ivp event callables and their (name, message function)."""
    cache = _Cached(system, u_of_t)
    aero = system.aero
    events, info = [], []
    for i, (name, (_, direction, message)) in enumerate(system._event_info.items()):

        def g(t, y, i=i):
            return float(cache(t, y)["events"][i])

        g.terminal, g.direction = True, direction
        events.append(g)
        info.append((name, lambda out, message=message: message))

    def table(t, y):
        return aero.range_margin(cache(t, y)["airdata"])

    table.terminal, table.direction = True, -1
    events.append(table)
    info.append(
        (
            "table range",
            lambda out: (
                "left the table range: " + (aero.range_violation(out["airdata"]) or aero.range_edge(out["airdata"]))
            ),
        )
    )

    def divergence(t, y):
        out = cache(t, y)
        return _divergence_margin(limits, out["omega_b"], float(np.linalg.norm(out["v_cg_b"])), speed0)

    divergence.terminal, divergence.direction = True, -1
    events.append(divergence)
    info.append(
        (
            "divergence",
            lambda out: _divergence_message(limits, out["omega_b"], float(np.linalg.norm(out["v_cg_b"])), speed0),
        )
    )
    return events, info


def _table_ivp(system, x0, T, u_of_t, options, limits, speed0):
    events, info = _events(system, u_of_t, limits, speed0)
    nfev = [0]

    def fun(t, y):
        nfev[0] += 1
        return system.rhs(t, y, u_of_t(t))

    t_eval = None
    if options.dt is not None:
        n = math.floor(T / options.dt + 1e-9)
        t_eval = np.minimum(options.dt * np.arange(n + 1), T)
        if t_eval[-1] < T * (1 - 1e-12):
            t_eval = np.append(t_eval, T)
    t0 = _time.perf_counter()
    sol = solve_ivp(
        fun,
        (0.0, T),
        x0,
        method=options.solver,
        t_eval=t_eval,
        events=events,
        rtol=options.rtol,
        atol=options.atol,
        max_step=options.max_step,
    )
    wall = _time.perf_counter() - t0
    times, states = sol.t, sol.y.T
    status, message, event = FINISHED, "reached the final time", None
    if sol.status == -1:
        status, message, event = FAILED, f"integration failed: {sol.message}", "failure"
    elif sol.status == 1:
        for k, te in enumerate(sol.t_events):
            if len(te):
                t_e, y_e = float(te[0]), sol.y_events[k][0]
                if times.size == 0 or times[-1] < t_e:
                    times, states = np.append(times, t_e), np.vstack([states, y_e])
                out = system.outputs(y_e, u_of_t(t_e))
                event = info[k][0]
                message = f"{info[k][1](out)} at t = {t_e:.6g} s"
                break
        status = EVENT
    inputs = np.array([u_of_t(t) for t in times]).reshape(len(times), len(system.input_names))
    finite = np.all(np.isfinite(states), axis=1)
    if not finite.all():
        k = int(np.argmin(finite))
        times, states, inputs = times[:k], states[:k], inputs[:k]
        status, event = FAILED, "divergence"
        message = f"non-finite state at t = {sol.t[k]:.6g} s (integration diverged)"
    outs = system.outputs_along(states, inputs)
    info_d = {
        "method": "solve_ivp",
        "solver": options.solver,
        "nfev": nfev[0],
        "steps": int(sol.t.size),
        "wall_s": wall,
    }
    return _trajectory(
        system,
        times,
        states,
        inputs,
        outs,
        status,
        message,
        event,
        "table",
        system.aircraft.chord,
        speed0,
        info_d,
        x0,
        system.state_names,
        system.state_units,
        system.input_names,
    )


def _first_violation(system, outs, limits, speed0, prev_events):
    """Index of the first sample that ends the run, with (event name, message); or (None, None).

    Vectorised over the samples; at one sample the checks go: non-finite values, the rig's
    events (a sign change from the previous sample), the table range, the divergence limits.
    """
    aero = system.aero
    n = outs["airdata"].shape[0]
    if n == 0:
        return None, None
    keys = ("v_cg_b", "omega_b", "force_b", "moment_b", "airdata")
    finite = np.all(np.isfinite(np.hstack([outs[k].reshape(n, -1) for k in keys])), axis=1)
    names = system.event_names
    ev = outs["events"].reshape(n, -1)
    before = np.vstack([np.asarray(prev_events, dtype=float).reshape(1, -1), ev[:-1]])
    crossed = system.events_crossed(before, ev)
    in_range = aero.range_margins(outs["airdata"]) >= 0
    speed = np.linalg.norm(outs["v_cg_b"], axis=1)
    rate = np.max(np.abs(outs["omega_b"]), axis=1)
    lo, hi = limits.speed_range
    inside = (rate <= limits.max_rate) & (speed >= lo * speed0) & (speed <= hi * speed0)
    ok = finite & ~crossed.any(axis=1) & in_range & inside
    if ok.all():
        return None, None
    k = int(np.argmin(ok))
    if not finite[k]:
        return k, ("divergence", "non-finite state or loads (integration diverged)")
    if crossed[k].any():
        name = names[int(np.argmax(crossed[k]))]
        return k, (name, system._event_info[name][2])
    if not in_range[k]:
        return k, ("table range", "left the table range: " + aero.range_violation(outs["airdata"][k]))
    return k, ("divergence", _divergence_message(limits, outs["omega_b"][k], float(speed[k]), speed0))


#: Largest number of RK4 steps in one compiled Function.
_RK4_BLOCK = 1024


def _table_rk4(system, x0, T, u_of_t, constant_u, options, limits, speed0, out0):
    h_wanted = options.dt if options.dt is not None else system.aircraft.chord / (50.0 * speed0)
    n_total = max(1, math.ceil(T / h_wanted - 1e-9))
    h = T / n_total
    block = min(n_total, _RK4_BLOCK)
    t0 = _time.perf_counter()
    fun = system.rk4_function(block, compiled=options.compiled)
    build_s = _time.perf_counter() - t0
    t_start = _time.perf_counter()
    n_u = len(system.input_names)
    u0 = np.asarray(u_of_t(0.0), dtype=float).reshape(n_u)
    out0 = {key: np.asarray(v, dtype=float).reshape(1, -1) for key, v in out0.items()}
    prev_events = out0["events"][0]
    status, message, event = FINISHED, "reached the final time", None
    done, x = 0, x0
    pieces = [(np.zeros(1), x0[None, :], u0[None, :], out0)]
    integrate_s = 0.0
    while done < n_total:
        steps = np.arange(done, done + block)
        if constant_u:
            U = np.broadcast_to(u0, (block, n_u))
        else:
            U = np.array([u_of_t(k * h) for k in steps]).reshape(block, n_u)
        t1 = _time.perf_counter()
        X, *rest = fun(x, U, h)
        integrate_s += _time.perf_counter() - t1
        m = min(block, n_total - done)
        X, U, tk = X.reshape(block, -1)[:m], U[:m], (steps[:m] + 1) * h
        # the input reported at a sample is the one held over the step that ends there
        outs = {key: v.reshape(block, -1)[:m] for key, v in zip(OUTPUTS, rest)}
        k, found = _first_violation(system, outs, limits, speed0, prev_events)
        if k is not None:
            event, msg = found
            t_bad = tk[k]
            status = FAILED if msg.startswith("non-finite") else EVENT
            message = f"{msg} between t = {t_bad - h:.6g} and {t_bad:.6g} s"
            X, U, tk = X[:k], U[:k], tk[:k]
            outs = {key: v[:k] for key, v in outs.items()}
        pieces.append((tk, X, U, outs))
        if k is not None or m == 0:
            break
        prev_events = outs["events"][-1]
        x = X[-1]
        done += m
    times = np.concatenate([p[0] for p in pieces])
    states = np.vstack([p[1] for p in pieces])
    inputs = np.vstack([np.asarray(p[2]).reshape(len(p[0]), n_u) for p in pieces])
    outs = {key: np.vstack([p[3][key].reshape(p[1].shape[0], -1) for p in pieces]) for key in pieces[0][3]}
    info_d = {
        "method": "rk4",
        "h": h,
        "steps": int(times.size - 1),
        "compiled": options.compiled,
        "build_s": build_s,
        "integrate_s": integrate_s,
        "wall_s": _time.perf_counter() - t_start,
    }
    return _trajectory(
        system,
        times,
        states,
        inputs,
        outs,
        status,
        message,
        event,
        "table",
        system.aircraft.chord,
        speed0,
        info_d,
        x0,
        system.state_names,
        system.state_units,
        system.input_names,
    )
