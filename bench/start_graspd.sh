# Sourced by bench/load.sh and bench/ab.sh: start_graspd NAME BINARY [FLAGS...] starts BINARY on
# a free 127.0.0.1 port with stdout in $work/out and stderr in $work/log, waits until it is
# listening and /readyz answers 200 (10 s each at most), and sets pid and url. NAME prefixes
# the error when it does not start; the caller's EXIT trap stops it.
start_graspd() {
  local name=$1 bin=$2 port=
  shift 2
  "$bin" --host 127.0.0.1 --port 0 "$@" >"$work/out" 2>"$work/log" &
  pid=$!
  for _ in $(seq 200); do grep -q listening "$work/out" 2>/dev/null && break; sleep 0.05; done
  port=$(sed -n 's/^graspd listening on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$work/out")
  [ -n "$port" ] || { echo "$name: $bin did not start:" >&2; cat "$work/log" >&2; exit 1; }
  url=http://127.0.0.1:$port
  for _ in $(seq 200); do
    [ "$(curl -s -o /dev/null -w '%{http_code}' "$url/readyz")" = 200 ] && return 0
    sleep 0.05
  done
  echo "$name: $bin never answered /readyz with 200:" >&2; cat "$work/log" >&2; exit 1
}
