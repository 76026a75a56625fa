# studies: study runners/reports (studies/*.cpp) and the CLI (studies/cli).
file(GLOB BIONICWEAR_STUDIES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_studies STATIC ${BIONICWEAR_STUDIES_SOURCES})
target_link_libraries(bionicwear_studies PUBLIC bionicwear_optimize bionicwear_dem bionicwear_mesher bionicwear_design
                      PRIVATE bionicwear_warnings)
# Built-in design files (the chute objectives' defaults).
target_compile_definitions(bionicwear_studies PRIVATE BIONICWEAR_DESIGNS_DIR="${PROJECT_SOURCE_DIR}/studies/designs")

file(GLOB BIONICWEAR_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(bionicwear ${BIONICWEAR_CLI_SOURCES})
target_link_libraries(bionicwear PRIVATE bionicwear_studies CLI11::CLI11 bionicwear_warnings)
set_target_properties(bionicwear PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
