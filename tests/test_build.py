"""aero.build end to end on reduced cases: physics where it is clean, cache, executors, input checks.

The separated-flow VLM is not converged yet (docs/method.md), so no test asserts a separated
number: separated builds here check only the machinery and what holds exactly for a flat
plate (no in-plane force, no yawing moment).  Physics is tested in attached flow, where the
solution is validated.  The cases are reduced to keep the file fast: coarse lattices
(rows=3, 4), short transients and steady-state limits, 1 x 2 to 2 x 3 grids; each test says
why its tolerance is what it is.
"""

import math
import os
import pickle
import warnings
from pathlib import Path

import numpy as np
import pytest

import aero
import vlm
from aero.build import (
    RunDivergedError,
    SerialExecutor,
    _wing_identity,
    build_tables,
    code_fingerprint,
    load_record,
    run_key,
    store_record,
)
from aero.characteristic import CharacteristicMotions, plan_runs

DEG = np.radians

#: The reduced separated case: 8 runs of 9 to 38 steps on 12 panels.  Steady
#: and coning runs stop at 3 chords, before vlm applies its steady-state test at all (it waits
#: for the wake length, 4 chords), so they are "not steady" whatever the solver's state.
SEP_WING = vlm.delta_wing(rows=3)
SEP_GRID = (DEG([25.0]), DEG([0.0, 5.0]))
SEP_MOTIONS = CharacteristicMotions(pitch_frequency=0.3, roll_frequency=0.3, transient=2.0, max_travel=3.0)

#: The attached case: 24 runs on 20 panels, a grid symmetric in psi.
ATT_WING = vlm.delta_wing(rows=4)
ATT_SIGMA, ATT_PSI = DEG([4.0, 8.0]), DEG([-5.0, 0.0, 5.0])


