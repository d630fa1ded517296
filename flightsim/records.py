"""JSON-friendly records of trims and modes, and their text table: what ``python -m flightsim
trim`` prints and the flight scenarios write (infinities and NaN as None, strict JSON)."""

from __future__ import annotations

import math

#: Columns of the mode table, ``(key, header with unit)``.
MODE_COLUMNS = (
    ("name", "mode"),
    ("eigenvalue_real_1_s", "Re lambda [1/s]"),
    ("eigenvalue_imag_1_s", "Im lambda [1/s]"),
    ("damping_ratio", "damping [-]"),
    ("natural_frequency_rad_s", "omega_n [rad/s]"),
    ("period_s", "period [s]"),
    ("time_to_half_s", "t_half [s]"),
    ("time_to_double_s", "t_double [s]"),
)


def finite_or_none(v):
    """``float(v)``, or None for inf / NaN (strict JSON)."""
    v = float(v)
    return v if math.isfinite(v) else None


def mode_record(mode) -> dict:
    """One :class:`flightsim.Mode` as a flat dict (keys of :data:`MODE_COLUMNS`; inf, nan as None)."""
    return {
        "name": mode.name,
        "eigenvalue_real_1_s": float(mode.eigenvalue.real),
        "eigenvalue_imag_1_s": float(mode.eigenvalue.imag),
        "damping_ratio": finite_or_none(mode.damping_ratio),
        "natural_frequency_rad_s": float(mode.natural_frequency),
        "period_s": finite_or_none(mode.period),
        "time_to_half_s": finite_or_none(mode.time_to_half),
        "time_to_double_s": finite_or_none(mode.time_to_double),
    }


def is_flight_mode(mode) -> bool:
    """False for the zero roots of position and heading and the quaternion-norm root."""
    return not mode.name.startswith(("neutral", "quaternion"))


#: The trim variables that are not angles: name -> the unit suffix of their record key.
_NOT_ANGLES = {
    "speed": "m_s",
    "spin_rate": "rad_s",
    "radius": "m",
    "descent_rate": "m_s",
    "sigma_dot_hat": "b_2U",
    "psi_dot_hat": "b_2U",
    "phi_dot_hat": "b_2U",
}


def trim_variables_record(trim) -> dict:
    """The trim's named unknowns with units in the keys: angles and inputs in deg
    (``theta_deg``), the rest in their own units (``speed_m_s``, a spin's ``spin_rate_rad_s``,
    ``radius_m``, ``descent_rate_m_s`` and reduced rates ``psi_dot_hat_b_2U``)."""
    out = {}
    for k, v in trim.variables.items():
        if k in _NOT_ANGLES:
            out[f"{k}_{_NOT_ANGLES[k]}"] = float(v)
        else:  # an angle or an input, rad
            out[f"{k}_deg"] = math.degrees(float(v))
    return out


def _fmt(v, spec="10.4g"):
    if v is None:
        return f"{'-':>{spec.split('.')[0]}}"
    return format(v, spec)


def format_modes(records) -> str:
    """A text table of mode records (:func:`mode_record`), one line each, units in the header."""
    width = max([len("mode")] + [len(r["name"]) for r in records])
    head = f"{'mode':<{width}s} " + " ".join(f"{h:>16s}" for _, h in MODE_COLUMNS[1:])
    lines = [head, "-" * len(head)]
    for r in records:
        lines.append(f"{r['name']:<{width}s} " + " ".join(_fmt(r[k], "16.6g") for k, _ in MODE_COLUMNS[1:]))
    return "\n".join(lines)
