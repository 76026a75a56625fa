# util: tiny shared helpers (errors, atomic file writes, key=value
# parsing, progress).  Lowest layer; everything may use it.
file(GLOB BIONICWEAR_UTIL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_util STATIC ${BIONICWEAR_UTIL_SOURCES})
target_include_directories(bionicwear_util PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(bionicwear_util PUBLIC nlohmann_json::nlohmann_json fmt::fmt tomlplusplus::tomlplusplus
                      PRIVATE bionicwear_warnings)
add_dependencies(bionicwear_util bionicwear_stamp)
