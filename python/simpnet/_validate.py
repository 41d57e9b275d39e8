"""Argument checks shared by the workspace generator and the query sets: each raises
ValueError naming the argument and what was expected."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

#: The workspace families (SPEC section 2).
FAMILIES = ("simple", "complex")
#: The collision backends of CollisionChecker (the core refuses any other name).
COLLISION_BACKENDS = ("spheres", "cover", "fcl")


def _wrap(delta: np.ndarray) -> np.ndarray:
    return (delta + np.pi) % (2 * np.pi) - np.pi


def _family(family: Any, name: str = "family") -> str:
    if family not in FAMILIES or not isinstance(family, str):
        raise ValueError(f"{name}: expected one of {FAMILIES}, got {family!r}")
    return family


def _collision_backend(value: Any, name: str) -> str:
    """``value`` if it names a collision backend, else ValueError naming ``name``: settings that
    are stored (evaluation, data set) are checked when made, not when a checker is built."""
    if value not in COLLISION_BACKENDS or not isinstance(value, str):
        raise ValueError(f"{name}: expected one of {', '.join(COLLISION_BACKENDS)}, got {value!r}")
    return value


def _seed(seed: Any, name: str = "seed") -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"{name}: expected a non-negative int, got {seed!r}")
    return int(seed)


def _count(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 0:
        raise ValueError(f"{name}: expected a non-negative int, got {value!r}")
    return int(value)


def _finite(value: Any, name: str) -> float:
    try:
        finite = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(value)
    except OverflowError:  # an int beyond float range
        finite = False
    if not finite:
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value)


def _pair(value: Any, name: str) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected (lo, hi), got {value!r}") from None
    return _finite(lo, name), _finite(hi, name)


def _region(region: Any) -> tuple[tuple[float, float], ...]:
    try:
        axes = list(region)
    except TypeError:
        raise ValueError(f"region: expected ((x_lo, x_hi), (y_lo, y_hi), (z_lo, z_hi)), got {region!r}") from None
    if len(axes) != 3:
        raise ValueError(f"region: expected 3 (lo, hi) ranges, got {len(axes)}")
    out = tuple(_pair(a, "region") for a in axes)
    if any(lo > hi for lo, hi in out):
        raise ValueError(f"region: expected lo <= hi on every axis, got {out}")
    return out


def _float_array(value: Any, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    if not isinstance(value, list):
        raise ValueError(f"{name}: expected a nested list of numbers")
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a nested list of numbers of shape "
                         f"{tuple('n' if s is None else s for s in shape)}") from None
    if len(value) == 0:
        arr = arr.reshape((0,) + tuple(s for s in shape[1:]))
    if arr.ndim != len(shape) or any(s is not None and a != s for a, s in zip(arr.shape, shape)):
        raise ValueError(f"{name}: expected shape {tuple('n' if s is None else s for s in shape)}, "
                         f"got {arr.shape}")
    if not _all_numbers(value):
        raise ValueError(f"{name}: expected numbers, not booleans or strings")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: expected finite numbers")
    return arr


def _all_numbers(value: Any) -> bool:
    if isinstance(value, list):
        return all(_all_numbers(v) for v in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)
