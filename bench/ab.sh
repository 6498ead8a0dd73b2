#!/usr/bin/env bash
# Interleaved cache-hit runs of two or more graspd binaries: the same 16-connection wrk run
# against each in turn, N rounds, then the median p50, p99, hits/s and graspd CPU per hit of
# each. Interleaving keeps a machine whose speed drifts from favouring one binary.
#
#   bench/ab.sh OLD_GRASPD NEW_GRASPD            4 rounds of 6 s
#   N=6 D=10s bench/ab.sh a/graspd b/graspd c/graspd
#   C=64 bench/ab.sh a/graspd b/graspd           64 connections instead of 16
#   a binary may be a wrapper script (for example one that sets an environment variable)
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: bench/ab.sh GRASPD [GRASPD...]" >&2; exit 2; }
rounds=${N:-4}
duration=${D:-6s}
connections=${C:-16}
for tool in wrk curl python3; do
  command -v "$tool" >/dev/null || { echo "ab: $tool is missing (scripts/install-deps installs it)" >&2; exit 1; }
done
work=$(mktemp -d)
pid=
trap '[ -n "$pid" ] && kill -TERM "$pid" 2>/dev/null; rm -rf "$work"' EXIT
echo '{"object": {"polygon": [[0, 0], [70, 0], [70, 50], [0, 50]]}}' >"$work/hit.json"
cat >"$work/post.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$work/hit.json"); wrk.body = f:read("*a"); f:close()
LUA
. "$(dirname "$0")/start_graspd.sh"
ticks() { awk '{print $14 + $15}' "/proc/$pid/stat"; }
for round in $(seq "$rounds"); do
  for k in $(seq $#); do
    bin=${!k}
    start_graspd ab "$bin" --http-queue 1024
    curl -s -o /dev/null -H 'Content-Type: application/json' --data-binary @"$work/hit.json" "$url/v1/grasps"
    t0=$(ticks)
    wrk -t2 -c"$connections" -d"$duration" --latency -s "$work/post.lua" "$url/v1/grasps" >"$work/wrk.txt"
    t1=$(ticks)
    kill -TERM "$pid"; wait "$pid" || true; pid=
    echo "$k $round $((t1 - t0)) $(tr '\n' ' ' <"$work/wrk.txt")" >>"$work/runs.txt"
  done
done
python3 - "$work/runs.txt" "$(getconf CLK_TCK)" "$@" <<'PY'
import re, statistics, sys
runs, tck, bins = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def ms(text):
    v, unit = re.match(r"([\d.]+)(us|ms|s)", text).groups()
    return float(v) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[unit]
rows = {}
for line in open(runs):
    k, _, ticks, text = line.split(" ", 3)
    n = int(re.search(r"(\d+) requests in", text).group(1))
    p50 = ms(re.search(r"\s50%\s+([\d.]+(?:us|ms|s))\s", text).group(1))
    p99 = ms(re.search(r"\s99%\s+([\d.]+(?:us|ms|s))\s", text).group(1))
    rps = float(re.search(r"Requests/sec:\s+(\S+)", text).group(1))
    rows.setdefault(int(k), []).append((p50, p99, rps, int(ticks) / tck / n * 1e6))
print("| graspd | runs | p50 | p99 | hits/s | graspd CPU per hit |")
print("|---|---|---|---|---|---|")
for k, v in sorted(rows.items()):
    med = [statistics.median(x[i] for x in v) for i in range(4)]
    print(f"| {bins[k - 1]} | {len(v)} | {med[0]:.3f} ms | {med[1]:.3f} ms | {med[2]:.0f} | {med[3]:.1f} us |")
PY
