# Installs the build tree into a fresh prefix, then configures, builds and runs the consumer
# project against it. Arguments: -DBUILD_DIR= -DSOURCE_DIR= -DWORK_DIR=
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build
                        -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer against the installed coordkit failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer failed")
endif()
execute_process(COMMAND ${WORK_DIR}/build/consumer RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "the consumer computed a wrong value")
endif()
# The installed Python package imports and analyses from the prefix alone (when it was built).
file(GLOB installed_package ${WORK_DIR}/prefix/lib/python*/dist-packages/coordkit)
if(installed_package AND EXISTS /usr/bin/python3)
  get_filename_component(site ${installed_package} DIRECTORY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site} /usr/bin/python3 -c
                          "import coordkit; g = coordkit.loads('agents: [{name: a, controls: [x]}]\\nobjective: [{expr: \"(a.x - 2)^2\"}]\\n'); a = g.analyze(starts=3); assert abs(a.solutions[0][0] - 2) < 1e-9, a.solutions; print(coordkit.__file__)"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE where)
  if(rc OR NOT where MATCHES "${WORK_DIR}/prefix")
    message(FATAL_ERROR "the installed Python package does not import from the prefix (${where})")
  endif()
endif()
