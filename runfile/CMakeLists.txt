# The run file between the stages: its layout (schema.hpp), the HDF5 pieces the engine's
# writer is made of (writing.hpp) and the one reader (reader.hpp: inspect, render, report).
# No simulation here: render and report link this library and bedload_core, never
# bedload_engine (tests/stage_links/ checks that).
add_library(bedload_runfile STATIC reader.cpp writing.cpp)
target_link_libraries(bedload_runfile PUBLIC bedload_core hdf5::hdf5_cpp hdf5::hdf5)
