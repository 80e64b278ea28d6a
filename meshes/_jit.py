"""The one numba configuration every kernel of the project compiles with.

Kernels (``lattice/_kernels.py``, ``continuum/_kernels.py``, ...) import ``njit`` from
here so that caching, fastmath and error model are set in one place.
"""

import functools
import os

# The parallel kernels (continuum/_kernels.py) are launched about a thousand times per
# ``reproduce`` on small inputs (the exact l1 ridges query the distance once per candidate
# piece). OpenMP's default wait policy spins idle threads between launches; on a busy 2-core
# machine that burnt three times the queries' own CPU time. Passive waiting changes no result.
# Set before numba loads its OpenMP layer, unless the caller chose a policy.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

import numba  # noqa: E402 - after the wait policy

#: ``njit`` is always nopython (passing ``nopython`` again only warns). ``cache=True`` so a
#: kernel compiles once per machine; ``fastmath`` stays off because the exact references and the integer automaton must be bit-reproducible;
#: ``error_model="numpy"`` keeps division semantics identical to numpy's.
NUMBA_FLAGS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}

njit = functools.partial(numba.njit, **NUMBA_FLAGS)
