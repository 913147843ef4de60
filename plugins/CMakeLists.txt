# In-tree plugins: each is built with packlab_add_plugin (cmake/packlabPlugin.cmake) into
# build/plugins-out/, where the build-tree packlab discovers it, and loads through the same loader
# as any third-party plugin. plugins/examples/ is NOT built here: it is built out of tree against
# an installed packlab (tests/plugins/example_out_of_tree.sh).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/protocols/CMakeLists.txt)
  add_subdirectory(protocols)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/metrics/CMakeLists.txt)
  add_subdirectory(metrics)
endif()
