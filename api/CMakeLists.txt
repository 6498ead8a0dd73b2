# grasp::api -- the JSON contract: request/response JSON, validation and problem details, plan
# inputs as they arrive over HTTP, the one-call service functions and the similar-part cache's
# logic. No image decoding and no pictures (grasp::vision, grasp::render).
# grasp::problem -- the problem details (RFC 9457) every layer and the HTTP client share: the
# catalogue, to_json and its reader. Only core's status header, so the client links no planner.
grasp_add_library(grasp_problem ALIAS grasp::problem
  SOURCES src/problem.cpp
  PUBLIC_DEPS nlohmann_json::nlohmann_json)
target_include_directories(grasp_problem PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/core/include>)

grasp_add_library(grasp_api ALIAS grasp::api
  SOURCES
    src/base64.cpp
    src/frame.cpp
    src/json_reader.cpp
    src/media_type.cpp
    src/plan_input.cpp
    src/request.cpp
    src/response.cpp
    src/scene.cpp
    src/service.cpp
    src/sha256.cpp
    src/similar.cpp
  PUBLIC_DEPS grasp::core grasp::problem nlohmann_json::nlohmann_json)
# SHA-256 of contour_hash from libcrypto (libssl-dev, which cpp-httplib's pkg-config file needs).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(grasp_api PRIVATE OpenSSL::Crypto)
