"""Export an aircraft and its Eq. (1) tables to a JSBSim aircraft directory.

:func:`export_jsbsim` writes ``<folder>/<name>/<name>.xml`` (JSBSim ``fdm_config``
``version="2.0"``): metrics, mass balance, three structure ground contacts (apex and the
trailing-edge corners) and the aerodynamics.  Writing needs nothing beyond the standard
library; flying it needs ``pip install jsbsim`` (:func:`import_jsbsim`;
``tests/test_jsbsim.py`` flies one).  docs/interop.md explains the mapping; in short:

* **One definition of the Eq. (1) inputs** (:mod:`flightsim.airdata`, docs/flightsim.md
  section 4).  The file recomputes them each step with JSBSim functions, from JSBSim's own
  air-relative body velocity at the centre of mass (``velocities/u|v|w-aero-fps``) and
  body rates (``velocities/p|q|r-aero-rad_sec``): the velocity of the tables' moment
  reference point R, v_R = v_cg + omega x r_cg->R, then sigma = atan2(sqrt(v^2 + w^2), u),
  psi = atan2(v, w), sigma_dot = q cos psi - r sin psi, phi_dot = (q sin psi + r cos psi) /
  max(sin sigma, sin sigma_floor), psi_dot = p - phi_dot cos sigma, all times b / 2U_R.
  In JSBSim's angles (at the centre of mass, R = cg): sigma = acos(cos alpha cos beta) and
  psi = atan2(tan beta, sin alpha), from (u, v, w) = V (cos alpha cos beta, sin beta,
  sin alpha cos beta) = U (cos sigma, sin sigma sin psi, sin sigma cos psi).  It is not the
  identity: alpha = atan(tan sigma cos psi), beta = asin(sin sigma sin psi).
* **Tables.**  The static terms are JSBSim 2-D tables over those sigma and psi properties
  (``aero/hialpha/sigma-rad``, ``aero/hialpha/psi-rad``), the rate terms the same tables
  multiplied by the matching dimensionless rate properties.  The grid is completed to
  negative psi by the mirror parities (:meth:`aero.Tables.mirrored`).  JSBSim tables are
  bilinear, so flightsim's ``TableAero(..., interpolation="linear")`` is the same model.
* **Loads.**  Body axes X, Y, Z (forward, starboard, down) and ROLL, PITCH, YAW about the
  aerodynamic reference point ``AERORP`` placed at R; JSBSim moves them to the centre of
  mass exactly as flightsim does (M_cg = M_R + r_cg->R x F).  The wing's dynamic pressure
  uses U_R, as flightsim.  The aircraft's increments (fin, ``CD0``, controls) are about the
  centre of mass with its air data (beta = ``aero/beta-rad`` = asin(v/V), rates times
  ``aero/bi2vel`` = b/2V); their forces are applied at AERORP too, so the file adds the
  moment -(r_cg->R x F_inc) that cancels JSBSim's transfer.  Controls are properties
  ``hialpha/controls/<name>-rad`` (0 by default), set them from a script or a flight
  control system.
* **Out of range.**  JSBSim tables clamp (docs/traps.md): outside the grid the terms are
  those of its edge.  :func:`export_jsbsim` warns (:class:`TableRangeWarning`) naming the
  part of the envelope it is asked to cover (default: every sigma in [0, 180] deg and psi in
  [-180, 180] deg) that the grid does not cover.
* **Atmosphere and gravity** are JSBSim's (standard atmosphere, WGS84 gravity, rotating
  earth), not flightsim's constant density and flat earth; ``Aircraft.density`` is not
  written.  :func:`standard_altitude` gives the altitude at which JSBSim's standard
  atmosphere has a given density (the troposphere only), to start a flight there.

Units: the file is written in JSBSim's own units (FT, FT2, IN, LBS, SLUG*FT2, LBS/FT), each
converted here with the exact definitions (1 ft = 0.3048 m, 1 lb = 0.45359237 kg, g0 =
9.80665 m/s^2, so 1 slug ft^2 = 1.3558179483314004 kg m^2), because JSBSim's own factors
for SI units are rounded (KG*M2: 1.35594, 9e-5 off; M: 3.2808399, 1.5e-9 off; N/M: 14.5939).
``emptywt`` compensates JSBSim's slug-to-lb factor 32.174049 (1.4e-8 off) so that its mass
in slugs is exact.  Forces are lbf (qbar in psf times ft^2) and moments lbf ft.
"""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import dataclass
from xml.sax.saxutils import escape

