# dem: the embedded DEM wear core (particles, contacts, walls, wear laws,
# scenarios, the verify and bench cases).
file(GLOB_RECURSE BIONICWEAR_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_dem STATIC ${BIONICWEAR_DEM_SOURCES})
target_link_libraries(bionicwear_dem PUBLIC bionicwear_mesher bionicwear_analytic bionicwear_util OpenMP::OpenMP_CXX
                      PRIVATE bionicwear_warnings)
# Value-neutral code generation for the hot loops: sqrt needs no errno
# branch and floating-point code may be if-converted.  Every result stays
# IEEE-exact (tests/regression compares bit for bit).
target_compile_options(bionicwear_dem PRIVATE -fno-math-errno -fno-trapping-math)
# zlib: CRC-32 of simulate checkpoints (dem/engine/checkpoint.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(bionicwear_dem PRIVATE ZLIB::ZLIB)
