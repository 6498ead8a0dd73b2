# The OpenAPI document graspd serves, linted with Redocly's recommended rules (redocly.yaml): the
# real graspd on an ephemeral loopback port, GET /openapi.json, @redocly/cli (npm, pinned in
# package-lock.json; scripts/install-deps runs npm ci here). 0 errors and 0 warnings pass.
find_program(GRASP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(GRASP_PYTHON3 NAMES python3 REQUIRED)
add_test(NAME graspd_openapi_lint
  COMMAND ${GRASP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/lint_served.py --graspd $<TARGET_FILE:graspd>)
set_tests_properties(graspd_openapi_lint PROPERTIES TIMEOUT 180)
