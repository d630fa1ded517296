"""Numeric calls of casadi Functions through bound scratch buffers (internal).

Every equation of :mod:`flightsim` is written once, from casadi primitives, and evaluated
with numbers through the same :class:`casadi.Function` (the approach of ``aero.model``): an
ordinary casadi call costs ~40 us in conversions, a call through ``Function.buffer`` a few
microseconds.  :class:`Numeric` binds numpy arrays once and copies inputs in and outputs out.

Layout: a casadi (n x m) dense matrix is stored column-major, which is the memory layout of a
C-ordered numpy array of shape (m, n); so an (n x N) mapped input is bound to a numpy array of
shape (N, n), one row per point.
"""

from __future__ import annotations

import shutil
import threading
import warnings

import casadi as ca
import numpy as np

#: Flags for casadi's just-in-time compilation of the table-mode integrator (flightsim.integrate).
JIT_FLAGS = ["-O3", "-march=native"]


def have_compiler() -> bool:
    """True when a C compiler (``cc``, ``gcc`` or ``clang``) is on the PATH for casadi's jit."""
    return any(shutil.which(c) for c in ("cc", "gcc", "clang"))


def jit(function: ca.Function, name: str | None = None) -> ca.Function:
    """``function`` compiled to machine code by casadi's shell jit, or itself without a compiler.

    The compiled Function computes the same expression graph; results agree with the VM to
    round-off (the compiler may contract multiply-adds).  Without a C compiler a warning is
    issued once per call and the virtual machine is used.
    """
    if not have_compiler():
        warnings.warn(
            "no C compiler on the PATH: the casadi virtual machine is used (slower)", RuntimeWarning, stacklevel=2
        )
        return function
    ins = [ca.MX.sym(function.name_in(i), function.sparsity_in(i)) for i in range(function.n_in())]
    outs = function(*ins)
    outs = list(outs) if isinstance(outs, (list, tuple)) else [outs]
    return ca.Function(
        name or function.name() + "_jit",
        ins,
        outs,
        [function.name_in(i) for i in range(function.n_in())],
        [function.name_out(i) for i in range(function.n_out())],
        {"jit": True, "compiler": "shell", "jit_options": {"flags": JIT_FLAGS, "verbose": False}},
    )


class Numeric:
    """A casadi Function evaluated with numbers through bound buffers.

    Parameters
    ----------
    function : casadi.Function
        Dense inputs and outputs.

    ``self(*args)`` copies each argument (array_like of the input's size) into its buffer,
    evaluates, and returns a tuple of output arrays (copies), each of shape
    ``(n_cols, n_rows)`` squeezed to ``(n_rows,)`` for a column vector.  Thread-safe (a lock
    guards the buffers).  ``self.function`` is the casadi Function itself.
    """

    def __init__(self, function: ca.Function):
        self.function = function
        self._ins = [np.zeros((function.size2_in(i), function.size1_in(i))) for i in range(function.n_in())]
        self._outs = [np.zeros((function.size2_out(i), function.size1_out(i))) for i in range(function.n_out())]
        self._flat = [a.reshape(-1) for a in self._ins]
        self._squeeze = [o[0] if o.shape[0] == 1 else o for o in self._outs]
        self._buffer, self._trigger = function.buffer()
        for i, a in enumerate(self._ins):
            self._buffer.set_arg(i, memoryview(a))
        for k, a in enumerate(self._outs):
            self._buffer.set_res(k, memoryview(a))
        self._lock = threading.Lock()
        # Our Functions are arithmetic, interpolants and their maps: they have no failure mode,
        # so the status (a ~1 us call) is checked once here, at zero inputs, not on every call.
        self._trigger()
        if self._buffer.ret() != 0:
            raise RuntimeError(f"casadi evaluation of {function.name()} failed (status {self._buffer.ret()})")

    def __call__(self, *args):
        with self._lock:
            for a, v in zip(self._flat, args):
                a[:] = np.ravel(v)
            self._trigger()
            return tuple(o.copy() for o in self._squeeze)

    def __reduce__(self):
        return Numeric, (self.function,)