def _quiet_build(*args, **kwargs):
    """build_tables with its steady-state warnings recorded (the short separated runs never pass)."""
    kwargs.setdefault("progress", False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        tables = build_tables(*args, **kwargs)
    return tables, [str(w.message) for w in caught]


def _small(executor=None, **kwargs):
    return _quiet_build(SEP_WING, *SEP_GRID, executor, motions=SEP_MOTIONS, **kwargs)


def _assert_bitwise_equal(a, b):
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            assert np.array_equal(a.term(t)[k], b.term(t)[k]), (t, k)
    assert sorted(a.diagnostics) == sorted(b.diagnostics)
    for name in a.diagnostics:
        assert np.array_equal(a.diagnostics[name], b.diagnostics[name], equal_nan=True), name
    assert a.settings == b.settings


@pytest.fixture(scope="module")
def reference():
    """The small separated build, serial, no cache: what every other executor must reproduce."""
    return _small(SerialExecutor())


@pytest.fixture(scope="module")
def attached():
    tables, _ = _quiet_build(ATT_WING, ATT_SIGMA, ATT_PSI, SerialExecutor(), separation=False, enforce_parity=False)
    return tables


def _events(log):
    return [e.source for e in log]


def _entries(folder):
    return sorted(p for p in os.listdir(folder) if p.startswith("run-"))


# ---------------------------------------------------------------------------- input checks
@pytest.mark.parametrize(
    "change, error, match",
    [
        ({"wing": vlm.delta_wing().describe()}, TypeError, "wing must be a vlm.Wing"),
        ({"sigma": [20.0, 25.0]}, ValueError, "sigma grid .*degrees given"),
        ({"psi": []}, ValueError, "psi grid must be a non-empty"),
        ({"sigma": DEG([25.0, 20.0])}, ValueError, "sigma grid must be strictly increasing"),
        ({"sigma": DEG([[20.0, 25.0]])}, ValueError, "sigma grid must be a non-empty 1-D"),
        ({"psi": [0.0, float("nan")]}, ValueError, "psi grid must be .*finite"),
        ({"sigma": [1.565]}, ValueError, "pitch amplitude reaches"),
        ({"executor": "pool"}, TypeError, "executor must be a concurrent.futures.Executor"),
        ({"motions": {"pitch_amplitude": 0.01}}, TypeError, "motions must be an aero.CharacteristicMotions"),
        ({"options": {"core": 0.5}}, TypeError, "options must be a vlm.SolverOptions"),
        ({"separation": "yes"}, TypeError, "separation must be True or False"),
        ({"speed": 0.0}, ValueError, r"speed must be a finite number in \(0"),
        ({"workers": 0}, ValueError, "workers .*must be an integer >= 1"),
        ({"workers": 2.0}, TypeError, "workers .*must be an integer"),
        ({"on_run": "print"}, TypeError, "on_run must be a callable"),
        ({"cache_dir": __file__}, ValueError, "cache_dir must be a directory"),
        (
            {"motions": CharacteristicMotions(pitch_frequency=3.0)},
            ValueError,
            "pitch_frequency = 3.0 .*steps per cycle",
        ),
    ],
)
def test_bad_input_raises_naming_the_value(change, error, match):
    """A wrong type raises TypeError, a wrong value ValueError, each naming the value."""
    args = {"wing": SEP_WING, "sigma": DEG([25.0]), "psi": DEG([0.0]), "executor": SerialExecutor()}
    kwargs = {"progress": False}
    for k, v in change.items():
        (args if k in args else kwargs)[k] = v
    with pytest.raises(error, match=match):
        build_tables(args["wing"], args["sigma"], args["psi"], args["executor"], **kwargs)


# ---------------------------------------------------------------------------- attached physics
def test_attached_static_normal_force_slope(attached):
    """Attached flow is linear at 4-8 deg: CN / (sin s cos s) is the lift-curve slope of the AR 1
    delta, which on a coarse lattice approaches lifting-surface theory (1.293 /rad) from below
    (tests/test_vlm_reference.py: 1.180 on 5 rows, so somewhat less on 4); it must lie in (1.05,
    1.293) and change by < 1 % from 4 to 8 deg, so the table's finite-difference dCN/dsigma is
    that slope times the secant of sin s cos s over 4-8 deg (to 1 %).  The pitch oscillation's
    in-phase slope (Eq. 5) at k = 0.2 lags the static one by a few per cent: within 8 %."""
    cn = attached.static["CN"][:, 1]
    kp = cn / (np.sin(ATT_SIGMA) * np.cos(ATT_SIGMA))
    assert np.all((1.05 < kp) & (kp < 1.293)) and abs(kp[1] - kp[0]) < 0.01 * kp[0]
    fd = (cn[1] - cn[0]) / (ATT_SIGMA[1] - ATT_SIGMA[0])
    sc = np.sin(ATT_SIGMA) * np.cos(ATT_SIGMA)
    assert abs(fd - kp.mean() * (sc[1] - sc[0]) / (ATT_SIGMA[1] - ATT_SIGMA[0])) < 0.01 * fd
    slope = attached.diagnostics["pitch/slope/CN"][:, 1]
    assert np.all(np.abs(slope - fd) < 0.08 * fd)
    assert np.max(np.abs(attached.diagnostics["pitch/slope_error/CN"][:, 1])) < 0.08 * fd


def test_attached_parities_hold_on_a_symmetric_grid(attached):
    """Raw terms (no enforcement) at psi = -5 and +5 deg obey the mirror parities.  Static,
    sigma_dot and psi_dot come from runs that are exact mirror images once the start-up has
    died out (attached: periodic to ~1e-6 after 5 chords, tested below): 1e-6 of the term's
    scale.  phi_dot comes from a one-sided difference at one positive rate, whose mirror is a
    negative rate: it differs by the curvature term C'' rate / 2, the same at +-psi as at
    psi = 0 (where it is the whole residual); of order 1e-3 at rate 0.05: < 1e-2."""
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            a, p = attached.term(t)[k], aero.PARITY[t][k]
            scale = max(1e-3, float(np.max(np.abs(a))))
            res = np.abs(a[:, 0] - p * a[:, 2]) / 2
            if t == "phi_dot":
                assert np.all(res < 1e-2), (t, k, res)
            else:
                assert np.all(res < 1e-6 * scale), (t, k, res)
            name = f"parity/{t}/{k}"
            if name in attached.diagnostics:
                np.testing.assert_allclose(np.abs(attached.diagnostics[name][:, 2]), res, rtol=1e-12, atol=1e-300)


def test_attached_odd_terms_vanish_at_zero_roll(attached):
    """At psi = 0 a steady run and a pitch oscillation are symmetric: CY, Cl, Cn vanish to
    roundoff (< 1e-10).  A roll oscillation about psi = 0 moves CN, CX, Cm at twice the
    frequency only, so their psi_dot terms vanish too, to the start-up residue (< 1e-8)."""
    for k in ("CY", "Cl", "Cn"):
        assert np.all(np.abs(attached.static[k][:, 1]) < 1e-10)
        assert np.all(np.abs(attached.sigma_dot[k][:, 1]) < 1e-10)
    for k in ("CX", "CN", "Cm"):
        assert np.all(np.abs(attached.psi_dot[k][:, 1]) < 1e-8)
    # the even terms there are real: roll damping and the coning term of Cl (conventions)
    assert np.all(attached.psi_dot["Cl"][:, 1] < 0) and np.all(np.abs(attached.phi_dot["Cl"][:, 1]) > 1e-3)


def test_attached_oscillations_agree_with_the_steady_runs_and_converge(attached):
    """The oscillation mean (Eq. 4) is the steady value up to amplitude^2 / 4 d2C/dsigma2 and
    the start-up residue: < 2e-4 (CX, whose curvature is largest, comes nearest).
    Cycle to cycle, the rate terms change by < 1e-5 after the default
    attached transient (wake length + 1 chord), and every steady run meets its test."""
    d = attached.diagnostics
    for m in ("pitch", "roll"):
        for k in vlm.COEFFICIENTS:
            assert np.max(np.abs(d[f"{m}/mean_error/{k}"])) < 2e-4, (m, k)
            assert np.max(d[f"{m}/cycle_change/{k}"]) < 1e-5, (m, k)
    assert d["steady/met"].all() and d["coning/met"].all()
    assert attached.settings["transient_chords"] == vlm.SolverOptions().wake_length + 1.0


def test_a_half_grid_with_enforced_parities_mirrors_onto_the_full_one(attached):
    """A build on psi >= 0 with parities enforced, completed by Tables.mirrored(), matches the
    build that really ran at psi = -5 deg (within the parity residuals bounded above).  Runs
    do not depend on the rest of the grid: the shared columns are bitwise equal, except the
    odd terms at psi = 0, which enforcement sets to zero."""
    half, _ = _quiet_build(ATT_WING, ATT_SIGMA, ATT_PSI[1:], SerialExecutor(), separation=False)
    full = half.mirrored()
    np.testing.assert_array_equal(full.psi, ATT_PSI)
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            odd = aero.PARITY[t][k] == -1
            assert np.array_equal(half.term(t)[k][:, 1], attached.term(t)[k][:, 2])
            if not odd:
                assert np.array_equal(half.term(t)[k][:, 0], attached.term(t)[k][:, 1])
            else:
                assert np.all(half.term(t)[k][:, 0] == 0.0)
            tol = 1e-2 if t == "phi_dot" else 1e-6
            np.testing.assert_allclose(full.term(t)[k], attached.term(t)[k], atol=tol)


# ---------------------------------------------------------------------------- separated machinery
def test_separated_flat_plate_terms_have_no_in_plane_force_or_yaw(reference):
    """Separated edges carry no suction: CX, CY and Cn vanish in every run, hence in every
    term (to roundoff); CN, Cl, Cm do not.  No separated number is asserted beyond that."""
    tables, _ = reference
    for t in aero.TERMS:
        for k in ("CX", "CY", "Cn"):
            assert np.max(np.abs(tables.term(t)[k])) < 1e-10, (t, k)
    assert np.all(tables.static["CN"] > 0) and np.all(tables.static["Cm"] != 0)


def test_runs_that_miss_the_steady_state_are_recorded_and_warned(reference):
    """The reduced case stops steady and coning runs at 3 chords, without a steady state: the
    build must say so (diagnostics and a warning), not assume steadiness."""
    tables, messages = reference
    assert not tables.diagnostics["steady/met"].any() and not tables.diagnostics["coning/met"].any()
    np.testing.assert_allclose(tables.diagnostics["steady/travel"], 3.0)
    assert any("steady runs stopped at max_travel" in m for m in messages)
    assert any("coning runs stopped at max_travel" in m for m in messages)


def test_settings_and_diagnostics_are_recorded_and_saved(reference, tmp_path):
    tables, _ = reference
    s = tables.settings
    assert s["separation"] is True and s["runs"] == 8 and s["transient_chords"] == 2.0
    assert s["pitch"]["steps_per_cycle"] == 16 and s["pitch"]["reduced_frequency"] == pytest.approx(0.3, rel=0.03)
    assert s["motions"]["coning_rates"] == [0.05] and s["code"]["vlm_sources"]
    d = tables.diagnostics
    for name in (
        "steady/met",
        "coning/travel",
        "pitch/cycle_change/CN",
        "roll/mean_error/Cl",
        "roll/slope_error/Cm",
        "parity/psi_dot/CN",
        "parity/static/Cl",
    ):
        assert name in d and d[name].shape == (1, 2)
    assert "pitch/slope_error/CN" not in d  # a single sigma: no finite difference
    assert np.isnan(d["parity/static/Cl"][0, 1]) and np.isfinite(d["parity/static/Cl"][0, 0])
    tables.save(tmp_path / "t.npz")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # built by this code: no warning about other code
        _assert_bitwise_equal(aero.Tables.load(tmp_path / "t.npz"), tables)


def test_divergence_is_reported_with_the_grid_point_and_motion():
    """A run that blows up (here: an admissible wake speed below U) stops the build with the
    run's name in the message; it is a vlm.VLMDivergenceError, and it survives pickling
    (it may come back from a worker process)."""
    with pytest.raises(RunDivergedError) as err:
        build_tables(
            SEP_WING,
            DEG([25.0]),
            DEG([5.0]),
            SerialExecutor(),
            motions=SEP_MOTIONS,
            options=vlm.SolverOptions(scheme=vlm.NumericalScheme(max_wake_speed=0.5)),
            progress=False,
        )
    e = err.value
    assert isinstance(e, vlm.VLMDivergenceError) and e.step == 2 and "wake node speed" in e.quantity
    assert "sigma = 25 deg, psi = 5 deg" in str(e) and "VLM diverged at step 2" in str(e)
    assert "oscillation" in str(e) or "steady" in str(e)
    again = pickle.loads(pickle.dumps(e))
    assert str(again) == str(e) and again.step == 2


# ---------------------------------------------------------------------------- cache
def test_second_build_comes_from_the_cache_bitwise(reference, tmp_path):
    log = []
    first, _ = _small(SerialExecutor(), cache_dir=tmp_path, on_run=log.append)
    assert _events(log) == ["computed"] * 8 and len(_entries(tmp_path)) == 8
    log.clear()
    second, _ = _small(SerialExecutor(), cache_dir=tmp_path, on_run=log.append)
    assert _events(log) == ["cache"] * 8 and all(e.seconds is None for e in log)
    _assert_bitwise_equal(first, reference[0])
    _assert_bitwise_equal(second, reference[0])
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".tmp-")]  # no temporary files left


