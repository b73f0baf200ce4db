"""The hcsp package against the refine CLI (run by .ci/run after `pip install ./crates/hcsp-py`).

The CLI binary is $REFINE_BIN, or target/release/refine under the repository (CI builds it
before this test runs); a missing binary is a failure, not a skip.
"""

import json
import os
import signal
import subprocess
import time

import pytest

import hcsp

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
FIXTURES = os.path.join(ROOT, "fixtures")
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
REFINE = os.environ.get("REFINE_BIN", os.path.join(TARGET, "release", "refine"))


def fixture(name):
    return os.path.join(FIXTURES, name)


def cli(*args):
    assert os.path.isfile(REFINE), f"the refine CLI is not built at {REFINE} (set REFINE_BIN)"
    return subprocess.run([REFINE, *args], capture_output=True, text=True, timeout=600)


def test_load_and_summary_are_the_clis():
    problem = hcsp.load(fixture("single.ron"))
    assert problem.name == "single"
    assert problem.robots == ["r1"]
    out = cli("inspect", fixture("single.ron"))
    assert out.returncode == 0, out.stderr
    assert problem.summary().strip() == out.stdout.strip()


@pytest.mark.parametrize("name", ["single.ron", "fig1.ron", "fig1_goal.ron"])
def test_solve_gives_the_clis_plan_for_the_same_seed(tmp_path, name):
    problem = hcsp.load(fixture(name))
    plan = problem.solve(seed=1, time_limit=120.0)
    mine, theirs = tmp_path / "mine.json", tmp_path / "theirs.json"
    plan.save_json(mine)
    out = cli("solve", fixture(name), "--seed", "1", "--time-limit", "120", "-q",
              "--json", str(theirs))
    assert out.returncode == 0, out.stdout + out.stderr
    assert mine.read_bytes() == theirs.read_bytes()
    doc = json.loads(mine.read_text())
    assert plan.makespan_s == doc["makespan_s"]
    assert f"makespan {plan.makespan_s:.2f} s = {plan.makespan_steps} steps" in out.stdout
    # The trajectory as numpy arrays: the document's knots, in the robots' joint order.
    for i, robot in enumerate(problem.robots):
        t, q = plan.trajectory(robot)
        knots = doc["robots"][i]["trajectory"]
        assert t.shape == (len(knots),) and q.shape == (len(knots), 10)
        assert t.tolist() == [k["t"] for k in knots]
        assert q.tolist() == [k["q"] for k in knots]
        assert plan.joint_names(robot) == doc["robots"][i]["joints"]
        assert (plan.trajectory(i)[0] == t).all()
    actions = plan.actions()
    assert [a["kind"] for a in actions] == [a["kind"] for a in doc["actions"]]
    assert all(("grasp" in a) == (a["kind"] == "transit") for a in actions)
    stats = plan.stats
    assert len(stats["steps"]) == 4 and stats["planning_time_s"] > 0
    # A plan of straight solo motions meets its bound: equal up to floating-point rounding
    # (single.ron seed 1: 11.238277790714616 against 11.23827779071461).
    assert stats["makespan_lower_bound_s"] <= plan.makespan_s + 1e-9


def test_a_json_problem_from_text_and_dict_is_the_ron_problem(tmp_path):
    converted = tmp_path / "single.json"
    out = cli("convert", fixture("single.ron"), str(converted))
    assert out.returncode == 0, out.stderr
    text = converted.read_text()
    ron = hcsp.load(fixture("single.ron"))
    for problem in (hcsp.Problem.from_json(text, base_dir=FIXTURES),
                    hcsp.Problem.from_dict(json.loads(text), base_dir=FIXTURES)):
        assert problem.summary() == ron.summary()
        assert problem.solve(seed=2).to_json() == ron.solve(seed=2).to_json()


def test_bad_input_raises_with_the_clis_message(tmp_path):
    bad = tmp_path / "bad.ron"
    src = open(fixture("single.ron")).read()
    bad.write_text(src.replace('region: "a")', 'region: "nowhere")'))
    with pytest.raises(hcsp.BadInput) as e:
        hcsp.load(bad)
    out = cli("inspect", str(bad))
    assert out.returncode == 2
    assert str(e.value) == out.stderr.strip().removeprefix("error: ")
    assert "bad.ron" in str(e.value) and '"nowhere"' in str(e.value)
    assert isinstance(e.value, hcsp.HcspError)
    with pytest.raises(hcsp.BadInput, match="no/such/problem.ron"):
        hcsp.load("no/such/problem.ron")
    with pytest.raises(hcsp.BadInput, match=r"<json>:1:"):
        hcsp.Problem.from_json("{ not json")
    problem = hcsp.load(fixture("single.ron"))
    with pytest.raises(ValueError, match="schedule must be"):
        problem.solve(schedule="lockstep")
    with pytest.raises(ValueError, match="time_limit must be"):
        problem.solve(time_limit=-1)


