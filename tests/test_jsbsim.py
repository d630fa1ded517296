"""flightsim.jsbsim_export: the exported aircraft flies in JSBSim as flightsim's table mode.

The export itself is checked without JSBSim (version 2.0, the range warning, the refusals,
the exact unit conversions, the standard-atmosphere altitude).  The JSBSim tests need the
optional ``jsbsim`` package (``pip install jsbsim``; it is in the ``test`` extra) and skip
with the reason when it is missing; nothing is installed at run time.  JSBSim runs in a
subprocess (an unknown property name aborts the interpreter when the FDM is destroyed:
docs/traps.md), which first checks every property it reads with the property
manager's ``hasNode``.

Flight: the default aircraft with a roll damper (:func:`fly_test_aircraft`) on attached
tables of the 3-row delta, sideslipping and rolling at sigma = 25 deg, 6.5 m/s, for 5 s, in
JSBSim (dt 1 ms, Adams-Bashforth 4) at the altitude of the aircraft's density and in
flightsim (RK4, 1 ms, bilinear tables as JSBSim's); the loads at the start must be the same
numbers and the histories agree within the bound the test derives.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import textwrap
import warnings
import xml.etree.ElementTree as ET
from decimal import Decimal

import numpy as np
import pytest
from synthetic import random_tables

import aero
import flightsim as fs
import vlm
from flightsim.jsbsim_export import (
    FT,
    INCH,
    JSBSIM_PROPERTIES,
    JSBSIM_SLUG_TO_LB,
    LBF,
    SLUG,
    SLUG_FT2,
    SLUG_FT3,
    TableRangeWarning,
    export_jsbsim,
    export_jsbsim_script,
    standard_altitude,
    standard_density,
    uncovered_range,
)

HAVE_JSBSIM = importlib.util.find_spec("jsbsim") is not None
#: JSBSim integrates rotational rate and position with rectangular Euler by default, which at
#: 1 ms builds up phase and amplitude error on the light plate's fast, growing roll
#: oscillation within a second; code 5 (Adams-Bashforth 4) for all four keeps it inside the
#: fly-test's tolerance.
INTEGRATORS = {
    f"simulation/integrator/{a}/{b}": 5 for a in ("rate", "position") for b in ("rotational", "translational")
}

#: The start of every JSBSim child script: the configuration from argv, an executive on its root.
_PRELUDE = textwrap.dedent("""
    import json, os, sys
    os.environ["JSBSIM_DEBUG"] = "0"
    import jsbsim
    cfg = json.loads(sys.argv[1])
    fdm = jsbsim.FGFDMExec(cfg["root"])
""")
_FLY = _PRELUDE + textwrap.dedent("""
    pm = fdm.get_property_manager()
    bad = [n for n in cfg["properties"] if not pm.hasNode(n)]
    if bad:
        sys.exit(f"unknown JSBSim properties {bad}")
    if not fdm.load_model(cfg["model"]):
        sys.exit("load_model failed")
    for n in cfg["record"] + list(cfg["set"]):
        if not pm.hasNode(n):
            sys.exit(f"unknown property {n} after loading")
    fdm.set_dt(cfg["dt"])
    for k, v in cfg["ic"].items():
        fdm[k] = v
    fdm.run_ic()
    for k, v in cfg["set"].items():
        fdm[k] = v
    fdm.run_ic()
    out = {n: [fdm[n]] for n in cfg["record"]}
    for i in range(1, int(round(cfg["duration"] / cfg["dt"])) + 1):
        fdm.run()
        if i % cfg["every"] == 0:
            for n in cfg["record"]:
                out[n].append(fdm[n])
    print(json.dumps(out))
