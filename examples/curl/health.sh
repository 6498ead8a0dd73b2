#!/usr/bin/env bash
# GET /livez then GET /readyz: one JSON line each; exit 22 when not ready (503 not-ready).
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/livez"
echo
"${CURL[@]}" "$BASE/readyz"
echo
