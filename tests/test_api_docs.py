"""Every parameter of the packages' public faces is documented: each argument of a public
function or class constructor, and each field of a public dataclass, is named in its
docstring (the habit python-control keeps; issue-free for a newcomer reading help())."""

from __future__ import annotations

import dataclasses
import importlib
import inspect

import pytest

SKIP = {"self", "cls", "args", "kwargs"}


def _public(package):
    module = importlib.import_module(package)
    for name in module.__all__:
        yield f"{package}.{name}", getattr(module, name)


def _undocumented(obj) -> list[str]:
    if inspect.isfunction(obj):
        names, doc = list(inspect.signature(obj).parameters), obj.__doc__ or ""
    elif inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        names, doc = [f.name for f in dataclasses.fields(obj) if f.init], obj.__doc__ or ""
    elif inspect.isclass(obj) and obj.__init__ is not object.__init__ and inspect.isfunction(obj.__init__):
        names, doc = (
            list(inspect.signature(obj.__init__).parameters),
            (obj.__doc__ or "") + (obj.__init__.__doc__ or ""),
        )
    else:
        return []
    return [n for n in names if n not in SKIP and not n.startswith("_") and n not in doc]


@pytest.mark.parametrize("package", ["vlm", "aero", "flightsim"])
def test_every_public_parameter_is_named_in_its_docstring(package):
    missing = {name: bad for name, obj in _public(package) if (bad := _undocumented(obj))}
    assert not missing, missing


#: Public callables that forward ``**kwargs`` to a fixed signature (tested below).
FORWARDING = {"flightsim.free_to_roll", "flightsim.free_to_pitch"}


def _accepts_any_keyword(obj) -> bool:
    target = obj.__init__ if inspect.isclass(obj) else obj
    if not inspect.isfunction(target):  # a builtin or inherited constructor (object, Exception, tuple)
        return False
    return any(p.kind is p.VAR_KEYWORD for p in inspect.signature(target).parameters.values())


@pytest.mark.parametrize("package", ["vlm", "aero", "flightsim"])
def test_no_public_function_swallows_unknown_keywords(package):
    """A misspelt keyword is an error, never silently ignored: no public function or class of
    the packages' faces takes ``**kwargs`` (the few methods that forward them are tested
    below)."""
    swallowing = [
        name for name, obj in _public(package) if callable(obj) and name not in FORWARDING and _accepts_any_keyword(obj)
    ]
    assert not swallowing, swallowing


def test_keywords_forwarded_to_a_fixed_signature_are_checked_there():
    """The public callables that forward ``**kwargs`` pass them to a fixed signature, so a
    misspelt keyword raises TypeError naming it."""
    import flightsim as fs

    aircraft = fs.default_aircraft()
    with pytest.raises(TypeError, match="dampin"):
        fs.free_to_roll(aircraft, 0.4, 15.0, dampin=0.1)
    with pytest.raises(TypeError, match="pivto"):
        fs.free_to_pitch(aircraft, 0.4, 15.0, pivto=0.5)
    with pytest.raises(TypeError, match="mas"):
        aircraft.replace(mas=1.0)
