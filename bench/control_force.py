"""Benchmark: 10 s of a Panda pressing on a wall under hybrid motion–force control (MR 11.6) at
1 kHz with RK4 (the wall acting inside the plant at every RK4 stage), the law inside the
compiled loop against the same law (its numpy version) in the interpreted loop, same process.
The interpreted run is timed over 0.5 s and scaled (it is linear in the number of steps).

Run: .venv/bin/python bench/control_force.py   Writes nothing.
"""
import time

import numpy as np

import mantis as mt
from mantis.control import HybridMotionForce, Wall, simulate_control


def main():
    panda = mt.models.load("panda")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    x0 = mt.fk(panda, q0)[:3, 3]
    wall = Wall(x0 - [0, 0, 0.001], [0, 0, 1.0], stiffness=1e4)
    law = HybridMotionForce(panda, x0 + [0, 0.03, 0], 900.0, 60.0, kp_null=10.0, kd_null=5.0,
                            normal=wall, f_d=[0, 0, -20.0], kfp=1.0, kfi=20.0)

    def run(T, compiled):
        return simulate_control(panda, q0, np.zeros(7), law, q0, T, dt=1e-3, method="rk4",
                                environment=wall, saturate=False, compiled=compiled)

    t = time.perf_counter()
    run(0.01, True)
    first = time.perf_counter() - t
    best = np.inf
    for _ in range(3):
        t = time.perf_counter()
        res = run(10.0, True)
        best = min(best, time.perf_counter() - t)
    assert res.success
    T_py = 0.5
    t = time.perf_counter()
    run(T_py, False)
    py = (time.perf_counter() - t) * 10.0 / T_py
    print("hybrid motion–force, Panda on a wall, 10 s at 1 kHz, RK4 (10 000 steps, 40 000 "
          "contact + forward-dynamics evaluations)")
    print(f"  first call (compile or cache load) {first:8.2f} s")
    print(f"  compiled loop                      {best:8.3f} s   real-time factor "
          f"{10.0 / best:7.1f}x")
    print(f"  interpreted loop (scaled from {T_py} s) {py:8.2f} s   real-time factor "
          f"{10.0 / py:7.2f}x")
    print(f"  ratio interpreted / compiled       {py / best:8.1f}x")
    print(f"  final force on the wall {res.contact_force[-1, 2]:.3f} N (F_d = 20 N)")


if __name__ == "__main__":
    main()
