# Metric plugins: each a *.packlab.so loaded through the plugin loader.
foreach(metric coordination density_fluctuation pore_size voronoi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${metric}/CMakeLists.txt)
    add_subdirectory(${metric})
  endif()
endforeach()
