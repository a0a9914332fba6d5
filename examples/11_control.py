"""Modern Robotics ch. 11: robot control.

Computed torque (MR 11.4.3) against PD + gravity compensation (MR 11.4.2) on the Panda when the
controller's model has 10 % mass error: both stay bounded, computed torque tracks a quintic
better, and the steady-state offsets left by the wrong gravity model are the ones the laws
predict; with an exact model only the 1 ms zero-order hold disturbs ë + K_d ė + K_p e = 0. Velocity-input task-space control (MR 11.3.2, eq. 11.16) on the UR5: the pose error decays
as e^{−K_p t} along the geodesic. LQR on the planar 2R arm linearized about its upright
equilibrium (Ogata ch. 10 with mt.linearize): the nonlinear arm is balanced from a 0.1 rad tilt.
"""
import numpy as np

import mantis as mt

# --- computed torque vs PD + gravity, 10 % model error (MR 11.4) ---------------------------
panda = mt.models.load("panda")
q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
traj = mt.quintic_trajectory(q0, q0 + 0.5, 1.5)
model = mt.scaled_inertia(panda, 1.1)                  # the controller believes 10 % heavier
kp, kd = 100.0, 20.0
ct_exact = mt.ComputedTorque(panda, kp, kd)
ct = mt.ComputedTorque(model, kp, kd)
Md = np.diag(mt.mass_matrix(model, q0))                 # PD + g with the same bandwidth
pdg = mt.PDGravity(model, kp * Md, kd * Md)
runs = {name: mt.simulate_control(panda, q0, np.zeros(7), law, traj, 3.0, dt=1e-3)
        for name, law in [("computed torque, exact model", ct_exact),
                          ("computed torque, 10 % mass error", ct),
                          ("PD + gravity, 10 % mass error", pdg)]}
for name, res in runs.items():
    assert res.success, res.message
    print(f"{name:34s} max |e| = {np.abs(res.error).max():.2e} rad, "
          f"final |e| = {np.abs(res.error[-1]).max():.2e} rad")
e_exact, e_ct, e_pdg = (np.abs(r.error).max() for r in runs.values())
assert e_exact < 1e-3                 # exact model: only the 1 ms zero-order hold disturbs it
assert e_ct < e_pdg < 0.1             # both bounded, computed torque better
# at rest the wrong gravity model leaves the offset the laws predict (MR 11.4.2–11.4.3):
# computed torque M̃ K_p e = g − g̃, PD + g K_p e = g − g̃, at the final configuration
for name, gain in [("computed torque, 10 % mass error", lambda q: kp * mt.mass_matrix(model, q)),
                   ("PD + gravity, 10 % mass error", lambda q: np.diag(kp * Md))]:
    q = runs[name].q[-1]
    e_theory = np.linalg.solve(gain(q), mt.gravity_torques(panda, q) - mt.gravity_torques(model, q))
    np.testing.assert_allclose(runs[name].error[-1], e_theory, rtol=0.03, atol=5e-4)
    print(f"{name}: steady-state offset as predicted, max |e_ss| = {np.abs(e_theory).max():.2e} rad")

# --- velocity-input task-space control: the geodesic decay (MR 11.3.2) ----------------------
ur5 = mt.models.load("ur5")
q = np.array([0.3, -1.2, 1.5, -1.0, 1.2, 0.4])
X_d = mt.fk(ur5, q + 0.15)
res = mt.simulate_velocity_control(ur5, q, mt.TaskSpaceVelocity(ur5, 3.0), X_d, 1.0, dt=1e-2,
                                   hold=False)
dev = np.abs(res.X_e - np.exp(-3.0 * res.t)[:, None] * res.X_e[0]).max()
print(f"UR5 velocity control: |X_e(1 s)| = {np.linalg.norm(res.X_e[-1]):.2e}, "
      f"deviation from e^(-K_p t) X_e(0): {dev:.1e}")
assert res.success and dev < 1e-8

# --- LQR on the linearized planar 2R arm, balanced upright (Ogata ch. 10) -------------------
arm = mt.models.load("planar2r")
g = [0.0, -9.81, 0.0]
q_up = np.array([np.pi / 2, 0.0])
tau0 = mt.rnea(arm, q_up, np.zeros(2), np.zeros(2), gravity=g)
A, B = mt.linearize(arm, q_up, gravity=g)
assert mt.is_controllable(A, B) and not mt.is_stable(A)
K, S, E = mt.lqr(A, B, np.diag([10.0, 10.0, 1.0, 1.0]), np.eye(2))
assert (E.real < 0).all()


def balance(t, q, qd, ref):
    return tau0 - K @ np.concatenate([q - q_up, qd])


res = mt.simulate_control(arm, q_up + [0.1, -0.1], np.zeros(2), balance, q_up, 5.0, dt=1e-3,
                          gravity=g, saturate=False)
print(f"planar 2R balanced by LQR: |q − q_up| from 0.1 to {np.abs(res.error[-1]).max():.1e} rad")
assert res.success and np.abs(res.error[-1]).max() < 1e-4
