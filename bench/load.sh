#!/usr/bin/env bash
# HTTP load on loopback: starts graspd on a free 127.0.0.1 port, measures cold-plan latency (every
# request a new contour: a full sweep) with curl, then drives cache hits with wrk at 16 and 64
# connections, and stops graspd with SIGTERM. Also prints graspd's resident memory before and after
# the cold plans (each leaves one cached result). Bounded: a few fixed-length runs, loopback only.
#
#   bench/load.sh                    defaults: 10 s per wrk run, 20 cold plans
#   DURATION=30s COLD=50 bench/load.sh
#   GRASPD_WORKERS=4 bench/load.sh   any GRASPD_* variable reaches graspd
#   HTTP_THREADS=16 bench/load.sh    graspd --http-threads (default: max(64, 2 x queue depth + 8))
#   PRESET=h-redis bench/load.sh     another build folder; GRASPD_BIN=path/to/graspd any binary
#   FLOOR=1 bench/load.sh            then the same hit runs against bench/httplib_floor (the same
#                                    library and connection settings, an empty handler answering
#                                    a body of the hit answer's size): the floor under graspd
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${PRESET:-release}
graspd=${GRASPD_BIN:-build/$preset/server/graspd}
duration=${DURATION:-10s}
cold=${COLD:-20}
for tool in wrk curl python3; do
  command -v "$tool" >/dev/null || { echo "load: $tool is missing (scripts/install-deps installs it)" >&2; exit 1; }
done
[ -x "$graspd" ] || { echo "load: $graspd is missing; build first (make load does)" >&2; exit 1; }

work=$(mktemp -d)
trap 'kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; [ -n "${KEEP:-}" ] && echo "load: kept $work" >&2 || rm -rf "$work"' EXIT
. bench/start_graspd.sh
start_graspd load "$graspd" ${HTTP_THREADS:+--http-threads $HTTP_THREADS} --http-queue 1024

# The request the hit runs repeat: a 70 x 50 mm rectangle, the default full search (360 angles).
cat >"$work/hit.json" <<'JSON'
{"object": {"polygon": [[0, 0], [70, 0], [70, 50], [0, 50]]}}
JSON
cat >"$work/post.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$work/hit.json"); wrk.body = f:read("*a"); f:close()
LUA
# The same hits from a client that accepts compression as browsers and Python requests do.
{ cat "$work/post.lua"; echo 'wrk.headers["Accept-Encoding"] = "gzip, deflate, br"'; } >"$work/post_gzip.lua"

# Cold plans: a new contour each time (widths 60.0, 60.5, ... mm), full search, one at a time.
rss() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB$/\1/p' "/proc/$pid/status"; }
rss0=$(rss)
: >"$work/cold.txt"
for k in $(seq 0 $((cold - 1))); do
  w=$(python3 -c "print(60 + 0.5 * $k)")
  body="{\"object\": {\"polygon\": [[0, 0], [$w, 0], [$w, 45], [0, 45]]}}"
  curl -s -o "$work/cold.out" -w '%{http_code} %{time_total}\n' -H 'Content-Type: application/json' \
    -d "$body" "$url/v1/grasps" >>"$work/cold.txt"
done
rss1=$(rss)
size=$(curl -s -o "$work/hit.out" -w '%{size_download}' -H 'Content-Type: application/json' \
  --data-binary @"$work/hit.json" "$url/v1/grasps")
first=$(python3 -c "import json; print(json.load(open('$work/hit.out'))['cache'])")

# graspd's CPU time (user + system, clock ticks) around each run: CPU per hit is steadier than
# latency on a machine whose speed drifts.
ticks() { awk '{print $14 + $15}' "/proc/$pid/stat"; }
run_wrk() {  # connections, script, output name
  local t0; t0=$(ticks)
  wrk -t2 -c"$1" -d"$duration" --latency -s "$work/$2.lua" "$url/v1/grasps" >"$work/wrk$3.txt"
  echo "$(( $(ticks) - t0 ))" >"$work/ticks$3.txt"
}
run_wrk 16 post 16
run_wrk 64 post 64
run_wrk 16 post_gzip 16gzip

