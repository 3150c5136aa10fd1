"""coordkit: when should a team of agents coordinate?

Load a problem file (docs/problem-format.md), evaluate it, analyse it, and read the results as
numpy arrays; ``coordkit.plot`` draws the figures with matplotlib.

>>> import coordkit
>>> game = coordkit.load("data/paper/dynamic_T6.yaml")
>>> a = game.analyze(starts=200, seed=1)
>>> a.classes[:3], a.p.shape
"""
import json
import os
import shutil
import subprocess

import numpy as np

from ._coordkit import InputError  # noqa: F401  (file, line, column, message)
from . import _coordkit

__all__ = ["load", "loads", "Game", "GameBuilder", "Analysis", "solve", "verify", "InputError"]
__version__ = "0.1.0"


def _sparse(triple):
    import scipy.sparse

    data, (rows, cols), shape = triple
    return scipy.sparse.csr_matrix((data, (rows, cols)), shape=shape)


class Analysis:
    """The result of :meth:`Game.analyze`.

    Arrays (k distinct solutions, n decision variables, m constraints, I intervals):
    ``solutions`` (k, n), ``multipliers`` (k, m), ``costs`` (k,) team costs, ``hits`` (k,),
    ``classes`` (list of "coordinated" / "uncoordinated" / "rejected"), ``intervals`` (list of I
    stage lists), ``p`` (I,) the optimal coordination distribution p*, ``q`` (I,) the nominal one,
    ``fbar`` (I,) mean costs (NaN where no solution is coordinated on the interval).
    """

    def __init__(self, game, core):
        self.game = game
        self._core = core
        arrays = core._arrays()
        self.solutions = arrays["solutions"]
        self.multipliers = arrays["multipliers"]
        self.costs = arrays["costs"]
        self.hits = arrays["hits"].astype(int)
        self.classes = list(arrays["classes"])
        self.intervals = [list(s) for s in arrays["intervals"]]
        self.p = arrays["p"]
        self.q = arrays["q"]
        self.fbar = arrays["fbar"]

    def report(self):
        """The analysis as report.json holds it (docs/report.md), as a dict."""
        return json.loads(self._core._report_json())

    def summary(self):
        """The table `coordkit analyze` prints."""
        return self._core._summary()

    def write(self, path):
        """Writes the report to ``path`` (through a temporary file, then a rename)."""
        tmp = path + ".tmp"
        with open(tmp, "w") as out:
            out.write(json.dumps(self.report(), indent=2) + "\n")
        os.replace(tmp, path)


class Game:
    """A compiled game: ``name``, ``horizon``, ``agents``, ``parameters`` (dict), and the labels
    of its ``variables``, ``constraints`` and ``states`` in the order arrays use."""

    def __init__(self, core):
        self._core = core

    name = property(lambda self: self._core.name)
    horizon = property(lambda self: self._core.horizon)
    file = property(lambda self: self._core.file)
    agents = property(lambda self: list(self._core.agents))
    parameters = property(lambda self: dict(self._core.parameters))
    variables = property(lambda self: list(self._core.variables))
    constraints = property(lambda self: list(self._core.constraints))
    states = property(lambda self: list(self._core.states))

    def check(self):
        """The structure `coordkit check` describes, as a dict of counts and labels."""
        return {
            "name": self.name,
            "horizon": self.horizon,
            "agents": self.agents,
            "variables": len(self.variables),
            "constraints": len(self.constraints),
            "states": len(self.states),
        }

    def eval(self, point, multipliers=None):
        """Values and derivatives at ``point`` (an array of the decision variables, or a dict of
        labels to values, the rest 0).

        Returns a dict: ``objectives`` (one per objective), ``gradients`` (scipy.sparse, one row
        per objective), ``constraints``, ``jacobian`` (scipy.sparse, constraints x variables),
        ``hessians`` (per agent, its Lagrangian's Hessian at the multipliers, scipy.sparse,
        symmetric) and ``states`` (every state at every stage, in ``states`` order).
        """
        if isinstance(point, dict):
            index = {v: k for k, v in enumerate(self.variables)}
            x = np.zeros(len(index))
            for label, value in point.items():
                if label not in index:
                    raise KeyError(f"no decision variable {label!r} (see Game.variables)")
                x[index[label]] = value
        else:
            x = np.asarray(point, dtype=float)
        y = None if multipliers is None else [float(v) for v in np.asarray(multipliers).ravel()]
        out = self._core._eval([float(v) for v in x.ravel()], y)
        out["gradients"] = _sparse(out["gradients"])
        out["jacobian"] = _sparse(out["jacobian"])
        out["hessians"] = [_sparse(h) for h in out["hessians"]]
        return out

    def analyze(self, **settings):
        """Algorithm 1: solutions from random starts, their classes, the intervals on which each
        is coordinated and the coordination problem. Keywords are the analysis settings of
        docs/problem-format.md (``starts``, ``seed``, ``threads``, ``search``, ...); they win over
        the file's. The GIL is released while it runs; Ctrl-C stops it at the next start and
        raises KeyboardInterrupt."""
        return Analysis(self, self._core._analyze(settings))


