#!/usr/bin/env bash
# Connection fairness under a crowd: starts graspd on a free 127.0.0.1 port, opens CLIENTS
# keep-alive connections that each send GET /livez every INTERVAL seconds
# (tests/integration/crowd.py), and after WARM seconds times another client's PROBES requests
# (readiness and small plans alternating, a new connection each). Prints crowd.py's JSON line per
# run, graspd's connection gauges during the crowd, and the CPU graspd used. Bounded: one run per
# binary, loopback only.
#
#   bench/crowd.sh                          2 000 clients, 1.5 s apart, 20 probes
#   CLIENTS=400 PROBES=10 bench/crowd.sh
#   GRASPD_BIN=path/to/graspd bench/crowd.sh   any binary (e.g. one built from an older commit);
#   BINS="old/graspd new/graspd" bench/crowd.sh   several, one after the other
set -euo pipefail
cd "$(dirname "$0")/.."
clients=${CLIENTS:-2000}
interval=${INTERVAL:-1.5}
warm=${WARM:-10}
probes=${PROBES:-20}
bins=${BINS:-${GRASPD_BIN:-build/${PRESET:-release}/server/graspd}}
for tool in curl python3; do
  command -v "$tool" >/dev/null || { echo "crowd: $tool is missing" >&2; exit 1; }
done
# Each client is a descriptor here and one in graspd (which raises its own soft limit).
need=$((clients + 256))
if [ "$(ulimit -n)" != unlimited ] && [ "$(ulimit -n)" -lt "$need" ]; then
  ulimit -n "$need" 2>/dev/null || ulimit -n "$(ulimit -Hn)"
fi
[ "$(ulimit -n)" = unlimited ] || [ "$(ulimit -n)" -ge "$need" ] ||
  { echo "crowd: ulimit -n is $(ulimit -n), $clients clients need $need (raise the hard limit)" >&2; exit 1; }

work=$(mktemp -d)
pid=
trap 'kill -TERM "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true; rm -rf "$work"' EXIT
. bench/start_graspd.sh

cpu_seconds() {  # utime + stime of a process, seconds
  awk -v hz="$(getconf CLK_TCK)" '{print ($14 + $15) / hz}' "/proc/$1/stat"
}

for bin in $bins; do
  [ -x "$bin" ] || { echo "crowd: $bin is missing; build it first" >&2; exit 1; }
  start_graspd crowd "$bin" --workers 2
  port=${url##*:}
  cpu0=$(cpu_seconds "$pid")
  python3 tests/integration/crowd.py --port "$port" --clients "$clients" --interval "$interval" \
    --warm "$warm" --probes "$probes" --probe-gap 0.5 >"$work/result" &
  crowd=$!
  sleep $((warm / 2))  # mid-run, while the crowd is connected
  gauges=$(curl -s -m 10 "$url/metrics" | grep -E '^graspd_http_(connections_(open|idle|queued)|threads_busy|threads_returned_total) ' | tr '\n' ' ' || true)
  wait "$crowd"
  cpu1=$(cpu_seconds "$pid")
  echo "== $bin"
  cat "$work/result"
  echo "mid-run: ${gauges:-(no answer to /metrics)}"
  echo "graspd CPU during the run: $(echo "$cpu1 - $cpu0" | bc) s"
  kill -TERM "$pid"; wait "$pid" || true; pid=
done