import numpy as np

import aero
from vlm import COEFFICIENTS

from .aircraft import INCREMENT_VARIABLES, Aircraft
from .airdata import SIGMA_FLOOR

# Exact definitions (international foot and pound, standard gravity): SI per US unit.
FT = 0.3048  # m per ft
INCH = 0.0254  # m per in
LB = 0.45359237  # kg per lb (mass)
LBF = 4.4482216152605  # N per lbf: LB * 9.80665, exact
# the nearest doubles to the exact quotients (a product of the rounded factors is 1 ulp off)
SLUG = 14.593902937206364  # kg per slug: LBF / FT = 14.59390293720636483
SLUG_FT2 = 1.3558179483314004  # kg m^2 per slug ft^2: LBF * FT, exact
SLUG_FT3 = 515.3788183931962  # kg/m^3 per slug/ft^3: LBF / FT^4 = 515.37881839319620
#: JSBSim's own slug-to-lb factor (FGJSBBase::slugtolb; exact 32.17404855643...): its mass
#: is ``emptywt`` (lb) / 32.174049, so the file writes ``emptywt`` = mass (slug) * 32.174049.
JSBSIM_SLUG_TO_LB = 32.174049

# US 1976 standard atmosphere, troposphere, with JSBSim's constants (FGStandardAtmosphere:
# sea-level pressure 2116.228 psf, R* = 8.31432 J/(mol K), M_air = 28.9645 g/mol): T = T0 - L H
# in geopotential altitude H = r0 h / (r0 + h), rho = rho0 (T / T0)^(g0 / (R L) - 1).
_T0, _LAPSE, _P0 = 288.15, 0.0065, 2116.228 * LBF / FT**2  # K, K/m, Pa (101325.54)
_R_GAS = 8.31432 / 0.0289645  # J/(kg K)
_RHO0 = _P0 / (_R_GAS * _T0)  # 1.22501 kg/m^3
_EXPONENT = 9.80665 / (_R_GAS * _LAPSE) - 1.0  # 4.25590
_R0 = 6356766.0  # m, US 1976 earth radius for geopotential altitude (JSBSim: 20855531.5 ft)
TROPOPAUSE_M = 11000.0  # geopotential altitude of the tropopause, m
#: JSBSim's built-in properties the exported file reads (checked with hasNode by the tests).
JSBSIM_PROPERTIES = (
    "velocities/u-aero-fps",
    "velocities/v-aero-fps",
    "velocities/w-aero-fps",
    "velocities/p-aero-rad_sec",
    "velocities/q-aero-rad_sec",
    "velocities/r-aero-rad_sec",
    "atmosphere/rho-slugs_ft3",
    "aero/qbar-psf",
    "aero/beta-rad",
    "aero/bi2vel",
    "velocities/vt-fps",
    "metrics/Sw-sqft",
    "metrics/bw-ft",
    "metrics/cbarw-ft",
)
PREFIX = "aero/hialpha/"
_RATE_PROPERTY = {"sigma_dot": "sigma-dot-hat", "psi_dot": "psi-dot-hat", "phi_dot": "phi-dot-hat"}


class TableRangeWarning(UserWarning):
    """The exported tables do not cover the envelope JSBSim will be asked for; JSBSim clamps."""


def import_jsbsim():
    """Import the optional ``jsbsim`` package, or raise ImportError saying how to install it."""
    try:
        import jsbsim
    except ImportError:
        raise ImportError(
            "flying an exported aircraft needs JSBSim: `pip install jsbsim` (or `pip install -e .[test]`)"
        ) from None
    return jsbsim