""")


def _run_jsbsim(script, cfg):
    """Run a JSBSim script in a subprocess (JSBSIM_DEBUG=0); its last stdout line, parsed as JSON."""
    r = subprocess.run(
        [sys.executable, "-c", script, json.dumps(cfg)],
        capture_output=True,
        text=True,
        env=dict(os.environ, JSBSIM_DEBUG="0"),
        timeout=120,
        check=False,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_export_writes_version_2_and_warns_naming_the_uncovered_range(tmp_path):
    tables = random_tables()
    with pytest.warns(TableRangeWarning, match=r"sigma in \[30, 180\] deg.*psi in \[10, 180\] deg"):
        name = export_jsbsim(fs.default_aircraft(), tables, tmp_path, name="t")
    root = ET.parse(tmp_path / name / f"{name}.xml").getroot()
    assert root.tag == "fdm_config" and root.get("version") == "2.0"
    axes = [a.get("name") for a in root.iter("axis")]
    assert axes == ["X", "Y", "Z", "ROLL", "PITCH", "YAW"]
    assert len(list(root.iter("table"))) == 24  # 4 terms x 6 coefficients
    # an envelope inside the grid gives no warning; psi < 0 is covered by the mirror parities
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        export_jsbsim(
            fs.default_aircraft(),
            tables,
            tmp_path,
            name="u",
            sigma_range=np.radians([21, 29]),
            psi_range=np.radians([-9, 9]),
        )
    assert uncovered_range(tables, np.radians([20, 30]), np.radians([-10, 10])) == []


def test_export_refuses_another_planform_and_wrong_types(tmp_path):
    tables = random_tables(wing=vlm.delta_wing(2.0, rows=3))
    with pytest.raises(ValueError, match="span / chord"):
        export_jsbsim(fs.default_aircraft(), tables, tmp_path)
    with pytest.raises(TypeError, match="aero.Tables"):
        export_jsbsim(fs.default_aircraft(), {"sigma": 1}, tmp_path)


def fly_test_aircraft() -> fs.Aircraft:
    """The default aircraft ballasted for a centre of mass at 0.60 c (as far ahead of the attached
    tables' centre of pressure, 0.64 c, as the default's 0.57 c is of the separated one (0.60 c)), with
    a roll damper, at 1.1 kg/m^3: the fly-test's aircraft.

    On the attached 3-row tables the plain default aircraft's roll oscillation is unstable:
    from p0 = 0.3 rad/s it grows to 4 rad/s and leaves psi = +-30 deg after 2.6 s (flightsim,
    this start), so it leaves any affordable table within a few seconds.  A roll-damping
    increment Cl_p = -0.035 (per unit p b / 2V; the wing's own psi_dot term is -0.06) makes
    it nearly neutral: over 5 s the oscillation keeps going (p up to 0.5 rad/s) with psi
    within -2..4.3 deg and sigma 17.5 to 31 deg in the phugoid, inside a grid of sigma
    15..35 deg and psi 0..15 deg.  The density 1.1 kg/m^3 is flown in JSBSim at its standard
    altitude (1130 m).
    """
    ac = fs.default_aircraft(cg=0.60)
    return ac.replace(density=1.1, increments={**ac.increments, "Cl_p": -0.035})


def _products_aircraft():
    inertia = fs.aircraft.inertia_tensor(4.0e-3, 1.6e-2, 1.9e-2, Ixy=-5e-4, Ixz=8e-4, Iyz=6e-4)
    return fs.default_aircraft().replace(inertia=inertia, cg_z=0.01, controls={})


def test_mass_inertia_and_lengths_read_back_exactly(tmp_path):
    # JSBSim's SI factors are rounded (KG*M2 1.35594: 9e-5; M 3.2808399: 1.5e-9), so the file is in
    # its own units, converted with the exact definitions: reading them back gives the aircraft's
    aircraft = _products_aircraft()
    with pytest.warns(TableRangeWarning):
        name = export_jsbsim(aircraft, random_tables(wing=vlm.delta_wing(rows=3)), tmp_path, name="m")
    root = ET.parse(tmp_path / name / f"{name}.xml").getroot()
    mb, metrics = root.find("mass_balance"), root.find("metrics")

    def value(parent, tag, unit):
        e = parent.find(tag)
        assert e.get("unit") == unit, (tag, e.get("unit"))
        return float(e.text)

    I = aircraft.inertia
    expect = {"ixx": I[0, 0], "iyy": I[1, 1], "izz": I[2, 2], "ixy": -I[0, 1], "ixz": I[0, 2], "iyz": -I[1, 2]}
    for tag, v in expect.items():
        assert value(mb, tag, "SLUG*FT2") * SLUG_FT2 == pytest.approx(v, rel=1e-12)
    exact = Decimal("0.45359237") * Decimal("9.80665")  # lbf in N (lb in kg times g0)
    assert (LBF, SLUG, SLUG_FT2, SLUG_FT3) == tuple(
        float(x) for x in (exact, exact / Decimal("0.3048"), exact * Decimal("0.3048"), exact / Decimal("0.3048") ** 4)
    )
    assert value(mb, "emptywt", "LBS") / JSBSIM_SLUG_TO_LB * SLUG == pytest.approx(aircraft.mass, rel=1e-12)
    cg = mb.find("location")
    assert cg.get("unit") == "IN"
    assert float(cg.find("x").text) * INCH == pytest.approx(aircraft.cg * aircraft.chord, rel=1e-12)
    assert float(cg.find("z").text) * INCH == pytest.approx(-aircraft.cg_z, rel=1e-12)
    assert value(metrics, "wingarea", "FT2") * FT**2 == pytest.approx(aircraft.area, rel=1e-12)
    assert value(metrics, "wingspan", "FT") * FT == pytest.approx(aircraft.span, rel=1e-12)
    assert value(metrics, "chord", "FT") * FT == pytest.approx(aircraft.chord, rel=1e-12)


_MASS = _PRELUDE + textwrap.dedent("""
    pm = fdm.get_property_manager()
    if not fdm.load_model(cfg["model"]):
        sys.exit("load_model failed")
    bad = [n for n in cfg["record"] if not pm.hasNode(n)]
    if bad:
        sys.exit(f"unknown JSBSim properties {bad}")
    out = {}
    for h in cfg["altitudes_ft"]:
        fdm["ic/h-sl-ft"] = h
        fdm.run_ic()
        out[str(h)] = {n: fdm[n] for n in cfg["record"]}
    print(json.dumps(out))
""")


@pytest.mark.skipif(not HAVE_JSBSIM, reason="jsbsim is not installed (pip install jsbsim, or pip install -e .[test])")
def test_jsbsim_has_the_exact_mass_and_inertia_and_its_density_at_standard_altitude(tmp_path):
    aircraft = _products_aircraft()
    with pytest.warns(TableRangeWarning):
        name = export_jsbsim(aircraft, random_tables(wing=vlm.delta_wing(rows=3)), tmp_path / "aircraft", name="m")
    densities = [1.225, 1.2, 1.1, 0.9, 0.6, 0.4, 0.3648]
    alts = [standard_altitude(rho) for rho in densities]
    assert alts[0].geometric_m == pytest.approx(0.085, abs=0.005)  # JSBSim's sea level is 1.22501 kg/m^3
    record = [
        "atmosphere/rho-slugs_ft3",
        "position/h-sl-ft",
        "inertia/mass-slugs",
        *(f"inertia/i{a}-slugs_ft2" for a in ("xx", "yy", "zz", "xy", "xz", "yz")),
    ]
    out = _run_jsbsim(
        _MASS, {"root": str(tmp_path), "model": name, "record": record, "altitudes_ft": [a.geometric_ft for a in alts]}
    )
    for rho, alt in zip(densities, alts):
        d = out[str(alt.geometric_ft)]
        assert d["position/h-sl-ft"] == pytest.approx(alt.geometric_ft, rel=1e-9, abs=1e-6)
        # US 1976 with JSBSim's constants; the troposphere's 1.225 (1 - 2.25577e-5 h)^4.2559 is 1e-5 off
        assert d["atmosphere/rho-slugs_ft3"] * SLUG_FT3 == pytest.approx(rho, rel=1e-9)
        assert standard_density(alt.geometric_m) == pytest.approx(rho, rel=1e-12)
    d = out[str(alts[0].geometric_ft)]
    assert d["inertia/mass-slugs"] * SLUG == pytest.approx(aircraft.mass, rel=1e-12)
    I = aircraft.inertia
    # JSBSim reports the products as written: <ixy> = int x y dm, <ixz> = -int x z dm, <iyz> = int y z dm
    for a, v in {"xx": I[0, 0], "yy": I[1, 1], "zz": I[2, 2], "xy": -I[0, 1], "xz": I[0, 2], "yz": -I[1, 2]}.items():
        assert d[f"inertia/i{a}-slugs_ft2"] * SLUG_FT2 == pytest.approx(v, rel=1e-12), a


def test_standard_altitude_inverts_the_troposphere_and_refuses_outside_it():
    for h in (0.0, 500.0, 1130.0, 8000.0, 11000.0):
        rho = standard_density(h)
        alt = standard_altitude(rho)
        assert alt.geometric_m == pytest.approx(h, abs=1e-6)
        assert alt.geometric_ft == pytest.approx(alt.geometric_m / FT, rel=1e-15)
        assert alt.geopotential_m <= alt.geometric_m
    # the ISA formula, in geopotential altitude: 1e-5
    alt = standard_altitude(1.1)
    assert 1.225 * (1 - 2.25577e-5 * alt.geopotential_m) ** 4.2559 == pytest.approx(1.1, rel=2e-5)
    for bad in (1.3, 0.2, 0.0, -1.0, float("nan")):
        with pytest.raises(
            ValueError, match=r"density .* kg/m\^3 is outside JSBSim's standard troposphere: 0.3639.* to 1.225"
        ):
            standard_altitude(bad)
    with pytest.raises(ValueError, match="outside the troposphere"):
        standard_density(12000.0)


@pytest.mark.skipif(not HAVE_JSBSIM, reason="jsbsim is not installed (pip install jsbsim, or pip install -e .[test])")
def test_exported_aircraft_flies_in_jsbsim_as_flightsim_table_mode(tmp_path):
    """5 s of free flight in JSBSim and in flightsim's table mode agree along the whole history.

    Same aircraft (:func:`fly_test_aircraft`), tables (attached, 3-row delta, sigma 15..35
    deg, psi 0..15 deg), start (sigma 25 deg, psi 2 deg, 6.5 m/s, rolled 0.1 rad, p0 = 0.3
    rad/s, elevons -0.165 rad) and step (1 ms; RK4 in flightsim, Adams-Bashforth 4 in
    JSBSim).  The start altitude is where JSBSim's standard atmosphere has the aircraft's
    density (:func:`standard_altitude`); JSBSim's initial density must match it to 1e-4.
    u, v, w, p, q, r and the Euler angles are compared every 0.1 s.

    What differs, each bounded:

    * the loads at the same state: the same Eq. (1), increments and moment transfer, and
      bilinear tables on both sides (``interpolation="linear"``): equal to 1e-6 at the start;
    * mass and inertia: written in slug and slug ft^2 with the exact factors (read back to
      1e-12 in ``test_mass_inertia_and_lengths_read_back_exactly``; JSBSim's own KG*M2 factor
      made them 9e-5 small).  So the angular accelerations at the start agree to 1e-6;
    * the earth: JSBSim's WGS84 gravity and rotating earth move v_dot at the same state
      (normal gravity at 45 deg and 1.1 km is 3.9e-3 m/s^2 below g0, Coriolis 2 Omega V ~
      1e-3 m/s^2): at most 0.02 m/s after 5 s if nothing fed back; asserted below 5e-3 m/s^2;
    * density: JSBSim's changes with altitude (-1e-4 per m), flightsim's is constant; the
      flight descends and climbs a few metres (5 m net in 5 s), so 5e-4 in the loads.

    Tolerance: flightsim flies a second time with the last two changed as JSBSim has them
    (gravity g0 less the norm of the offset at the start, and the density JSBSim reached farthest
    from the aircraft's); the running maximum of that run's departure from the first, times
    3, plus 1e-3 (m/s, rad/s, rad: the integrators and the Coriolis terms the second run
    leaves out) is the tolerance at each sample.  An inertia 1 % off, or Cl_p -0.030 instead
    of -0.035 on one side, fails it by more than a factor 10.
    """
    wing = vlm.delta_wing(rows=3)
    tables = aero.build_tables(
        wing,
        np.radians([15.0, 20.0, 25.0, 30.0, 35.0]),
        np.radians([0.0, 5.0, 10.0, 15.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
    )
    aircraft = fly_test_aircraft()
    sigma_range, psi_range = np.radians([15.0, 35.0]), np.radians([-15.0, 15.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the flight stays in the grid: no range warning
        name = export_jsbsim(
            aircraft, tables, tmp_path / "aircraft", name="hialpha_delta", sigma_range=sigma_range, psi_range=psi_range
        )
    sigma, psi, speed, duration, dt, every = np.radians(25.0), np.radians(2.0), 6.5, 5.0, 1e-3, 100
    euler, omega = (0.1, 0.0, 0.0), (0.3, 0.0, 0.0)
    delta_e = -0.165  # trim deflection at 25 deg (docs/flightsim.md section 3)
    v0 = speed * np.array([np.cos(sigma), np.sin(sigma) * np.sin(psi), np.sin(sigma) * np.cos(psi)])
    altitude = standard_altitude(aircraft.density)
    ic = {
        "ic/h-sl-ft": altitude.geometric_ft,
        "ic/lat-geod-deg": 45.0,
        "ic/long-gc-deg": 0.0,
        "ic/u-fps": v0[0] / FT,
        "ic/v-fps": v0[1] / FT,
        "ic/w-fps": v0[2] / FT,
        "ic/phi-rad": euler[0],
        "ic/theta-rad": euler[1],
        "ic/psi-true-rad": euler[2],
        "ic/p-rad_sec": omega[0],
        "ic/q-rad_sec": omega[1],
        "ic/r-rad_sec": omega[2],
    }
    states = [
        "velocities/u-aero-fps",
        "velocities/v-aero-fps",
        "velocities/w-aero-fps",
        "velocities/p-aero-rad_sec",
        "velocities/q-aero-rad_sec",
        "velocities/r-aero-rad_sec",
        "attitude/phi-rad",
        "attitude/theta-rad",
        "attitude/psi-rad",
    ]
    record = states + [
        "atmosphere/rho-slugs_ft3",
        "position/h-sl-ft",
        *(f"accelerations/{a}dot-ft_sec2" for a in "uvw"),
        *(f"accelerations/{a}dot-rad_sec2" for a in "pqr"),
        "aero/hialpha/sigma-rad",
        "aero/hialpha/psi-rad",
        "forces/fbx-aero-lbs",
        "forces/fby-aero-lbs",
        "forces/fbz-aero-lbs",
        "moments/l-aero-lbsft",
        "moments/m-aero-lbsft",
        "moments/n-aero-lbsft",
    ]
    cfg = {
        "root": str(tmp_path),
        "model": name,
        "properties": list(JSBSIM_PROPERTIES),
        "dt": dt,
        "ic": ic,
        "set": {"hialpha/controls/delta_e-rad": delta_e, **INTEGRATORS},
        "duration": duration,
        "record": record,
        "every": every,
    }
    j = {k: np.array(v) for k, v in _run_jsbsim(_FLY, cfg).items()}
    # the same start: JSBSim's density is the aircraft's; its sigma, psi of R are those we set
    assert j["atmosphere/rho-slugs_ft3"][0] * SLUG_FT3 == pytest.approx(aircraft.density, rel=1e-4)
    r_ref = aircraft.r_cg_to_point_b(tables.moment_reference)
    v_ref = v0 + np.cross(omega, r_ref)
    assert j["aero/hialpha/sigma-rad"][0] == pytest.approx(np.arctan2(np.hypot(v_ref[1], v_ref[2]), v_ref[0]), abs=1e-9)
    assert j["aero/hialpha/psi-rad"][0] == pytest.approx(np.arctan2(v_ref[1], v_ref[2]), abs=1e-9)

    block = fs.TableAero(tables, aircraft, interpolation="linear")
    x0 = fs.FreeFlight.initial_state(
        speed, sigma, psi, euler=euler, omega_b=omega, position_e=(0, 0, -altitude.geometric_m)
    )
    # the loads at the start are the same numbers (Eq. 1, increments, moment transfer)
    loads = block.loads(0.0, v0, np.array(omega), np.array([delta_e, 0.0]))
    force_js = np.array([j[f"forces/fb{a}-aero-lbs"][0] for a in "xyz"]) * LBF
    moment_js = np.array([j[f"moments/{a}-aero-lbsft"][0] for a in "lmn"]) * LBF * FT
    np.testing.assert_allclose(force_js, loads.force_b, rtol=1e-6, atol=1e-6 * np.max(np.abs(loads.force_b)))
    np.testing.assert_allclose(moment_js, loads.moment_b, rtol=1e-6, atol=1e-6 * np.max(np.abs(loads.moment_b)))

    options = fs.IntegrationOptions(method="rk4", dt=dt)

    def history(ac, gravity):
        tr = fs.simulate(
            fs.FreeFlight(ac, gravity=gravity),
            fs.TableAero(tables, ac, interpolation="linear"),
            x0,
            duration,
            u=[delta_e, 0.0],
            options=options,
        )
        assert tr.success, tr.message
        k = np.arange(0, tr.time.size, every)
        assert np.allclose(tr.time[k], np.arange(k.size) * every * dt)
        return np.column_stack([tr.v_cg_b[k], tr.omega_b[k], *fs.rigid_body.euler_from_quaternion(tr.states[k, 6:10])])

    fs_hist = history(aircraft, fs.rigid_body.STANDARD_GRAVITY)
    js_hist = np.column_stack([j[n] * (FT if n.endswith("-fps") else 1.0) for n in states])
    # the earth model's acceleration offset at the start: JSBSim minus flightsim
    system = fs.system.FlightSystem(fs.FreeFlight(aircraft), block)
    x_dot = system.rhs(0.0, x0, np.array([delta_e, 0.0]))
    offset_v_dot = np.array([j[f"accelerations/{a}dot-ft_sec2"][0] for a in "uvw"]) * FT - x_dot[3:6]
    offset_omega_dot = np.array([j[f"accelerations/{a}dot-rad_sec2"][0] for a in "pqr"]) - x_dot[10:13]
    # same loads, mass and inertia: the angular accelerations agree to 1e-6 (the inertias 9e-5
    # small of JSBSim's KG*M2 factor would give 9e-5); the earth model moves v_dot
    # by less than 5e-3 m/s^2 (normal gravity at 45 deg and 1.1 km is 3.9e-3 below g0; Coriolis
    # 2 Omega V ~ 1e-3)
    assert np.all(np.abs(offset_omega_dot) <= 1e-6 * np.max(np.abs(x_dot[10:13]))), offset_omega_dot
    assert np.linalg.norm(offset_v_dot) < 5e-3, offset_v_dot
    # the bounded differences, flown in flightsim: gravity weaker by the offset's size, and the
    # density JSBSim reached farthest from the aircraft's
    rho_js = j["atmosphere/rho-slugs_ft3"] * SLUG_FT3
    rho_far = float(rho_js[np.argmax(np.abs(rho_js - aircraft.density))])
    bound_hist = history(
        aircraft.replace(density=rho_far), fs.rigid_body.STANDARD_GRAVITY - np.linalg.norm(offset_v_dot)
    )
    floor = 1e-3
    bound = np.maximum.accumulate(np.abs(bound_hist - fs_hist), axis=0)
    tolerance = 3.0 * bound + floor
    diff = np.abs(js_hist - fs_hist)
    diff[:, 6:] = np.abs(np.angle(np.exp(1j * (js_hist[:, 6:] - fs_hist[:, 6:]))))  # JSBSim's psi is in [0, 2 pi)
    fmt = {"float": "{:.2g}".format}
    print(
        "max |JSBSim - flightsim| (u v w m/s, p q r rad/s, phi theta psi rad):",
        np.array2string(diff.max(axis=0), formatter=fmt),
        "\ntolerance at the end:",
        np.array2string(tolerance[-1], formatter=fmt),
        "\nacceleration offset at the start:",
        offset_v_dot,
        offset_omega_dot,
    )
    assert np.all(diff <= tolerance), (diff / tolerance).max(axis=0)
    assert np.all(np.ptp(fs_hist[:, :6], axis=0) > 0.1)  # every state moved: the comparison is not vacuous


def test_missing_jsbsim_says_how_to_install_it(monkeypatch):
    from flightsim.jsbsim_export import import_jsbsim

    monkeypatch.setitem(sys.modules, "jsbsim", None)  # makes `import jsbsim` raise ImportError
    with pytest.raises(ImportError, match="pip install jsbsim"):
        import_jsbsim()


_ACCEL = _PRELUDE + textwrap.dedent("""
    if not fdm.load_model(cfg["model"]):
        sys.exit("load_model failed")
    fdm.set_dt(1e-3)
    for k, v in cfg["ic"].items():
        fdm[k] = v
    fdm.run_ic()  # evaluates the accelerations at the initial state without integrating
    print(json.dumps([fdm[f"accelerations/{a}dot-rad_sec2"] for a in "pqr"] + [fdm["atmosphere/rho-slugs_ft3"]]))
""")


@pytest.mark.skipif(not HAVE_JSBSIM, reason="jsbsim is not installed (pip install jsbsim, or pip install -e .[test])")
def test_products_of_inertia_give_jsbsim_the_same_angular_accelerations(tmp_path):
    # JSBSim's <ixz> is the tensor entry (-int x z dm) while <ixy>, <iyz> are int x y dm, int y z dm
    # (the opposite sign on ixz moves r_dot far beyond the tolerance).  At the same state the
    # angular accelerations agree to 1e-6 of the largest (what is left is the earth's rotation,
    # 7.3e-5 rad/s, in JSBSim's gyroscopic terms; with the inertia in KG*M2, JSBSim's rounded
    # factor would give 1e-4).
    tables = random_tables(wing=vlm.delta_wing(rows=3))
    aircraft = _products_aircraft().replace(cg_z=0.0)
    with pytest.warns(TableRangeWarning):
        name = export_jsbsim(aircraft, tables, tmp_path / "aircraft", name="products")
    sigma, psi, speed, omega = np.radians(25.0), np.radians(2.0), 6.5, (0.3, 0.1, 0.3)
    v0 = speed * np.array([np.cos(sigma), np.sin(sigma) * np.sin(psi), np.sin(sigma) * np.cos(psi)])
    ic = {
        "ic/h-sl-ft": 1000.0 / FT,
        "ic/lat-geod-deg": 45.0,
        "ic/u-fps": v0[0] / FT,
        "ic/v-fps": v0[1] / FT,
        "ic/w-fps": v0[2] / FT,
        "ic/p-rad_sec": omega[0],
        "ic/q-rad_sec": omega[1],
        "ic/r-rad_sec": omega[2],
    }
    *omega_dot_js, rho = _run_jsbsim(_ACCEL, {"root": str(tmp_path), "model": name, "ic": ic})
    aircraft = aircraft.replace(density=rho * SLUG_FT3)  # JSBSim's density at 1000 m
    x0 = fs.FreeFlight.initial_state(speed, sigma, psi, omega_b=omega, position_e=(0, 0, -1000.0))
    system = fs.system.FlightSystem(fs.FreeFlight(aircraft), fs.TableAero(tables, aircraft, interpolation="linear"))
    omega_dot_fs = system.rhs(0.0, x0, np.zeros(0))[10:13]
    print("angular accelerations, JSBSim - flightsim:", np.array(omega_dot_js) - omega_dot_fs)
    np.testing.assert_allclose(omega_dot_js, omega_dot_fs, atol=1e-6 * np.max(np.abs(omega_dot_fs)))


_SCRIPT = _PRELUDE + textwrap.dedent("""
    if not fdm.load_script(cfg["script"]):
        sys.exit("load_script failed")
    fdm.run_ic()
    start = {n: fdm[n] for n in cfg["read"]}
    while fdm.run():
        pass
    print(json.dumps({"start": start, "end": fdm["simulation/sim-time-sec"]}))
""")


@pytest.mark.skipif(not HAVE_JSBSIM, reason="jsbsim is not installed (pip install jsbsim, or pip install -e .[test])")
def test_exported_script_runs_the_aircraft_from_its_initial_conditions(tmp_path):
    """``export_jsbsim_script`` writes a root folder JSBSim runs as it is: the script loads,
    the initial body velocity, attitude and altitude are those asked for (the altitude where
    JSBSim's atmosphere has the aircraft's density), the four integrators are Adams-Bashforth
    4, the control input is set, and the run reaches its end time.  Bad arguments are refused
    before anything is written."""
    tables = random_tables(wing=vlm.delta_wing(rows=3))
    aircraft = fs.default_aircraft()
    sigma, psi, speed = np.radians(25.0), np.radians(2.0), 6.5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TableRangeWarning)
        script = export_jsbsim_script(
            aircraft,
            tables,
            tmp_path,
            name="glider",
            speed=speed,
            sigma=sigma,
            psi=psi,
            euler=(0.1, 0.05, 0.0),
            omega_b=(0.3, 0.0, 0.0),
            inputs={"delta_e": -0.2},
            duration=0.2,
            dt=1e-3,
        )
    assert script == str(tmp_path / "scripts" / "glider.xml")
    assert (tmp_path / "aircraft" / "glider" / "glider.xml").is_file()
    read = [
        "velocities/u-fps",
        "velocities/v-fps",
        "velocities/w-fps",
        "attitude/phi-rad",
        "attitude/theta-rad",
        "position/h-sl-ft",
        "hialpha/controls/delta_e-rad",
        *(f"simulation/integrator/{a}/{b}" for a in ("rate", "position") for b in ("rotational", "translational")),
    ]
    out = _run_jsbsim(_SCRIPT, {"root": str(tmp_path), "script": "scripts/glider.xml", "read": read})
    start = out["start"]
    v0 = speed * np.array([np.cos(sigma), np.sin(sigma) * np.sin(psi), np.sin(sigma) * np.cos(psi)]) / FT
    np.testing.assert_allclose([start[f"velocities/{a}-fps"] for a in "uvw"], v0, rtol=1e-9, atol=1e-9)
    assert (start["attitude/phi-rad"], start["attitude/theta-rad"]) == (pytest.approx(0.1), pytest.approx(0.05))
    assert start["position/h-sl-ft"] == pytest.approx(standard_altitude(aircraft.density).geometric_ft, abs=0.1)
    assert start["hialpha/controls/delta_e-rad"] == -0.2
    assert all(start[n] == 5 for n in read if n.startswith("simulation/integrator"))
    assert out["end"] == pytest.approx(0.2, abs=2e-3)
    with pytest.raises(ValueError, match="unknown control inputs"):
        export_jsbsim_script(aircraft, tables, tmp_path / "x", speed=speed, sigma=sigma, inputs={"flap": 0.1})
    with pytest.raises(ValueError, match="speed must be a positive number"):
        export_jsbsim_script(aircraft, tables, tmp_path / "x", speed=-1.0, sigma=sigma)
    assert not (tmp_path / "x").exists()
