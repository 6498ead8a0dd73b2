# grasp::api -- request/response JSON, validation and problem details, one-call service functions.
grasp_add_library(grasp_api ALIAS grasp::api
  SOURCES
    src/json_reader.cpp
    src/problem.cpp
    src/request.cpp
    src/response.cpp
    src/service.cpp
    src/sha256.cpp
  PUBLIC_DEPS grasp::core nlohmann_json::nlohmann_json)
