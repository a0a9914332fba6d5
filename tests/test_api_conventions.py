"""The API conventions of DESIGN.md, checked over every public name so no module can drift.

- options are keyword-only: a parameter with a default is keyword-only unless it is one of the
  data arguments the API contract lists positionally (``_POSITIONAL``);
- every status enum derives from ``mantis._result.Status``/``IntStatus``, has a ``SUCCESS``
  member, and each member reads as words;
- every result class mixes in ``mantis._result.Result`` (``.success``, ``.status``,
  ``.message``) and real results have a one-line message and a short repr;
- docstrings state the book section and, for array functions, the shapes;
- one name, one meaning: a name exported by two packages is the same object.
"""
from __future__ import annotations

import enum
import importlib
import inspect
import re

import numpy as np
import pytest

import mantis as mt
from mantis._result import IntStatus, Result, Status

PACKAGES = ["spatial", "model", "kinematics", "kinematics.inverse", "dynamics", "trajectory",
            "control", "planning", "mechanisms", "viz",
            "uncertainty"]  # MDPs and POMDPs

# Data arguments that the API contract (DESIGN.md) lists positionally although they have a
# default: they are data, not options.
_POSITIONAL = {"frame", "q0", "qd0", "tau0", "v_max", "a_max", "robot", "tau_max", "controller",
               "ref", "n", "T", "tau", "qd", "qdd", "obstacles", "goal", "path", "target",
               "duration", "seq", "intrinsic", "q",
               "B", "C", "D"}  # the matrices of a linear system (mantis.control)

_BOOK = re.compile(r"\b(MR|ETH|Siciliano|Featherstone|Khatib|Lynch|LaValle|Park|Craig|Corke|"
                   r"Spong|Choset|Sugihara|Kuffner|Karaman|Dubins|Reeds|Carpentier|Paden|Kahan|"
                   r"Pieper|Zhang|Tsai|Ogata|Kalman|Anderson|Kautsky|Franklin|Van Dooren|"
                   r"Sutton|Thrun|Kaelbling|Pineau|Spaan|Cassandra|Puterman|Bellman)\b")
_SHAPE = re.compile(r"\((?:\.\.\.|\d+|[A-Za-z]{1,3})'?\s*(?:[,)]|or\b)|\d\s*×\s*\d|\b[Ss]hapes?\b")


def _ids(x):
    return x if isinstance(x, str) else None


def _public():
    for name in mt.__all__:
        obj = getattr(mt, name)
        if inspect.ismodule(obj) or name.startswith("_"):
            continue
        yield name, obj


def _functions():
    return [(n, f) for n, f in _public() if inspect.isfunction(f)]


def _enums():
    return [(n, e) for n, e in _public() if inspect.isclass(e) and issubclass(e, enum.Enum)
            and n.endswith("Status")]


def _results():
    return [(n, c) for n, c in _public() if inspect.isclass(c) and n.endswith("Result")]


@pytest.mark.parametrize("name, f", _functions(), ids=_ids)
def test_options_are_keyword_only(name, f):
    bad = [p.name for p in inspect.signature(f).parameters.values()
           if p.default is not p.empty and p.kind is p.POSITIONAL_OR_KEYWORD
           and p.name not in _POSITIONAL]
    assert not bad, f"mt.{name}: options {bad} must be keyword-only (put them after `*`)"


@pytest.mark.parametrize("name, E", _enums(), ids=_ids)
def test_status_enums_read_as_words(name, E):
    assert issubclass(E, (Status, IntStatus)), f"{name} must derive from mantis._result.Status"
    assert "SUCCESS" in E.__members__, f"{name} has no SUCCESS member"
    assert E.SUCCESS.success and not any(m.success for m in E if m is not E.SUCCESS)
    for m in E:
        s = str(m)
        assert s == m.message and re.search("[a-z]{3}", s) and "\n" not in s, (name, m, s)


