# mesher: SurfaceSpec -> triangles (CGAL, OpenVDB), STL/OBJ/VTK I/O.
# CGAL and OpenVDB stay PRIVATE and inside the few files listed in
# BIONICWEAR_MESHER_HEAVY (each takes ~1 min and ~2 GB to compile); the
# other files (stl_io, vtk_io, mesh_metrics, build) include no CGAL.
file(GLOB BIONICWEAR_MESHER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bionicwear_mesher STATIC ${BIONICWEAR_MESHER_SOURCES})
set(BIONICWEAR_MESHER_HEAVY ${CMAKE_CURRENT_SOURCE_DIR}/cdt.cpp ${CMAKE_CURRENT_SOURCE_DIR}/checks.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/wear_offset.cpp)
target_link_libraries(bionicwear_mesher PUBLIC bionicwear_design
                      PRIVATE bionicwear_warnings CGAL::CGAL OpenVDB::openvdb TBB::tbb)
