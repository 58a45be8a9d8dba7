"""One linear-algebra thread while an identification runs (:func:`single_thread`).

The least squares of an identification factorises a tall, narrow Jacobian (thousands of rows,
a few to twenty columns) at every iteration.  OpenBLAS splits such a factorisation over its
threads, and on a machine whose cores are busy with other work the threads spin waiting for
each other: an 8770 × 16 SVD took 3.7 ms of CPU on one thread and 184 ms (670 ms wall) on two
of a shared two-core machine.  The computation is the same on one thread; only its rounding
may differ, as it does between processors (the fits' tight tolerances hold their optima to
well below 1e-6 relative either way).

The OpenBLAS libraries loaded in the process (numpy's and scipy's) are found in
``/proc/self/maps`` and set through their ``openblas_set_num_threads``; where there is no such
file or library (another BLAS, another system), nothing is changed.
"""

from __future__ import annotations

import contextlib
import ctypes


def _openblas_libraries() -> list:
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as f:
            paths = {line.split()[-1] for line in f if "openblas" in line.split()[-1].lower() and ".so" in line.split()[-1]}
    except OSError:
        return []
    libs = []
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in ("scipy_", ""):
            get = getattr(lib, f"{prefix}openblas_get_num_threads64_", None) or getattr(lib, f"{prefix}openblas_get_num_threads", None)
            put = getattr(lib, f"{prefix}openblas_set_num_threads64_", None) or getattr(lib, f"{prefix}openblas_set_num_threads", None)
            if get is not None and put is not None:
                get.restype = ctypes.c_int
                put.argtypes = [ctypes.c_int]
                libs.append((get, put))
                break
    return libs


@contextlib.contextmanager
def single_thread():
    """Run the block with every loaded OpenBLAS on one thread, then restore their counts."""
    libs = _openblas_libraries()
    before = [get() for get, _ in libs]
    for _, put in libs:
        put(1)
    try:
        yield
    finally:
        for (_, put), n in zip(libs, before):
            put(n)
