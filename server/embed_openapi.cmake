# cmake -DIN=openapi.json -DOUT=openapi_embed.cpp -P embed_openapi.cmake
# Embeds the hand-written OpenAPI document into the binary as a raw string literal, after
# checking that it is JSON.
file(READ "${IN}" text)
string(JSON version ERROR_VARIABLE json_error GET "${text}" openapi)
if(json_error)
  message(FATAL_ERROR "${IN} is not valid JSON (or lacks \"openapi\"): ${json_error}")
endif()
if(NOT version MATCHES "^3\\.1\\.")
  message(FATAL_ERROR "${IN}: expected OpenAPI 3.1.x, got ${version}")
endif()
string(FIND "${text}" ")graspd_openapi\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )graspd_openapi\"")
endif()
file(WRITE "${OUT}.tmp"
  "// Generated from server/openapi.json by server/embed_openapi.cmake: do not edit.\n"
  "#include \"server_impl.h\"\n"
  "namespace grasp::server::detail {\n"
  "const char* const kOpenApiJson = R\"graspd_openapi(${text})graspd_openapi\";\n"
  "}  // namespace grasp::server::detail\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
