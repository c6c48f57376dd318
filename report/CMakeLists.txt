# The validation report: HTML + PDF from run files, figures by gnuplot. It reads run files
# through bedload_runfile and re-runs a scene with the `bedload` binary, never linking the
# simulation (tests/stage_links/).
file(GLOB BEDLOAD_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bedload_report STATIC ${BEDLOAD_REPORT_SOURCES})
find_package(nlohmann_json REQUIRED)
target_link_libraries(bedload_report PUBLIC bedload_core bedload_runfile nlohmann_json::nlohmann_json)
