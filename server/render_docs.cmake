# cmake -DREDOC_JS=<redoc.standalone.js> -DOUT=<file> -P render_docs.cmake
# Redoc's script for the API reference (GET /docs/redoc.standalone.js), from the @redocly/cli
# install that tests/openapi pins. Its one outside address, the "API docs by Redocly" logo (an
# image that hides itself when it fails to load), becomes an empty data: URI: the page loads
# nothing from elsewhere, since a cell's network is often closed.
file(READ ${REDOC_JS} script)
string(REPLACE "https://cdn.redoc.ly/redoc/logo-mini.svg" "data:," script "${script}")
string(FIND "${script}" "https://cdn.redoc" left)
if(NOT left EQUAL -1)
  message(FATAL_ERROR "render_docs: ${REDOC_JS} still names a CDN address")
endif()
file(WRITE ${OUT}.tmp "${script}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
