#!/usr/bin/env bash
# What a start costs, per problem (paper T = 6 and T = 10, every robot problem in data/robots):
# time and iterations per start, failures and their share of the time, from bench/start_costs
# (one thread, the multistart's restart policy, the file's seed), compared with the numbers
# stored in bench/baseline.json (ratios now / baseline; the baseline names its commit).
#   scripts/bench.sh [--starts N]                 measure and compare with the baseline (each
#                                                 problem from its first N starts, default 200, or
#                                                 the file's own count when that is smaller: ten
#                                                 drones' 20 starts take about 4 s each)
#   scripts/bench.sh --update [--starts N]        measure and store as the new baseline
#   scripts/bench.sh --problems "FILE..." ...      these problems only (default: the paper's two and
#                                                 every data/robots file)
#   scripts/bench.sh --paired OTHER_BUILD [--rounds R] [--starts N]
#                                                 this build and OTHER_BUILD (a build directory of
#                                                 another commit, configured with
#                                                 -DCOORDKIT_BUILD_BENCH=ON) run alternately R
#                                                 times (default 3): the median ratio per problem
#   scripts/bench.sh --analyses OTHER_CHECKOUT [--rounds R] [--update]
#                                                 the whole analyses of the fast-core issue (T = 10
#                                                 with 2000 starts, T = 6, three robots, the swap at
#                                                 T = 100; T = 10 on 1 and 2 threads) with this
#                                                 build's CLI and OTHER_CHECKOUT/build/app/coordkit
#                                                 (run in its checkout) alternately, R rounds
#                                                 (default 11): speed-ups and whether the reports
#                                                 agree (scripts/bench_analyses.py); --update stores
#                                                 them in bench/analyses.json
# The machine is shared: single runs differ by up to +-40 % here, so the plain mode takes the
# median of three runs and only --paired (alternating builds) gives ratios worth quoting.
set -euo pipefail
caller=$PWD  # relative OTHER_BUILD / OTHER_CHECKOUT paths are the caller's
cd "$(dirname "$0")/.."
starts=200 update=0 paired="" rounds="" chosen="" analyses=""
while (($#)); do
  case "$1" in
    --starts) starts=$2; shift 2 ;;
    --update) update=1; shift ;;
    --paired) paired=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --problems) chosen=$2; shift 2 ;;
    --analyses) analyses=$2; shift 2 ;;
    *) echo "bench.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for dir in paired analyses; do
  if [ -n "${!dir}" ] && [ "${!dir#/}" = "${!dir}" ]; then printf -v "$dir" '%s' "$caller/${!dir}"; fi
done
command -v python3 >/dev/null || { apt-get update -qq && apt-get install -y -qq python3; }
scripts/setup.sh >/dev/null
BENCH_DIR=${COORDKIT_BENCH_DIR:-build-bench}
cmake -S . -B "$BENCH_DIR" -DCMAKE_BUILD_TYPE=Release -DCOORDKIT_BUILD_BENCH=ON \
  -DCOORDKIT_BUILD_TESTS=OFF >/dev/null
if [ -n "$analyses" ]; then
  cmake --build "$BENCH_DIR" --target coordkit_cli -j "$(nproc)" >/dev/null
  json=()
  [ "$update" = 1 ] && json=(--json bench/analyses.json)
  exec python3 scripts/bench_analyses.py --this "$BENCH_DIR/app/coordkit" --other "$analyses" \
    --rounds "${rounds:-11}" --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" \
    "${json[@]}"
fi
cmake --build "$BENCH_DIR" --target start_costs -j "$(nproc)" >/dev/null
rounds=${rounds:-3}
if [ -n "$chosen" ]; then
  read -r -a problems <<<"$chosen"
else
  problems=(data/paper/dynamic_T6.yaml data/paper/dynamic_T10.yaml data/robots/*.yaml)
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if [ -n "$paired" ]; then
  [ -x "$paired/bench/start_costs" ] || { echo "bench.sh: $paired/bench/start_costs not built" >&2; exit 2; }
  # One uncounted warm-up of each (page cache, frequency scaling).
  "$BENCH_DIR/bench/start_costs" --starts 5 "${problems[@]}" >/dev/null
  "$paired/bench/start_costs" --starts 5 "${problems[@]}" >/dev/null
  for r in $(seq "$rounds"); do
    "$BENCH_DIR/bench/start_costs" --starts "$starts" "${problems[@]}" >"$tmp/a$r.jsonl"
    "$paired/bench/start_costs" --starts "$starts" "${problems[@]}" >"$tmp/b$r.jsonl"
  done
  python3 - "$tmp" "$rounds" "$paired" <<'PY'
import json, statistics, sys
d, rounds, other = sys.argv[1], int(sys.argv[2]), sys.argv[3]
load = lambda f: {j["problem"]: j for j in map(json.loads, open(f))}
a = [load(f"{d}/a{r}.jsonl") for r in range(1, rounds + 1)]
b = [load(f"{d}/b{r}.jsonl") for r in range(1, rounds + 1)]
print(f"this build / {other}, {rounds} alternating rounds: median of the per-round ratios")
print(f"{'problem':32} {'s/start ratio':>14} {'iter/start A':>13} {'iter/start B':>13} {'converged A/B':>14}")
for p in a[0]:
    ratio = statistics.median(x[p]["seconds_per_start"] / y[p]["seconds_per_start"] for x, y in zip(a, b))
    print(f"{p:32} {ratio:14.3f} {a[0][p]['iterations_per_start']:13.1f} {b[0][p]['iterations_per_start']:13.1f}"
          f" {a[0][p]['converged']:>6}/{b[0][p]['converged']:<7}")
PY
  exit 0
fi

# Three runs; per problem the run with the median time per start.
for r in 1 2 3; do "$BENCH_DIR/bench/start_costs" --starts "$starts" "${problems[@]}" >"$tmp/now$r.jsonl"; done
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
python3 - "$tmp" bench/baseline.json "$update" "$commit" "$starts" <<'PY'
import json, os, sys
tmp, base_file, update, commit, starts = sys.argv[1:6]
runs = [{j["problem"]: j for j in map(json.loads, open(f"{tmp}/now{r}.jsonl"))} for r in (1, 2, 3)]
now = {p: sorted((run[p] for run in runs), key=lambda j: j["seconds_per_start"])[1] for p in runs[0]}
base = json.load(open(base_file)) if os.path.exists(base_file) else None
print(f"{'problem':32} {'vars':>6} {'conv':>9} {'s/start':>10} {'iter/start':>10} {'all iter':>9} {'fail share':>10} {'vs base':>8}")
for p, j in now.items():
    ratio = ""
    if base and p in base["problems"] and base["problems"][p]["starts"] == j["starts"]:
        ratio = f"{j['seconds_per_start'] / base['problems'][p]['seconds_per_start']:8.3f}"
    print(f"{p:32} {j['variables']:6} {j['converged']:>4}/{j['starts']:<4} {j['seconds_per_start']:10.2e}"
          f" {j['iterations_per_start']:10.1f} {j.get('attempt_iterations_per_start', float('nan')):9.1f}"
          f" {j['share_of_time_in_failures']:10.2f} {ratio:>8}")
if base:
    print(f"baseline: commit {base['commit']}, {base['starts']} starts per problem")
if update == "1":
    json.dump({"commit": commit, "starts": int(starts), "problems": now}, open(base_file, "w"), indent=2)
    open(base_file, "a").write("\n")
    print(f"{base_file}: written (commit {commit})")
PY
