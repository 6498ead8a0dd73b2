#!/usr/bin/env bash
# GET /metrics: Prometheus text format (requests by route and status, latencies, cache, queue).
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/metrics"