# ---------------------------------------------------------------------------- atmosphere
@dataclass(frozen=True)
class StandardAltitude:
    """Where the standard atmosphere has a given density (:func:`standard_altitude`).

    Attributes
    ----------
    geometric_m, geometric_ft : float
        Geometric altitude above sea level (JSBSim's ``ic/h-sl-ft``), m and ft.  On the
        standard day this is also the pressure altitude JSBSim reports.
    geopotential_m : float
        Geopotential altitude, m (the US 1976 tables' argument).
    density : float
        The density asked for, kg/m^3.
    """

    geometric_m: float
    geometric_ft: float
    geopotential_m: float
    density: float


def standard_density(geometric_m: float) -> float:
    """US 1976 standard-atmosphere density, kg/m^3, at a geometric altitude in the troposphere, m.

    rho = rho0 (1 - L H / T0)^4.2559 with H = r0 h / (r0 + h) (rho0 = 1.22501 kg/m^3, L / T0 =
    2.25577e-5 /m, r0 = 6356.766 km), with JSBSim's constants: its standard atmosphere to
    1e-9 relative at 0 to 11 km (``tests/test_jsbsim.py``).
    """
    h = float(geometric_m)
    geopotential = _R0 * h / (_R0 + h)
    if not 0.0 <= geopotential <= TROPOPAUSE_M:
        raise ValueError(
            f"altitude {h!r} m is outside the troposphere (0 to {_R0 * TROPOPAUSE_M / (_R0 - TROPOPAUSE_M):.6g} m)"
        )
    return _RHO0 * (1.0 - _LAPSE * geopotential / _T0) ** _EXPONENT


def standard_altitude(density: float) -> StandardAltitude:
    """The altitude at which JSBSim's standard atmosphere has ``density`` (kg/m^3).

    Inverts :func:`standard_density` in the troposphere (sea level, rho = 1.22501 kg/m^3, to
    the tropopause at 11 km geopotential, 11.019 km geometric, rho = 0.36392 kg/m^3): fly the
    export there, at ``ic/h-sl-ft`` = ``geometric_ft``, to give JSBSim flightsim's constant
    density (``Aircraft.density``) at the start.  A density outside that range is a
    ValueError naming it and the range.
    """
    rho = float(density)
    low = _RHO0 * (1.0 - _LAPSE * TROPOPAUSE_M / _T0) ** _EXPONENT
    if not (math.isfinite(rho) and low <= rho <= _RHO0):
        raise ValueError(
            f"density {density!r} kg/m^3 is outside JSBSim's standard troposphere: "
            f"{low:.6g} (11 km) to {_RHO0:.6g} kg/m^3 (sea level)"
        )
    geopotential = _T0 / _LAPSE * (1.0 - (rho / _RHO0) ** (1.0 / _EXPONENT))
    geometric = _R0 * geopotential / (_R0 - geopotential)
    return StandardAltitude(
        geometric_m=geometric, geometric_ft=geometric / FT, geopotential_m=geopotential, density=rho
    )


# ---------------------------------------------------------------------------- range
def _uncovered(low, high, want_low, want_high):
    parts = []
    if want_low < low:
        parts.append((want_low, min(low, want_high)))
    if want_high > high:
        parts.append((max(high, want_low), want_high))
    return parts


def uncovered_range(tables: aero.Tables, sigma_range=(0.0, math.pi), psi_range=(-math.pi, math.pi)) -> list:
    """Parts of the (sigma, psi) envelope the tables' grid (mirrored to psi < 0) does not cover.

    Returns a list of human-readable strings in degrees (empty when covered).
    """
    t = tables.mirrored()
    out = []
    for name, grid, (lo, hi) in (("sigma", t.sigma, sigma_range), ("psi", t.psi, psi_range)):
        for a, b in _uncovered(float(grid[0]), float(grid[-1]), float(lo), float(hi)):
            out.append(
                f"{name} in [{math.degrees(a):.4g}, {math.degrees(b):.4g}] deg (grid "
                f"{math.degrees(grid[0]):.4g} to {math.degrees(grid[-1]):.4g} deg)"
            )
    return out


# ---------------------------------------------------------------------------- XML pieces
def _p(name):
    return f"<property>{name}</property>"


