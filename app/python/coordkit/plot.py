"""The figures of ``coordkit plot`` with matplotlib (landscape, slice, hessians, trajectories,
p_heatmap, fbar_heatmap, robots, price_of_communication, coalitions), from a report (a dict from
``Analysis.report()`` or a report.json path). Each function returns a matplotlib Figure."""
import json
import math

import numpy as np

_CLASS_COLOURS = {"coordinated": "#2ca02c", "uncoordinated": "#d62728", "rejected": "#7f7f7f"}


def _report(report):
    if isinstance(report, dict):
        return report
    with open(report) as f:
        return json.load(f)


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(layout="constrained", **kw)  # not in pyplot: no display, nothing leaks


def _drawn(r, solutions="non-rejected"):
    sols = sorted(r["solutions"], key=lambda s: s["team_cost"])
    if solutions == "all":
        return sols
    if solutions == "non-rejected":
        return [s for s in sols if s["class"] != "rejected"]
    ids = set(solutions)
    return [s for s in sols if s["id"] in ids]


def _grid(n):
    cols = 1 if n <= 1 else 2 if n <= 4 else 3
    return cols, max(1, math.ceil(n / cols))


def trajectories(report, solutions="non-rejected", limit=12):
    """Each agent's first state over the stages (seconds where the problem has dt), with the
    maximal coordinated sets as green bars."""
    r = _report(report)
    sols = _drawn(r, solutions)[:limit]
    dt = r["problem"]["parameters"].get("dt")
    cols, rows = _grid(len(sols))
    fig = _figure(figsize=(4.5 * cols, 3.2 * rows))
    for k, s in enumerate(sols):
        ax = fig.add_subplot(rows, cols, k + 1)
        lo, hi = math.inf, -math.inf
        for agent in r["problem"]["agents"]:
            states = s["states"].get(agent) or {}
            if not states:
                continue
            name, z = next(iter(states.items()))
            t = np.arange(1, len(z) + 1, dtype=float)
            if dt:
                t = (t - 1) * dt
            ax.plot(t, z, marker="o", ms=3, label=f"{agent}.{name}")
            lo, hi = min(lo, min(z)), max(hi, max(z))
        span = max(hi - lo, 1e-6)
        for b, m in enumerate(s["maximal_coordinated_sets"]):
            a, e = m["set"][0], m["set"][-1] + 1
            if dt:
                a, e = (a - 1) * dt, (e - 1) * dt
            ax.fill_between([a, e], lo - 0.06 * span * (1.5 * b + 1.5),
                            lo - 0.06 * span * (1.5 * b + 0.5), color="#2ca02c", alpha=0.8)
        ax.set_title(f"#{s['id']} {s['class']}, cost {s['team_cost']:.4f}", fontsize=9,
                     color=_CLASS_COLOURS[s["class"]])
        ax.set_xlabel("time (s)" if dt else "t")
        ax.grid(True, alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.suptitle(f"{r['problem']['name']}: trajectories and coordination intervals")
    return fig


def _heatmap(report, key, title, cmap):
    r = _report(report)
    T = r["problem"]["horizon"]
    grid = np.full((T, T), np.nan)
    absent = np.zeros((T, T), dtype=bool)
    for I in r["intervals"]:
        if "start" not in I:
            continue
        s, length = I["start"], I["end"] - I["start"] + 1
        if I["excluded"]:
            absent[length - 1, s - 1] = True
        else:
            grid[length - 1, s - 1] = I[key]
    fig = _figure(figsize=(6.5, 5.5))
    ax = fig.add_subplot(1, 1, 1)
    ax.imshow(np.where(absent, 1.0, np.nan), origin="lower", cmap="Greys", vmin=0, vmax=4,
              extent=(0.5, T + 0.5, 0.5, T + 0.5))
    im = ax.imshow(grid, origin="lower", cmap=cmap, extent=(0.5, T + 0.5, 0.5, T + 0.5))
    fig.colorbar(im, ax=ax)
    if T <= 12:
        for (length, s), v in np.ndenumerate(grid):
            if not np.isnan(v) and (key != "p" or v > 0):
                ax.text(s + 1, length + 1, f"{v:.3f}", ha="center", va="center", fontsize=7)
    ax.set_xlabel("first stage s of S")
    ax.set_ylabel("length of S")
    ax.set_title(f"{r['problem']['name']}: {title}\n(grey: no solution coordinated on S)",
                 fontsize=9)
    return fig


def p_heatmap(report):
    """p* of every contiguous interval, first stage against length."""
    return _heatmap(report, "p", "optimal coordination distribution p*", "Oranges")


def fbar_heatmap(report):
    """fbar(S), the mean cost of the solutions coordinated on S."""
    return _heatmap(report, "fbar", "mean cost fbar(S)", "RdYlGn_r")


def robots(report, solutions="non-rejected", limit=6):
    """Paths in the plane of agents with 2-D positions, their bodies, the obstacles and the
    overlaps between samples (red crosses)."""
    r = _report(report)
    sols = _drawn(r, solutions)[:limit]
    order = {"uncoordinated": 0, "coordinated": 1, "rejected": 2}
    sols.sort(key=lambda s: order[s["class"]])
    geometry = r["problem"].get("geometry") or {}
    bodies = {a: (b["position"], b["radius"]) for a, b in geometry.get("agents", {}).items()
              if len(b["position"]) == 2}
    if not bodies and sols:
        radius = r["problem"]["parameters"].get("radius", 0.0)
        bodies = {a: (["px", "py"], radius) for a, st in sols[0]["states"].items()
                  if "px" in st and "py" in st}
    cols, rows = _grid(len(sols))
    fig = _figure(figsize=(5 * cols, 4.2 * rows))
    import matplotlib.patches as patches

    for k, s in enumerate(sols):
        ax = fig.add_subplot(rows, cols, k + 1)
        paths = {}
        for agent, (pos, radius) in bodies.items():
            st = s["states"].get(agent, {})
            if pos[0] not in st or pos[1] not in st:
                continue
            x, y = np.asarray(st[pos[0]]), np.asarray(st[pos[1]])
            paths[agent] = (x, y)
            line, = ax.plot(x, y, marker="o", ms=2.5, label=agent)
            for px, py in zip(x, y):
                if radius > 0:
                    ax.add_patch(patches.Circle((px, py), radius, color=line.get_color(),
                                                alpha=0.06, lw=0))
            ax.plot(x[0], y[0], "^", color=line.get_color(), ms=8)
            ax.plot(x[-1], y[-1], "s", color=line.get_color(), ms=7)
        for o in geometry.get("obstacles", []):
            _obstacle(ax, o, patches)
        for v in s.get("continuous_collisions", []):
            who = [a for a in v["name"].split("/")[1:] if a in paths]
            if not who:
                continue
            t, f = v["stage"] - 1, v["fraction"]
            xs = [paths[a][0][t] + f * (paths[a][0][t + 1] - paths[a][0][t]) for a in who]
            ys = [paths[a][1][t] + f * (paths[a][1][t + 1] - paths[a][1][t]) for a in who]
            ax.plot(np.mean(xs), np.mean(ys), "x", color="#d62728", ms=9, mew=2)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"#{s['id']} {s['class']}, cost {s['team_cost']:.4f}", fontsize=9,
                     color=_CLASS_COLOURS[s["class"]])
        ax.grid(True, alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.suptitle(f"{r['problem']['name']}: paths in the plane")
    return fig


def _obstacle(ax, o, patches):
    style = dict(facecolor="#525252", alpha=0.35, edgecolor="#252525")
    shape = o["shape"]
    if shape == "circle":
        ax.add_patch(patches.Circle(o["centre"][:2], o["radius"], **style))
    elif shape == "box":
        (x, y), (w, h) = o["centre"], o["size"]
        ax.add_patch(patches.Rectangle((x - w / 2, y - h / 2), w, h, **style))
    elif shape == "polygon":
        ax.add_patch(patches.Polygon(o["vertices"], closed=True, **style))
    elif shape == "superellipse":
        th = np.linspace(0, 2 * np.pi, 97)
        n = o["exponent"]
        (cx, cy), (a, b) = o["centre"], o["semi_axes"]
        xs = cx + a * np.sign(np.cos(th)) * np.abs(np.cos(th)) ** (2 / n)
        ys = cy + b * np.sign(np.sin(th)) * np.abs(np.sin(th)) ** (2 / n)
        ax.add_patch(patches.Polygon(np.column_stack([xs, ys]), closed=True, **style))
    else:  # half_plane, lane: their boundary lines
        nx, ny = o["normal"][:2]
        for b in [o["upper"]] + ([o["lower"]] if shape == "lane" else []):
            if abs(ny) > abs(nx):
                ax.axline((0, b / ny), slope=-nx / ny, color="#252525", lw=2)
            else:
                ax.axvline(b / nx, color="#252525", lw=2)


def landscape(report):
    """The team cost over the two decision variables of a static game, with its solutions."""
    r = _report(report)
    l = r["landscape"]
    n = l["points"]
    xs = np.linspace(*l["x_range"], n)
    ys = np.linspace(*l["y_range"], n)
    fig = _figure(figsize=(6.5, 6))
    ax = fig.add_subplot(1, 1, 1)
    cs = ax.contourf(xs, ys, np.asarray(l["team_cost"]), levels=18, cmap="viridis")
    fig.colorbar(cs, ax=ax)
    for s in r["solutions"]:
        x = [v for series in s["variables"].values() for vals in series.values() for v in vals]
        ax.plot(x[0], x[1], "+", ms=14, mew=2, color=_CLASS_COLOURS[s["class"]])
    ax.set_xlabel(l["x"])
    ax.set_ylabel(l["y"])
    ax.set_aspect("equal")
    ax.set_title(f"{r['problem']['name']}: team cost")
    return fig


def slice(report):
    """The team cost along the first variable at the grid row nearest the second = 0, with the
    solutions on it: along one agent's variable alone an uncoordinated point is a minimum."""
    r = _report(report)
    l = r["landscape"]
    n = l["points"]
    xs = np.linspace(*l["x_range"], n)
    ys = np.linspace(*l["y_range"], n)
    row = int(np.argmin(np.abs(ys)))
    fig = _figure(figsize=(7, 4))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(xs, np.asarray(l["team_cost"])[row], lw=2, label="team cost")
    for s in r["solutions"]:
        x = [v for series in s["variables"].values() for vals in series.values() for v in vals]
        if abs(x[1] - ys[row]) < 1e-6:
            ax.plot(x[0], s["team_cost"], "o", ms=8, color=_CLASS_COLOURS[s["class"]])
    ax.set_xlabel(l["x"])
    ax.set_ylabel("team cost")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{r['problem']['name']}: slice at {l['y']} = {ys[row]:.3f}")
    return fig


def hessians(report, limit=9):
    """The team Lagrangian's Hessian at each solution (where the report has it), the agents'
    diagonal blocks outlined, with the full and block minimum eigenvalues in the title."""
    r = _report(report)
    sols = [s for s in _drawn(r) if s.get("hessian") is not None][:limit]
    sizes = {}
    for v in r["problem"]["variables"]:
        sizes[v["agent"]] = sizes.get(v["agent"], 0) + 1
    cols, rows = _grid(len(sols))
    fig = _figure(figsize=(4 * cols, 3.8 * rows))
    import matplotlib.patches as patches

    for k, s in enumerate(sols):
        H = np.asarray(s["hessian"], dtype=float)
        m = max(np.abs(H).max(), 1e-12)
        ax = fig.add_subplot(rows, cols, k + 1)
        ax.imshow(H, cmap="RdBu_r", vmin=-m, vmax=m)
        ax.set_xticks(range(H.shape[0]))
        ax.set_yticks(range(H.shape[0]))
        at = 0
        for agent in r["problem"]["agents"]:
            size = sizes.get(agent, 0)
            ax.add_patch(patches.Rectangle((at - 0.5, at - 0.5), size, size, fill=False, lw=2))
            at += size
        if H.shape[0] <= 6:
            for (i, j), v in np.ndenumerate(H):
                ax.text(j, i, f"{v:.3f}", ha="center", va="center", fontsize=7)
        ev = s["evidence"]
        full = ev["full_min_eigenvalue"]
        ax.set_title(f"#{s['id']} {s['class']}: min eig "
                     f"{'n/a' if full is None else f'{full:.3f}'}", fontsize=8,
                     color=_CLASS_COLOURS[s["class"]])
    fig.suptitle(f"{r['problem']['name']}: Hessian at each solution")
    return fig


def _set_label(s):
    name = "+".join(s["coalition"]) + " " if "coalition" in s else ""
    if "start" in s:
        return f"{name}[{s['start']}, {s['end']}]"
    return name + "{" + ",".join(str(t) for t in s["stages"]) + "}"


def price_of_communication(report, section=None, top=8):
    """p* of the sets with the most mass at some scale, and the share of the attainable saving,
    against the scale of the communication cost c (a line where coordinating stops paying).
    ``section``: the report's price_of_communication (default) or a dict like it (e.g.
    ``report["coordinated_equilibria"]["price_of_communication"]``)."""
    r = _report(report)
    price = section if section is not None else r["price_of_communication"]
    scales = np.array(price["scales"])
    sets = sorted(price["sets"], key=lambda s: -max(s["p"]))[:top]
    fig = _figure(figsize=(8, 6.5))
    ax, bx = fig.add_subplot(2, 1, 1), fig.add_subplot(2, 1, 2)
    for s in sets:
        ax.semilogx(scales, s["p"], lw=2, label=_set_label(s))
    ax.set_ylabel("p*_S")
    ax.legend(fontsize=7, loc="upper right")
    bx.semilogx(scales, price["share"], lw=2, label="saving / attainable")
    bx.axhline(price["threshold"], ls=":", color="#d62728", label=f"{100 * price['threshold']:g} %")
    stop = price["stops_paying_at"]
    for a in (ax, bx):
        a.grid(True, alpha=0.3)
        a.set_xlabel("scale of the communication cost c")
        if stop is not None:
            a.axvline(stop, ls="--", color="#555555")
    bx.set_ylabel("share of the attainable saving")
    bx.set_ylim(0, 1.05)
    bx.legend(fontsize=7)
    fig.suptitle(f"{r['problem']['name']}: the price of communication")
    return fig


def coalitions(report):
    """Each coalition's mass in p* against its nominal mass q (report with coalitions)."""
    r = _report(report)
    names = ["+".join(c["agents"]) for c in r["coalitions"]]
    x = np.arange(len(names))
    fig = _figure(figsize=(7, 4))
    ax = fig.add_subplot(1, 1, 1)
    ax.bar(x - 0.2, [c["p"] for c in r["coalitions"]], 0.4, label="p*", color="#e6550d")
    ax.bar(x + 0.2, [c["q"] for c in r["coalitions"]], 0.4, label="q (nominal)", color="#9ecae1")
    ax.set_xticks(x, names)
    ax.set_ylabel("probability")
    ax.legend()
    ax.set_title(f"{r['problem']['name']}: mass of each coalition in p* and in q")
    return fig


def figures(report):
    """Every figure the report supports, by name."""
    r = _report(report)
    out = {}
    if "landscape" in r:
        out["landscape"] = landscape(r)
        out["slice"] = slice(r)
        if any(s.get("hessian") is not None for s in r["solutions"]):
            out["hessians"] = hessians(r)
    with_states = any(st for s in r["solutions"] for st in s["states"].values())
    if r["problem"]["horizon"] > 1 and with_states:
        out["trajectories"] = trajectories(r)
    if r["problem"]["horizon"] > 1 and any("start" in I and not I["excluded"]
                                           for I in r["intervals"]):
        out["p_heatmap"] = p_heatmap(r)
        out["fbar_heatmap"] = fbar_heatmap(r)
    geometry = r["problem"].get("geometry")
    if (geometry and geometry.get("agents")) or any(
            "px" in st for s in r["solutions"][:1] for st in s["states"].values()):
        out["robots"] = robots(r)
    if "price_of_communication" in r:
        out["price_of_communication"] = price_of_communication(r)
    if "coalitions" in r:
        out["coalitions_p"] = coalitions(r)
    return out
