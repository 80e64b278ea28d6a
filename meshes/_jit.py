"""The one numba configuration every kernel of the project compiles with.

Kernels (``lattice/_kernels.py``, ``continuum/_kernels.py``, ...) import ``njit`` from
here so that caching, fastmath and error model are set in one place.
"""

import functools

import numba

#: ``njit`` is always nopython (passing ``nopython`` again only warns). ``cache=True`` so a
#: kernel compiles once per machine; ``fastmath`` stays off because the exact references and the integer automaton must be bit-reproducible;
#: ``error_model="numpy"`` keeps division semantics identical to numpy's.
NUMBA_FLAGS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}

njit = functools.partial(numba.njit, **NUMBA_FLAGS)
