find_package(GTest REQUIRED)
file(GLOB BEDLOAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(bedload_tests ${BEDLOAD_TEST_SOURCES})
target_link_libraries(bedload_tests PRIVATE bedload_app GTest::gtest GTest::gtest_main)
target_compile_definitions(bedload_tests PRIVATE
  BEDLOAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}" BEDLOAD_BINARY="$<TARGET_FILE:bedload>")
include(GoogleTest)
gtest_discover_tests(bedload_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