def test_an_interrupted_build_redoes_only_the_missing_runs(reference, tmp_path):
    """The hook stops the build after 3 computed runs (as an interrupt would): those 3 are in
    the cache, and the rerun computes exactly the other 5."""

    class Stop(Exception):
        pass

    def stop_after_three(event):
        if event.done == 3:
            raise Stop

    with pytest.raises(Stop):
        _small(SerialExecutor(), cache_dir=tmp_path, on_run=stop_after_three)
    assert len(_entries(tmp_path)) == 3
    log = []
    tables, _ = _small(SerialExecutor(), cache_dir=tmp_path, on_run=log.append)
    assert sorted(_events(log)) == ["cache"] * 3 + ["computed"] * 5
    _assert_bitwise_equal(tables, reference[0])


def test_deleted_entries_are_recomputed(reference, tmp_path):
    _small(SerialExecutor(), cache_dir=tmp_path)
    for name in _entries(tmp_path)[:2]:
        os.remove(tmp_path / name)
    log = []
    tables, _ = _small(SerialExecutor(), cache_dir=tmp_path, on_run=log.append)
    assert _events(log).count("computed") == 2
    _assert_bitwise_equal(tables, reference[0])


def test_corrupt_or_foreign_entries_are_detected_and_recomputed(reference, tmp_path):
    """Four kinds of bad entry: a truncated file, a file of another run under this run's name
    (wrong key inside), an array changed after the checksum was taken, and junk.  Each is
    reported with its reason and recomputed; the tables are as if nothing had happened."""
    _small(SerialExecutor(), cache_dir=tmp_path)
    names = _entries(tmp_path)
    truncated, foreign, tampered, junk = (tmp_path / n for n in names[:4])
    truncated.write_bytes(truncated.read_bytes()[: truncated.stat().st_size // 2])
    foreign.write_bytes((tmp_path / names[5]).read_bytes())
    with np.load(tampered) as z:
        arrays = {n: z[n] for n in z.files}
    arrays["coef/CN"] = arrays["coef/CN"] + 1e-9
    np.savez(tampered, **arrays)  # same key and checksum, one value changed
    junk.write_text("not a cache entry")
    log = []
    with pytest.warns(RuntimeWarning) as caught:
        tables = build_tables(
            SEP_WING,
            *SEP_GRID,
            SerialExecutor(),
            motions=SEP_MOTIONS,
            cache_dir=tmp_path,
            progress=False,
            on_run=log.append,
        )
    text = " ".join(str(w.message) for w in caught)
    assert "unreadable" in text and "holds another run" in text and "checksum mismatch" in text
    assert _events(log).count("computed") == 4
    _assert_bitwise_equal(tables, reference[0])
    # and the recomputed entries are whole again
    log.clear()
    _small(SerialExecutor(), cache_dir=tmp_path, on_run=log.append)
    assert _events(log) == ["cache"] * 8


def test_entries_with_a_valid_checksum_but_impossible_histories_are_recomputed(reference, tmp_path):
    """An entry written whole (its checksum holds) can still hold histories no run has: a NaN
    coefficient, a time that does not increase, or fewer steps than its fixed-travel run.
    Each is reported by path and reason and recomputed; the tables are as if nothing had
    happened."""
    from aero.characteristic import RunRecord

    _small(SerialExecutor(), cache_dir=tmp_path)
    entries = []
    for name in _entries(tmp_path):
        with np.load(tmp_path / name) as z:
            entries.append(
                (
                    name,
                    str(z["key"]),
                    RunRecord(z["time"], z["travel"], {k: z[f"coef/{k}"] for k in vlm.COEFFICIENTS}, None),
                )
            )
    entries.sort(key=lambda e: -len(e[2].time))  # the longest are oscillations: fixed travel
    (short_name, short_key, longest), (nan_name, nan_key, nan_rec), (rev_name, rev_key, rev_rec) = entries[:3]
    n = len(longest.time) // 2
    store_record(
        tmp_path,
        short_key,
        RunRecord(longest.time[:n], longest.travel[:n], {k: v[:n] for k, v in longest.coefficients.items()}, None),
    )
    store_record(
        tmp_path,
        nan_key,
        RunRecord(
            nan_rec.time, nan_rec.travel, {**nan_rec.coefficients, "CN": np.full_like(nan_rec.time, np.nan)}, None
        ),
    )
    store_record(
        tmp_path,
        rev_key,
        RunRecord(
            rev_rec.time[::-1].copy(),
            rev_rec.travel[::-1].copy(),
            {k: v[::-1].copy() for k, v in rev_rec.coefficients.items()},
            None,
        ),
    )
    log = []
    with pytest.warns(RuntimeWarning) as caught:
        tables = build_tables(
            SEP_WING,
            *SEP_GRID,
            SerialExecutor(),
            motions=SEP_MOTIONS,
            cache_dir=tmp_path,
            progress=False,
            on_run=log.append,
        )
    text = " ".join(str(w.message) for w in caught)
    assert "non-finite values in coef/CN" in text and "not increasing" in text and f"{n} steps, the run has" in text
    for name in (short_name, nan_name, rev_name):
        assert str(tmp_path / name) in text
    assert _events(log).count("computed") == 3
    _assert_bitwise_equal(tables, reference[0])


def test_cache_entries_round_trip_and_truncation_at_any_length_is_caught(tmp_path):
    """Every prefix of an entry (a write cut anywhere) is refused, never half-read."""
    runs, _ = plan_runs(SEP_WING, DEG([25.0]), DEG([0.0]), SEP_MOTIONS, vlm.SolverOptions(), True, 1.0)
    result = vlm.simulate(SEP_WING, runs[0].motion, travel=0.6)
    from aero.characteristic import RunRecord

    record = RunRecord.from_result(result)
    path = store_record(tmp_path, "k" * 64, record)
    back, why = load_record(tmp_path, "k" * 64)
    assert why == "" and back.steady is None
    for k in vlm.COEFFICIENTS:
        assert np.array_equal(back.coefficients[k], record.coefficients[k])
    whole = path.read_bytes()
    for cut in range(0, len(whole), max(1, len(whole) // 97)):
        path.write_bytes(whole[:cut])
        rec, why = load_record(tmp_path, "k" * 64)
        assert rec is None and why, cut
    assert load_record(tmp_path, "x" * 64) == (None, "missing")


def test_cache_key_covers_everything_that_determines_a_run():
    runs, _ = plan_runs(SEP_WING, DEG([25.0]), DEG([0.0]), SEP_MOTIONS, vlm.SolverOptions(), True, 1.0)
    fp = code_fingerprint()
    ident = _wing_identity(SEP_WING)
    base = run_key(runs[0], ident, vlm.SolverOptions(), True, 1.0, fp)
    assert base == run_key(runs[0], _wing_identity(vlm.delta_wing(rows=3)), vlm.SolverOptions(), True, 1.0, dict(fp))
    others = {
        run_key(runs[1], ident, vlm.SolverOptions(), True, 1.0, fp),  # another motion
        run_key(runs[0], _wing_identity(vlm.delta_wing(rows=4)), vlm.SolverOptions(), True, 1.0, fp),
        run_key(
            runs[0], _wing_identity(vlm.delta_wing(rows=3, moment_reference=0.4)), vlm.SolverOptions(), True, 1.0, fp
        ),  # another reference point: the same lattice, other loads
        run_key(runs[0], ident, vlm.SolverOptions(core=0.4), True, 1.0, fp),
        run_key(runs[0], ident, vlm.SolverOptions(), False, 1.0, fp),
        run_key(runs[0], ident, vlm.SolverOptions(), True, 2.0, fp),
        run_key(runs[0], ident, vlm.SolverOptions(), True, 1.0, dict(fp, vlm_sources="edited")),
    }
    assert base not in others and len(others) == 7
    # the steady-state test matters for steady runs only
    tighter, _ = plan_runs(
        SEP_WING,
        DEG([25.0]),
        DEG([0.0]),
        CharacteristicMotions(
            pitch_frequency=0.3, roll_frequency=0.3, transient=2.0, max_travel=3.0, steady_tolerance=1e-4
        ),
        vlm.SolverOptions(),
        True,
        1.0,
    )
    assert run_key(tighter[0], ident, vlm.SolverOptions(), True, 1.0, fp) != base
    assert run_key(tighter[2], ident, vlm.SolverOptions(), True, 1.0, fp) == run_key(
        runs[2], ident, vlm.SolverOptions(), True, 1.0, fp
    )


# ---------------------------------------------------------------------------- executors
def test_process_pool_gives_bitwise_identical_tables(reference, capsys):
    """The default executor (2 spawned workers, 1 numba thread each) reproduces the serial
    build bitwise; the progress bar reports the runs."""
    tables, _ = _small(None, workers=2, progress=True)
    _assert_bitwise_equal(tables, reference[0])
    assert "characteristic runs" in capsys.readouterr().err


@pytest.mark.slow
def test_dask_executor_gives_bitwise_identical_tables(reference):
    """dask.distributed's Client.get_executor() on a 2-process LocalCluster (one thread
    each) reproduces the serial build bitwise."""
    distributed = pytest.importorskip(
        "distributed", reason="dask[distributed] is not installed (pip install -e .[test])"
    )
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        tables, _ = _small(client.get_executor())
    _assert_bitwise_equal(tables, reference[0])
    assert math.isfinite(tables.static["CN"][0, 0])


def test_any_grid_works_negative_sigma_and_psi_without_zero():
    """A grid need not be the paper's: negative sigma (the wing upside down) and a psi grid
    without 0 (no mirror partners, so no parity diagnostics; Tables.mirrored still completes
    it).  Attached flow on 12 panels, 16 runs."""
    tables, _ = _quiet_build(
        vlm.delta_wing(rows=3), DEG([-5.0, 5.0]), DEG([3.0, 8.0]), SerialExecutor(), separation=False
    )
    assert tables.static["CN"].shape == (2, 2)
    assert np.all(tables.static["CN"][0] < 0) and np.all(tables.static["CN"][1] > 0)
    assert not [n for n in tables.diagnostics if n.startswith("parity/")]
    np.testing.assert_allclose(tables.mirrored().psi, DEG([-8.0, -3.0, 3.0, 8.0]))


def test_the_python_api_honours_the_cache_environment_variable(monkeypatch, tmp_path):
    """build_tables(cache_dir=None) caches in $HIALPHA_CACHE when it is set (as the command
    lines do) and not at all otherwise; cache_dir=False never caches."""
    from aero.build import SerialExecutor

    monkeypatch.setenv("HIALPHA_CACHE", str(tmp_path / "env"))
    log = []
    _small(SerialExecutor(), on_run=log.append)
    stored = sorted((tmp_path / "env").glob("run-*.npz"))
    assert stored and all(e.source == "computed" for e in log)
    log.clear()
    _small(SerialExecutor(), on_run=log.append)
    assert {e.source for e in log} == {"cache"}
    log.clear()
    _small(SerialExecutor(), cache_dir=False, on_run=log.append)
    assert {e.source for e in log} == {"computed"}
    monkeypatch.delenv("HIALPHA_CACHE")
    _small(SerialExecutor())
    assert sorted((tmp_path / "env").glob("run-*.npz")) == stored
    with pytest.raises(TypeError, match="cache_dir"):
        _small(SerialExecutor(), cache_dir=3)


def test_default_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    """One run cache for every scenario and command line: $HIALPHA_CACHE, else ~/.cache/hialpha/runs."""
    monkeypatch.setenv("HIALPHA_CACHE", str(tmp_path))
    assert aero.default_cache_dir() == tmp_path
    monkeypatch.delenv("HIALPHA_CACHE")
    assert aero.default_cache_dir() == Path.home() / ".cache" / "hialpha" / "runs"


def test_build_command_line_checks_its_output_before_building(tmp_path, capsys):
    """python -m aero.build: an --out that cannot be written (a folder, or a file in a missing
    folder) and bad input exit 2 with a message, before any run (this test has no cache and
    would take a minute to build the default grid)."""
    from aero import build

    for out, why in ((tmp_path, "is a folder"), (tmp_path / "missing" / "t.npz", "does not exist")):
        assert build.main(["--out", str(out), "--no-progress", "--no-cache"]) == 2
        assert why in capsys.readouterr().err
    assert build.main(["--rows", "0", "--no-progress", "--no-cache"]) == 2
    assert "rows" in capsys.readouterr().err
