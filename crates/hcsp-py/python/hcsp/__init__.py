"""The refiner from Python: load a problem, solve it, validate a plan.

    import hcsp
    problem = hcsp.load("fixtures/fig1.ron")
    plan = problem.solve(seed=1, time_limit=60.0)
    print(plan.makespan_s, plan.makespan_steps)
    plan.save_json("plan.json")            # hcsp-plan/2, as `refine solve --json`
    t, q = plan.trajectory("r1")           # numpy arrays: knot times, joint values

Everything is the `refine` CLI's own code (crates/refine), so a plan found here is the CLI's
plan for the same problem, seed and options. Errors are ``HcspError``s: ``BadInput`` for a
problem or plan that cannot be used, ``NoPlan`` when no valid plan was found in the limits;
their messages are the CLI's.
"""

import json as _json
import os as _os

import numpy as _np

from . import _native
from ._native import BadInput, HcspError, NoPlan

__all__ = ["BadInput", "HcspError", "NoPlan", "Plan", "Problem", "load", "validate"]
__version__ = _native.__version__


class Problem:
    """A loaded, checked problem with its robot models (``hcsp.load``, ``from_json``,
    ``from_dict``)."""

    def __init__(self, native):
        self._native = native

    @classmethod
    def from_json(cls, text, base_dir="."):
        """A problem from the JSON problem format (docs/problem-format.md); robot model
        paths in it are relative to ``base_dir``."""
        return cls(_native.problem_from_json(text, _os.fspath(base_dir)))

    @classmethod
    def from_dict(cls, d, base_dir="."):
        """A problem from the decoded JSON problem format."""
        return cls.from_json(_json.dumps(d), base_dir)

    @property
    def name(self):
        """The problem's name."""
        return self._native.name

    @property
    def robots(self):
        """The robots' names, in the problem's order."""
        return list(self._native.robots)

    def summary(self):
        """What ``refine inspect`` prints."""
        return self._native.summary()

    def solve(self, seed=1, time_limit=60.0, variant="full", schedule="async", improve=0.0,
              improve_rounds=None):
        """Refines the task plan and validates the plan, as ``refine solve`` does: same
        problem, seed and options, same plan. ``variant`` is "full", "merge12" or
        "merge123"; ``schedule`` "async" or "sync". Raises ``NoPlan`` (with the CLI's
        message) when no valid plan is found within ``time_limit`` seconds. Ctrl-C (a
        notebook's stop button) stops the solve promptly and raises ``KeyboardInterrupt``.

        ``improve`` (s) keeps refining with new seeds after the first plan and returns the
        shortest plan (``refine solve --improve``); ``improve_rounds`` bounds the rounds (with
        time to spare, the same plan on any machine). Every round is in
        ``plan.stats["improvement"]``: the improvement curve. Ctrl-C during the rounds ends
        them and returns the best plan so far."""
        native = self._native.solve(seed, float(time_limit), variant, schedule, float(improve),
                                    improve_rounds)
        return Plan(native, self)

    def validate(self, plan_json):
        """Every violation of an hcsp-plan/2 document (text, dict or ``Plan``), as text;
        ``[]`` when the plan is valid. Raises ``BadInput`` for a document that does not fit
        the problem."""
        if isinstance(plan_json, Plan):
            plan_json = plan_json.to_json()
        elif isinstance(plan_json, dict):
            plan_json = _json.dumps(plan_json)
        return list(self._native.validate(plan_json))

    def __repr__(self):
        return f"<hcsp.Problem {self.name!r}: {len(self.robots)} robots>"


class Plan:
    """A validated plan (``Problem.solve``)."""

    def __init__(self, native, problem):
        self._native = native
        self.problem = problem

    @property
    def makespan_s(self):
        """When the last robot finishes (s)."""
        return self._native.makespan_s

    @property
    def makespan_steps(self):
        """The makespan in 240 Hz simulation steps, rounded up (the paper's unit)."""
        return self._native.makespan_steps

    @property
    def stats(self):
        """How the plan was found: ``steps`` (per step: time and counters), ``planning_time_s``,
        ``backtracks`` (each with its step pair and cause), ``makespan_lower_bound_s``, and with
        ``improve`` the rounds in ``improvement`` (each ``round``, ``seed``, ``ended_at_s``,
        ``makespan_s``, ``best_makespan_s``, ``outcome``)."""
        return _json.loads(self._native.stats_json())

    def to_json(self, samples=False, json_dir="."):
        """The hcsp-plan/2 document as text (robot model paths relative to ``json_dir``);
        ``samples=True`` adds the state of everything every 1/240 s."""
        return self._native.to_json(_os.fspath(json_dir), samples)

    def to_dict(self, samples=False, json_dir="."):
        """The hcsp-plan/2 document, decoded."""
        return _json.loads(self.to_json(samples, json_dir))

    def save_json(self, path, samples=False):
        """Writes the hcsp-plan/2 document, as ``refine solve --json [--json-samples]``."""
        self._native.save_json(_os.fspath(path), samples)

    def save_ron(self, path):
        """Writes plan.ron, as ``refine solve --out``."""
        self._native.save_ron(_os.fspath(path))

    def trajectory(self, robot):
        """Robot ``robot``'s (name or index) trajectory knots: ``t`` (shape (n,), s) and ``q``
        (shape (n, joints)), in the order of ``joint_names(robot)``; the robot moves linearly
        in joint space between knots."""
        t, q = self._native.trajectory(robot)
        return _np.asarray(t, dtype=float), _np.asarray(q, dtype=float).reshape(len(t), -1)

    def joint_names(self, robot):
        """Robot ``robot``'s (name or index) joint names, in the order of its ``q``."""
        names = self._native.joint_names()
        i = robot if isinstance(robot, int) else self.problem.robots.index(robot)
        return list(names[i])

    def actions(self):
        """The abstract actions in the task plan's order, each a dict: ``robot``, ``kind``,
        ``object``, ``from``, ``to``, ``start``, ``end``, ``config``, and ``grasp``
        (transits) or ``placement`` (transfers), as in hcsp-plan/2."""
        return self.to_dict()["actions"]

    def __repr__(self):
        return f"<hcsp.Plan for {self.problem.name!r}: makespan {self.makespan_s:.2f} s>"


def load(path):
    """Loads and checks a problem file (RON, or JSON by its ``.json`` name) and its robot
    models. Raises ``BadInput`` naming the file, the item and what is wrong."""
    return Problem(_native.load(_os.fspath(path)))


def validate(problem, plan_json):
    """``problem.validate(plan_json)``: every violation, ``[]`` for a valid plan."""
    return problem.validate(plan_json)
