"""Input checking shared by the public functions: clear errors instead of numpy tracebacks."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike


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