def _h(name):
    """A property of this export (``aero/hialpha/<name>``)."""
    return _p(PREFIX + name)


def _f(x) -> str:
    """A number as XML text (shortest exact repr, no -0.0)."""
    return repr(float(x) + 0.0)


def _v(x):
    return f"<value>{float(x)!r}</value>"


def _product(*items):
    return "<product>" + "".join(items) + "</product>"


def _sum(*items):
    return items[0] if len(items) == 1 else "<sum>" + "".join(items) + "</sum>"


def _table(values, sigma, psi):
    rows = ["          " + " ".join(f"{x!r}" for x in psi)]
    for i, s in enumerate(sigma):
        rows.append(f"  {s!r} " + " ".join(f"{float(v)!r}" for v in values[i]))
    return (
        "<table>"
        f'<independentVar lookup="row">{PREFIX}sigma-rad</independentVar>'
        f'<independentVar lookup="column">{PREFIX}psi-rad</independentVar>'
        "<tableData>\n" + "\n".join(rows) + "\n</tableData></table>"
    )


def _function(name, body, description=""):
    return (
        f'  <function name="{PREFIX}{name}">'
        + (f"<description>{escape(description)}</description>" if description else "")
        + body
        + "</function>"
    )


def _airdata_functions(r_ft, span_ft, sigma_floor):
    rx, _, rz = r_ft
    u, v, w = (_p(f"velocities/{c}-aero-fps") for c in "uvw")
    p, q, r = (_p(f"velocities/{c}-aero-rad_sec") for c in "pqr")
    sin_psi, cos_psi = f"<sin>{_h('psi-rad')}</sin>", f"<cos>{_h('psi-rad')}</cos>"
    f = [
        # v_R = v_cg + omega x r_cg->R, r = (rx, 0, rz) ft
        _function("uR-fps", _sum(u, _product(q, _v(rz))), "u of the moment reference point R, ft/s"),
        _function("vR-fps", _sum(v, _product(r, _v(rx)), _product(p, _v(-rz))), "v of R, ft/s"),
        _function("wR-fps", _sum(w, _product(q, _v(-rx))), "w of R, ft/s"),
        _function(
            "UR-fps",
            f"<sqrt>{_sum(*(_product(_h(n), _h(n)) for n in ('uR-fps', 'vR-fps', 'wR-fps')))}</sqrt>",
            "airspeed of R, ft/s",
        ),
        _function(
            "sigma-rad",
            f"<atan2><sqrt>{_sum(_product(_h('vR-fps'), _h('vR-fps')), _product(_h('wR-fps'), _h('wR-fps')))}"
            f"</sqrt>{_h('uR-fps')}</atan2>",
            "sigma = atan2(sqrt(v^2 + w^2), u) of R",
        ),
        _function("psi-rad", f"<atan2>{_h('vR-fps')}{_h('wR-fps')}</atan2>", "psi = atan2(v, w) of R"),
        _function("b2U-sec", f"<quotient>{_v(span_ft / 2)}{_h('UR-fps')}</quotient>", "b / 2U_R, s"),
        _function(
            "sigma-dot-hat",
            _product(_sum(_product(q, cos_psi), _product(_v(-1), r, sin_psi)), _h("b2U-sec")),
            "(q cos psi - r sin psi) b/2U",
        ),
        _function(
            "phi-dot-hat",
            _product(
                f"<quotient>{_sum(_product(q, sin_psi), _product(r, cos_psi))}"
                f"<max><sin>{_h('sigma-rad')}</sin>{_v(math.sin(sigma_floor))}</max></quotient>",
                _h("b2U-sec"),
            ),
            "(q sin psi + r cos psi) / max(sin sigma, sin sigma_floor) b/2U",
        ),
        _function(
            "psi-dot-hat",
            _sum(_product(p, _h("b2U-sec")), _product(_v(-1), _h("phi-dot-hat"), f"<cos>{_h('sigma-rad')}</cos>")),
            "p b/2U - phi_dot_hat cos sigma",
        ),
        _function(
            "qbarR-psf",
            _product(_v(0.5), _p("atmosphere/rho-slugs_ft3"), _h("UR-fps"), _h("UR-fps")),
            "dynamic pressure of R, psf",
        ),
    ]
    return f


