"""Other file formats for the Eq. (1) tables and for simulated trajectories: CSV and MATLAB.

The project's own formats stay the reference: :meth:`aero.Tables.save` (``.npz`` with a JSON
header) and :meth:`flightsim.Trajectory.to_csv`.  This module writes the same data for tools
that read neither (spreadsheets, MATLAB/Octave, pandas), and reads it back.

Tables to CSV (:func:`tables_to_csv`)
    One header row, then one row per grid point (sigma, psi), sigma varying slowest.
    Columns ``sigma [rad]``, ``psi [rad]`` and one column per term and coefficient,
    ``<term>_<coefficient> [<unit>]`` for the 4 terms x 6 coefficients (24 columns):
    ``static_CN [1]``, ``sigma_dot_CN [1/(rate b/2U)]``, ... The rate terms are per unit
    dimensionless rate (rate b / 2U, docs/conventions.md section 5).  Angles stay in
    radians, as in the code; the unit is in every header.  Numbers are written with 17
    significant digits (``repr``), so they read back exactly.  The metadata come first, as
    comment lines: a title line saying how many lines to skip, then one line
    ``# <key>: <JSON>`` per entry of :meth:`aero.Tables.header` (schema, schema_version,
    coefficients, terms, units, wing, moment_reference, settings, diagnostics, version; the
    diagnostics' arrays are only in the ``.npz`` and ``.mat``).  Readers skip them with
    ``pandas.read_csv(path, comment="#")`` or ``numpy.loadtxt(path, delimiter=",",
    skiprows=12)`` (the count is in the title line: the metadata lines plus 2);
    :func:`tables_from_csv` parses them.

Tables to MATLAB (:func:`tables_to_mat`, read back with :func:`tables_from_mat`)
    A ``.mat`` (version 5, ``scipy.io.savemat``) with ``sigma_rad`` and ``psi_rad`` (column
    vectors), the 24 arrays ``<term>_<coefficient>`` of shape (n_sigma, n_psi) (rows:
    sigma, columns: psi), and the strings ``schema``, ``version``, ``units`` (JSON),
    ``coefficients``, ``terms`` and ``header_json`` (the full JSON header of
    :meth:`aero.Tables.header`: wing, moment reference, settings).  Diagnostics are stored
    as ``diag_<name>``.

Trajectories to MATLAB (:func:`trajectory_to_mat`, read back with :func:`trajectory_from_mat`)
    One column vector per CSV column of :meth:`flightsim.Trajectory.columns`, named by the
    CSV header without its unit (``t``, ``travel``, ``u``, ``sigma``, ``CN_wing``, ...;
    characters outside ``[A-Za-z0-9_]`` become ``_``), a struct ``units`` with the same
    field names holding the unit strings, the cell array ``columns`` of the original CSV
    headers (``"name [unit]"``, in order), and ``mode``, ``message``, ``event``, ``status``,
    ``chord_m``, ``reference_speed_m_s``, ``info_json``.

In MATLAB: ``d = load('tables.mat'); surf(d.psi_rad, d.sigma_rad, d.static_CN)``.
"""

from __future__ import annotations

import csv
import json
import os
import re

import numpy as np

from vlm import COEFFICIENTS

from .tables import SCHEMA, SCHEMA_VERSION, TERMS, Tables

#: Unit of each term's values, as written in the CSV header and the ``.mat`` ``units``.
TERM_UNITS = {"static": "1", "sigma_dot": "1/(rate b/2U)", "psi_dot": "1/(rate b/2U)", "phi_dot": "1/(rate b/2U)"}


def _scipy_io():
    try:
        import scipy.io
    except ImportError:  # pragma: no cover - scipy is a core dependency
        raise ImportError(
            "MATLAB export needs scipy: install it with `pip install scipy` "
            "(or `pip install -e .`, which depends on it)"
        ) from None
    return scipy.io


def _folder_of(path):
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    os.makedirs(folder, exist_ok=True)


def table_columns() -> list:
    """The 24 term-coefficient column names, ``<term>_<coefficient>``, in file order."""
    return [f"{t}_{k}" for t in TERMS for k in COEFFICIENTS]


# ---------------------------------------------------------------------------- tables: CSV
def _csv_metadata_lines(tables: Tables) -> list:
    """The leading comment lines of the tables CSV: a title, then ``# <key>: <JSON>`` per header entry."""
    header = tables.header()
    n = len(header)
    title = (
        f"# {header['schema']} written by aero.export.tables_to_csv: {n} metadata lines follow, then "
        f"the column header; numpy.loadtxt(path, delimiter=',', skiprows={n + 2}) or "
        "pandas.read_csv(path, comment='#') read the numbers"
    )
    return [title] + [f"# {k}: {json.dumps(v, default=float)}" for k, v in header.items()]


