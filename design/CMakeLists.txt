# design: geometry as mathematics (chute base surfaces, textures, design files).
file(GLOB BIONICWEAR_DESIGN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_design STATIC ${BIONICWEAR_DESIGN_SOURCES})
target_link_libraries(bionicwear_design PUBLIC bionicwear_util Eigen3::Eigen PRIVATE bionicwear_warnings)
