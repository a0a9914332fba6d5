"""Compile Mantis' kernels ahead of use, in parallel processes (``mantis warmup``).

Numba compiles a kernel on its first call and caches the machine code on disk; a fresh
install therefore pays for every kernel family once, at the first call that needs it. The
warm-up runs one small call of each family (the README tour's functions) in a pool of worker
processes, so the families compile side by side on the machine's cores and land in the shared
on-disk cache; later processes load them in milliseconds.

Families are independent tasks; a kernel that two families share may be compiled twice (the
cache keeps one), which costs less than serialising the families.
"""
from __future__ import annotations

import os
import time

__all__ = ["FAMILIES", "warmup"]


def _spatial():
    import numpy as np

    import mantis as mt
    V = np.array([0.1, 0.2, 0.3, 1.0, 2.0, 3.0])
    T = mt.exp6(V)
    mt.log6(T), mt.adjoint(T), mt.log3(T[:3, :3]), mt.exp3(V[:3])
    mt.exp6(np.stack([V, V]))


def _kinematics():
    import numpy as np

    import mantis as mt
    r = mt.models.load("ur5")
    q = np.zeros(r.nq)
    mt.fk(r, q), mt.fk_all(r, q), mt.jacobian(r, q), mt.jacobian(r, q, ref="body")
    mt.fk(r, np.zeros((2, r.nq)))


def _ik():
    import mantis as mt
    r = mt.models.load("ur5")
    q = r.neutral() + 0.1
    mt.ik(r, mt.fk(r, q), seed=0)
    mt.ik(r, mt.fk(r, q[None]), seed=0)


def _analytic_ik():
    import mantis as mt
    r = mt.models.load("ur5")
    mt.analytic_ik(r, mt.fk(r, r.neutral() + 0.1))


def _dynamics():
    import numpy as np

    import mantis as mt
    r = mt.models.load("ur5")
    q, z = np.zeros(r.nq), np.zeros(r.nv)
    mt.rnea(r, q, z, z), mt.mass_matrix(r, q), mt.forward_dynamics(r, q, z, z)
    mt.rnea(r, np.zeros((2, r.nq)), np.zeros((2, r.nv)), np.zeros((2, r.nv)))


def _simulate():
    import numpy as np

    import mantis as mt
    r = mt.models.load("ur5")
    mt.simulate(r, np.zeros(r.nq), np.zeros(r.nv), 0.01, 1e-3)


def _control():
    import numpy as np

    import mantis as mt
    r = mt.models.load("ur5")
    q, z = r.neutral(), np.zeros(r.nv)
    law = mt.ComputedTorque(r, 10.0, 2.0)
    law(0.0, q, z, q)
    mt.simulate_control(r, q, z, law, q, 0.01)


def _trajectory():
    import numpy as np
    import scipy.interpolate

    import mantis as mt
    r = mt.models.load("ur5")
    q = r.neutral()
    path = scipy.interpolate.CubicSpline([0, 0.5, 1], [q, q + 0.4, q - 0.3])
    mt.time_optimal(path, r.velocity_limit, np.full(r.nv, 5.0), robot=r)


def _planning():
    import mantis as mt
    from mantis.planning import box
    r = mt.models.load("panda")
    w = mt.CollisionWorld(r, [box([0.1, 0.1, 0.1], [0.6, 0.3, 0.6])])
    q = r.neutral()
    w.in_collision(q), w.motion_valid(q, q + 0.1), w.distance(q)
    mt.rrt_connect(w, q, q + 0.2, seed=0, max_samples=20)


def _vision():
    import mantis as mt
    cam = mt.Camera(500.0, 500.0, 320.0, 240.0, dist=(-0.1, 0.01, 0.0, 0.0, 0.0))
    mt.project(cam, [[0.1, 0.0, 1.0], [0.0, 0.1, 2.0]])


def _sensors():
    import numpy as np

    import mantis as mt
    r = mt.models.load("panda")
    q = np.tile(r.neutral(), (3, 1))
    mt.imu_signals(r, q, q * 0.1, q * 0.01)


#: name -> one small call of each kernel family (the README tour's functions).
FAMILIES = {"spatial": _spatial, "kinematics": _kinematics, "ik": _ik,
            "analytic_ik": _analytic_ik, "dynamics": _dynamics, "simulate": _simulate,
            "control": _control, "trajectory": _trajectory, "planning": _planning,
            "vision": _vision, "sensors": _sensors}


def _run(name):
    os.environ["MANTIS_COMPILE_NOTICE"] = "0"  # the parent reports
    t = time.perf_counter()
    FAMILIES[name]()
    return name, time.perf_counter() - t


def warmup(*, jobs=None, families=None, report=print):
    """Compile (or load from the on-disk cache) every kernel family in ``jobs`` worker
    processes (default: the usable cores); ``report(line)`` is called as each finishes.
    Returns {family: seconds}. Not a textbook algorithm (the library's start-up)."""
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from multiprocessing import get_context

    names = list(FAMILIES) if families is None else list(families)
    for n in names:
        if n not in FAMILIES:
            from .errors import InvalidInputError
            raise InvalidInputError(f"unknown kernel family {n!r} (one of {', '.join(FAMILIES)})")
    if jobs is None:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    jobs = max(1, min(int(jobs), len(names)))
    out = {}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as ex:
        for f in as_completed([ex.submit(_run, n) for n in names]):
            n, dt = f.result()
            out[n] = dt
            report(f"  {n:12s} {dt:7.2f} s")
    report(f"{len(names)} kernel families ready in {time.perf_counter() - t0:.1f} s "
           f"({jobs} processes)")
    return out
