# analytic: the closed-form wear and contact models of thesis ch. 2 / 4 / 5 / 6
# (Archard, Finnie, Hertz/Thornton, Roberts' chute flow, flash temperature)
# behind `bionicwear analytic`; the DEM core uses its contact models for the
# time-step bound and `verify` checks the DEM against it.
file(GLOB_RECURSE BIONICWEAR_ANALYTIC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_analytic STATIC ${BIONICWEAR_ANALYTIC_SOURCES})
target_link_libraries(bionicwear_analytic PUBLIC bionicwear_util PRIVATE bionicwear_warnings)