def _options(params, horizon):
    return {str(k): str(v) for k, v in (params or {}).items()}, horizon


def load(path, params=None, horizon=None):
    """Loads a problem file. ``params`` override parameters (numbers or expressions of T and
    earlier parameters, as ``--param``); ``horizon`` overrides T. A bad file raises
    :class:`InputError` with ``file``, ``line``, ``column`` and ``message``."""
    p, h = _options(params, horizon)
    return Game(_coordkit._load(os.fspath(path), p, h))


def loads(text, params=None, horizon=None):
    """Loads a problem from YAML text (see :func:`load`)."""
    p, h = _options(params, horizon)
    return Game(_coordkit._loads(text, p, h))


class GameBuilder:
    """Builds a game in Python: agents, controls, states, terms and constraints as expression
    strings (the problem-file language), then :meth:`build` compiles it.

    >>> b = GameBuilder(horizon=6, parameters={"tau": 0.5})
    >>> b.agent("a", controls=["u"], states={"z": {"next": "z + u", "initial": 0}})
    >>> b.term("tau * a.u^2", over="controls")
    >>> game = b.build()
    """

    def __init__(self, name=None, horizon=1, formulation="substituted", parameters=None):
        self._doc = {"horizon": horizon, "formulation": formulation, "agents": []}
        if name:
            self._doc["name"] = name
        if parameters:
            self._doc["parameters"] = dict(parameters)

    def agent(self, name, **spec):
        """An agent: ``controls``, ``states``, ``model``, ``initial``, ... as in a file."""
        self._doc["agents"].append({"name": name, **spec})
        return self

    def term(self, expr, over="controls", agent=None, name=None):
        """A term of the team objective, or of ``agent``'s own (a general-sum game)."""
        term = {"expr": expr, "over": over}
        if name:
            term["name"] = name
        if agent is None:
            self._doc.setdefault("objective", []).append(term)
        else:
            self._doc.setdefault("objectives", {}).setdefault(agent, []).append(term)
        return self

    def constraint(self, name, expr, over="controls", **spec):
        """A constraint ``lhs >= rhs``, ``<=`` or ``==`` (``owner``, ``shared``, loops...)."""
        self._doc.setdefault("constraints", []).append(
            {"name": name, "expr": expr, "over": over, **spec})
        return self

    def analysis(self, **settings):
        self._doc.setdefault("analysis", {}).update(settings)
        return self

    def text(self):
        """The problem as YAML text (JSON is YAML)."""
        return json.dumps(self._doc, indent=1)

    def build(self):
        return loads(self.text())


def solve(game, start=None):
    """Solves the game's MCP (its KKT system with shared multipliers) by semismooth Newton from
    ``start`` (variables then multipliers; default 0). Returns a dict with ``status``, ``z``,
    ``natural_residual`` and ``iterations``."""
    n = len(game.variables) + len(game.constraints)
    z0 = np.zeros(n) if start is None else np.asarray(start, dtype=float).ravel()
    return game._core._solve([float(v) for v in z0])


def _cli():
    path = os.environ.get("COORDKIT_CLI") or shutil.which("coordkit")
    if not path:
        raise RuntimeError("the coordkit command line is not on PATH (set COORDKIT_CLI)")
    return path


def verify(report):
    """Recomputes every residual and verdict of a stored report (``coordkit verify``): a report
    path, or an :class:`Analysis` (written to a temporary file). Returns (ok, output)."""
    import tempfile

    if isinstance(report, Analysis):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "report.json")
            report.write(path)
            return verify(path)
    run = subprocess.run([_cli(), "verify", os.fspath(report)], capture_output=True, text=True)
    return run.returncode == 0, run.stdout + run.stderr
