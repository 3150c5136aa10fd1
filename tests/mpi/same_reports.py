"""One command under `mpirun -np K` for K = 1, 2, 3: the reports must be the same but for the
timing fields and `ranks`, which must say K. Run by ctest (tests/CMakeLists.txt, mpi.*):

    same_reports.py MPIEXEC CLI COMMAND FILE [ARGS...]
"""
import json
import os
import subprocess
import sys
import tempfile


def without_timing_and_ranks(report):
    if isinstance(report, dict):
        return {k: without_timing_and_ranks(v) for k, v in report.items()
                if "second" not in k and k != "ranks"}
    if isinstance(report, list):
        return [without_timing_and_ranks(v) for v in report]
    return report


def main():
    mpiexec, cli, command, *rest = sys.argv[1:]
    reports = {}
    with tempfile.TemporaryDirectory() as work:
        for ranks in (1, 2, 3):
            out = os.path.join(work, str(ranks))
            run = subprocess.run([mpiexec, "--oversubscribe", "-np", str(ranks), cli, command,
                                  *rest, "--quiet", "--out", out], capture_output=True, text=True)
            if run.returncode not in (0, 3):
                sys.exit(f"-np {ranks}: exit {run.returncode}\n{run.stdout}\n{run.stderr}")
            if run.stdout.strip():
                sys.exit(f"-np {ranks}: --quiet printed {run.stdout!r}")
            with open(os.path.join(out, "report.json")) as f:
                reports[ranks] = json.load(f)
            # Only rank 0 writes: the directory holds the report and nothing half-written.
            left = sorted(os.listdir(out))
            if left != ["report.json"]:
                sys.exit(f"-np {ranks}: the output directory holds {left}")
    for ranks, report in reports.items():
        if report["starts"]["ranks"] != ranks:
            sys.exit(f"-np {ranks}: the report says ranks = {report['starts']['ranks']}")
        if without_timing_and_ranks(report) != without_timing_and_ranks(reports[1]):
            sys.exit(f"-np {ranks}: the report differs from -np 1's")
    solutions = len(reports[1]["solutions"])
    if solutions == 0:
        sys.exit("no solution: nothing was compared")
    print(f"{command} {os.path.basename(rest[0])}: the same report on 1, 2 and 3 ranks "
          f"({solutions} solutions)")


if __name__ == "__main__":
    main()
