#!/usr/bin/env bash
# GET /v1/grasps/{contour_hash}: plans the triangle (so it is cached), then fetches the cached
# RESULT by the contour_hash of the first answer; prints the fetched RESULT.
. "$(dirname "$0")/common.sh"
hash=$("${CURL[@]}" "$BASE/v1/grasps" -H 'Content-Type: application/json' \
         --data-binary "@$EXAMPLES/shapes/triangle.json" |
       grep -o '"contour_hash": *"sha256:[0-9a-f]*"' | head -n 1 | grep -o 'sha256:[0-9a-f]*')
"${CURL[@]}" "$BASE/v1/grasps/$hash"
echo
