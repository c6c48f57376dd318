# The off-screen renderer (docs/render.md): OSMesa (llvmpipe) draws, libpng writes, FreeType letters.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
file(GLOB BEDLOAD_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bedload_render STATIC ${BEDLOAD_RENDER_SOURCES})
target_link_libraries(bedload_render PUBLIC bedload_engine PRIVATE PkgConfig::OSMESA PNG::PNG
                                                              Freetype::Freetype)
