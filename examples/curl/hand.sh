#!/usr/bin/env bash
# GET /v1/hand: the default hand and every default constant.
. "$(dirname "$0")/common.sh"
"${CURL[@]}" "$BASE/v1/hand"
echo
