"""Compiled numerics, for the code that runs in the 500 Hz control loop.

On 3- to 7-element arrays, numpy's per-call cost is most of the work, and several times larger when
the caches are cold, as they are at every wake-up of a 500 Hz loop; compiled with numba, a function
is one call. Each function is compiled for its signature when its module is imported (or loaded
from numba's on-disk cache), never by a first call in the middle of a control loop.
"""

from numba import njit, types

F = types.float64
# float arrays of 1 to 4 dimensions, any layout, read-only or not (arguments are never written to)
V, M, T3, T4 = (types.Array(F, ndim, "A", readonly=True) for ndim in (1, 2, 3, 4))


def compiled(signature):
    """``njit`` for ``signature`` (e.g. ``V(V, F)``), compiled at import and cached on disk; an array it
    returns is a new, writable one."""
    returns = signature.return_type
    if isinstance(returns, types.Array):
        signature = returns.copy(readonly=False)(*signature.args)
    return njit(signature, cache=True)