def test_a_time_limit_is_honoured_with_no_plan():
    problem = hcsp.load(fixture("fig1.ron"))
    started = time.monotonic()
    with pytest.raises(hcsp.NoPlan) as e:
        problem.solve(seed=1, time_limit=0.05)
    elapsed = time.monotonic() - started
    assert "time limit" in str(e.value), str(e.value)
    assert isinstance(e.value, hcsp.HcspError) and not isinstance(e.value, hcsp.BadInput)
    # Far below a solve (Fig. 1 takes seconds); a generous bound for a loaded machine.
    assert elapsed < 5.0, elapsed


def test_ctrl_c_stops_a_solve_promptly():
    # MERGE 1-3 on Fig. 1 runs to any limit. A real SIGINT, as Ctrl-C or a notebook's stop
    # button sends it, one second in ends it with KeyboardInterrupt.
    problem = hcsp.load(fixture("fig1.ron"))
    # A process started in the background by a shell without job control (as CI may start
    # this one) inherits SIGINT ignored, and Python then leaves it so: install Python's own
    # handler, as an interactive interpreter or a notebook kernel has it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    started = time.monotonic()
    killer = subprocess.Popen(["sh", "-c", f"sleep 1; kill -INT {os.getpid()}"])
    try:
        with pytest.raises(KeyboardInterrupt):
            problem.solve(seed=1, time_limit=120.0, variant="merge123")
        ended = time.monotonic()
    finally:
        killer.wait()
        signal.signal(signal.SIGINT, previous)
    lag = ended - started - 1.0
    # Prompt: the planner checks its stop flag where it checks the time limit; generous for a
    # loaded machine.
    assert lag < 2.0, lag
    # The package still works afterwards.
    assert problem.solve(seed=1, time_limit=60.0, variant="full").makespan_s > 0


def test_improve_rounds_give_the_clis_plan_and_curve(tmp_path):
    problem = hcsp.load(fixture("single.ron"))
    plan = problem.solve(seed=1, time_limit=120.0, improve_rounds=3)
    mine, theirs = tmp_path / "mine.json", tmp_path / "theirs.json"
    plan.save_json(mine)
    out = cli("solve", fixture("single.ron"), "--seed", "1", "--time-limit", "120", "-q",
              "--improve-rounds", "3", "--json", str(theirs))
    assert out.returncode == 0, out.stdout + out.stderr
    assert mine.read_bytes() == theirs.read_bytes()
    rounds = plan.stats["improvement"]
    assert [r["round"] for r in rounds] == [0, 1, 2, 3]
    assert plan.makespan_s == min(r["makespan_s"] for r in rounds)
    assert rounds[-1]["best_makespan_s"] == plan.makespan_s
    with pytest.raises(ValueError, match="improve"):
        problem.solve(seed=1, improve=-1.0)


def test_ctrl_c_during_improvement_returns_the_best_plan():
    # single.ron's rounds take a fraction of a second: a SIGINT one second in falls in the
    # rounds, which end with the best plan so far instead of KeyboardInterrupt.
    problem = hcsp.load(fixture("single.ron"))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    started = time.monotonic()
    killer = subprocess.Popen(["sh", "-c", f"sleep 1; kill -INT {os.getpid()}"])
    try:
        plan = problem.solve(seed=1, time_limit=120.0, improve=100.0)
        ended = time.monotonic()
    finally:
        killer.wait()
        signal.signal(signal.SIGINT, previous)
    assert ended - started - 1.0 < 2.0
    rounds = plan.stats["improvement"]
    assert len(rounds) >= 2, rounds
    assert plan.makespan_s == min(r["makespan_s"] for r in rounds if r["makespan_s"])
    assert problem.validate(plan) == []


def test_validate_passes_a_plan_and_catches_a_broken_one():
    problem = hcsp.load(fixture("single.ron"))
    plan = problem.solve(seed=1)
    assert problem.validate(plan) == []
    assert hcsp.validate(problem, plan.to_json()) == []
    doc = plan.to_dict()
    doc["actions"][1]["placement"]["xyz"][0] += 0.3
    violations = problem.validate(doc)
    assert violations, "a placement 30 cm off its table must be caught"
    assert any("contain" in v.lower() or "region" in v.lower() for v in violations), violations
    doc["robots"][0]["name"] = "r7"
    with pytest.raises(hcsp.BadInput, match=r'robots\[0\].name: no robot "r7"'):
        problem.validate(doc)
    other = hcsp.load(fixture("fig1.ron"))
    with pytest.raises(hcsp.BadInput, match='the plan is for problem "single", not "fig1"'):
        other.validate(plan)