def _coefficient_functions(tables, aircraft):
    """Wing coefficient C_k (Eq. 1 over the tables) and increment coefficients dC_k, per k."""
    t = tables.mirrored()
    sigma, psi = [float(x) for x in t.sigma], [float(x) for x in t.psi]
    funcs = []
    for k in COEFFICIENTS:
        terms = [_table(t.static[k], sigma, psi)]
        for term, prop in _RATE_PROPERTY.items():
            terms.append(_product(_h(prop), _table(t.term(term)[k], sigma, psi)))
        funcs.append(_function(f"{k}-wing", _sum(*terms), f"Eq. 1: {k} of the wing about R"))
    inc = aircraft.increments
    variables = {
        "beta": _p("aero/beta-rad"),
        "p": _product(_p("velocities/p-aero-rad_sec"), _p("aero/bi2vel")),
        "q": _product(_p("velocities/q-aero-rad_sec"), _p("aero/bi2vel")),
        "r": _product(_p("velocities/r-aero-rad_sec"), _p("aero/bi2vel")),
    }
    for k in COEFFICIENTS:
        items = [_v(0.0)]
        items += [_product(_v(inc[f"{k}_{x}"]), variables[x]) for x in INCREMENT_VARIABLES if inc.get(f"{k}_{x}", 0.0)]
        items += [
            _product(_v(d[k]), _p(f"hialpha/controls/{n}-rad")) for n, d in aircraft.controls.items() if d.get(k, 0.0)
        ]
        funcs.append(_function(f"d{k}", _sum(*items), f"increment of {k} about the centre of mass"))
    # increment force coefficients along body x, y, z (CD0 along -v_cg / V)
    cd0 = float(inc.get("CD0", 0.0))
    for axis, k, sign, vel in (("x", "CX", 1.0, "u"), ("y", "CY", 1.0, "v"), ("z", "CN", -1.0, "w")):
        drag = _product(_v(-cd0), f"<quotient>{_p(f'velocities/{vel}-aero-fps')}{_p('velocities/vt-fps')}</quotient>")
        funcs.append(
            _function(
                f"f{axis}-inc",
                _sum(_product(_v(sign), _h(f"d{k}")), drag),
                f"increment force along {axis}_B / (qbar S)",
            )
        )
    return funcs


def _axis(name, body):
    return f'    <axis name="{name}"><function name="{PREFIX}{name.lower()}-total">{body}</function></axis>'


