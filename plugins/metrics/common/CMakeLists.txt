# Code shared by the metric plugins (fits); linked into each plugin that needs it.
find_package(GSL REQUIRED)
add_library(packlab_metrics_common STATIC least_squares.cpp)
set_target_properties(packlab_metrics_common PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(packlab_metrics_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packlab_metrics_common PUBLIC packlab::core GSL::gsl)
