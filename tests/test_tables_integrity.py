"""aero.Tables files carry a checksum and a numerics version, and load refuses what fails them.

Each test saves synthetic tables, edits the file the way a person or an older build would
(an array scaled, the moment reference changed, a header of another solver, a file without a
checksum) and loads it.  ``_rewrite`` edits the file's arrays and header; with ``seal=True``
it recomputes the checksum, as a consistent file of other code would have it, so that the
checks after the checksum are reached.
"""

import json
import warnings

import numpy as np
import pytest
from synthetic import random_tables

import aero
import vlm
from aero import tables as tables_module
from aero.tables import NUMERICS_VERSION


@pytest.fixture
def saved(tmp_path):
    tables = random_tables(seed=5)
    tables = aero.Tables(
        tables.sigma,
        tables.psi,
        **{t: tables.term(t) for t in aero.TERMS},
        wing=tables.wing,
        moment_reference=0.55,
        settings={"code": {"vlm_sources": tables_module.vlm_source_hash()}},
        diagnostics={"steady/met": np.ones((3, 3), dtype=bool), "parity/static/Cl": np.full((3, 3), np.nan)},
    )
    path = tmp_path / "tables.npz"
    tables.save(path)
    return tables, path


def _read(path):
    with np.load(path) as z:
        arrays = {n: z[n] for n in z.files}
    return json.loads(str(arrays.pop("header"))), arrays


def _rewrite(path, out, edit, seal=False):
    """``path`` with ``edit(header, arrays)`` applied, written to ``out`` (checksum recomputed
    if ``seal``)."""
    header, arrays = _read(path)
    edit(header, arrays)
    if seal:
        header["checksum"] = tables_module._seal(header, arrays)
    np.savez(out, header=np.array(json.dumps(header, sort_keys=True)), **arrays)
    return out


def _load_quietly(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return aero.Tables.load(path)


def test_round_trip_is_bitwise_and_saving_again_gives_the_same_checksum(saved, tmp_path):
    tables, path = saved
    back = _load_quietly(path)
    for name in ("sigma", "psi"):
        assert getattr(back, name).tobytes() == getattr(tables, name).tobytes()
    for t in aero.TERMS:
        for k in vlm.COEFFICIENTS:
            a, b = back.term(t)[k], tables.term(t)[k]
            assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), (t, k)
    for name, a in tables.diagnostics.items():
        assert back.diagnostics[name].dtype == a.dtype and back.diagnostics[name].tobytes() == a.tobytes(), name
    assert back.moment_reference == 0.55 and back.settings == tables.settings and back.version == tables.version
    back.save(tmp_path / "again.npz")
    header, _ = _read(path)
    assert header["numerics_version"] == NUMERICS_VERSION
    assert _read(tmp_path / "again.npz")[0] == header  # the same digests: the same bytes


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda h, a: a.__setitem__("static/CN", a["static/CN"] * 1.5), "array 'static/CN' was changed"),
        (lambda h, a: a.__setitem__("diag/steady/met", ~a["diag/steady/met"]), "array 'diag/steady/met' was changed"),
        (lambda h, a: a.__setitem__("psi", a["psi"].astype(np.float32)), "array 'psi' was changed"),
        (lambda h, a: a.pop("phi_dot/Cl"), "array 'phi_dot/Cl' is missing"),
        (lambda h, a: a.__setitem__("extra", np.zeros(3)), "array 'extra' was added"),
        (lambda h, a: h.__setitem__("moment_reference", 0.6), "header field 'moment_reference' was changed"),
        (lambda h, a: h["wing"].__setitem__("span", 2.0), "header field 'wing' was changed"),
        (lambda h, a: h.__setitem__("note", "hand made"), "header field 'note' was added"),
        (lambda h, a: h.__setitem__("checksum", "none"), "checksum field is malformed"),
    ],
)
def test_a_file_edited_after_saving_is_refused_naming_what_changed(saved, tmp_path, edit, match):
    _, path = saved
    edited = _rewrite(path, tmp_path / "edited.npz", edit)
    with pytest.raises(ValueError, match=match) as caught:
        aero.Tables.load(edited)
    assert str(caught.value).startswith(f"{edited}: does not match the checksum saved with it")


def test_a_file_without_a_checksum_predates_the_checks_and_is_refused(saved, tmp_path):
    """As Tables.save wrote them before the checks: no checksum, no numerics version."""
    _, path = saved

    def older(header, arrays):
        del header["checksum"], header["numerics_version"]

    old = _rewrite(path, tmp_path / "old.npz", older)
    with pytest.raises(ValueError, match=r"old.npz: no checksum: the file predates the integrity checks .* rebuild"):
        aero.Tables.load(old)


@pytest.mark.parametrize("numerics", [NUMERICS_VERSION - 1, NUMERICS_VERSION + 1, None])
def test_a_file_of_another_numerics_version_is_refused(saved, tmp_path, numerics):
    _, path = saved
    other = _rewrite(path, tmp_path / "other.npz", lambda h, a: h.__setitem__("numerics_version", numerics), seal=True)
    with pytest.raises(
        ValueError,
        match=rf"other.npz: built with numerics version {numerics!r}, but this code "
        rf"computes numerics version {NUMERICS_VERSION}: .* rebuild the tables",
    ):
        aero.Tables.load(other)


def test_other_code_of_the_same_numerics_version_loads_with_one_warning(saved, tmp_path):
    """A refactor (another package version, other vlm sources) must not invalidate a file."""
    tables, path = saved

    def refactored(header, arrays):
        header["version"] = "0.0.1-other"
        header["settings"]["code"]["vlm_sources"] = "0" * 64

    other = _rewrite(path, tmp_path / "refactored.npz", refactored, seal=True)
    with pytest.warns(UserWarning) as caught:
        back = aero.Tables.load(other)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert message.startswith(f"{other}: built by other code")
    assert "package version '0.0.1-other'" in message and "vlm source hash 000000000000..." in message
    assert back.version == "0.0.1-other"
    np.testing.assert_array_equal(back.static["CN"], tables.static["CN"])
    only_version = _rewrite(path, tmp_path / "version.npz", lambda h, a: h.__setitem__("version", "9"), seal=True)
    with pytest.warns(UserWarning, match="package version '9'") as caught:
        aero.Tables.load(only_version)
    assert len(caught) == 1 and "vlm source hash" not in str(caught[0].message)


def test_a_consistent_file_missing_a_header_field_names_it(saved, tmp_path):
    _, path = saved
    no_ref = _rewrite(path, tmp_path / "no_ref.npz", lambda h, a: h.pop("moment_reference"), seal=True)
    with pytest.raises(ValueError, match="no_ref.npz: missing 'moment_reference'"):
        aero.Tables.load(no_ref)