rows="16 64 16gzip"
if [ -n "${FLOOR:-}" ]; then
  floor=$(dirname "$graspd")/../bench/httplib_floor
  [ -x "$floor" ] || { echo "load: $floor is missing (a release build makes it)" >&2; exit 1; }
  kill -TERM "$pid"; wait "$pid" || true
  "$floor" "$size" >"$work/floor.out" 2>&1 &
  pid=$!
  for _ in $(seq 200); do grep -q listening "$work/floor.out" 2>/dev/null && break; sleep 0.05; done
  port=$(sed -n 's/^httplib_floor listening on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$work/floor.out")
  [ -n "$port" ] || { echo "load: httplib_floor did not start:" >&2; cat "$work/floor.out" >&2; exit 1; }
  url=http://127.0.0.1:$port
  run_wrk 16 post 16floor
  run_wrk 64 post 64floor
  rows="$rows 16floor 64floor"
fi

python3 - "$work" "$size" "$first" "$duration" "$rss0" "$rss1" "$(getconf CLK_TCK)" "$rows" <<'PY'
import re, statistics, sys
work, size, first, duration = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
clk_tck, rows = int(sys.argv[7]), sys.argv[8].split()
rss0, rss1 = int(sys.argv[5]), int(sys.argv[6])
cold = [line.split() for line in open(f"{work}/cold.txt")]
bad = [c for c in cold if c[0] != "200"]
ms = sorted(float(t) * 1000 for _, t in cold)
def pct(xs, p):
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]
def wrk(c):
    text = open(f"{work}/wrk{c}.txt").read()
    size = re.search(r"requests in [^,]+, (\S+) read", text).group(1)
    lat = dict(re.findall(r"^\s+(50|99)%\s+(\S+)\s*$", text, re.M))
    rps = re.search(r"Requests/sec:\s+(\S+)", text).group(1)
    errors = re.search(r"Non-2xx or 3xx responses: (\d+)", text)
    sockerr = re.search(r"Socket errors: (.*)", text)  # "connect 0, read 0, write 0, timeout N"
    n = int(re.search(r"(\d+) requests in", text).group(1))
    cpu_us = int(open(f"{work}/ticks{c}.txt").read()) / clk_tck / max(1, n) * 1e6
    return lat["50"], lat["99"], rps, errors.group(1) if errors else "0", sockerr.group(1) if sockerr else "none", size, cpu_us
print(f"\ncold plans (new contour, 360 angles, one at a time, curl): n={len(ms)}, "
      f"p50 {pct(ms, 50):.1f} ms, p99 {pct(ms, 99):.1f} ms, mean {statistics.mean(ms):.1f} ms, non-200: {len(bad)}")
print(f"cache-hit answer: {size} bytes; the first repeat was a {first}")
print(f"resident memory: {rss0 / 1024:.1f} MiB before the cold plans, {rss1 / 1024:.1f} MiB after: "
      f"{(rss1 - rss0) / max(1, len(ms)):.0f} KiB per cached result\n")
print(f"| server | connections | Accept-Encoding | p50 | p99 | requests/s | server CPU per hit | read | non-2xx | socket errors |  (wrk -t2, {duration})")
print("|---|---|---|---|---|---|---|---|---|---|")
for name in rows:
    c = re.match(r"\d+", name).group(0)
    server = "httplib_floor" if name.endswith("floor") else "graspd"
    accept = "gzip, deflate, br" if name.endswith("gzip") else "-"
    p50, p99, rps, non2xx, sock, size, cpu_us = wrk(name)
    print(f"| {server} | {c} | {accept} | {p50} | {p99} | {rps} | {cpu_us:.1f} us | {size} | {non2xx} | {sock} |")
PY
echo
grep -c '"cache":"hit"\|cache=hit' "$work/log" | sed 's/^/access-log lines with cache=hit: /'
