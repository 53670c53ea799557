"""Argument checks for the public entry points: a ``ValueError`` that names the argument."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from .system import MultiAgentSystem


def real_array(name: str, value: ArrayLike, ndim: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite real float array, or raise ``ValueError`` naming ``name``."""
    try:
        arr = np.asarray(value)
    except Exception as exc:  # ragged lists, objects whose __array__ raises
        raise ValueError(f"{name} must be a numeric array; could not convert it ({exc})") from None
    if not (np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.bool_)):
        raise ValueError(f"{name} must be a numeric array; got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise ValueError(f"{name} must be real; got complex entries")
        arr = arr.real
    arr = arr.astype(float)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}-D array; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; it contains NaN or infinity")
    return arr


def finite_scalar(name: str, value: Any, minimum: float | None = None) -> float:
    """Return ``value`` as a finite float (``> minimum`` when given), or raise ``ValueError``."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or np.ndim(value) != 0:
        raise ValueError(f"{name} must be a single real number; got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number; got {value!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite; got {x}")
    if minimum is not None and not x > minimum:
        raise ValueError(f"{name} must be > {minimum:g}; got {x:g}")
    return x


def integer(name: str, value: Any, minimum: int | None = None,
            maximum: int = 10**15) -> int:
    """Return ``value`` as an ``int`` (``3.0`` too; not ``2.5``, a bool, NaN), within bounds.

    No count or index is above 10**15: beyond, a size is absurd (and overflows a float).
    """
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be an integer; got the bool {value!r}")
    if isinstance(value, (int, np.integer)):
        out = int(value)
    elif isinstance(value, (float, np.floating)) and np.isfinite(value) and value == int(value):
        out = int(value)
    else:
        raise ValueError(f"{name} must be an integer; got {value!r}")
    if minimum is not None and out < minimum:
        raise ValueError(f"{name} must be >= {minimum}; got {out}")
    if out > maximum:
        raise ValueError(f"{name} must be <= {maximum:.4g}; got {value!r}")
    return out


def slice_edges(k1: Any, k2: Any, r: int) -> tuple[int, int]:
    """Return the 0-based edges ``k1 != k2`` of a slice of the ``r`` delay bounds."""
    k1, k2 = (integer(name, k, 0, r - 1) for name, k in (("k1", k1), ("k2", k2)))
    if k1 == k2:
        raise ValueError(f"k1 and k2 must be two different edges; got {k1} twice")
    return k1, k2


def per_edge(name: str, value: Any, r: int, minimum: float = 0.0,
             below: float | None = None) -> np.ndarray:
    """Return one float per edge (a scalar means every edge) in ``[minimum, below)``."""
    arr = real_array(name, value)
    if arr.ndim == 0:
        arr = np.full(r, float(arr))
    if arr.shape != (r,):
        raise ValueError(f"{name} needs one value per edge (r = {r}, in Procedure 1 order); "
                         f"got shape {arr.shape}")
    bad = np.flatnonzero((arr < minimum) | (arr >= below if below is not None else False))
    if bad.size:
        k = int(bad[0])
        bound = f"[{minimum:g}, {below:g})" if below is not None else f">= {minimum:g}"
        why = " (Theorem 1 needs mu_k < 1)" if below == 1 else ""
        raise ValueError(f"{name}_{k + 1} = {arr[k]:g} must be {bound}{why}")
    return arr


def as_system(value: Any, name: str = "system") -> MultiAgentSystem:
    """Return the ``MultiAgentSystem`` meant: the system itself, or an ``Example``'s ``.system``.

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> as_system(ex) is ex.system
    True
    """
    # the class is recognised by a marker: system.py imports this module, not the reverse
    if getattr(type(value), "_lessonlib_system", False):
        return value
    if getattr(type(getattr(value, "system", None)), "_lessonlib_system", False):
        return value.system
    raise ValueError(f"{name} must be a lessonlib.MultiAgentSystem (or an examples.Example, "
                     f"whose .system is used); got {type(value).__name__}")


def frozen(arr: ArrayLike) -> np.ndarray:
    """Return a read-only float copy of ``arr`` (the model objects are immutable)."""
    out = np.array(arr, dtype=float, copy=True)
    out.flags.writeable = False
    return out
