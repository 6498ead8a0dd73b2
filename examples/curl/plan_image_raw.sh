#!/usr/bin/env bash
# POST /v1/grasps with a raw PNG body, options as query parameters: prints the RESULT.
# (A graspd built without image decoding answers 415 unsupported-media-type; exit 22.)
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/v1/grasps?pixels_per_mm=4&step_deg=5" -H 'Content-Type: image/png' \
  --data-binary "@$EXAMPLES/shapes/half_disc.png"
echo