def tables_to_csv(tables: Tables, path) -> None:
    """Write ``tables`` as tidy CSV: metadata comments, then one row per (sigma, psi), 24 term columns.

    Parameters
    ----------
    tables : aero.Tables
    path : str or path-like
        File to write (its folder is created).

    Notes
    -----
    First the comment lines (``#``): a title naming the number of lines to skip and one
    ``# <key>: <JSON>`` line per entry of :meth:`aero.Tables.header`.  Then the header
    ``sigma [rad], psi [rad], static_CX [1], ..., phi_dot_Cn [1/(rate b/2U)]``; sigma varies
    slowest.  Read it back with :func:`tables_from_csv`.
    """
    _folder_of(path)
    header = ["sigma [rad]", "psi [rad]"] + [f"{t}_{k} [{TERM_UNITS[t]}]" for t in TERMS for k in COEFFICIENTS]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        fh.writelines(line + w.dialect.lineterminator for line in _csv_metadata_lines(tables))
        w.writerow(header)
        for i, s in enumerate(tables.sigma):
            for j, p in enumerate(tables.psi):
                row = [s, p] + [getattr(tables, t)[k][i, j] for t in TERMS for k in COEFFICIENTS]
                w.writerow([repr(float(v)) for v in row])


_METADATA_LINE = re.compile(r"#\s*([A-Za-z_][A-Za-z0-9_]*):\s(.*)")


def tables_from_csv(path) -> dict:
    """Read a file written by :func:`tables_to_csv` (with or without its metadata lines).

    Lines starting with ``#`` are comments.  Those of the form ``# <key>: <JSON>`` are the
    metadata (a value that is not JSON is kept as its text); any other comment is ignored,
    and a file without comments (written before they were added) reads as before.

    Returns
    -------
    dict
        ``sigma``, ``psi`` (grids, rad) and ``<term>_<coefficient>`` arrays of shape
        (n_sigma, n_psi); ``units``: column name -> unit string; ``metadata``: the header of
        :meth:`aero.Tables.header` as written (schema, version, units, wing,
        moment_reference, settings, ...), ``{}`` when the file has none.  Raises ValueError
        when the file is not a complete tidy grid, or its metadata name another schema or
        schema version.
    """
    metadata, lines = {}, []
    with open(path, newline="") as fh:
        for line in fh.read().splitlines():
            if line.startswith("#"):
                m = _METADATA_LINE.fullmatch(line.rstrip())
                if m:
                    try:
                        metadata[m.group(1)] = json.loads(m.group(2))
                    except json.JSONDecodeError:
                        metadata[m.group(1)] = m.group(2)
            elif line.strip():
                lines.append(line)
    if "schema" in metadata and (metadata["schema"] != SCHEMA or metadata.get("schema_version") != SCHEMA_VERSION):
        raise ValueError(
            f"{path}: schema {metadata['schema']!r} version {metadata.get('schema_version')!r}; this "
            f"code reads {SCHEMA!r} version {SCHEMA_VERSION}"
        )
    rows = list(csv.reader(lines))
    if not rows:
        raise ValueError(f"{path}: empty file")
    names, units = [], {}
    for h in rows[0]:
        m = re.fullmatch(r"\s*(\S+)\s*\[(.*)\]\s*", h)
        if not m:
            raise ValueError(f"{path}: header {h!r} is not 'name [unit]'")
        names.append(m.group(1))
        units[m.group(1)] = m.group(2)
    if names[:2] != ["sigma", "psi"] or sorted(names[2:]) != sorted(table_columns()):
        raise ValueError(f"{path}: columns {names} are not sigma, psi and the 24 term columns")
    data = np.array(rows[1:], dtype=float).reshape(-1, len(names))
    sigma, psi = np.unique(data[:, 0]), np.unique(data[:, 1])
    if data.shape[0] != sigma.size * psi.size:
        raise ValueError(f"{path}: {data.shape[0]} rows do not form a {sigma.size} x {psi.size} grid")
    order = np.lexsort((data[:, 1], data[:, 0]))
    data = data[order]
    out = {"sigma": sigma, "psi": psi, "units": units, "metadata": metadata}
    for c, name in enumerate(names[2:], start=2):
        out[name] = data[:, c].reshape(sigma.size, psi.size)
    return out


# ---------------------------------------------------------------------------- tables: MATLAB
def tables_to_mat(tables: Tables, path) -> None:
    """Write ``tables`` to a MATLAB ``.mat`` file (version 5, ``scipy.io.savemat``).

    Variables: ``sigma_rad``, ``psi_rad``, the 24 ``<term>_<coefficient>`` arrays
    (n_sigma x n_psi), ``diag_<name>``, and the strings ``schema``, ``version``,
    ``units``, ``coefficients``, ``terms``, ``header_json`` (module docstring).
    """
    sio = _scipy_io()
    _folder_of(path)
    data = {
        "sigma_rad": np.asarray(tables.sigma, dtype=float).reshape(-1, 1),
        "psi_rad": np.asarray(tables.psi, dtype=float).reshape(-1, 1),
    }
    for t in TERMS:
        for k in COEFFICIENTS:
            data[f"{t}_{k}"] = np.asarray(getattr(tables, t)[k], dtype=float)
    for n, a in tables.diagnostics.items():
        data["diag_" + _field_name(n)] = np.asarray(a)
    header = tables.header()
    units = {"sigma_rad": "rad", "psi_rad": "rad"} | {c: TERM_UNITS[c.rsplit("_", 1)[0]] for c in table_columns()}
    data |= {
        "schema": header["schema"],
        "version": str(tables.version),
        "units": json.dumps(units),
        "coefficients": " ".join(COEFFICIENTS),
        "terms": " ".join(TERMS),
        "header_json": json.dumps(header, sort_keys=True, default=float),
    }
    sio.savemat(os.fspath(path), data, do_compression=True)


