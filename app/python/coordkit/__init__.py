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
import sys

import numpy as np

from ._coordkit import InputError  # noqa: F401  (file, line, column, message)
from . import _coordkit

__all__ = ["load", "loads", "load_mcp", "Game", "GameBuilder", "Analysis", "Mcp", "Search",
           "Verification", "solve", "verify", "InputError"]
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
        _write_json(self.report(), path)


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


class Search:
    """The result of :meth:`Mcp.search` (``coordkit solve``).

    Arrays (k distinct solutions, n components): ``solutions`` (k, n), ``residuals`` (k,) natural
    residuals, ``hits`` (k,), ``origins`` (list: "given start", "multistart", "deflation"),
    ``known_found`` (one bool per known solution of the file), ``ok`` (every given start solved
    and every known solution found: ``coordkit solve --check``).
    """

    def __init__(self, mcp, report_json, table, ok):
        self.mcp = mcp
        self._report = json.loads(report_json)
        self._table = table
        self.ok = bool(ok)
        sols = self._report["solutions"]
        labels = mcp.labels
        self.solutions = np.array([[s["values"][name] for name in labels] for s in sols],
                                  dtype=float).reshape(len(sols), len(labels))
        self.residuals = np.array([s["natural_residual"] for s in sols], dtype=float)
        self.hits = np.array([s["hits"] for s in sols], dtype=int)
        self.origins = [s["origin"] for s in sols]
        self.known_found = [k["found"] for k in self._report["known_solutions"]]

    def report(self):
        """The search as ``coordkit solve`` writes report.json (schema coordkit.mcp-report)."""
        return json.loads(json.dumps(self._report))

    def summary(self):
        """The table ``coordkit solve`` prints."""
        return self._table

    def write(self, path):
        """Writes the report to ``path`` (through a temporary file, then a rename)."""
        _write_json(self._report, path)


class Mcp:
    """A problem file as a mixed complementarity problem, as ``coordkit solve`` reads it: a
    ``kind: mcp`` file as written, a game file as its KKT system with shared multipliers.

    ``labels`` names every component (a game's multipliers as ``y.LABEL``), ``lower`` and
    ``upper`` are the bounds, ``starts`` the file's named starts (dict of arrays)."""

    def __init__(self, core):
        self._core = core

    name = property(lambda self: self._core.name)
    file = property(lambda self: self._core.file)
    is_game = property(lambda self: self._core.is_game)
    labels = property(lambda self: list(self._core.labels))
    lower = property(lambda self: self._core.lower)
    upper = property(lambda self: self._core.upper)
    starts = property(lambda self: dict(self._core.starts))

    def point(self, values):
        """An array over the components from a dict of labels to values (the rest 0), or an
        array of the right length."""
        if isinstance(values, dict):
            index = {v: k for k, v in enumerate(self.labels)}
            z = np.zeros(len(index))
            for label, value in values.items():
                if label not in index:
                    raise KeyError(f"no component {label!r} (see Mcp.labels)")
                z[index[label]] = value
            return z
        return np.asarray(values, dtype=float).ravel()

    def eval(self, z):
        """``F`` (array), ``jacobian`` (scipy.sparse, n x n) and the ``natural_residual``
        ||z - mid(l, u, z - F)||_inf at ``z`` (array or dict of labels)."""
        out = self._core._eval([float(v) for v in self.point(z)])
        out["jacobian"] = _sparse(out["jacobian"])
        return out

    def search(self, start="standard", **settings):
        """``coordkit solve``: the given starts (``start``: "standard" -- the file's starts --,
        "none", a start's name, "name=v,...", or "REPORT.json[:K]"), seeded random starts and
        deflation; keywords are the settings of ``coordkit solve`` (``starts``, ``seed``,
        ``scale``, ``deflation_starts``, ``tolerance``, ``max_iterations``, ...). Returns a
        :class:`Search`; the GIL is released while it runs and Ctrl-C raises
        KeyboardInterrupt."""
        explicit = start != "standard"
        return Search(self, *self._core._search(settings, str(start), explicit))


