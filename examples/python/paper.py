"""Reproduces the paper's figures from data/paper/ with matplotlib (figures in out/python/).

    PYTHONPATH=build/python python3 examples/python/paper.py
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")

import coordkit  # noqa: E402
import coordkit.plot  # noqa: E402

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
out = sys.argv[1] if len(sys.argv) > 1 else os.path.join("out", "python")
os.makedirs(out, exist_ok=True)
for name in ["static", "remark_quadratic", "dynamic_T6", "dynamic_T10"]:
    game = coordkit.load(os.path.join(root, "data", "paper", name + ".yaml"))
    analysis = game.analyze()
    best = analysis.p.argmax()
    print(f"{name}: {len(analysis.classes)} solutions "
          f"({analysis.classes.count('uncoordinated')} uncoordinated); "
          f"most mass p* = {analysis.p[best]:.4f} on stages {analysis.intervals[best]}")
    for figure, fig in coordkit.plot.figures(analysis.report()).items():
        path = os.path.join(out, f"{name}_{figure}.png")
        fig.savefig(path, dpi=110)
        print("  " + path)