def _string(value) -> str:
    a = np.asarray(value)
    return str(a.reshape(-1)[0]) if a.size else ""


def tables_from_mat(path) -> Tables:
    """Read a file written by :func:`tables_to_mat` back into :class:`aero.Tables`."""
    sio = _scipy_io()
    d = sio.loadmat(os.fspath(path))
    if "header_json" not in d:
        raise ValueError(f"{path} is not a tables file written by aero.export.tables_to_mat (no header_json)")
    header = json.loads(_string(d["header_json"]))
    try:
        terms = {t: {k: d[f"{t}_{k}"] for k in COEFFICIENTS} for t in TERMS}
    except KeyError as exc:
        raise ValueError(f"{path}: missing array {exc}") from None
    diag = {n: d["diag_" + _field_name(n)] for n in header.get("diagnostics", [])}
    return Tables(
        d["sigma_rad"].reshape(-1),
        d["psi_rad"].reshape(-1),
        **terms,
        wing=header["wing"],
        moment_reference=header["moment_reference"],
        settings=header.get("settings", {}),
        diagnostics=diag,
        version=header.get("version", "unknown"),
    )


# ---------------------------------------------------------------------------- trajectories
def _field_name(name: str) -> str:
    f = re.sub(r"[^A-Za-z0-9_]", "_", name.strip())
    return f if f and f[0].isalpha() else "x_" + f


def _split_header(h: str):
    m = re.fullmatch(r"\s*(.*?)\s*\[(.*)\]\s*", h)
    return (m.group(1), m.group(2)) if m else (h, "")


def trajectory_to_mat(trajectory, path) -> None:
    """Write a :class:`flightsim.Trajectory` to a MATLAB ``.mat`` file.

    Every CSV column of :meth:`flightsim.Trajectory.columns` becomes a column vector named
    after its header without the unit; ``units`` (struct), ``columns`` (cell array of the CSV
    headers) and the run's metadata come with it (module docstring).
    """
    sio = _scipy_io()
    _folder_of(path)
    data, units, headers = {}, {}, []
    for header, values in trajectory.columns():
        name, unit = _split_header(header)
        field = _field_name(name)
        if field in data or field in ("units", "columns"):
            raise ValueError(f"trajectory column {header!r} maps to the MATLAB name {field!r} twice")
        data[field] = np.asarray(values, dtype=float).reshape(-1, 1)
        units[field] = unit
        headers.append(header)
    meta = {
        "units": units,
        "columns": np.array(headers, dtype=object).reshape(-1, 1),
        "mode": trajectory.mode,
        "message": trajectory.message,
        "event": trajectory.event or "",
        "status": int(trajectory.status),
        "chord_m": float(trajectory.chord),
        "reference_speed_m_s": float(trajectory.reference_speed),
        "info_json": json.dumps(trajectory.info, default=str, sort_keys=True),
    }
    clash = set(meta) & set(data)
    if clash:
        raise ValueError(f"trajectory columns {sorted(clash)} clash with the metadata names of the .mat file")
    sio.savemat(os.fspath(path), data | meta, do_compression=True)


def trajectory_from_mat(path) -> dict:
    """Read a file written by :func:`trajectory_to_mat`.

    Returns
    -------
    dict
        ``columns`` (list of CSV headers, in order), ``data`` (header -> 1-D array, as
        :meth:`flightsim.Trajectory.columns`), and ``mode``, ``message``, ``event``,
        ``status``, ``chord_m``, ``reference_speed_m_s``, ``info`` (dict).
    """
    sio = _scipy_io()
    d = sio.loadmat(os.fspath(path))
    if "columns" not in d or "info_json" not in d:
        raise ValueError(f"{path} is not a trajectory file written by aero.export.trajectory_to_mat")
    headers = [_string(c) for c in d["columns"].reshape(-1)]
    data = {h: d[_field_name(_split_header(h)[0])].reshape(-1) for h in headers}
    return {
        "columns": headers,
        "data": data,
        "mode": _string(d["mode"]),
        "message": _string(d["message"]),
        "event": _string(d["event"]) or None,
        "status": int(d["status"].reshape(-1)[0]),
        "chord_m": float(d["chord_m"].reshape(-1)[0]),
        "reference_speed_m_s": float(d["reference_speed_m_s"].reshape(-1)[0]),
        "info": json.loads(_string(d["info_json"])),
    }
