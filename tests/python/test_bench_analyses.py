"""scripts/bench_analyses.py (scripts/bench.sh --analyses): its timing of a CLI run and its
judgement of whether two builds' reports agree, on a real report of the paper's T = 6 game."""
import copy
import importlib.util
import os
import tempfile

import pytest

SOURCE = os.environ.get("COORDKIT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ["COORDKIT_CLI"]

spec = importlib.util.spec_from_file_location(
    "bench_analyses", os.path.join(SOURCE, "scripts", "bench_analyses.py"))
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


@pytest.fixture(scope="module")
def timed_t6():
    with tempfile.TemporaryDirectory() as d:
        return bench.run(CLI, ["analyze", "data/paper/dynamic_T6.yaml", "--threads", "1"], SOURCE, d)


def test_a_run_is_timed_and_its_report_read(timed_t6):
    wall, cpu, report = timed_t6
    assert 0 < wall < 60 and 0 < cpu < 60
    # The paper's T = 6 game has 11 distinct first-order solutions from the file's 1000 starts.
    assert len(report["solutions"]) == 11


def test_the_same_report_agrees_with_itself(timed_t6):
    s = bench.summary(timed_t6[2])
    assert bench.agreement(s, s).startswith("same: 11 solutions")


def test_a_changed_class_is_a_difference(timed_t6):
    report = copy.deepcopy(timed_t6[2])
    first = report["solutions"][0]
    first["class"] = "uncoordinated" if first["class"] != "uncoordinated" else "coordinated"
    line = bench.agreement(bench.summary(timed_t6[2]), bench.summary(report))
    assert line.startswith("DIFFERENT") and "10 in both" in line


def test_a_missing_solution_is_a_difference(timed_t6):
    report = copy.deepcopy(timed_t6[2])
    hits = report["solutions"][3]["hits"]
    del report["solutions"][3]
    line = bench.agreement(bench.summary(timed_t6[2]), bench.summary(report))
    assert line.startswith("DIFFERENT") and "10 in both" in line
    assert f"found at most {hits} times" in line


def test_a_moved_probability_is_a_difference(timed_t6):
    report = copy.deepcopy(timed_t6[2])
    report["intervals"][0]["p"] += 1e-6
    line = bench.agreement(bench.summary(timed_t6[2]), bench.summary(report))
    assert line.startswith("DIFFERENT") and "p* within 1.0e-06" in line


def test_a_team_cost_moved_beyond_1e_9_is_a_difference(timed_t6):
    report = copy.deepcopy(timed_t6[2])
    report["solutions"][0]["team_cost"] += 1e-7
    line = bench.agreement(bench.summary(timed_t6[2]), bench.summary(report))
    assert line.startswith("DIFFERENT") and "10 in both" in line


def test_an_interval_with_other_members_of_the_same_count_is_a_difference(timed_t6):
    report = copy.deepcopy(timed_t6[2])
    members = report["intervals"][0]["members"]
    outside = next(s["id"] for s in report["solutions"]
                   if s["id"] not in members
                   and all(abs(s["team_cost"] - report["solutions"][m]["team_cost"]) > 1e-6
                           for m in members))
    members[-1] = outside  # as many members, one of them another solution
    line = bench.agreement(bench.summary(timed_t6[2]), bench.summary(report))
    assert line.startswith("DIFFERENT") and "interval members differ" in line
