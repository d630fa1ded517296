"""Coupled mode of :func:`flightsim.simulate`: the VLM stepped with the body
(:class:`flightsim.CoupledVLMAero`), one committed VLM step per step, explicit or iterated
hand-off (module :mod:`flightsim.integrate` describes both); and forced motions, table block
evaluated or VLM stepped along a prescribed motion.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

import vlm

from .aero_blocks import SteppedAero
from .integrate import _divergence_margin, _divergence_message, _stack_loads, _trajectory
from .trajectory import EVENT, FAILED, FINISHED


# ---------------------------------------------------------------------------- forced motion
def _forced_table(rig, aero, T, u_of_t, options):
    dt = options.dt if options.dt is not None else aero.aircraft.chord / (50.0 * rig.speed)
    n = max(1, math.ceil(T / dt - 1e-9))
    times = np.linspace(0.0, T, n + 1)
    loads, kins, kept = [], [], []
    status, message, event = FINISHED, "reached the final time", None
    for t in times:
        v, w = rig.kinematics(t, aero.moment_reference)
        try:
            ld = aero.loads(t, v, w, u_of_t(t))
        except ValueError as exc:
            status, event, message = EVENT, "table range", f"left the table range at t = {t:.6g} s: {exc}"
            break
        loads.append(ld)
        kins.append((v, w))
        kept.append(t)
    outs = _stack_loads(loads, kins)
    inputs = np.array([u_of_t(t) for t in kept]).reshape(len(kept), len(aero.control_names))
    return _trajectory(
        None,
        kept,
        np.zeros((len(kept), 0)),
        inputs,
        outs,
        status,
        message,
        event,
        "forced table",
        aero.aircraft.chord,
        rig.speed,
        {"method": "forced", "dt": T / n},
        None,
        (),
        (),
        aero.control_names,
    )


def _forced_coupled(rig, aero, T, u_of_t, progress):
    h = aero.dt
    n = max(1, math.ceil(T / h - 1e-9))
    loads, kins, kept = [], [], []
    status, message, event = FINISHED, "reached the final time", None
    bar = _bar(progress, n, "coupled VLM (forced)")
    t0 = _time.perf_counter()
    for k in range(1, n + 1):
        t = k * h
        v, w = rig.kinematics(t, aero.moment_reference)
        try:
            ld = aero.loads(aero.time + h, v, w, u_of_t(t))
        except vlm.VLMDivergenceError as exc:
            status, event, message = EVENT, "vlm", f"{exc} at t = {t:.6g} s"
            break
        loads.append(ld)
        kins.append((v, w))
        kept.append(t)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    outs = _stack_loads(loads, kins)
    inputs = np.array([u_of_t(t) for t in kept]).reshape(len(kept), len(aero.control_names))
    return _trajectory(
        None,
        kept,
        np.zeros((len(kept), 0)),
        inputs,
        outs,
        status,
        message,
        event,
        "forced coupled",
        aero.aircraft.chord,
        rig.speed,
        {"method": "forced", "h": h, "wall_s": _time.perf_counter() - t0},
        None,
        (),
        (),
        aero.control_names,
    )


def _bar(progress, total, desc):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="step", leave=False)


# ---------------------------------------------------------------------------- coupled mode
def _coupled(system, x0, T, u_of_t, coupling, limits, speed0, progress):
    aero: SteppedAero = system.aero
    if aero.time != 0.0:
        raise ValueError(f"the coupled block has already run to t = {aero.time:.6g} s: give a fresh one or reset() it")
    h = aero.dt
    n_total = max(1, math.ceil(T / h - 1e-9))
    ac = system.aircraft
    qs = 0.5 * ac.density * speed0**2 * ac.area
    scale = np.array([qs, qs, qs, qs * ac.span, qs * ac.chord, qs * ac.span])
    rhs = system.rhs_with_history

    def project(x):
        return system._project(x)[0]

    def rk4(x, u, f0, slope):
        """One RK4 step with the VLM's loads f0 + slope (t - t_n) (about the centre of mass)."""
        k1 = rhs(x, u, f0)
        k2 = rhs(x + 0.5 * h * k1, u, f0 + 0.5 * h * slope)
        k3 = rhs(x + 0.5 * h * k2, u, f0 + 0.5 * h * slope)
        k4 = rhs(x + h * k3, u, f0 + h * slope)
        return project(x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4))

    zero6 = np.zeros(6)
    coupled = system.history_coupled
    x, t = x0, 0.0
    history = []  # committed VLM loads about the cg at t_1, t_2, ...
    times, states, loads, kins, inputs, iterations = [], [], [], [], [], []
    status, message, event = FINISHED, "reached the final time", None
    bar = _bar(progress, n_total, f"coupled VLM ({coupling.scheme})")
    events = system._event_info
    prev_events = system._events(x0)[0].reshape(-1) if events else np.zeros(0)
    t_wall = _time.perf_counter()
    n_trials = 0
    for n in range(n_total):
        u = u_of_t(t)
        t_next = (n + 1) * h
        try:
            if n == 0:  # impulsive start: one trial step predicts the loads of the first step
                x_p = rk4(x, u, zero6, zero6)
                v, w = system._kinematics(x_p)
                guess = aero.trial(t_next, v, w).history_b
                n_trials += 1
            elif coupling.extrapolation == 1 and n >= 2:
                guess = 2 * history[-1] - history[-2]
            else:
                guess = history[-1]
            f_start = history[-1] if n >= 1 else None
            if coupling.scheme == "explicit":
                if n == 0:
                    f0, slope = guess, zero6
                elif coupling.extrapolation == 0 or n == 1:
                    f0, slope = history[-1], zero6
                else:
                    f0, slope = history[-1], (history[-1] - history[-2]) / h
                x_new = rk4(x, u, f0, slope)
                v, w = system._kinematics(x_new)
                step = aero.advance(t_next, v, w)
                iterations.append(1)
            else:
                omega, r_prev, step = coupling.relaxation, None, None
                for k in range(coupling.max_iterations):
                    f0 = guess if f_start is None else f_start
                    slope = zero6 if f_start is None else (guess - f_start) / h
                    x_new = rk4(x, u, f0, slope)
                    v, w = system._kinematics(x_new)
                    step = aero.trial(t_next, v, w)
                    n_trials += 1
                    # residual of the loads the state responds to, in coefficient units
                    r = np.where(coupled, (step.history_b - guess) / scale, 0.0)
                    if float(np.max(np.abs(r))) <= coupling.tolerance:
                        break
                    if r_prev is not None:  # Aitken's dynamic relaxation (Kuettler & Wall 2008)
                        dr = r - r_prev
                        denom = float(dr @ dr)
                        if denom > 0:
                            omega = -omega * float(r_prev @ dr) / denom
                    guess = np.where(coupled, guess + omega * r * scale, step.history_b)
                    r_prev = r
                else:
                    status, event = EVENT, "coupling"
                    message = (
                        f"coupling sub-iterations did not converge in {coupling.max_iterations} at "
                        f"t = {t_next:.6g} s (residual {float(np.max(np.abs(r))):.3g} in coefficients)"
                    )
                    break
                aero.commit(step)
                iterations.append(k + 1)
        except vlm.VLMDivergenceError as exc:
            status, event, message = EVENT, "vlm", f"{exc} at t = {t_next:.6g} s"
            break
        if not np.all(np.isfinite(x_new)):
            status, event, message = (
                FAILED,
                "divergence",
                f"non-finite state at t = {t_next:.6g} s (integration diverged)",
            )
            break
        history.append(step.history_b)
        ld = aero.assemble(step, u)
        x, t = x_new, t_next
        times.append(t)
        states.append(x)
        loads.append(ld)
        kins.append(step.kinematics)
        inputs.append(u)
        if bar is not None:
            bar.update(1)
        speed = float(np.linalg.norm(step.kinematics[0]))
        if _divergence_margin(limits, step.kinematics[1], speed, speed0) < 0:
            status, event = EVENT, "divergence"
            message = _divergence_message(limits, step.kinematics[1], speed, speed0) + f" at t = {t:.6g} s"
            break
        if events:
            ev = system._events(x)[0].reshape(-1)
            fired = system.events_crossed(prev_events, ev)[0]
            if fired.any():
                name = system.event_names[int(np.argmax(fired))]
                status, event = EVENT, name
                message = f"{events[name][2]} between t = {t - h:.6g} and {t:.6g} s"
            prev_events = ev
            if status != FINISHED:
                break
    if bar is not None:
        bar.close()
    wall = _time.perf_counter() - t_wall
    outs = _stack_loads(loads, kins)
    info = {
        "method": "coupled",
        "scheme": coupling.scheme,
        "extrapolation": coupling.extrapolation,
        "h": h,
        "steps": len(times),
        "vlm_trial_steps": n_trials,
        "iterations": np.array(iterations),
        "wall_s": wall,
    }
    return _trajectory(
        system,
        times,
        np.array(states).reshape(len(times), system.rig.n_states),
        inputs,
        outs,
        status,
        message,
        event,
        "coupled",
        ac.chord,
        speed0,
        info,
        x0,
        system.state_names,
        system.state_units,
        system.input_names,
    )
