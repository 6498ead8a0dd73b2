#!/usr/bin/env bash
# POST /v1/grasps as multipart/form-data: an "image" file part and an "options" JSON part.
# (A graspd built without image decoding answers 415 unsupported-media-type; exit 22.)
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/v1/grasps" \
  -F "image=@$EXAMPLES/shapes/l_shape.png;type=image/png" \
  -F 'options={"pixels_per_mm": 4, "search": {"step_deg": 5}};type=application/json'
echo
