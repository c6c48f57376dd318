file(GLOB BEDLOAD_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bedload_engine STATIC ${BEDLOAD_ENGINE_SOURCES})
target_include_directories(bedload_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(bedload_engine PUBLIC BEDLOAD_VERSION="${PROJECT_VERSION}+${BEDLOAD_GIT_VERSION}")
target_link_libraries(bedload_engine PUBLIC bedload_flags Eigen3::Eigen yaml-cpp fmt::fmt
                                            hdf5::hdf5_cpp hdf5::hdf5)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bedload_engine PUBLIC OpenMP::OpenMP_CXX)
endif()
# The exponential integrator's phi functions compute both the series and the closed form
# and select one; GCC 12's tree-sink pass moves the expm1 call back into a branch, which
# AVX2 loops cannot if-convert, and the exponential kernel ran scalar (check_simd_loops.py).
set_source_files_properties(integrator.cpp PROPERTIES COMPILE_OPTIONS -fno-tree-sink)
