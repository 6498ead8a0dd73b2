#!/usr/bin/env bash
# POST /v1/grasps/evaluate: scores the given poses without moving them; prints {"grasps": [...]}.
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/v1/grasps/evaluate" -H 'Content-Type: application/json' \
  --data-binary "@$EXAMPLES/requests/evaluate.json"
echo
