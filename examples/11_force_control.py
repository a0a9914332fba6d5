"""Modern Robotics ch. 11.5–11.7: force control, hybrid motion–force control and impedance
control of a Panda against a stiff wall (a spring–damper plane acting inside the simulation).

Checks: force control settles at the desired force (MR eq. 11.50: the integral term removes the
error); hybrid control (MR eq. 11.64) keeps the force while tracking a motion along the wall; the
impedance law's static contact matches the two springs in series, K (x_d − x) = k_wall d.
"""
import numpy as np

import mantis as mt
from mantis.control import ForceControl, HybridMotionForce, Impedance, Wall

panda = mt.models.load("panda")
q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
x0 = mt.fk(panda, q0)[:3, 3]
k_wall = 1e4
floor = Wall(x0 - [0, 0, 0.001], [0, 0, 1.0], stiffness=k_wall)    # 1 mm below the flange
fd = np.array([0.0, 0.0, -20.0])                                   # press 20 N down


def run(law, T=2.0):
    res = mt.simulate_control(panda, q0, np.zeros(7), law, q0, T, environment=floor,
                              saturate=False)
    assert res.success, res.message
    return res


# Force control (MR 11.5): the force the robot exerts, −f, settles at F_d.
res = run(ForceControl(panda, fd, 1.0, 20.0, damping=30.0))
print(f"force control: exerted {-res.contact_force[-1]} N (F_d = {fd})")
assert np.allclose(-res.contact_force[-1], fd, atol=0.2)

# Hybrid motion–force control (MR 11.6): force along the normal, motion along y.
goal = x0 + [0.0, 0.03, 0.0]
res = run(HybridMotionForce(panda, goal, 900.0, 60.0, kp_null=10.0, kd_null=5.0, normal=floor,
                            f_d=fd, kfp=1.0, kfi=20.0))
x = mt.fk(panda, res.q[-1])[:3, 3]
print(f"hybrid: pushes {res.contact_force[-1, 2]:.3f} N, y error {abs(x[1] - goal[1]):.1e} m")
assert abs(res.contact_force[-1, 2] - 20.0) < 0.2 and abs(x[1] - goal[1]) < 1e-3

# Impedance control (MR 11.7.1) with a target 9 mm inside the wall: springs in series.
K = 2000.0
xt = x0 + [0.0, 0.0, -0.01]
res = run(Impedance(panda, xt, [800.0, 800.0, K], 120.0, kp_null=10.0, kd_null=5.0), T=3.0)
f = res.contact_force[-1, 2]
d = floor.penetration(mt.fk(panda, res.q[-1])[:3, 3])
f_series = K * k_wall / (K + k_wall) * (floor.point[2] - xt[2])   # K (x − x_d) = k d, in series
print(f"impedance: contact {f:.3f} N, springs in series {f_series:.3f} N, penetration "
      f"{1e3 * d:.3f} mm")
assert abs(f - f_series) < 0.01 * f_series and abs(f - k_wall * d) < 1e-6 * f
