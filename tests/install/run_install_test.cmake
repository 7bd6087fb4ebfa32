# Driven by ctest: install, configure the downstream project, build it, run it.
function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${step} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${step}: ok\n${out}")
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${DOWNSTREAM_BUILD}")
run("install" ${CMAKE_COMMAND} --install "${HUDOR_BUILD_DIR}" --prefix "${PREFIX}")
run("configure downstream" ${CMAKE_COMMAND} -S "${DOWNSTREAM_SOURCE}" -B "${DOWNSTREAM_BUILD}"
    -G "${GENERATOR}" -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DCMAKE_PREFIX_PATH=${PREFIX}
    -DCMAKE_BUILD_TYPE=Release)
run("build downstream" ${CMAKE_COMMAND} --build "${DOWNSTREAM_BUILD}")
run("run downstream" "${DOWNSTREAM_BUILD}/downstream")