def _write_json(document, path):
    tmp = os.fspath(path) + ".tmp"
    with open(tmp, "w") as out:
        out.write(json.dumps(document, indent=2) + "\n")
    os.replace(tmp, path)


def _options(params, horizon):
    return {str(k): str(v) for k, v in (params or {}).items()}, horizon


def load(path, params=None, horizon=None):
    """Loads a problem file: a :class:`Game`, or an :class:`Mcp` for a ``kind: mcp`` file.
    ``params`` override parameters (numbers or expressions of T and earlier parameters, as
    ``--param``); ``horizon`` overrides T. A bad file raises :class:`InputError` with ``file``,
    ``line``, ``column`` and ``message``."""
    path = os.fspath(path)
    if _coordkit._kind(path) == "mcp":
        if params or horizon is not None:
            raise ValueError(f"{path}: a kind: mcp file has no parameters or horizon to override")
        return load_mcp(path)
    p, h = _options(params, horizon)
    return Game(_coordkit._load(path, p, h))


def load_mcp(path):
    """Loads any problem file as its complementarity problem (:class:`Mcp`), as ``coordkit
    solve`` does: a game file becomes its KKT system with shared multipliers."""
    return Mcp(_coordkit._load_mcp(os.fspath(path)))


def loads(text, params=None, horizon=None):
    """Loads a problem from YAML text (see :func:`load`)."""
    p, h = _options(params, horizon)
    return Game(_coordkit._loads(text, p, h))


class GameBuilder:
    """Builds a game in Python: agents, controls, states, terms and constraints as expression
    strings (the problem-file language), then :meth:`build` compiles it. An error in what was
    built raises :class:`InputError` at the Python line that added it (``file``, ``line``), with
    ``column`` the column in the expression when the error is in one.

    >>> b = GameBuilder(horizon=6, parameters={"tau": 0.5})
    >>> b.agent("a", controls=["u"], states={"z": {"next": "z + u", "initial": 0}})
    >>> b.term("tau * a.u^2", over="controls")
    >>> game = b.build()
    """

    def __init__(self, name=None, horizon=1, formulation="substituted", parameters=None):
        self._head = {"horizon": horizon, "formulation": formulation}
        if name:
            self._head["name"] = name
        if parameters:
            self._head["parameters"] = dict(parameters)
        self._analysis = {}
        # (section, agent or None, entry, (file, line) of the call that added it)
        self._entries = []

    def _add(self, section, entry, agent=None):
        caller = sys._getframe(2)
        self._entries.append((section, agent, entry, (caller.f_code.co_filename,
                                                      caller.f_lineno)))
        return self

    def agent(self, name, **spec):
        """An agent: ``controls``, ``states``, ``model``, ``initial``, ... as in a file."""
        return self._add("agents", {"name": name, **spec})

    def term(self, expr, over="controls", agent=None, name=None):
        """A term of the team objective, or of ``agent``'s own (a general-sum game)."""
        term = {"expr": expr, "over": over}
        if name:
            term["name"] = name
        return self._add("objective" if agent is None else "objectives", term, agent)

    def constraint(self, name, expr, over="controls", **spec):
        """A constraint ``lhs >= rhs``, ``<=`` or ``==`` (``owner``, ``shared``, loops...)."""
        return self._add("constraints", {"name": name, "expr": expr, "over": over, **spec})

    def analysis(self, **settings):
        self._analysis.update(settings)
        return self

    def _document(self):
        """The YAML text, one line per entry (JSON flow is YAML), and the entry of each line."""
        lines = [f"{key}: {json.dumps(value)}" for key, value in self._head.items()]
        where = {}
        for section in ("agents", "objective", "constraints"):
            entries = [e for e in self._entries if e[0] == section]
            if entries:
                lines.append(f"{section}:")
                for e in entries:
                    lines.append("- " + json.dumps(e[2]))
                    where[len(lines)] = e
        owners = [e[1] for e in self._entries if e[0] == "objectives"]
        if owners:
            lines.append("objectives:")
            for agent in dict.fromkeys(owners):
                lines.append(f"  {json.dumps(agent)}:")
                for e in self._entries:
                    if e[0] == "objectives" and e[1] == agent:
                        lines.append("  - " + json.dumps(e[2]))
                        where[len(lines)] = e
        if self._analysis:
            lines.append(f"analysis: {json.dumps(self._analysis)}")
        return "\n".join(lines) + "\n", where

    def text(self):
        """The problem as YAML text (what :meth:`build` loads)."""
        return self._document()[0]

    def build(self):
        text, where = self._document()
        try:
            return loads(text)
        except InputError as error:
            entry = where.get(error.line)
            if entry is None:
                raise
            raise _builder_error(error, text.splitlines()[error.line - 1], entry) from None


