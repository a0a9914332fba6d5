"""Pre-image backchaining: backprojections against the closed-form cone shadow (friction: the
landing interval; frictionless: the sliding funnel), compliant motion against the generalized
damper's closed form, and a backchained plan checked by seeded Monte-Carlo runs."""
import numpy as np
import pytest

from mantis.errors import InvalidInputError, ShapeError
from mantis.uncertainty import (backchain, backprojection, compliant_motion, compliant_world,
                                execute_backchain)

A = np.radians(10)
SLOT = [[1.8, 0], [2.2, 0], [2.2, 0.3], [1.8, 0.3]]     # goal cells: [1.8, 2.2] × [0, 0.2]


def _corners(w, f):
    """(cells, 4) x and y of the points at fractions f (lo, hi) of every cell's side."""
    ny, nx = w.shape
    J, I = np.divmod(np.arange(ny * nx), nx)
    ox, oy = np.meshgrid(f, f)
    X = w.cell * (I[:, None] + ox.ravel()) + w.bounds[0]
    Y = w.cell * (J[:, None] + oy.ravel()) + w.bounds[1]
    return X, Y


def test_backprojection_with_sticking_is_the_cone_shadow():
    wide = [[1.2, 0], [2.8, 0], [2.8, 0.3], [1.2, 0.3]]   # goal cells: [1.2, 2.8] × [0, 0.2]
    w = compliant_world([], wide, bounds=(0, 0, 4, 3), uncertainty=A, friction=1.0, cell=0.2)
    B = backprojection(w, None, -np.pi / 2).ravel()

    def lands_in(X, Y, m):               # the landing interval on y = 0.2 inside the slot
        s = np.maximum(Y - 0.2, 0) * np.tan(A)
        return (X - s > 1.2 + m) & (X + s < 2.8 - m)
    # a cell whose points a tenth of a cell beyond it all land inside (with the drift of one
    # substep, half a cell, as margin) is in; one with a corner whose cone leaves the slot is
    # out (the corners bound every point of the cell)
    inside = lands_in(*_corners(w, [-0.1, 1.1]), 0.1 * np.tan(A) + 1e-6).all(1)
    X, Y = _corners(w, [0.0, 1.0])
    outside = ~lands_in(X, Y, -1e-6).all(1) & (Y.min(1) > 0.2)
    assert inside.sum() >= 20 and B[inside].all()
    assert not B[outside].any()


def test_backprojection_frictionless_is_the_sliding_funnel():
    w = compliant_world([], SLOT, bounds=(0, 0, 4, 3), uncertainty=A, friction=0.0, cell=0.2)
    B = backprojection(w, None, -np.pi / 3).ravel()       # down-right, 30° from the vertical
    def xa(X, Y):                        # where the rightmost ray meets y = 0.2
        return X + np.maximum(Y - 0.2, 0) * np.tan(np.pi / 6 + A)
    inside = (xa(*_corners(w, [-0.1, 1.1])) < 2.2 - 0.15).all(1)
    X, Y = _corners(w, [0.0, 1.0])
    outside = (xa(X, Y) > 2.2 + 1e-6).any(1) & (Y.min(1) > 0.2)
    assert inside.sum() > 50 and B[inside].all()
    assert not B[outside].any()


@pytest.mark.parametrize("mu", [0.0, 0.3, 1.5])
def test_compliant_motion_matches_the_generalized_damper(mu):
    w = compliant_world([], [[3.4, 2.4], [3.8, 2.4], [3.8, 2.8], [3.4, 2.8]], bounds=(0, 0, 4, 3),
                        uncertainty=A, friction=mu, cell=0.2)
    L = 1.5
    Y = compliant_motion(w, [[1.0, 0.5]], [-np.pi / 4], length=L)[0]
    c = np.sqrt(0.5)
    t1 = 0.5 / c                                          # free flight to the floor
    speed = max(c - mu * c, 0.0)                          # ‖d_t‖ − μ|d_n|, or sticking
    assert np.allclose(Y, [1.5 + speed * (L - t1), 0.0], atol=1e-9)


def _world():
    obs = [[[0, 0], [1.8, 0], [1.8, 0.4], [0, 0.4]], [[2.2, 0], [4, 0], [4, 0.4], [2.2, 0.4]],
           [[0, 1.6], [1.4, 1.6], [1.4, 1.85], [0, 1.85]]]
    goal = [[1.8, 0], [2.2, 0], [2.2, 0.35], [1.8, 0.35]]
    return compliant_world(obs, goal, bounds=(0, 0, 4, 3), uncertainty=A, friction=0.25,
                           cell=0.2)


def test_backchained_plan_reaches_the_goal_from_every_start_in_its_preimage():
    w = _world()
    cmds = np.radians([-90, -60, -120, 0])
    plan = backchain(w, [0.4, 2.6], cmds)
    assert plan.success, plan.message
    P = plan.preimages
    assert len(P) >= 2 and all((P[k] <= P[k + 1]).all() for k in range(len(P) - 1))
    assert P[-1].ravel()[w.cell_of([[0.4, 2.6]])[0]]
    rng = np.random.default_rng(0)
    ny, nx = w.shape
    cells = rng.choice(np.flatnonzero(P[-1].ravel()), 1500)
    X = np.stack([(cells % nx + rng.random(len(cells))) * w.cell,
                  (cells // nx + rng.random(len(cells))) * w.cell], 1)
    X = X[w.free(X)]
    run = execute_backchain(plan, X, seed=1)
    assert run.success and run.reached.all(), run.message
    assert w.in_goal(run.final).all()


def test_bad_input():
    with pytest.raises(InvalidInputError, match="uncertainty"):
        compliant_world([], SLOT, bounds=(0, 0, 4, 3), uncertainty=2.0)
    with pytest.raises(InvalidInputError, match="friction"):
        compliant_world([], SLOT, bounds=(0, 0, 4, 3), friction=-1.0)
    with pytest.raises(InvalidInputError, match="goal"):
        compliant_world([], [[0, 0], [1, 1], [2, 2]], bounds=(0, 0, 4, 3))
    with pytest.raises(ShapeError, match="bounds"):
        compliant_world([], SLOT, bounds=(0, 0, 4))
    with pytest.raises(InvalidInputError, match="cell"):
        compliant_world([], SLOT, bounds=(0, 0, 4, 3), cell=1e-4)
    with pytest.raises(InvalidInputError, match="whole"):     # no grid cell inside the goal
        compliant_world([], SLOT, bounds=(0, 0, 4, 3), cell=0.5)
    w = compliant_world([], SLOT, bounds=(0, 0, 4, 3), cell=0.2)
    assert backchain(w, [9.0, 9.0], [-1.5]).status.name == "START_INVALID"
    with pytest.raises(ShapeError, match="target"):
        backprojection(w, np.zeros((2, 2), bool), -1.5)
    with pytest.raises(InvalidInputError, match="plan"):
        execute_backchain(backchain(w, [9.0, 9.0], [-1.5]), [[1.0, 1.0]])
