#!/usr/bin/env bash
# POST /v1/grasps with a JSON request (a 70 x 50 mm rectangle, 5 degree steps): prints the RESULT.
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/v1/grasps" -H 'Content-Type: application/json' \
  --data-binary "@$EXAMPLES/shapes/rectangle.json"
echo
