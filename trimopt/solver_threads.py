"""One BLAS thread for CasADi's linear solvers (MUMPS under Ipopt).

CasADi ships its own OpenBLAS (``libcasadi-tp-openblas``), which MUMPS calls for the
dense kernels of its fronts. The fronts of trimopt's KKT systems (collocation OCPs, trims)
are far too small to gain from threads, while OpenBLAS' worker threads, started when the
library is loaded, busy-wait and cost time on a shared machine (see docs/scaling.md).

:func:`limit_casadi_blas_threads` loads that library with ``OPENBLAS_NUM_THREADS=1`` in
the environment (OpenBLAS reads it when it is loaded), then restores the environment, so
numpy's own OpenBLAS and child processes are untouched. A user's own
``OPENBLAS_NUM_THREADS`` wins. It is called once when :mod:`trimopt` is imported.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os

__all__ = ["limit_casadi_blas_threads"]

_LIB = "libcasadi-tp-openblas.so.0"


def limit_casadi_blas_threads() -> bool:
    """Load CasADi's OpenBLAS single-threaded, if it is there and not yet configured.

    Returns
    -------
    bool
        True when the library was loaded with one thread by this call (False: the user
        set ``OPENBLAS_NUM_THREADS``, or this CasADi build has no such library).
    """
    if "OPENBLAS_NUM_THREADS" in os.environ:
        return False
    spec = importlib.util.find_spec("casadi")
    if spec is None or not spec.submodule_search_locations:
        return False
    path = os.path.join(list(spec.submodule_search_locations)[0], _LIB)
    if not os.path.exists(path):
        return False
    os.environ["OPENBLAS_NUM_THREADS"] = "1"
    try:
        ctypes.CDLL(path).openblas_set_num_threads(1)
    except (OSError, AttributeError):  # another platform or build: leave it as it is
        return False
    finally:
        del os.environ["OPENBLAS_NUM_THREADS"]
    return True
