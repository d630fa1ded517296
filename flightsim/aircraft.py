"""The aircraft: mass properties, reference geometry, centre of mass and coefficient increments.

Body axes B (docs/conventions.md): x forward along the root chord, y to starboard, z down.
Positions on the wing are given as in ``aero`` and ``vlm``: x / c aft of the apex on the root
chord (the tables' ``moment_reference`` uses the same measure).

The flat-plate aerodynamics of the tables and of the vortex-lattice method give no side
force, yawing moment or friction drag (docs/conventions.md), so free flight needs a
fin and friction drag, and control needs effectors.  They enter as **coefficient
increments about the centre of mass**, linear in the air data of the centre of mass and in
the control inputs (docs/flightsim.md section 3)::

    beta = asin(v / V),  p_hat, q_hat, r_hat = (p, q, r) b / 2V        (V = |v_cg_b|)
    dC_k = sum_x C_k_x x + sum_j C_k,j u_j     x in (beta, p, q, r),  u_j in rad
    F_b += qbar S (dCX, dCY, -dCN) - qbar S CD0 v_cg_b / V
    M_b += qbar S (b dCl, c dCm, b dCn)                                  (qbar = rho V^2 / 2)

All three rates are made dimensionless with b / 2V, as the project's Eq. (1) rates.

:func:`default_aircraft` describes a plausible free-flying model of the paper's delta wing
(numbers and their derivation in its docstring and docs/flightsim.md section 3).
:meth:`Aircraft.from_toml` reads the same data from a TOML file (keys with their units).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from types import MappingProxyType

import casadi as ca
import numpy as np

from vlm import _checks

from vlm import COEFFICIENTS

from .rigid_body import cross

#: Air-data variables an increment may multiply (rates dimensionless with b / 2V).
INCREMENT_VARIABLES = ("beta", "p", "q", "r")
#: Every increment name: "CD0" (friction drag along -v) and "<coefficient>_<variable>".
INCREMENT_NAMES = ("CD0",) + tuple(f"{k}_{x}" for k in COEFFICIENTS for x in INCREMENT_VARIABLES)


# ---------------------------------------------------------------------------- inertia
def inertia_tensor(Ixx, Iyy, Izz, Ixy=0.0, Ixz=0.0, Iyz=0.0) -> np.ndarray:
    """Inertia tensor (3, 3), kg m^2, from moments and products of inertia in body axes.

    Products are the integrals Ixy = int x y dm, Ixz = int x z dm, Iyz = int y z dm, so the
    tensor is [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]] (the usual aircraft
    convention: a positive Ixz for a nose-down principal axis).
    """
    return np.array([[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]], dtype=float) + 0.0  # no -0.0


def check_inertia(inertia) -> np.ndarray:
    """Validate an inertia tensor: finite, symmetric, positive definite, triangle inequality.

    Returns it as a read-only float array; raises ValueError naming what is wrong.
    """
    try:
        a = np.array(inertia, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"inertia must be a 3 x 3 array of numbers (kg m^2), got {inertia!r}") from None
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"inertia must be a finite 3 x 3 array (kg m^2), got shape {a.shape}")
    scale = np.max(np.abs(a))
    if scale == 0 or not np.allclose(a, a.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f"inertia tensor must be symmetric and non-zero, got {a.tolist()}")
    a = 0.5 * (a + a.T)
    moments = np.linalg.eigvalsh(a)
    if moments[0] <= 1e-12 * scale:
        raise ValueError(f"inertia tensor is not positive definite: principal moments {moments.tolist()} kg m^2")
    tol = 1e-9 * moments[-1]
    if moments[0] + moments[1] < moments[2] - tol:
        raise ValueError(
            "inertia violates the triangle inequality: principal moments "
            f"{moments[0]:.6g} + {moments[1]:.6g} < {moments[2]:.6g} kg m^2 (no rigid body has this inertia)"
        )
    a.setflags(write=False)
    return a


# ---------------------------------------------------------------------------- validation
def _number(name, value, unit, positive=False, low=None, high=None):
    return _checks.real(name, value, 0.0 if positive else low, high, low_open=positive, what=f" ({unit})")


def _unknown(kind, key, known):
    return ValueError(f"unknown {kind} {key!r}{_checks.suggestion(key, known)}; known: {', '.join(known)}")


@dataclass(frozen=True, eq=False)
class Aircraft:
    """A rigid aircraft built around a flat wing.

    Attributes
    ----------
    name : str
    mass : float
        kg.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass, body axes, kg m^2 (:func:`inertia_tensor`).
    area, span, chord : float
        Reference area S (m^2), span b (m) and root chord c (m) of the coefficients.
    cg : float
        Centre of mass, x / c aft of the apex on the root chord.
    cg_z : float
        Centre of mass below the wing plane (along +z_B), m.
    density : float
        Air density, kg/m^3 (constant).
    increments : mapping of str -> float
        Coefficient increments about the centre of mass (:data:`INCREMENT_NAMES`): ``CD0``
        (drag along -v) and ``<coefficient>_<variable>`` per rad of beta or per unit rate
        (rate b / 2V).  Missing names are 0.
    controls : mapping of str -> mapping of str -> float
        Control inputs, in order: name -> {coefficient: increment per rad of input}, about the
        centre of mass.  The names are the inputs u of the simulator.
    """

    name: str = "aircraft"
    mass: float = 1.0
    inertia: np.ndarray = field(default_factory=lambda: np.eye(3))
    area: float = 0.25
    span: float = 0.5
    chord: float = 1.0
    cg: float = 0.5
    cg_z: float = 0.0
    density: float = 1.225
    increments: dict = field(default_factory=dict)
    controls: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")
        object.__setattr__(self, "mass", _number("mass", self.mass, "kg", positive=True))
        object.__setattr__(self, "inertia", check_inertia(self.inertia))
        for key, unit in (("area", "m^2"), ("span", "m"), ("chord", "m"), ("density", "kg/m^3")):
            object.__setattr__(self, key, _number(key, getattr(self, key), unit, positive=True))
        object.__setattr__(self, "cg", _number("cg", self.cg, "x/c aft of the apex", low=-10.0, high=10.0))
        object.__setattr__(self, "cg_z", _number("cg_z", self.cg_z, "m"))
        if not isinstance(self.increments, dict | MappingProxyType):
            raise TypeError(f"increments must be a mapping name -> value, got {type(self.increments).__name__}")
        inc = {}
        for key, value in self.increments.items():
            if key not in INCREMENT_NAMES:
                raise _unknown("increment", key, INCREMENT_NAMES)
            inc[key] = _number(f"increment {key}", value, "per rad or per unit rate b/2V")
        if inc.get("CD0", 0.0) < 0:
            raise ValueError(f"increment CD0 (friction drag) must be >= 0, got {inc['CD0']!r}")
        object.__setattr__(self, "increments", MappingProxyType(inc))
        if not isinstance(self.controls, dict | MappingProxyType):
            raise TypeError(
                f"controls must be a mapping name -> {{coefficient: value}}, got {type(self.controls).__name__}"
            )
        controls = {}
        for name, derivs in self.controls.items():
            if not (isinstance(name, str) and name.isidentifier()):
                raise ValueError(f"control names must be identifiers, got {name!r}")
            if not isinstance(derivs, dict | MappingProxyType):
                raise TypeError(f"controls[{name!r}] must map coefficient names to increments per rad, got {derivs!r}")
            d = {}
            for k, value in derivs.items():
                if k not in COEFFICIENTS:
                    raise _unknown(f"coefficient of control {name!r}", k, COEFFICIENTS)
                d[k] = _number(f"controls[{name!r}][{k!r}]", value, "per rad")
            controls[name] = MappingProxyType(d)
        object.__setattr__(self, "controls", MappingProxyType(controls))

    # ------------------------------------------------------------------ description
    @property
    def control_names(self) -> tuple:
        """Names of the control inputs u, in order (rad)."""
        return tuple(self.controls)

    def replace(self, **changes) -> Aircraft:
        """A copy with some attributes changed (validated again)."""
        return replace(self, **changes)

    def r_cg_to_point_b(self, x_aft_of_apex: float) -> np.ndarray:
        """Vector from the centre of mass to the root-chord point at ``x_aft_of_apex`` (x/c), B, m."""
        return np.array([(self.cg - float(x_aft_of_apex)) * self.chord, 0.0, -self.cg_z])

    def principal_moments(self) -> np.ndarray:
        """Principal moments of inertia, ascending, kg m^2."""
        return np.linalg.eigvalsh(self.inertia)

    def to_dict(self) -> dict:
        """The TOML layout of :meth:`from_dict` (keys with units)."""
        I = self.inertia
        return {
            "name": self.name,
            "mass_kg": self.mass,
            "density_kg_m3": self.density,
            "area_m2": self.area,
            "span_m": self.span,
            "chord_m": self.chord,
            "cg_aft_of_apex_c": self.cg,
            "cg_below_wing_m": self.cg_z,
            "inertia_kg_m2": {
                "Ixx": float(I[0, 0]),
                "Iyy": float(I[1, 1]),
                "Izz": float(I[2, 2]),
                "Ixy": float(-I[0, 1]) + 0.0,
                "Ixz": float(-I[0, 2]) + 0.0,
                "Iyz": float(-I[1, 2]) + 0.0,
            },
            "increments": dict(self.increments),
            "controls": {n: dict(d) for n, d in self.controls.items()},
        }

    def to_toml(self) -> str:
        """TOML text that :meth:`from_toml` reads back to an equal aircraft."""
        d = self.to_dict()
        lines = [f"name = {_toml_str(d['name'])}"]
        lines += [
            f"{k} = {d[k]!r}"
            for k in ("mass_kg", "density_kg_m3", "area_m2", "span_m", "chord_m", "cg_aft_of_apex_c", "cg_below_wing_m")
        ]
        lines += ["", "[inertia_kg_m2]"] + [f"{k} = {v!r}" for k, v in d["inertia_kg_m2"].items()]
        lines += ["", "[increments]"] + [f"{k} = {v!r}" for k, v in d["increments"].items()]
        for n, derivs in d["controls"].items():
            lines += ["", f"[controls.{n}]"] + [f"{k} = {v!r}" for k, v in derivs.items()]
        return "\n".join(lines) + "\n"

    def __reduce__(self):
        # mapping proxies do not pickle: rebuild from the data (sweeps send aircraft to workers)
        return Aircraft.from_dict, (self.to_dict(), "pickled aircraft")

    def same_as(self, other: Aircraft) -> bool:
        """True when ``other`` holds the same data."""
        return isinstance(other, Aircraft) and self.to_dict() == other.to_dict()

    # ------------------------------------------------------------------ files
    @classmethod
    def from_dict(cls, data: dict, source: str = "aircraft data") -> Aircraft:
        """An aircraft from the TOML layout (see docs/flightsim.md section 3 and :meth:`to_dict`).

        Top-level keys: ``mass_kg``, ``area_m2``, ``span_m``, ``chord_m``,
        ``cg_aft_of_apex_c`` and the table ``[inertia_kg_m2]`` (``Ixx``, ``Iyy``, ``Izz``,
        optional ``Ixy``, ``Ixz``, ``Iyz``) are required; ``name``, ``cg_below_wing_m``
        (default 0), ``density_kg_m3`` (default 1.225) and the tables ``[increments]`` and
        ``[controls.<name>]`` (default none) are optional.  Unknown or missing keys and bad
        values raise ValueError, values of the wrong type TypeError, naming the key and
        ``source``.
        """
        top = {
            "name": "name",
            "mass_kg": "mass",
            "density_kg_m3": "density",
            "area_m2": "area",
            "span_m": "span",
            "chord_m": "chord",
            "cg_aft_of_apex_c": "cg",
            "cg_below_wing_m": "cg_z",
        }
        required = ("mass_kg", "area_m2", "span_m", "chord_m", "cg_aft_of_apex_c", "inertia_kg_m2")
        tables = ("inertia_kg_m2", "increments", "controls")
        if not isinstance(data, dict):
            raise TypeError(f"{source}: expected a table of aircraft data, got {type(data).__name__}")
        known = tuple(top) + tables
        for key in data:
            if key not in known:
                raise ValueError(f"{source}: " + str(_unknown("key", key, known)))
        missing = [k for k in required if k not in data]
        if missing:
            raise ValueError(f"{source}: missing required key(s) {missing}")
        kwargs = {attr: data[key] for key, attr in top.items() if key in data}
        given = data["inertia_kg_m2"]
        if not isinstance(given, dict):
            raise TypeError(f"{source}: inertia_kg_m2 must be a table of Ixx, Iyy, Izz, Ixy, Ixz, Iyz")
        names = ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")
        for key in given:
            if key not in names:
                raise ValueError(f"{source}: " + str(_unknown("inertia component", key, names)))
        missing = [k for k in ("Ixx", "Iyy", "Izz") if k not in given]
        if missing:
            raise ValueError(f"{source}: inertia_kg_m2 needs {missing}")
        inertia = {k: given.get(k, 0.0) for k in names}
        try:
            for k, v in inertia.items():
                _number(f"inertia_kg_m2.{k}", v, "kg m^2")
            kwargs["inertia"] = inertia_tensor(**inertia)
            for key in ("increments", "controls"):
                value = data.get(key, {})
                if not isinstance(value, dict):
                    raise TypeError(f"[{key}] must be a table, got {value!r}")
                kwargs[key] = value
            return cls(**kwargs)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{source}: {exc}") from None

    @classmethod
    def from_toml(cls, path) -> Aircraft:
        """Read an aircraft from a TOML file (layout of :meth:`from_dict`)."""
        try:
            with open(path, "rb") as fh:
                data = tomllib.load(fh)
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:  # a TOML error or not UTF-8 text
            raise ValueError(f"{path}: not valid TOML ({exc})") from None
        return cls.from_dict(data, source=str(path))

    # ------------------------------------------------------------------ increments
    def increment_loads_sym(self, v_cg_b, omega_b, u):
        """Increment force and moment about the centre of mass (casadi; module docstring).

        Parameters
        ----------
        v_cg_b : casadi (3,) velocity of the centre of mass through the air, B, m/s.
        omega_b : casadi (3,) body rates, rad/s.
        u : casadi (n_controls,) control inputs, rad, in :attr:`control_names` order.

        Returns
        -------
        force_b, moment_b : casadi (3,), N and N m (about the centre of mass), and the six
        increment coefficients (list, COEFFICIENTS order, dimensionless).
        """
        inc = self.increments
        speed = ca.sqrt(ca.sumsqr(v_cg_b))
        qbar_s = 0.5 * self.density * speed * speed * self.area
        scale = self.span / (2 * speed)
        variables = {
            "beta": ca.asin(v_cg_b[1] / speed),
            "p": omega_b[0] * scale,
            "q": omega_b[1] * scale,
            "r": omega_b[2] * scale,
        }
        dc = []
        for k in COEFFICIENTS:
            total = 0
            for x in INCREMENT_VARIABLES:
                value = inc.get(f"{k}_{x}", 0.0)
                if value:
                    total = total + value * variables[x]
            for j, (name, derivs) in enumerate(self.controls.items()):
                value = derivs.get(k, 0.0)
                if value:
                    total = total + value * u[j]
            dc.append(total)
        force = qbar_s * ca.vertcat(dc[0], dc[1], -dc[2])
        cd0 = inc.get("CD0", 0.0)
        if cd0:
            force = force - qbar_s * cd0 * v_cg_b / speed
        moment = qbar_s * ca.vertcat(self.span * dc[3], self.chord * dc[4], self.span * dc[5])
        return force, moment, dc


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def transfer_sym(force_b, moment_about_a_b, r_b_to_a_b):
    """Moment about point B of a load given about point A: M_B = M_A + r_{B->A} x F (casadi)."""
    return moment_about_a_b + cross(r_b_to_a_b, force_b)


# ---------------------------------------------------------------------------- default model
#: Plate and ballast of the default model (docs/flightsim.md section 3): the plate's mass and
#: the ballast's station, x / c, and the centre of mass the ballast is sized for, x / c: ahead
#: of the separated neutral point on the default lattice over sigma 17-30 deg (0.58-0.62 c).
PLATE_MASS, BALLAST_AT, DESIGN_CG = 0.20, 1.0 / 3.0, 0.57
#: Centroid of the elevons, x / c.
ELEVON_AT = 0.94


def default_aircraft(aspect_ratio: float = 1.0, cg: float = DESIGN_CG) -> Aircraft:
    """A free-flying model of the paper's delta wing (1 m root chord, AR 1), 0.282 kg.

    ``aspect_ratio``: the same construction for a flat delta of another aspect ratio A
    (span b = A c / 2; e.g. 0.705 for the 80 deg delta of the wing-rock experiments): plate
    and ballast masses in proportion to the area (0.8 kg/m^2 and the ballast at c / 3, so the
    centre of mass stays at 0.57 c), the inertias of the same formulas, the fin a fixed share
    of the wing area at the same arm (CY_beta unchanged, Cn_beta and CY_r scaled by 0.5 m / b,
    Cn_r by (0.5 m / b)^2), the elevons at the same share of the span (their coefficients
    unchanged).  A = 1 gives the numbers below exactly.  ``cg``: the centre of mass, x / c aft
    of the apex in (1/3, 2/3), that the ballast is sized for (default 0.57, below); the
    inertias and the elevons' pitching moment follow it.

    * Wing: the flat AR 1 delta, c = 1 m, b = 0.5 m, S = 0.25 m^2; a 5 mm balsa plate
      (about 160 kg/m^3), 0.20 kg, centroid at 2/3 c.
    * Nose ballast at c/3 on the root chord, sized to put the centre of mass at **0.57 c** in
      the wing plane: 0.20 (2/3 - 0.57) / (0.57 - 1/3) = 0.0817 kg.
    * Inertia about the centre of mass (thin triangular plate plus a point mass; Ixz = 0 by
      symmetry): Ixx = m_p b^2 / 24 = 2.083e-3; Iyy = m_p c^2 / 18 + m_p (2/3 - 0.57)^2 c^2 +
      m_b (0.57 - 1/3)^2 c^2 = 1.7556e-2; Izz = Ixx + Iyy = 1.9639e-2 kg m^2 (a thin plate
      meets the triangle inequality with equality).
    * Why 0.57 c: separated tables on the default lattice (10 rows) put the neutral point
      x_np = h - dCm/dCN at 0.597 / 0.620 / 0.606 / 0.581 c at sigma 17.5 / 20 / 25 / 30 deg
      and the centre of pressure at 0.59-0.60 c.  A centre of mass at 0.57 c is statically
      stable over 17-30 deg (margin 1.1 % c at 30 deg, 5 % at 20) and nose-down there, and the
      elevons trim it with the trailing edges up by 9 / 12 / 20 / 22 deg at 17.5 / 20 / 25 /
      30 deg, inside their 30 deg bound (glide speeds 4.8 / 4.5 / 3.9 / 3.5 m/s): delta_e =
      -Cm_cg(sigma) / Cm_delta_e.  Further forward the elevons run out (at 0.56 c the 30 deg
      glide needs -29.6 deg); further aft the glider is neutral at 30 deg.  Near the grid's
      edge, at 15-16 deg, the neutral point lies at 0.55 c.  :func:`centre_of_pressure` gives
      x_cp of any tables, to place the centre of mass for other tables
      (``aircraft.replace(cg=...)``).
    * Fin (cruciform, 0.02 m^2 above and below the wing plane, so no rolling moment; lift
      slope 1.5 /rad, efficiency 0.7 in the wing's wake at high alpha; centroid at 0.87 c, an
      arm l = 0.27 m): CY_beta = -1.5 * 0.02 / 0.25 * 0.7 = -0.084, Cn_beta = -CY_beta l / b
      = 0.045, and from the fin's sideslip beta - r l / V: CY_r = -2 CY_beta l / b = 0.091,
      Cn_r = -2 Cn_beta l / b = -0.049 (per unit r b / 2V).
    * Friction drag CD0 = 0.01 (both faces of the plate at Re ~ 5e5, mostly laminar, plus
      edges).
    * Elevons (trailing-edge flaps, 12 % chord, centroid at 0.94 c and y = +-0.14 m):
      ``delta_e`` (symmetric, trailing edges down > 0): CN 0.30, Cm = -0.30 (0.94 - 0.57) =
      -0.111 per rad; ``delta_a`` (differential, right trailing edge down > 0): Cl = -2 * 0.15
      * 0.14 / 0.5 = -0.084 per rad.
    * Air: sea level, rho = 1.225 kg/m^3.  The model glides at about 3.9 m/s at sigma = 25 deg
      (separated tables); the wind-tunnel rigs run it at any speed (15 m/s in the benchmark).
    """
    _checks.real("aspect_ratio", aspect_ratio, 0.1, 4.0, what=" (a slender to a 45 deg delta)")
    c = 1.0
    b = 0.5 * aspect_ratio * c
    k = 0.5 / b  # 1 for the paper's wing
    _checks.real(
        "cg",
        cg,
        BALLAST_AT,
        2.0 / 3.0,
        low_open=True,
        high_open=True,
        what=" (x / c, between the ballast and the plate's centroid)",
    )
    plate = PLATE_MASS / k
    ballast = plate * (2.0 / 3.0 - cg) / (cg - BALLAST_AT)
    m = plate + ballast
    ixx = plate * b**2 / 24.0
    iyy = plate * c**2 / 18.0 + plate * (2.0 / 3.0 - cg) ** 2 * c**2 + ballast * (cg - BALLAST_AT) ** 2 * c**2
    name = "paper delta wing free-flight model (balsa plate, nose ballast, cruciform fin, elevons)"
    return Aircraft(
        name=name if aspect_ratio == 1.0 else name.replace("paper delta wing", f"AR {aspect_ratio:g} delta wing"),
        mass=m,
        inertia=inertia_tensor(ixx, iyy, ixx + iyy),
        area=0.5 * b * c,
        span=b,
        chord=c,
        cg=round(cg, 12),
        cg_z=0.0,
        density=1.225,
        increments={"CD0": 0.01, "CY_beta": -0.084, "Cn_beta": 0.045 * k, "CY_r": 0.091 * k, "Cn_r": -0.049 * k * k},
        controls={"delta_e": {"CN": 0.30, "Cm": -0.30 * (ELEVON_AT - cg)}, "delta_a": {"Cl": -0.084}},
    )


def centre_of_pressure(model, sigma: float, psi: float = 0.0) -> float:
    """x_cp / c aft of the apex of a :class:`aero.TobakSchiffModel` in steady flight.

    x_cp = h - Cm(h) / CN with h the model's moment reference (docs/conventions.md section 5):
    a centre of mass there makes the static pitching moment vanish at ``sigma`` and ``psi``
    (rad).
    """
    c = model.evaluate(float(sigma), float(psi), 0.0, 0.0, 0.0)
    if abs(c["CN"]) < 1e-12:
        raise ValueError(f"CN = {c['CN']!r} at sigma = {math.degrees(sigma):.4g} deg: no centre of pressure")
    return float(model.moment_reference - c["Cm"] / c["CN"])
