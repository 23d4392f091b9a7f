"""What a compiled kernel would cost a process: ``python benchmarks/bench_planner_numba.py``.

Numba is not a dependency of fcgrasp; this measures what adding it for §3.2 +
§3.3 would cost, with numba installed outside the project, for example
``pip install --target DIR numba`` (then remove DIR's own numpy) and
``PYTHONPATH=DIR python benchmarks/bench_planner_numba.py``. It prints the CPU
time of ``import numba``, of the first call of one compiled Sutherland–Hodgman
clip (its compilation: every process pays it unless numba caches the machine
code in files, which the project may not write beside its sources), and of one
call from Python once compiled.
"""

from __future__ import annotations

import time

CALLS = 100_000


def main() -> None:
    start = time.process_time()
    try:
        import numba
    except ImportError:
        raise SystemExit("numba is not installed (see this script's docstring)") from None
    t_import = time.process_time() - start
    import numpy as np

    @numba.njit(cache=False)
    def clip(xs, ys, n, a, b, c, out_x, out_y):  # the scalar kernel's loop (fcgrasp.convex.clip)
        m = 0
        px, py = xs[n - 1], ys[n - 1]
        dp = a * px + b * py - c
        for i in range(n):
            qx, qy = xs[i], ys[i]
            dq = a * qx + b * qy - c
            if (dp > 0 and dq < 0) or (dp < 0 and dq > 0):
                t = dp / (dp - dq)
                out_x[m], out_y[m] = px + t * (qx - px), py + t * (qy - py)
                m += 1
            if dq <= 0:
                out_x[m], out_y[m] = qx, qy
                m += 1
            px, py, dp = qx, qy, dq
        return m

    xs, ys = np.array([0.0, 1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0, 1.0])
    out_x, out_y = np.empty(9), np.empty(9)
    start = time.process_time()
    clip(xs, ys, 4, 1.0, 0.3, 0.5, out_x, out_y)
    t_compile = time.process_time() - start
    start = time.process_time()
    for _ in range(CALLS):
        clip(xs, ys, 4, 1.0, 0.3, 0.5, out_x, out_y)
    t_call = (time.process_time() - start) / CALLS
    print(f"numba {numba.__version__}: import {t_import:.2f} s CPU; first call (compiling one clip")
    print(f"kernel) {t_compile:.2f} s; one call from Python after that {1e6 * t_call:.2f} µs")


if __name__ == "__main__":
    main()