def _builder_error(error, line, entry):
    """The loader's error on a generated line, moved to the Python call that added the entry."""
    section, _, spec, (file, lineno) = entry
    what = {"agents": "agent", "objective": "term", "objectives": "term",
            "constraints": "constraint"}[section]
    label = spec.get("name") or spec.get("expr", "")
    column = 0
    # The error's column inside the expression string, when it falls there (no escapes).
    expr = spec.get("expr")
    if isinstance(expr, str) and json.dumps(expr) == f'"{expr}"':
        start = line.find(json.dumps(expr)) + 1  # 0-based index of the expression's first char
        if start > 0 and start < error.column <= start + len(expr):
            column = error.column - start
    message = f"{what} {label!r}: {error.message}"
    at = f", column {column} of the expression" if column else ""
    new = InputError(f"{file}:{lineno}: {message}{at}")
    new.file, new.line, new.column, new.message = file, lineno, column, message
    return new


def solve(problem, start=None):
    """Solves an :class:`Mcp`, or a :class:`Game`'s KKT system with shared multipliers, by
    semismooth Newton (with the restarts of ``coordkit solve``) from one ``start``: an array
    (a game's variables then multipliers), a dict of labels (:class:`Mcp`), or None -- the
    file's first start, else 0 clamped to the bounds. Returns a dict with ``status``,
    ``message``, ``z``, ``natural_residual``, ``iterations`` and ``attempts``."""
    if isinstance(problem, Mcp):
        if start is None:
            starts = problem.starts
            z0 = next(iter(starts.values())) if starts else np.clip(
                np.zeros(len(problem.labels)), problem.lower, problem.upper)
        else:
            z0 = problem.point(start)
        return problem._core._solve([float(v) for v in z0])
    n = len(problem.variables) + len(problem.constraints)
    z0 = np.zeros(n) if start is None else np.asarray(start, dtype=float).ravel()
    return problem._core._solve([float(v) for v in z0])


class Verification:
    """The result of :func:`verify`: ``ok``, ``failures`` (how many solutions failed),
    ``solutions`` (per solution a dict: ``stored_cost``, ``cost_difference``, ``stationarity``,
    ``feasibility``, ``complementarity``, ``stored_class``, ``recomputed_class`` and
    ``failures``, the reasons), and ``table`` (what ``coordkit verify`` prints). True when ok."""

    def __init__(self, solutions, failures, table):
        self.solutions = list(solutions)
        self.failures = int(failures)
        self.ok = self.failures == 0
        self.table = table

    def __bool__(self):
        return self.ok

    def __repr__(self):
        return f"Verification(ok={self.ok}, solutions={len(self.solutions)})"


def verify(report, problem=None, tol=1e-8, cost_tol=1e-9):
    """``coordkit verify``: every KKT residual, cost and verdict of an analysis report
    recomputed from the problem (``problem``, or the file the report names). ``report`` is a
    report.json path, an :class:`Analysis` or a report dict. Returns a :class:`Verification`;
    an unreadable or mismatched report raises :class:`InputError`."""
    import tempfile

    if isinstance(report, (Analysis, dict)):
        document = report.report() if isinstance(report, Analysis) else report
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "report.json")
            _write_json(document, path)
            return verify(path, problem, tol, cost_tol)
    problem = "" if problem is None else os.fspath(problem)
    return Verification(*_coordkit._verify(os.fspath(report), problem, float(tol),
                                           float(cost_tol)))
