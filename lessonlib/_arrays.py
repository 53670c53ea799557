"""Input checking shared by the public functions: clear errors instead of numpy tracebacks."""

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
    except Exception as exc:  # ragged lists and the like
        raise ValueError(f"{name} must be a numeric array; could not convert it ({exc})") from None
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.bool_)
    ):
        raise ValueError(f"{name} must be a numeric array; got dtype {arr.dtype}")
    if np.iscomplexobj(arr):
        if np.any(np.imag(arr) != 0):
            raise ValueError(f"{name} must be real; got complex entries")
        arr = np.real(arr)
    arr = arr.astype(float)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}-D array; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; it contains NaN or infinity")
    return arr


def finite_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float, or raise ``ValueError`` naming ``name``."""
    if np.ndim(value) != 0 if not isinstance(value, (str, bytes)) else False:
        raise ValueError(f"{name} must be a single real number; got shape {np.shape(value)}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number; got {value!r}") from None
    if not np.isfinite(x):
        raise ValueError(f"{name} must be finite; got {x}")
    return x


def positive_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float ``> 0``, or raise ``ValueError`` naming ``name``."""
    x = finite_scalar(name, value)
    if x <= 0:
        raise ValueError(f"{name} must be > 0; got {x:g}")
    return x


def integer(name: str, value: Any, minimum: int | None = None,
            maximum: int | None = None) -> int:
    """Return ``value`` as an ``int``, or raise ``ValueError`` naming ``name``.

    One rule for every count and index in lessonlib: Python and numpy integers are taken
    as they are, an integral float such as ``3.0`` is accepted (a slider or a computation
    may deliver one), and anything else (``2.5``, a string, a bool, NaN) is refused rather
    than truncated. ``minimum`` and ``maximum`` are inclusive bounds.
    """
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be an integer; got the bool {value!r}")
    if isinstance(value, (int, np.integer)):
        out = int(value)
    elif (isinstance(value, (float, np.floating)) and np.isfinite(value)
          and value == int(value) and abs(value) <= 2**53):  # an exact integer as a float
        out = int(value)
    else:
        raise ValueError(f"{name} must be an integer; got {value!r}")
    if minimum is not None and out < minimum:
        raise ValueError(f"{name} must be >= {minimum}; got {out}")
    if maximum is not None and out > maximum:
        raise ValueError(f"{name} must be <= {maximum}; got {out}")
    return out


def index(name: str, value: Any, size: int, what: str = "index") -> int:
    """Return a 0-based index in ``0..size-1``, or raise ``ValueError`` naming ``name``.

    A negative index is refused: in lessonlib ``-1`` never means "the last one" (agents
    and edges are numbered, and a sign slip should not silently pick another one).
    """
    i = integer(name, value)
    if not 0 <= i < size:
        raise ValueError(f"{name} = {i} is not a valid {what}: 0-based, in 0..{size - 1}"
                         + (" (a negative index does not count from the end here)"
                            if i < 0 else ""))
    return i


def norm2(M: ArrayLike) -> float:
    """Return the spectral norm ``||M||_2``, computed on the nonzero rows and columns only.

    The same value as ``numpy.linalg.norm(M, 2)``; the delayed terms of a network,
    ``Lbar_k kron BK``, touch a few block columns, so their norm costs a small SVD instead of
    one of the whole relative state.
    """
    M = np.asarray(M)
    if M.size == 0:
        return 0.0
    rows = np.flatnonzero(np.any(M != 0, axis=1))
    cols = np.flatnonzero(np.any(M != 0, axis=0))
    if rows.size == 0:
        return 0.0
    return float(np.linalg.norm(M[np.ix_(rows, cols)], 2))


def frozen(arr: np.ndarray) -> np.ndarray:
    """Return a read-only copy of ``arr`` (the model objects are immutable)."""
    out = np.array(arr, dtype=float, copy=True)
    out.flags.writeable = False
    return out


def per_edge(name: str, value: Any, r: int, *, allow_scalar: bool = True) -> np.ndarray:
    """Return one float per edge from a scalar or a length-``r`` sequence."""
    arr = real_array(name, value)
    if arr.ndim == 0 and allow_scalar:
        arr = np.full(r, float(arr))
    if arr.shape != (r,):
        raise ValueError(
            f"{name} needs one value per edge (r = {r}, in Procedure 1 order); "
            f"got shape {arr.shape}"
        )
    return arr


def as_system(value: Any, name: str = "system") -> MultiAgentSystem:
    """Return the :class:`~lessonlib.MultiAgentSystem` meant by ``value``, or raise ``ValueError``.

    The one rule of lessonlib for every function that takes a system: a
    ``MultiAgentSystem`` is used as it is, and an :class:`lessonlib.examples.Example`
    (anything whose ``.system`` is one) stands for its ``.system``. Anything else is
    refused with a message naming ``name``. (The class is recognised by a marker, so the
    modules that :mod:`lessonlib.system` itself imports can use this too.)

    Examples
    --------
    >>> import lessonlib as ll
    >>> ex = ll.examples.repaired()
    >>> as_system(ex) is ex.system
    True
    """
    if getattr(type(value), "_lessonlib_system", False):
        return value
    inner = getattr(value, "system", None)
    if getattr(type(inner), "_lessonlib_system", False):
        return inner
    raise ValueError(f"{name} must be a lessonlib.MultiAgentSystem (or an examples.Example, "
                     f"whose .system is used); got {type(value).__name__}")