# ---------------------------------------------------------------------------- export
def export_jsbsim(
    aircraft: Aircraft,
    tables: aero.Tables,
    folder,
    *,
    name: str | None = None,
    sigma_range=(0.0, math.pi),
    psi_range=(-math.pi, math.pi),
    sigma_floor: float = SIGMA_FLOOR,
) -> str:
    """Write a JSBSim aircraft directory for ``aircraft`` flying on ``tables``.

    Parameters
    ----------
    aircraft : flightsim.Aircraft
        Mass, inertia, reference geometry, centre of mass and increments.
    tables : aero.Tables
        The Eq. (1) tables of the aircraft's wing (sigma >= 0; psi >= 0 grids are mirrored).
    folder : path-like
        Aircraft root: the file is ``folder/<name>/<name>.xml`` (JSBSim's aircraft path).
    name : str, optional
        Model name (default: the aircraft's name, made file-safe).
    sigma_range, psi_range : (float, float)
        Envelope, rad, the file should cover; the part the grid misses is named in a
        :class:`TableRangeWarning` (JSBSim clamps there).  Default: all of sigma in [0, pi]
        and psi in [-pi, pi], which no finite grid covers.
    sigma_floor : float
        As in :func:`flightsim.airdata.eq1_inputs_sym`, rad.

    Returns
    -------
    str
        The model name (for ``FGFDMExec.load_model``).
    """
    if not isinstance(aircraft, Aircraft):
        raise TypeError(f"aircraft must be a flightsim.Aircraft, got {type(aircraft).__name__}")
    if not isinstance(tables, aero.Tables):
        raise TypeError(f"tables must be aero.Tables, got {type(tables).__name__}")
    if tables.sigma[0] < 0:
        raise ValueError("tables with sigma < 0 (signed sigma) are not supported by the JSBSim export")
    wing = tables.wing
    for label, a, t in (
        ("span / chord", aircraft.span / aircraft.chord, float(wing["span"]) / float(wing["root_chord"])),
        ("area / chord^2", aircraft.area / aircraft.chord**2, float(wing["area"]) / float(wing["root_chord"]) ** 2),
    ):
        if not math.isclose(a, t, rel_tol=1e-9):
            raise ValueError(f"the aircraft's {label} = {a:.6g} differs from the tables' wing ({t:.6g})")
    missing = uncovered_range(tables, sigma_range, psi_range)
    if missing:
        warnings.warn(
            "JSBSim tables clamp: the exported grid does not cover "
            + "; ".join(missing)
            + " (the terms there are those of the grid's edge)",
            TableRangeWarning,
            stacklevel=2,
        )
    name = name or "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in aircraft.name) or "aircraft"
    ac = aircraft
    c, b = ac.chord, ac.span
    r_ft = ac.r_cg_to_point_b(tables.moment_reference) / FT
    rx, _, rz = r_ft
    x_ref = tables.moment_reference * c  # structural frame: x aft of the apex, z up, metres
    I = ac.inertia
    qs_w = (_h("qbarR-psf"), _p("metrics/Sw-sqft"))
    qs_c = (_p("aero/qbar-psf"), _p("metrics/Sw-sqft"))
    # JSBSim moves forces at AERORP to the cg; cancel that for the increments: M += -(r x F_inc)
    corr = {
        "ROLL": _product(_v(rz), _h("fy-inc")),
        "PITCH": _sum(_product(_v(-rz), _h("fx-inc")), _product(_v(rx), _h("fz-inc"))),
        "YAW": _product(_v(-rx), _h("fy-inc")),
    }
    axes = [
        _axis("X", _sum(_product(*qs_w, _h("CX-wing")), _product(*qs_c, _h("fx-inc")))),
        _axis("Y", _sum(_product(*qs_w, _h("CY-wing")), _product(*qs_c, _h("fy-inc")))),
        _axis("Z", _sum(_product(_v(-1), *qs_w, _h("CN-wing")), _product(*qs_c, _h("fz-inc")))),
        _axis(
            "ROLL",
            _sum(
                _product(*qs_w, _p("metrics/bw-ft"), _h("Cl-wing")),
                _product(*qs_c, _p("metrics/bw-ft"), _h("dCl")),
                _product(*qs_c, corr["ROLL"]),
            ),
        ),
        _axis(
            "PITCH",
            _sum(
                _product(*qs_w, _p("metrics/cbarw-ft"), _h("Cm-wing")),
                _product(*qs_c, _p("metrics/cbarw-ft"), _h("dCm")),
                _product(*qs_c, corr["PITCH"]),
            ),
        ),
        _axis(
            "YAW",
            _sum(
                _product(*qs_w, _p("metrics/bw-ft"), _h("Cn-wing")),
                _product(*qs_c, _p("metrics/bw-ft"), _h("dCn")),
                _product(*qs_c, corr["YAW"]),
            ),
        ),
    ]
    k_spring = 200.0 * ac.mass * 9.80665 / c  # N/m: static deflection ~ c / 600 per contact
    k_damp = 2.0 * math.sqrt(k_spring * ac.mass)
    contacts = "".join(
        f'<contact type="STRUCTURE" name="{n}"><location unit="IN"><x>{_f(x / INCH)}</x><y>{_f(y / INCH)}</y>'
        f"<z>0.0</z></location><static_friction>0.8</static_friction><dynamic_friction>0.5</dynamic_friction>"
        f'<spring_coeff unit="LBS/FT">{_f(k_spring * FT / LBF)}</spring_coeff>'
        f'<damping_coeff unit="LBS/FT/SEC">{_f(k_damp * FT / LBF)}</damping_coeff></contact>\n'
        for n, x, y in (("APEX", 0.0, 0.0), ("LEFT_TIP", c, -b / 2), ("RIGHT_TIP", c, b / 2))
    )
    controls = "".join(f'  <property value="0">hialpha/controls/{escape(n)}-rad</property>\n' for n in ac.controls)
    xml = (
        f"""<?xml version="1.0"?>
<!-- Written by flightsim.jsbsim_export (hialpha {escape(str(tables.version))}): {escape(ac.name)} on the
     Tobak-Schiff tables (docs/interop.md).  sigma, psi and the Eq. (1) rates are recomputed from
     JSBSim's velocities and body rates as in flightsim.airdata; tables clamp outside the grid
     sigma {math.degrees(tables.sigma[0]):.4g}..{math.degrees(tables.sigma[-1]):.4g} deg,
     |psi| <= {math.degrees(np.max(np.abs(tables.psi))):.4g} deg. -->
<fdm_config name="{escape(name)}" version="2.0" release="ALPHA">
 <fileheader><author>hialpha flightsim.jsbsim_export</author><description>{escape(ac.name)}</description></fileheader>
 <metrics>
  <wingarea unit="FT2">{_f(ac.area / FT**2)}</wingarea><wingspan unit="FT">{_f(b / FT)}</wingspan><chord unit="FT">{_f(c / FT)}</chord>
  <location name="AERORP" unit="IN"><x>{_f(x_ref / INCH)}</x><y>0.0</y><z>0.0</z></location>
  <location name="EYEPOINT" unit="IN"><x>{_f(x_ref / INCH)}</x><y>0.0</y><z>0.0</z></location>
  <location name="VRP" unit="IN"><x>0.0</x><y>0.0</y><z>0.0</z></location>
 </metrics>
 <mass_balance>
  <ixx unit="SLUG*FT2">{_f(I[0, 0] / SLUG_FT2)}</ixx><iyy unit="SLUG*FT2">{_f(I[1, 1] / SLUG_FT2)}</iyy><izz unit="SLUG*FT2">{_f(I[2, 2] / SLUG_FT2)}</izz>
  <ixy unit="SLUG*FT2">{_f(-I[0, 1] / SLUG_FT2)}</ixy><ixz unit="SLUG*FT2">{_f(I[0, 2] / SLUG_FT2)}</ixz><iyz unit="SLUG*FT2">{_f(-I[1, 2] / SLUG_FT2)}</iyz>
  <emptywt unit="LBS">{_f(ac.mass / SLUG * JSBSIM_SLUG_TO_LB)}</emptywt>
  <location name="CG" unit="IN"><x>{_f(ac.cg * c / INCH)}</x><y>0.0</y><z>{_f(-ac.cg_z / INCH)}</z></location>
 </mass_balance>
 <ground_reactions>
{contacts} </ground_reactions>
 <propulsion/>
 <aerodynamics>
{controls}"""
        + "\n".join(_airdata_functions(r_ft, b / FT, sigma_floor) + _coefficient_functions(tables, ac) + axes)
        + """
 </aerodynamics>
</fdm_config>
"""
    )
    path = os.path.join(os.fspath(folder), name)
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, name + ".xml"), "w") as fh:
        fh.write(xml)
    return name


