find_package(GTest REQUIRED)
file(GLOB BEDLOAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The counting operator new of the benchmark, for the no-allocation test.
add_executable(bedload_tests ${BEDLOAD_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/bench/alloc_counter.cpp)
target_link_libraries(bedload_tests PRIVATE bedload_app GTest::gtest GTest::gtest_main)
target_compile_definitions(bedload_tests PRIVATE
  BEDLOAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BEDLOAD_BINARY="$<TARGET_FILE:bedload>")
include(GoogleTest)
gtest_discover_tests(bedload_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Native against portable (docs/build.md): the other instruction set's CLI, built alone in
# its own tree by a setup test (a no-op when `make test` has just built it), runs the same
# short scenes as this build's CLI, and the run files must agree within stated tolerances.
if(BEDLOAD_ARCH STREQUAL "portable")
  set(BEDLOAD_COMPARE_ARCH native)
  set(_compare_default ${CMAKE_SOURCE_DIR}/build)
else()
  set(BEDLOAD_COMPARE_ARCH portable)
  set(_compare_default ${CMAKE_SOURCE_DIR}/build-portable)
endif()
set(BEDLOAD_COMPARE_BUILD_DIR ${_compare_default} CACHE PATH
    "Build tree of the other instruction set, for the native/portable comparison test")
add_executable(bedload_arch_tests arch/test_arch.cpp)
target_link_libraries(bedload_arch_tests PRIVATE bedload_engine GTest::gtest GTest::gtest_main)
target_compile_definitions(bedload_arch_tests PRIVATE
  BEDLOAD_BINARY="$<TARGET_FILE:bedload>" BEDLOAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BEDLOAD_COMPARE_BINARY="${BEDLOAD_COMPARE_BUILD_DIR}/bin/bedload"
  BEDLOAD_ARCH_NAME="${BEDLOAD_ARCH}" BEDLOAD_COMPARE_ARCH="${BEDLOAD_COMPARE_ARCH}")
add_test(NAME ArchCompare.BuildOtherCli
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DBUILD_DIR=${BEDLOAD_COMPARE_BUILD_DIR} -DARCH=${BEDLOAD_COMPARE_ARCH}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/arch/build_cli.cmake)
set_tests_properties(ArchCompare.BuildOtherCli PROPERTIES
  FIXTURES_SETUP other_arch_cli RUN_SERIAL TRUE TIMEOUT 1800)
gtest_discover_tests(bedload_arch_tests DISCOVERY_TIMEOUT 60
  PROPERTIES FIXTURES_REQUIRED other_arch_cli TIMEOUT 300)

# The vector loops' generated code (tests/check_vector_code.sh): the kernels call libmvec.
add_test(NAME GeneratedCode.VectorLoopsStayVector
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_vector_code.sh
                 $<TARGET_FILE:bedload_engine> ${BEDLOAD_ARCH})
set_tests_properties(GeneratedCode.VectorLoopsStayVector PROPERTIES SKIP_RETURN_CODE 77)
add_test(NAME GeneratedCode.EveryOmpSimdLoopIsVectorised
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_simd_loops.py ${CMAKE_BINARY_DIR}
                 ${CMAKE_SOURCE_DIR} ${BEDLOAD_ARCH})
set_tests_properties(GeneratedCode.EveryOmpSimdLoopIsVectorised PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 600)

# Render and report never link the simulation library (tests/stage_links/).
include(${CMAKE_CURRENT_SOURCE_DIR}/stage_links/stage_links.cmake)
