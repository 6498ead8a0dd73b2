# libFuzzer targets: clang only, built by the "fuzz" preset (GRASP_FUZZ=ON), which
# compiles every library with ASan + UBSan + fuzzer coverage (-fsanitize=fuzzer-no-link).
# tests/fuzz/run.sh runs them (make fuzz-smoke, make fuzz); ctest --preset fuzz replays each
# committed corpus once (every seed and every kept crash input must pass).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRASP_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
endif()

function(grasp_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  grasp_warnings(${name})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  add_test(NAME ${name}_corpus COMMAND ${name} -runs=0 ${corpus})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()

grasp_add_fuzzer(fuzz_request SOURCES fuzz_request.cpp DEPS grasp::api grasp::vision grasp::render)
grasp_add_fuzzer(fuzz_raster SOURCES fuzz_raster.cpp DEPS grasp::api grasp::core)
grasp_add_fuzzer(fuzz_image SOURCES fuzz_image.cpp DEPS grasp::api grasp::vision grasp::render)

find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)
grasp_add_fuzzer(fuzz_multipart SOURCES fuzz_multipart.cpp
  DEPS grasp::server grasp::api PkgConfig::FUZZ_HTTPLIB spdlog::spdlog Threads::Threads)

add_custom_target(fuzzers DEPENDS fuzz_request fuzz_raster fuzz_image fuzz_multipart)
