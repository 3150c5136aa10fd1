"""The Python module against the command line and independent computations (run by ctest as
python.pytest: PYTHONPATH is the build's python/ directory, COORDKIT_CLI the CLI)."""
import glob
import inspect
import io
import json
import os
import signal
import subprocess
import tempfile
import threading

import numpy as np
import pytest

import coordkit
import coordkit.plot

SOURCE = os.environ.get("COORDKIT_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ["COORDKIT_CLI"]


def data(relative):
    return os.path.join(SOURCE, "data", relative)


def without_timing(report):
    """The report without what depends on the clock."""
    if isinstance(report, dict):
        return {k: without_timing(v) for k, v in report.items() if "second" not in k}
    if isinstance(report, list):
        return [without_timing(v) for v in report]
    return report


def cli_json(command, path, *args):
    """The report.json of `coordkit COMMAND PATH ARGS`."""
    with tempfile.TemporaryDirectory() as d:
        run = subprocess.run([CLI, command, path, "--quiet", "--out", d, *args],
                             capture_output=True, text=True)
        assert run.returncode in (0, 3), run.stderr
        with open(os.path.join(d, "report.json")) as f:
            return json.load(f)


def cli_report(path, *args):
    return cli_json("analyze", path, *args)


def cli_solve_report(path, *args):
    return cli_json("solve", path, *args)


def test_paper_t6_equals_the_cli_report():
    path = data("paper/dynamic_T6.yaml")
    a = coordkit.load(path).analyze()
    assert without_timing(a.report()) == without_timing(cli_report(path))
    # The paper's Figure 3: most mass on [4, 5].
    best = int(np.argmax(a.p))
    assert a.intervals[best] == [4, 5]
    assert a.p[best] == pytest.approx(0.1444, abs=5e-5)


GAMES = sorted(p for p in glob.glob(data("*/*.yaml"))
               if "kind: mcp" not in open(p).read())


@pytest.mark.parametrize("path", GAMES, ids=[os.path.relpath(p, data("")) for p in GAMES])
def test_every_data_game_equals_the_cli(path):
    a = coordkit.load(path).analyze(starts=4, threads=1)
    assert without_timing(a.report()) == without_timing(cli_report(path, "--starts", "4",
                                                                    "--threads", "1"))


MCPS = sorted(p for p in glob.glob(data("*/*.yaml")) if "kind: mcp" in open(p).read())


@pytest.mark.parametrize("path", MCPS, ids=[os.path.relpath(p, data("")) for p in MCPS])
def test_every_data_mcp_equals_the_cli(path):
    """coordkit solve through Python: the same report, and every solution a root of F."""
    mcp = coordkit.load(path)
    assert isinstance(mcp, coordkit.Mcp) and not mcp.is_game
    s = mcp.search(starts=20, seed=3)
    assert without_timing(s.report()) == without_timing(
        cli_solve_report(path, "--starts", "20", "--seed", "3"))
    assert s.solutions.shape == (len(s.hits), len(mcp.labels)) and len(s.hits) > 0
    for z, residual in zip(s.solutions, s.residuals):
        assert mcp.eval(z)["natural_residual"] == pytest.approx(residual, rel=1e-6, abs=1e-14)
        assert residual < 1e-8


def test_a_game_solved_as_its_mcp_equals_the_cli():
    path = data("robots/swap_2d.yaml")
    mcp = coordkit.load_mcp(path)
    game = coordkit.load(path)
    assert mcp.is_game and mcp.labels == game.variables + ["y." + c for c in game.constraints]
    s = mcp.search(starts=4)
    assert without_timing(s.report()) == without_timing(cli_solve_report(path, "--starts", "4"))


def test_mcp_jacobian_matches_finite_differences_and_solve_converges():
    mcp = coordkit.load(data("mcp/kojima_shindo_mcp.yaml"))
    rng = np.random.default_rng(5)
    z = rng.uniform(0.5, 1.5, size=len(mcp.labels))
    e = mcp.eval(z)
    J, h = e["jacobian"].toarray(), 1e-6
    for i in range(len(z)):
        step = np.zeros_like(z)
        step[i] = h
        fd = (mcp.eval(z + step)["F"] - mcp.eval(z - step)["F"]) / (2 * h)
        np.testing.assert_allclose(J[:, i], fd, rtol=1e-6, atol=1e-7)
    r = coordkit.solve(mcp)  # from the file's first start
    assert r["status"] == "solved" and r["natural_residual"] < 1e-10
    F = mcp.eval(r["z"])["F"]
    lo, z = mcp.lower, r["z"]
    # Complementarity by hand: F >= 0 where z is at its lower bound, F = 0 above it.
    assert np.all(np.where(z - lo > 1e-8, np.abs(F), -np.minimum(F, 0)) < 1e-8)
    r = coordkit.solve(mcp, {mcp.labels[0]: 1.0})
    assert r["natural_residual"] == pytest.approx(mcp.eval(r["z"])["natural_residual"], abs=1e-14)
    with pytest.raises(ValueError, match="expected a point of 4 components"):
        coordkit.solve(mcp, [1.0, 2.0])
    with pytest.raises(ValueError, match="--start"):
        mcp.search(start="z1=")
    with pytest.raises(ValueError, match="unknown setting"):
        mcp.search(nosuch=1)


def test_arrays_have_the_documented_shapes():
    g = coordkit.load(data("paper/dynamic_T6.yaml"))
    a = g.analyze(starts=50)
    k, n, m = len(a.classes), len(g.variables), len(g.constraints)
    assert a.solutions.shape == (k, n) and a.multipliers.shape == (k, m)
    assert a.costs.shape == (k,) and a.hits.shape == (k,)
    T = g.horizon
    assert len(a.intervals) == T * (T + 1) // 2 == a.p.shape[0] == a.fbar.shape[0]
    assert a.p.sum() == pytest.approx(1.0, abs=1e-9)
    assert set(a.classes) <= {"coordinated", "uncoordinated", "rejected"}
    # Each solution's cost is the objective at its variables.
    for x, cost in zip(a.solutions, a.costs):
        assert g.eval(x)["objectives"].sum() == pytest.approx(cost, rel=1e-12)


def test_eval_derivatives_match_finite_differences():
    g = coordkit.load(data("robots/swap_2d.yaml"))
    rng = np.random.default_rng(3)
    x = rng.normal(size=len(g.variables))
    y = rng.normal(size=len(g.constraints))
    e = g.eval(x, y)
    grad, jac = e["gradients"].toarray(), e["jacobian"].toarray()
    assert grad.shape == (1, len(x)) and jac.shape == (len(g.constraints), len(x))
    h = 1e-6
    for i in rng.choice(len(x), size=6, replace=False):
        step = np.zeros_like(x)
        step[i] = h
        up, down = g.eval(x + step), g.eval(x - step)
        fd = (up["objectives"] - down["objectives"]) / (2 * h)
        assert grad[0, i] == pytest.approx(fd[0], rel=1e-6, abs=1e-6)
        cfd = (up["constraints"] - down["constraints"]) / (2 * h)
        np.testing.assert_allclose(jac[:, i], cfd, rtol=1e-6, atol=1e-6)
    for H in e["hessians"]:
        assert (abs(H - H.T) > 1e-12).nnz == 0  # symmetric


def test_a_bad_file_raises_with_its_location():
    text = "agents:\n  - {name: a, controls: [u]}\nobjective: [{expr: \"a.u^2 + c.u\"}]\n"
    with pytest.raises(coordkit.InputError) as err:
        coordkit.loads(text)
    assert (err.value.line, err.value.column) == (3, 29)  # at the c of c.u
    assert "unknown agent 'c'" in err.value.message
    with pytest.raises(coordkit.InputError) as err:
        coordkit.load(data("paper/static.yaml"), params={"nosuch": 1})
    assert "unknown parameter 'nosuch'" in str(err.value)


def here():
    """The caller's line number."""
    return inspect.currentframe().f_back.f_lineno


def test_builder_errors_point_at_the_python_line():
    b = coordkit.GameBuilder(horizon=2)
    b.agent("a", controls=["u"])
    b.term("a.u^2 + c.u"); line = here()  # noqa: E702 (the line of the call)
    with pytest.raises(coordkit.InputError) as err:
        b.build()
    assert err.value.file == __file__ and err.value.line == line
    assert err.value.column == 9  # the c of c.u in the expression
    assert "unknown agent 'c'" in err.value.message
    b = coordkit.GameBuilder().agent("a", controls=["u"], bogus=1); line = here()  # noqa: E702
    with pytest.raises(coordkit.InputError) as err:
        b.build()
    assert (err.value.line, err.value.column) == (line, 0)
    assert "unknown key 'bogus'" in str(err.value)


def test_parameters_and_horizon_as_on_the_command_line():
    g = coordkit.load(data("robots/four_drones_swap.yaml"), params={"dt": "6/T"}, horizon=12)
    assert g.horizon == 12 and g.parameters["dt"] == pytest.approx(0.5)


def test_builder_makes_the_paper_static_game():
    file = coordkit.load(data("paper/static.yaml"))
    b = coordkit.GameBuilder(name="static", parameters=file.parameters)
    b.agent("a", controls=["x"]).agent("b", controls=["y"])
    # static.yaml's team objective, written again by hand
    b.term("tau * (a.x^2 + b.y^2) + gamma * exp(-((a.x - b.y) / rho)^2)")
    built = b.build()
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = rng.normal(size=2)
        assert built.eval(x)["objectives"][0] == pytest.approx(file.eval(x)["objectives"][0],
                                                               rel=1e-14)


def test_solve_reaches_a_solution_and_verify_accepts_the_report():
    g = coordkit.load(data("paper/dynamic_T6.yaml"))
    a = g.analyze(starts=40)
    start = np.concatenate([a.solutions[0] + 1e-3, a.multipliers[0]])
    r = coordkit.solve(g, start)
    assert r["status"] == "solved" and r["natural_residual"] < 1e-10
    np.testing.assert_allclose(r["z"][: len(g.variables)], a.solutions[0], atol=1e-8)
    v = coordkit.verify(a)
    assert v.ok and v.failures == 0, v.table
    assert len(v.solutions) == len(a.classes)
    assert all(s["stationarity"] < 1e-8 for s in v.solutions)
    assert [s["recomputed_class"] for s in v.solutions] == a.classes
    # A stored cost that is off by 1e-6 is caught, and only that solution fails.
    report = a.report()
    report["solutions"][1]["team_cost"] += 1e-6
    v = coordkit.verify(report)
    assert not v and v.failures == 1 and v.solutions[1]["failures"] == ["cost"], v.table
    assert v.solutions[1]["cost_difference"] == pytest.approx(1e-6, rel=1e-6)


def test_figures_render():
    import matplotlib

    matplotlib.use("Agg")
    for path in [data("paper/static.yaml"), data("paper/dynamic_T6.yaml"),
                 data("robots/highway_merge.yaml")]:
        report = coordkit.load(path).analyze(starts=20).report()
        figures = coordkit.plot.figures(report)
        if "static" in path:  # the paper's Figure 1 (a)-(c)
            assert {"landscape", "slice", "hessians"} <= set(figures)
        for name, fig in figures.items():
            png = io.BytesIO()
            fig.savefig(png, format="png")
            assert png.getvalue()[:4] == b"\x89PNG" and len(png.getvalue()) > 5000, name
    assert "robots" in figures  # the merge has bodies and a lane


BYSTANDER = """
name: static game with a bystander
parameters: {tau: 0.5, gamma: 1.0, rho: 1.5}
agents:
  - {name: a, controls: [x]}
  - {name: b, controls: [y]}
  - {name: c, controls: [z]}
objective:
  - {over: controls, expr: "tau * (a.x^2 + b.y^2) + gamma * exp(-((a.x - b.y) / rho)^2) + tau * c.z^2"}
"""


def test_beyond_the_paper_from_python():
    import matplotlib

    matplotlib.use("Agg")
    # Coalitions: of the three pairs only a and b gain from talking (fbar below the others').
    r = coordkit.loads(BYSTANDER).analyze(starts=40, coalitions="pairs").report()
    masses = {"+".join(c["agents"]): c for c in r["coalitions"]}
    assert set(masses) == {"a+b", "a+c", "b+c", "a+b+c"}
    assert masses["a+b"]["p"] > masses["a+b"]["q"]
    assert masses["a+c"]["p"] < masses["a+c"]["q"] and masses["b+c"]["p"] < masses["b+c"]["q"]
    # The price of communication: the saving falls with the scale of c, and its figures render.
    t6 = coordkit.load(data("paper/dynamic_T6.yaml")).analyze(starts=200).report()
    share = t6["price_of_communication"]["share"]
    assert all(b <= a + 1e-9 for a, b in zip(share, share[1:])) and share[-1] < 0.01
    for fig in [coordkit.plot.price_of_communication(t6), coordkit.plot.coalitions(r)]:
        png = io.BytesIO()
        fig.savefig(png, format="png")
        assert png.getvalue()[:4] == b"\x89PNG" and len(png.getvalue()) > 5000
    assert {"price_of_communication", "coalitions_p"} <= set(coordkit.plot.figures(t6)) | set(
        coordkit.plot.figures(r))


def test_verify_recomputes_the_coordinated_equilibria():
    # General-sum: every equilibrium is a new point, stored with x and multipliers.
    a = coordkit.load(data("beyond/two_stage_general_sum.yaml")).analyze()
    v = coordkit.verify(a)
    assert v and "3 equilibria of the partially coordinated games, 0 failed" in v.table, v.table
    report = a.report()
    report["coordinated_equilibria"]["sets"][1]["equilibria"][0]["team_cost"] += 1e-6
    v = coordkit.verify(report)
    assert not v and v.failures == 1 and "sets[1].equilibria[0]" in v.table and "cost" in v.table
    report = a.report()
    report["coordinated_equilibria"]["sets"][0]["equilibria"][0]["x"][0] += 1e-3
    v = coordkit.verify(report)
    assert not v and "residual" in v.table, v.table
    # A team game: the equilibria are the game's solutions, named by id.
    b = coordkit.load(data("beyond/bystander.yaml")).analyze(starts=30)
    assert all(e["solution"] >= 0 for s in b.report()["coordinated_equilibria"]["sets"]
               for e in s["equilibria"])
    assert coordkit.verify(b)


def test_ctrl_c_interrupts_a_deflated_search_and_an_mcp_search():
    import time

    g = coordkit.load(data("paper/dynamic_T10.yaml"))
    for run in [lambda: g.analyze(search="deflation", deflation_starts=1_000_000),
                lambda: coordkit.load(data("mcp/pies.yaml")).search(starts=10_000_000)]:
        timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
        begin = time.monotonic()
        timer.start()
        with pytest.raises(KeyboardInterrupt):
            run()
        timer.join()
        assert time.monotonic() - begin < 10  # stopped, not run to the end


def test_ctrl_c_interrupts_an_analysis():
    g = coordkit.load(data("paper/dynamic_T10.yaml"))
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        g.analyze(starts=10_000_000, threads=2)
    timer.join()
