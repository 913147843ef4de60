# Code shared by the metric plugins: the header that names the core's least squares
# (packlab/least_squares.hpp, compiled into packlab_core) in packlab::metrics, and GSL, which the
# plugins also call directly (e.g. voronoi's lngamma). Header-only, so an INTERFACE library.
find_package(GSL REQUIRED)
add_library(packlab_metrics_common INTERFACE)
target_include_directories(packlab_metrics_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packlab_metrics_common INTERFACE packlab::core GSL::gsl)
