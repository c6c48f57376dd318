# The setup of the native/portable comparison test: builds only the `bedload` CLI in
# BUILD_DIR for instruction set ARCH (native or portable), configuring the tree the first
# time. Incremental afterwards, so a no-op when nothing changed.
#   cmake -DSOURCE_DIR=... -DBUILD_DIR=... -DARCH=portable -P build_cli.cmake
if(NOT DEFINED JOBS)
  cmake_host_system_information(RESULT JOBS QUERY NUMBER_OF_LOGICAL_CORES)
endif()
if(EXISTS "${BUILD_DIR}/CMakeCache.txt")
  file(STRINGS "${BUILD_DIR}/CMakeCache.txt" arch_line REGEX "^BEDLOAD_ARCH:")
  string(REGEX REPLACE "^[^=]*=" "" configured "${arch_line}")
  if(NOT configured STREQUAL ARCH)
    message(FATAL_ERROR "${BUILD_DIR} is configured with BEDLOAD_ARCH=${configured}, not ${ARCH}; "
                        "remove it or set BEDLOAD_COMPARE_BUILD_DIR")
  endif()
else()
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BUILD_DIR}
                          -DCMAKE_BUILD_TYPE=Release -DBEDLOAD_ARCH=${ARCH}
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "configuring ${BUILD_DIR} (BEDLOAD_ARCH=${ARCH}) failed")
  endif()
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target bedload -j ${JOBS}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the ${ARCH} CLI in ${BUILD_DIR} failed")
endif()