#: JSBSim's integrator code for Adams-Bashforth 4 (``simulation/integrator/*/*``): with it
#: JSBSim follows flightsim's RK4 at 1 ms to about 1e-3 rad/s in roll rate over 5 s
#: (docs/interop.md); JSBSim's defaults do not.
ADAMS_BASHFORTH_4 = 5


def export_jsbsim_script(
    aircraft: Aircraft,
    tables: aero.Tables,
    root,
    *,
    speed: float,
    sigma: float,
    psi: float = 0.0,
    euler=(0.0, 0.0, 0.0),
    omega_b=(0.0, 0.0, 0.0),
    inputs=None,
    duration: float = 5.0,
    dt: float = 1e-3,
    latitude_deg: float = 45.0,
    name: str | None = None,
    **export_options,
) -> str:
    """Write a JSBSim root folder that flies the aircraft as exported: ``JSBSim --root=<root>
    --script=scripts/<name>.xml``.

    ``root/aircraft/<name>/<name>.xml`` is :func:`export_jsbsim`'s file (``export_options``
    go to it); beside it ``<name>_init.xml`` holds the initial conditions, and
    ``root/scripts/<name>.xml`` the run: ``duration`` s at ``dt`` s with every integrator
    set to :data:`ADAMS_BASHFORTH_4` and the control inputs (``inputs``: name -> rad) set.

    The start, as :meth:`flightsim.FreeFlight.initial_state`: airspeed ``speed`` (m/s) of
    the centre of mass at the angles ``sigma``, ``psi`` (rad; body velocity V (cos sigma,
    sin sigma sin psi, sin sigma cos psi)), attitude ``euler`` (roll, pitch, yaw; rad), body
    rates ``omega_b`` (rad/s), at ``latitude_deg`` and at the altitude where JSBSim's
    standard atmosphere has the aircraft's density (:func:`standard_altitude`).  Returns the
    path of the script.
    """
    for label, v in (("speed", speed), ("duration", duration), ("dt", dt)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{label} must be a positive number, got {v!r}")
    values = [sigma, psi, *euler, *omega_b, latitude_deg]
    if len(values) != 9 or not all(isinstance(v, (int, float, np.floating)) and math.isfinite(v) for v in values):
        raise ValueError(
            f"sigma, psi, euler (3), omega_b (3) and latitude_deg must be finite numbers, got "
            f"sigma={sigma!r}, psi={psi!r}, euler={euler!r}, omega_b={omega_b!r}, latitude_deg={latitude_deg!r}"
        )
    inputs = dict(inputs or {})
    unknown = sorted(set(inputs) - set(aircraft.control_names))
    if unknown:
        raise ValueError(f"unknown control inputs {unknown}; the aircraft's are {list(aircraft.control_names)}")
    root = os.fspath(root)
    name = export_jsbsim(aircraft, tables, os.path.join(root, "aircraft"), name=name, **export_options)
    u, v, w = speed * np.array([math.cos(sigma), math.sin(sigma) * math.sin(psi), math.sin(sigma) * math.cos(psi)])
    altitude = standard_altitude(aircraft.density)
    ic = [
        ("ubody", "FT/SEC", u / FT),
        ("vbody", "FT/SEC", v / FT),
        ("wbody", "FT/SEC", w / FT),
        ("latitude", "DEG", latitude_deg),
        ("longitude", "DEG", 0.0),
        *((k, "RAD", a) for k, a in zip(("phi", "theta", "psi"), euler)),
        ("altitude", "FT", altitude.geometric_ft),
        *((k, "RAD/SEC", r) for k, r in zip("pqr", omega_b)),
    ]
    with open(os.path.join(root, "aircraft", name, f"{name}_init.xml"), "w") as fh:
        fh.write(
            f'<?xml version="1.0"?>\n<initialize name="{name}_init">\n'
            + "".join(f'  <{k} unit="{unit}">{_f(x)}</{k}>\n' for k, unit, x in ic)
            + "</initialize>\n"
        )
    settings = [
        (f"simulation/integrator/{a}/{b}", ADAMS_BASHFORTH_4)
        for a in ("rate", "position")
        for b in ("rotational", "translational")
    ]
    settings += [(f"hialpha/controls/{k}-rad", float(x)) for k, x in inputs.items()]
    os.makedirs(os.path.join(root, "scripts"), exist_ok=True)
    script = os.path.join(root, "scripts", f"{name}.xml")
    with open(script, "w") as fh:
        fh.write(
            f'<?xml version="1.0"?>\n<runscript name="{escape(name)} from flightsim">\n'
            f'  <use aircraft="{name}" initialize="{name}_init"/>\n'
            f'  <run start="0.0" end="{_f(duration)}" dt="{_f(dt)}">\n'
            + "".join(f'    <property value="{_f(x)}">{p}</property>\n' for p, x in settings)
            + "  </run>\n</runscript>\n"
        )
    return script
