"""One command under `mpirun -np K` for K = 1, 2, 3: the JSON it writes (report.json; a sweep's
points, manifest and summary) must be the same but for the timing fields and `ranks`, which
must say K. Run by ctest (tests/CMakeLists.txt, mpi.*):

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
            files = {}
            for root, _, names in os.walk(out):
                for name in names:
                    path = os.path.join(root, name)
                    if name.endswith(".tmp"):
                        sys.exit(f"-np {ranks}: a half-written {path} was left")
                    if name.endswith(".json"):
                        with open(path) as f:
                            files[os.path.relpath(path, out)] = json.load(f)
            if not files:
                sys.exit(f"-np {ranks}: nothing was written")
            reports[ranks] = files
    for ranks, files in reports.items():
        if sorted(files) != sorted(reports[1]):
            sys.exit(f"-np {ranks}: wrote {sorted(files)}, -np 1 wrote {sorted(reports[1])}")
        for name, document in files.items():
            if "starts" in document and document["starts"].get("ranks") != ranks:
                sys.exit(f"-np {ranks}: {name} says ranks = {document['starts'].get('ranks')}")
            if without_timing_and_ranks(document) != without_timing_and_ranks(reports[1][name]):
                sys.exit(f"-np {ranks}: {name} differs from -np 1's")
    first = reports[1].get("report.json") or reports[1].get("summary.json")
    count = len(first.get("solutions", first.get("points", [])))
    if count == 0:
        sys.exit("no solution or point: nothing was compared")
    print(f"{command} {os.path.basename(rest[0])}: the same {len(reports[1])} JSON files on 1, 2 "
          f"and 3 ranks")


if __name__ == "__main__":
    main()