@pytest.mark.parametrize("name, C", _results(), ids=_ids)
def test_result_classes_share_one_shape(name, C):
    assert issubclass(C, Result), f"{name} must mix in mantis._result.Result"
    for attr in ("success", "status", "message"):
        assert hasattr(C, attr) or attr in getattr(C, "__dataclass_fields__", {}), (name, attr)


_NO_SHAPE = {"Robot", "JointType"}  # documented at length in their own attributes sections


@pytest.mark.parametrize("name, f", [(n, f) for n, f in _public() if callable(f)
                                     and not (inspect.isclass(f) and issubclass(f, (enum.Enum,
                                                                                   Exception)))],
                         ids=_ids)
def test_docstrings_cite_the_book_and_state_shapes(name, f):
    doc = inspect.getdoc(f) or ""
    assert doc, f"mt.{name} has no docstring"
    if name.endswith(("Result", "Status")):
        return
    mod = inspect.getmodule(f)
    text = doc + "\n" + (inspect.getdoc(mod) or "")
    assert _BOOK.search(text), f"mt.{name}: no book section (MR x.y, ETH x.y, or the paper)"
    if inspect.isfunction(f) and name not in _NO_SHAPE:
        assert _SHAPE.search(doc), f"mt.{name}: the docstring states no shape"


def test_one_name_one_meaning():
    owners = {}
    for pkg in PACKAGES:
        m = importlib.import_module(f"mantis.{pkg}")
        for n in getattr(m, "__all__", ()):
            obj = getattr(m, n)
            if n in owners and owners[n][1] is not obj:
                pytest.fail(f"{n!r} means different things in mantis.{owners[n][0]} and "
                            f"mantis.{pkg}")
            owners.setdefault(n, (pkg, obj))
    for n, (pkg, obj) in owners.items():
        if n in mt.__all__:
            assert getattr(mt, n) is obj, f"mt.{n} is not mantis.{pkg}.{n}"


def test_one_export_list():
    src = inspect.getsource(mt)
    assert "TYPE_CHECKING" not in src, "mantis/__init__.py keeps a second export list"
    assert set(mt.__all__) == set(dir(mt))
    for n in mt.__all__:
        getattr(mt, n)  # every exported name resolves


# ---------------------------------------------------------------- real results, small robot
def _planar():
    return mt.models.load("planar2r")


def _cases():
    r = _planar()
    q = np.array([0.3, 0.5])
    T = mt.fk(r, q)
    from mantis.planning import box2d
    from scipy.interpolate import CubicSpline
    path = CubicSpline([0, 1], [[0.0, 0.0], [1.0, 0.5]])
    yield "ik", lambda: mt.ik(r, T, seed=0, mask=(0, 0, 0, 1, 1, 0))
    yield "ik batch", lambda: mt.ik(r, np.stack([T, T]), seed=0, mask=(0, 0, 0, 1, 1, 0))
    yield "simulate", lambda: mt.simulate(r, q, np.zeros(2), 0.01, 1e-3)
    yield "simulate_control", lambda: mt.simulate_control(r, q, np.zeros(2), mt.PID(1.0), q, 0.01)
    yield "time_optimal", lambda: mt.time_optimal(path, np.ones(2), np.ones(2))
    yield "rrt_connect", lambda: mt.rrt_connect(mt.CollisionWorld(r, []), q, -q, seed=0)
    yield "sequence_points", lambda: mt.sequence_points(np.random.default_rng(0).random((6, 2)))
    del box2d


@pytest.mark.parametrize("name, make", list(_cases()), ids=lambda x: x if isinstance(x, str)
                         else "")
def test_real_results_are_short_and_readable(name, make):
    res = make()
    assert isinstance(res, Result), name
    assert len(repr(res)) < 300, (name, len(repr(res)))
    assert "\n" not in res.message and res.message, name
    st = res.status
    if isinstance(st, enum.Enum):
        assert str(st) == st.message and not str(st).isdigit()
        assert bool(res.success) == st.success
