"""Tables of the Tobak–Schiff coefficients over a (sigma, psi) grid, and their file format.

The model of the paper's Eq. (1) (docs/conventions.md for the angles, rates and signs):

    C_k = C_k(inf; sigma, psi) + (sigma_dot b/2U) C_k,sigmadot(sigma, psi)
        + (psi_dot b/2U) C_k,psidot(sigma, psi) + (phi_dot b/2U) C_k,phidot(inf; sigma, psi)

for k in CX, CY, CN, Cl, Cm, Cn.  A :class:`Tables` holds the four terms ("static",
"sigma_dot", "psi_dot", "phi_dot"), each a mapping from coefficient name to an array of shape
(len(sigma), len(psi)), with the grid in radians, the wing and the moment reference point the
terms belong to, and the settings that produced them.

Mirror symmetry (y -> -y; docs/conventions.md) maps psi to -psi and the rates psi_dot,
phi_dot to their negatives, and flips CY, Cl, Cn.  Hence :data:`PARITY`: the static and
sigma_dot terms of CX, CN, Cm are even in psi and those of CY, Cl, Cn odd; the psi_dot and
phi_dot terms the reverse.  A grid on psi >= 0 covers -psi_max..psi_max (:meth:`Tables.mirrored`).

File format (:meth:`Tables.save`): one ``.npz`` file (numpy's zip of arrays, read with
``allow_pickle=False``) holding ``sigma``, ``psi``, one array per term and coefficient named
``<term>/<coefficient>``, optional diagnostics ``diag/<name>``, and ``header``: a JSON
document with the schema name and version, the wing, the moment reference, the settings, the
units, the code version, the numerics version (:data:`NUMERICS_VERSION`) and ``checksum``: a
SHA-256 digest of each array (dtype, shape and bytes) and of each other header field (its
JSON).  :meth:`Tables.load` refuses a file whose digests do not match (naming the array or
field), one without them (written before the checks), and one of another numerics version;
it warns once, and loads, when only the package version or the hash of the vlm sources the
tables were built with differ from the running code's (docs/tables.md, "The tables file").
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
import zipfile
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

import vlm
from vlm import COEFFICIENTS, Wing, _checks

from ._files import write_npz_atomic

SCHEMA = "hialpha.tobak-schiff-tables"
SCHEMA_VERSION = 1
#: Version of the numbers: bump it whenever a change to the solver (vlm/) or to the build and
#: extraction (aero/build.py, aero/characteristic.py, aero/extraction.py) changes the terms
#: built from the same inputs.  :meth:`Tables.load` refuses a file of another numerics version (rebuild it); a
#: file that differs only in the package version or the vlm source hash loads, with a warning.
NUMERICS_VERSION = 1
TERMS = ("static", "sigma_dot", "psi_dot", "phi_dot")
_EVEN_STATIC = ("CX", "CN", "Cm")

#: Parity in psi of each term and coefficient (+1 even, -1 odd), from mirror symmetry.
PARITY = {
    term: {k: (1 if (k in _EVEN_STATIC) == (term in ("static", "sigma_dot")) else -1) for k in COEFFICIENTS}
    for term in TERMS
}


def code_version() -> str:
    """Installed version of this package ("unknown" when run from a bare source tree)."""
    try:
        return metadata.version("hialpha")
    except metadata.PackageNotFoundError:
        return "unknown"


def vlm_source_hash() -> str:
    """SHA-256 (hex) of the ``vlm/*.py`` sources: names and bytes, in name order."""
    h = hashlib.sha256()
    folder = Path(vlm.__file__).resolve().parent
    for path in sorted(folder.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def _json_digest(value) -> str:
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()


def _array_digest(a: np.ndarray) -> str:
    return hashlib.sha256(f"{a.dtype.str}\0{a.shape}\0".encode() + a.tobytes()).hexdigest()


def _seal(header: dict, arrays: dict) -> dict:
    """The ``checksum`` header field: a digest of each array and of each other header field."""
    return {
        "algorithm": "sha256",
        "arrays": {name: _array_digest(a) for name, a in sorted(arrays.items())},
        "header": {key: _json_digest(value) for key, value in sorted(header.items()) if key != "checksum"},
    }


def _seal_problems(header: dict, arrays: dict) -> list:
    """What of ``header`` and ``arrays`` does not match the file's ``checksum``, as phrases."""
    seal = header["checksum"]
    if (
        not isinstance(seal, dict)
        or seal.get("algorithm") != "sha256"
        or not all(isinstance(seal.get(part), dict) for part in ("arrays", "header"))
    ):
        return ["the checksum field is malformed (expected 'algorithm': 'sha256' and digests of 'arrays' and 'header')"]
    fields = {k: v for k, v in header.items() if k != "checksum"}
    problems = []
    for part, have, digest in (("array", arrays, _array_digest), ("header field", fields, _json_digest)):
        listed = seal["arrays" if part == "array" else "header"]
        for name in sorted(set(listed) | set(have)):
            if name not in have:
                problems.append(f"{part} {name!r} is missing")
            elif name not in listed:
                problems.append(f"{part} {name!r} was added")
            elif digest(have[name]) != listed[name]:
                problems.append(f"{part} {name!r} was changed")
    return problems


def angle_grid(name: str, values, strict: bool = False) -> np.ndarray:
    """``values`` as a read-only float array of angles in radians: 1-D, finite, strictly
    increasing and within +-pi/2 (``strict``: strictly within, as a build needs)."""
    g = _checks.increasing_grid(name, values, " (angles in radians)")
    worst = float(np.max(np.abs(g)))
    if worst > np.pi / 2 or (strict and worst == np.pi / 2):
        raise ValueError(
            f"{name} grid must lie {'strictly ' if strict else ''}within +-pi/2 rad, got max |{name}| = "
            f"{worst:.4g} (degrees given? use numpy.radians)"
        )
    g.setflags(write=False)
    return g


@dataclass(frozen=True, eq=False)
class Tables:
    """The Eq. (1) terms on a (sigma, psi) grid.

    Attributes
    ----------
    sigma, psi : ndarray, shape (n_sigma,), (n_psi,)
        Strictly increasing grids of the resultant angle of attack and the aerodynamic roll
        angle, rad.
    static, sigma_dot, psi_dot, phi_dot : dict of str -> ndarray, shape (n_sigma, n_psi)
        The four terms for each of the six coefficients; the rate terms per unit
        dimensionless rate (rate b / 2U), dimensionless.
    wing : dict
        ``vlm.Wing.describe()`` of the wing the terms were computed for.
    moment_reference : float
        Moment reference point and rotation centre, x / c aft of the apex on the root chord.
    settings : dict
        JSON-friendly settings that produced the terms (VLM options, motions, extraction).
    diagnostics : dict of str -> ndarray, shape (n_sigma, n_psi)
        Optional per-point checks of the build (for example cycle-to-cycle convergence).
    version : str
        Code version that built the tables.
    """

    sigma: np.ndarray
    psi: np.ndarray
    static: dict
    sigma_dot: dict
    psi_dot: dict
    phi_dot: dict
    wing: dict
    moment_reference: float = 0.5
    settings: dict = field(default_factory=dict)
    diagnostics: dict = field(default_factory=dict)
    version: str = field(default_factory=code_version)

    def __post_init__(self):
        sigma = angle_grid("sigma", self.sigma)
        psi = angle_grid("psi", self.psi)
        object.__setattr__(self, "sigma", sigma)
        object.__setattr__(self, "psi", psi)
        shape = (sigma.size, psi.size)
        for term in TERMS:
            given = getattr(self, term)
            if not isinstance(given, dict) or set(given) != set(COEFFICIENTS):
                raise ValueError(
                    f"Tables.{term} must map each of {COEFFICIENTS} to an array, got keys {sorted(given) if isinstance(given, dict) else type(given).__name__}"
                )
            packed = {}
            for k in COEFFICIENTS:
                a = np.array(given[k], dtype=float)
                if a.shape != shape:
                    raise ValueError(
                        f"Tables.{term}[{k!r}] must have shape (len(sigma), len(psi)) = {shape}, got {a.shape}"
                    )
                if not np.all(np.isfinite(a)):
                    bad = np.argwhere(~np.isfinite(a))[0]
                    raise ValueError(
                        f"Tables.{term}[{k!r}] is not finite at sigma = {np.degrees(sigma[bad[0]]):.4g} deg, psi = {np.degrees(psi[bad[1]]):.4g} deg"
                    )
                a.setflags(write=False)
                packed[k] = a
            object.__setattr__(self, term, packed)
        diag = {}
        for name, a in self.diagnostics.items():
            a = np.array(a)
            if a.shape != shape:
                raise ValueError(f"diagnostic {name!r} must have shape {shape}, got {a.shape}")
            diag[str(name)] = a
        object.__setattr__(self, "diagnostics", diag)
        if not isinstance(self.wing, dict) or "span" not in self.wing or "root_chord" not in self.wing:
            raise ValueError("Tables.wing must be vlm.Wing.describe() of the wing (with 'span' and 'root_chord')")
        ref = float(self.moment_reference)
        if not np.isfinite(ref):
            raise ValueError(f"moment_reference must be finite (x/c aft of the apex), got {self.moment_reference!r}")
        object.__setattr__(self, "moment_reference", ref)

    # ------------------------------------------------------------------ access
    def term(self, name: str) -> dict:
        """One of the four terms by name ("static", "sigma_dot", "psi_dot", "phi_dot")."""
        if name not in TERMS:
            raise ValueError(f"term must be one of {TERMS}, got {name!r}")
        return getattr(self, name)

    @property
    def span(self) -> float:
        return float(self.wing["span"])

    @property
    def root_chord(self) -> float:
        return float(self.wing["root_chord"])

    def check_wing(self, wing: Wing | dict) -> None:
        """Raise ValueError if ``wing`` is not the wing these tables were built for."""
        desc = wing.describe() if isinstance(wing, Wing) else dict(wing)
        diffs = []
        for key in sorted(set(desc) | set(self.wing)):
            a, b = self.wing.get(key), desc.get(key)
            same = (
                np.isclose(a, b, rtol=1e-12, atol=0.0)
                if isinstance(a, (int, float)) and isinstance(b, (int, float))
                else a == b
            )
            if not same:
                diffs.append(f"{key}: tables {a!r}, given {b!r}")
        if diffs:
            raise ValueError("these tables were built for another wing (" + "; ".join(diffs) + ")")

    def mirrored(self) -> Tables:
        """The same tables on -psi_max..psi_max, completed through the mirror parities.

        Requires a grid on psi >= 0 (returned unchanged if it already has negative psi).
        """
        if self.psi[0] < 0:
            return self
        has_zero = self.psi[0] == 0.0
        neg = -self.psi[::-1][:-1] if has_zero else -self.psi[::-1]
        psi = np.concatenate([neg, self.psi])

        def full(a, parity):
            mirrored = parity * a[:, ::-1]
            return np.concatenate([mirrored[:, :-1] if has_zero else mirrored, a], axis=1)

        terms = {t: {k: full(getattr(self, t)[k], PARITY[t][k]) for k in COEFFICIENTS} for t in TERMS}
        diag = {
            n: np.concatenate([a[:, ::-1][:, :-1] if has_zero else a[:, ::-1], a], axis=1)
            for n, a in self.diagnostics.items()
        }
        return Tables(
            self.sigma,
            psi,
            **terms,
            wing=self.wing,
            moment_reference=self.moment_reference,
            settings=self.settings,
            diagnostics=diag,
            version=self.version,
        )

    # ------------------------------------------------------------------ files
    def header(self) -> dict:
        return {
            "schema": SCHEMA,
            "schema_version": SCHEMA_VERSION,
            "coefficients": list(COEFFICIENTS),
            "terms": list(TERMS),
            "units": {
                "sigma": "rad",
                "psi": "rad",
                "rate terms": "per unit rate b/2U",
                "moment_reference": "x/c aft of the apex",
            },
            "wing": self.wing,
            "moment_reference": self.moment_reference,
            "settings": self.settings,
            "diagnostics": sorted(self.diagnostics),
            "version": self.version,
            "numerics_version": NUMERICS_VERSION,
        }

    def save(self, path) -> None:
        """Write the tables to one self-describing ``.npz`` file, atomically, with the
        checksum of its arrays and header that :meth:`load` verifies."""
        path = os.fspath(path)
        arrays = {"sigma": self.sigma, "psi": self.psi}
        for t in TERMS:
            for k in COEFFICIENTS:
                arrays[f"{t}/{k}"] = getattr(self, t)[k]
        for n, a in self.diagnostics.items():
            arrays[f"diag/{n}"] = np.asarray(a)
        header = json.loads(json.dumps(self.header(), sort_keys=True))  # digests of what load will read
        header["checksum"] = _seal(header, arrays)
        arrays["header"] = np.array(json.dumps(header, sort_keys=True))
        write_npz_atomic(path, arrays, prefix=".tables-")

    @classmethod
    def load(cls, path) -> Tables:
        """Read tables written by :meth:`save`.

        Raises ValueError for a foreign file, another schema, a file without a checksum (written
        before the checks) or whose arrays or header do not match it (naming them), and a file
        of another :data:`NUMERICS_VERSION`.  Warns (UserWarning) when the package version or
        the vlm source hash the tables were built with is not the running code's.
        """
        path = os.fspath(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                data = {name: z[name] for name in z.files}
        except FileNotFoundError:
            raise ValueError(f"{path}: no such tables file") from None
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:  # truncated, foreign or corrupt
            raise ValueError(f"{path} is not a tables file written by aero.Tables.save ({exc})") from None
        if "header" not in data:
            raise ValueError(f"{path} is not a tables file written by aero.Tables.save (no header)")
        try:
            header = json.loads(str(data["header"]))
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}: its header is not valid JSON ({exc})") from None
        if not isinstance(header, dict):
            raise ValueError(f"{path}: its header is not a JSON object")
        if header.get("schema") != SCHEMA:
            raise ValueError(f"{path}: schema {header.get('schema')!r} is not {SCHEMA!r}")
        if header.get("schema_version") != SCHEMA_VERSION:
            raise ValueError(
                f"{path}: schema version {header.get('schema_version')!r}; this code reads version "
                f"{SCHEMA_VERSION} only (rebuild the tables with this version)"
            )
        arrays = {name: a for name, a in data.items() if name != "header"}
        _check_seal(path, header, arrays)
        numerics = header.get("numerics_version")
        if numerics != NUMERICS_VERSION:
            raise ValueError(
                f"{path}: built with numerics version {numerics!r}, but this code computes numerics "
                f"version {NUMERICS_VERSION}: its terms are not what this solver gives; rebuild the "
                f"tables (python -m aero.build, or aero.build_tables)"
            )
        _warn_other_code(path, header)
        try:
            terms = {t: {k: data[f"{t}/{k}"] for k in COEFFICIENTS} for t in TERMS}
        except KeyError as exc:
            raise ValueError(f"{path}: missing array {exc}") from None
        try:
            diag = {n: data[f"diag/{n}"] for n in header.get("diagnostics", [])}
            grid, wing, reference = (data["sigma"], data["psi"]), header["wing"], header["moment_reference"]
        except KeyError as exc:
            raise ValueError(f"{path}: missing {exc} (in the arrays or the header)") from None
        return cls(
            *grid,
            **terms,
            wing=wing,
            moment_reference=reference,
            settings=header.get("settings", {}),
            diagnostics=diag,
            version=header.get("version", "unknown"),
        )


def _check_seal(path, header: dict, arrays: dict) -> None:
    """Raise ValueError unless the file's arrays and header match the checksum saved with them."""
    if "checksum" not in header:
        raise ValueError(
            f"{path}: no checksum: the file predates the integrity checks of aero.Tables.save and "
            f"cannot be trusted; rebuild the tables (python -m aero.build, or aero.build_tables) "
            f"and save them again"
        )
    problems = _seal_problems(header, arrays)
    if problems:
        raise ValueError(
            f"{path}: does not match the checksum saved with it ({'; '.join(problems)}): the file "
            f"was changed after aero.Tables.save wrote it; rebuild the tables or restore the file"
        )


def _warn_other_code(path, header: dict) -> None:
    """One warning naming what of the code that built the tables differs from the running code."""
    differs = []
    if header.get("version") != code_version():
        differs.append(f"package version {header.get('version')!r}, running {code_version()!r}")
    settings = header.get("settings")
    code = settings.get("code") if isinstance(settings, dict) else None
    built, running = (code.get("vlm_sources") if isinstance(code, dict) else None), vlm_source_hash()
    if built is not None and built != running:
        differs.append(f"vlm source hash {str(built)[:12]}..., running {running[:12]}...")
    if differs:
        warnings.warn(
            f"{path}: built by other code ({'; '.join(differs)}) of the same numerics version "
            f"{NUMERICS_VERSION}; loading it (if the solver's results changed, bump "
            f"aero.tables.NUMERICS_VERSION and rebuild)",
            UserWarning,
            stacklevel=3,
        )
