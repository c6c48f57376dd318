find_package(benchmark REQUIRED)
file(GLOB BEDLOAD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(bedload_bench ${BEDLOAD_BENCH_SOURCES})
target_link_libraries(bedload_bench PRIVATE bedload_app benchmark::benchmark)
target_compile_definitions(bedload_bench PRIVATE BEDLOAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               BEDLOAD_ARCH_NAME="${BEDLOAD_ARCH}")
