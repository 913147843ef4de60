# Voronoi / radical cell volumes and the k-gamma distribution (METHOD.md s.4.3): voronoi.packlab.so.
find_package(CGAL REQUIRED)

# The tessellation, in a static library so that tests/metrics/test_voronoi can check it directly
# (lattice volumes) besides loading the plugin. The k-gamma statistics are the SDK's
# (packlab/k_gamma.hpp, in packlab_core).
add_library(packlab_voronoi_core STATIC voronoi_cells.cpp)
set_target_properties(packlab_voronoi_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(packlab_voronoi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packlab_voronoi_core PUBLIC packlab::core PRIVATE CGAL::CGAL)

packlab_add_plugin(voronoi voronoi.cpp)
target_link_libraries(voronoi PRIVATE packlab_voronoi_core)
