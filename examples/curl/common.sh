# Sourced by the scripts beside it: the base URL, the bearer token and the examples folder.
#   GRASPD_URL        base URL (default http://127.0.0.1:8080, what `make run` serves)
#   GRASPD_API_TOKEN  sent as "Authorization: Bearer ..." when set (graspd --api-token)
set -eu
BASE=${GRASPD_URL:-http://127.0.0.1:8080}
BASE=${BASE%/}
EXAMPLES=$(cd "$(dirname "$0")/.." && pwd)
AUTH=()
if [ -n "${GRASPD_API_TOKEN:-}" ]; then AUTH=(-H "Authorization: Bearer $GRASPD_API_TOKEN"); fi
# -sS: no progress, but errors; --fail-with-body: exit 22 on 4xx/5xx after printing the problem.
CURL=(curl -sS --fail-with-body "${AUTH[@]}")
