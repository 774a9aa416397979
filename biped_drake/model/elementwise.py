"""Elementwise operations for rules written once and evaluated two ways: on float arrays (NUMPY),
or on arrays of pydrake.symbolic Expressions (SYMBOLIC), which a `SymbolicVectorSystem` compiles
into a C++ System. numpy's own functions cannot do the second: they ask a Formula for its truth."""

from __future__ import annotations

import numpy as np
from pydrake import symbolic


class NUMPY:
    where = staticmethod(np.where)
    greater = staticmethod(np.greater)
    greater_equal = staticmethod(np.greater_equal)
    less = staticmethod(np.less)
    logical_and = staticmethod(np.logical_and)
    minimum = staticmethod(np.minimum)
    maximum = staticmethod(np.maximum)
    abs = staticmethod(np.abs)
    sqrt = staticmethod(np.sqrt)
    arcsin = staticmethod(np.arcsin)


def _map(f, *args):
    """f over the broadcast elements of args, as an object array of their shape."""
    args = np.broadcast_arrays(*(np.asarray(a, dtype=object) for a in args))
    out = np.array([f(*xs) for xs in zip(*(a.ravel() for a in args))], dtype=object).reshape(args[0].shape)
    return out[()] if out.ndim == 0 else out  # a scalar stays a scalar


class SYMBOLIC:
    where = staticmethod(lambda c, a, b: _map(symbolic.if_then_else, c, a, b))
    greater = staticmethod(lambda a, b: _map(lambda x, y: x > y, a, b))
    greater_equal = staticmethod(lambda a, b: _map(lambda x, y: x >= y, a, b))
    less = staticmethod(lambda a, b: _map(lambda x, y: x < y, a, b))
    logical_and = staticmethod(lambda a, b: _map(symbolic.logical_and, a, b))
    minimum = staticmethod(lambda a, b: _map(symbolic.min, a, b))
    maximum = staticmethod(lambda a, b: _map(symbolic.max, a, b))
    abs = staticmethod(lambda a: _map(abs, a))
    sqrt = staticmethod(lambda a: _map(symbolic.sqrt, a))
    arcsin = staticmethod(lambda a: _map(symbolic.asin, a))
