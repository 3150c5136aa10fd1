#!/usr/bin/env python3
"""The fast-core issue's acceptance commands, this build against another commit's, side by side.

Each round runs every command once with this build's CLI and once with the other checkout's (in
that checkout, on its own data files), the order swapped every round, and this build's T = 10
analysis on 1 and on 2 threads. It prints medians of wall and CPU time, the median of the
per-round ratios (other / this: the speed-up), and whether the two reports agree: the number of
solutions, their classes and team costs, the members of every interval and p*. The machine is
shared, so only the paired ratios are worth quoting; --json stores them with the commit.

  bench_analyses.py --this CLI --other DIR [--rounds R] [--json FILE] [--commit C]
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

# (name, arguments after the executable); the commands, with the thread count made
# explicit so that both builds run alike.
COMMANDS = [
    ("T = 10, 2000 starts", ["analyze", "data/paper/dynamic_T10.yaml", "--starts", "2000", "--threads", "2"]),
    ("T = 6", ["analyze", "data/paper/dynamic_T6.yaml", "--threads", "2"]),
    ("three robots", ["analyze", "data/robots/three_robots.yaml", "--threads", "2"]),
    ("swap, T = 100", ["analyze", "data/robots/swap_2d.yaml", "--horizon", "100", "--threads", "2"]),
]
THREADS = ["analyze", "data/paper/dynamic_T10.yaml", "--starts", "2000", "--threads"]


def run(exe, args, cwd, out):
    """Wall and CPU seconds of one run, and its report (parsed)."""
    # stderr into a file, not a pipe: a pipe nobody reads while waiting could fill and block.
    with tempfile.TemporaryFile() as err_file:
        start = time.perf_counter()
        proc = subprocess.Popen([exe, *args, "--out", out], cwd=cwd, stdout=subprocess.DEVNULL,
                                stderr=err_file)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        err_file.seek(0)
        err = err_file.read().decode(errors="replace")
    if proc.returncode != 0:
        sys.exit(f"bench_analyses: {exe} {' '.join(args)} failed in {cwd}:\n{err}")
    with open(os.path.join(out, "report.json")) as f:
        report = json.load(f)
    return wall, usage.ru_utime + usage.ru_stime, report


def variables(solution):
    """A solution's variables, agent by agent, name by name."""
    v = solution["variables"]
    return [x for agent in sorted(v) for name in sorted(v[agent]) for x in v[agent][name]]


def summary(report):
    """What both builds must agree on."""
    sols = sorted((s["team_cost"], s["class"], s["hits"], variables(s)) for s in report["solutions"])
    return {
        "solutions": len(sols),
        "classes": {c: sum(1 for s in sols if s[1] == c) for c in sorted({s[1] for s in sols})},
        "found": sols,
        # Each interval's members by their solutions' team costs (ids differ between builds).
        "members": [sorted(report["solutions"][m]["team_cost"] for m in i["members"])
                    for i in report["intervals"]],
        "p": [i["p"] for i in report["intervals"]],
    }


def unmatched(a, b):
    """The hit counts of the solutions of a with no solution of b of the same class, team cost
    (to 1e-9) and variables (to 1e-6; mirror images share their team cost)."""
    def same(x, y):
        return (x[1] == y[1] and abs(x[0] - y[0]) <= 1e-9 and len(x[3]) == len(y[3])
                and all(abs(p - q) <= 1e-6 for p, q in zip(x[3], y[3])))
    rest = list(b)
    out = []
    for x in a:
        hits = x[2]
        j = next((j for j, y in enumerate(rest) if same(x, y)), None)
        if j is None:
            out.append(hits)
        else:
            rest.pop(j)
    return out


