# cmake -DBUILD=<graspd build dir> -DSOURCE=<tests/client/consumer> -DWORK=<scratch dir> -P this:
# installs graspd's build to WORK/prefix, checks that the package config finds no OpenCV, qhull
# or OpenSSL, then configures, builds and runs the consumer project
# against it with find_package(graspclient). FLAGS / LINK_FLAGS: the build's own compiler and
# linker flags (a sanitizer build's libraries need the consumer built the same way).
file(REMOVE_RECURSE ${WORK})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
# The package is the HTTP client alone: its config must not look for the planner's dependencies.
file(GLOB configs ${WORK}/prefix/lib*/cmake/graspclient/*.cmake)
foreach(config ${configs})
  file(READ ${config} text)
  foreach(dep OpenCV opencv qhull Qhull OpenSSL)
    string(FIND "${text}" "${dep}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${config} mentions ${dep}: the client package must not need it")
    endif()
  endforeach()
endforeach()
if(NOT configs)
  message(FATAL_ERROR "no graspclient package config installed under ${WORK}/prefix")
endif()
run(${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK}/build -DCMAKE_PREFIX_PATH=${WORK}/prefix
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WORK}/build/consumer)
file(REMOVE_RECURSE ${WORK})
