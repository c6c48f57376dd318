find_package(nlohmann_json REQUIRED)
file(GLOB BEDLOAD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM BEDLOAD_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(bedload_app STATIC ${BEDLOAD_APP_SOURCES})
# The CLI: every subcommand, so every stage.
target_link_libraries(bedload_app PUBLIC bedload_engine bedload_render bedload_report CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
add_executable(bedload main.cpp)
target_link_libraries(bedload PRIVATE bedload_app)