def agreement(a, b):
    """A line saying whether two reports agree (team costs to 1e-9, p* to 1e-9)."""
    only_a, only_b = unmatched(a["found"], b["found"]), unmatched(b["found"], a["found"])
    if only_a or only_b:
        return (f"DIFFERENT: {a['solutions']} solutions {a['classes']} against {b['solutions']} "
                f"{b['classes']}; {a['solutions'] - len(only_a)} in both, the others found at most "
                f"{max(only_a + only_b)} times")
    dp = max((abs(x - y) for x, y in zip(a["p"], b["p"])), default=0.0)
    members = len(a["members"]) == len(b["members"]) and all(
        len(x) == len(y) and all(abs(u - v) <= 1e-9 for u, v in zip(x, y))
        for x, y in zip(a["members"], b["members"]))
    same = members and len(a["p"]) == len(b["p"]) and dp <= 1e-9
    return (f"{'same' if same else 'DIFFERENT'}: {a['solutions']} solutions {a['classes']} "
            f"(classes, team costs to 1e-9, variables to 1e-6), interval members "
            f"{'equal' if members else 'differ'}, p* within {dp:.1e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--this", required=True, help="this build's coordkit executable")
    ap.add_argument("--other", required=True, help="a checkout of another commit with build/app/coordkit")
    ap.add_argument("--rounds", type=int, default=11)
    ap.add_argument("--json", help="store the medians here")
    ap.add_argument("--commit", default="unknown")
    a = ap.parse_args()
    here = os.getcwd()
    this = os.path.abspath(a.this)
    other = os.path.join(os.path.abspath(a.other), "build", "app", "coordkit")
    if not os.access(other, os.X_OK):
        sys.exit(f"bench_analyses: {other} is not an executable (build the other commit's CLI)")
    other_commit = subprocess.run(["git", "-C", a.other, "rev-parse", "--short", "HEAD"],
                                  capture_output=True, text=True).stdout.strip() or "unknown"
    tmp = tempfile.mkdtemp(prefix="bench_analyses.")
    try:
        measure(a, here, this, other, other_commit, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def measure(a, here, this, other, other_commit, tmp):
    """The rounds, the table and the stored medians."""
    times = {name: {"this": [], "other": [], "this_cpu": [], "other_cpu": [], "ratio": [],
                    "cpu_ratio": []} for name, _ in COMMANDS}
    threads = {"1": [], "2": [], "ratio": [], "search_1": [], "search_2": [], "search_ratio": []}
    reports = {}
    for r in range(a.rounds + 1):  # round 0 warms up (page cache, frequency) and is not counted
        for name, args in COMMANDS:
            order = [("this", this, here), ("other", other, a.other)]
            if r % 2:
                order.reverse()
            got = {}
            for who, exe, cwd in order:
                got[who] = run(exe, args, cwd, os.path.join(tmp, who))
                reports[(name, who)] = summary(got[who][2])
            if r == 0:
                continue
            t = times[name]
            for who in ("this", "other"):
                t[who].append(got[who][0])
                t[who + "_cpu"].append(got[who][1])
            t["ratio"].append(got["other"][0] / got["this"][0])
            t["cpu_ratio"].append(got["other"][1] / got["this"][1])
        got = {}
        for n in (["2", "1"] if r % 2 else ["1", "2"]):
            got[n] = run(this, THREADS + [n], here, os.path.join(tmp, "threads" + n))
        if r == 0:
            continue
        for n in ("1", "2"):
            threads[n].append(got[n][0])
            threads["search_" + n].append(got[n][2]["starts"]["seconds"])
        threads["ratio"].append(got["1"][0] / got["2"][0])
        threads["search_ratio"].append(got["1"][2]["starts"]["seconds"] / got["2"][2]["starts"]["seconds"])

    med = statistics.median
    print(f"this build ({a.commit}) against {other_commit}, {a.rounds} alternating rounds; medians")
    print(f"{'command':22} {'this s':>8} {'other s':>8} {'speed-up':>9} {'cpu speed-up':>13}  reports")
    results = {"commit": a.commit, "other": other_commit, "rounds": a.rounds, "commands": {}}
    for name, args in COMMANDS:
        t = times[name]
        agree = agreement(reports[(name, "this")], reports[(name, "other")])
        print(f"{name:22} {med(t['this']):8.3f} {med(t['other']):8.3f} {med(t['ratio']):8.2f}x"
              f" {med(t['cpu_ratio']):12.2f}x  {agree}")
        results["commands"][name] = {
            "arguments": args, "seconds": med(t["this"]), "other_seconds": med(t["other"]),
            "speed_up": med(t["ratio"]), "cpu_speed_up": med(t["cpu_ratio"]), "reports": agree}
    print(f"T = 10 on 1 and 2 threads (this build): command {med(threads['1']):.3f} s / "
          f"{med(threads['2']):.3f} s = {med(threads['ratio']):.2f}x; multistart (starts.seconds) "
          f"{med(threads['search_1']):.3f} s / {med(threads['search_2']):.3f} s = "
          f"{med(threads['search_ratio']):.2f}x")
    results["threads"] = {"command_1": med(threads["1"]), "command_2": med(threads["2"]),
                          "command_speed_up": med(threads["ratio"]),
                          "multistart_1": med(threads["search_1"]),
                          "multistart_2": med(threads["search_2"]),
                          "multistart_speed_up": med(threads["search_ratio"])}
    if a.json:
        with open(a.json + ".tmp", "w") as f:
            json.dump(results, f, indent=2)
            f.write("\n")
        os.replace(a.json + ".tmp", a.json)
        print(f"{a.json}: written")


if __name__ == "__main__":
    main()
