# optimize: objectives, NLopt drivers, grid sweeps, MPI evaluation farm,
# evaluation cache and resumable history.
file(GLOB_RECURSE BIONICWEAR_OPTIMIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_optimize STATIC ${BIONICWEAR_OPTIMIZE_SOURCES})
target_link_libraries(bionicwear_optimize PUBLIC bionicwear_util NLopt::nlopt MPI::MPI_CXX
                      PRIVATE bionicwear_warnings Pagmo::pagmo muparser::muparser)
