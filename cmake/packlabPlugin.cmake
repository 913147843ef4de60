# packlab_add_plugin(TARGET [OUTPUT_DIRECTORY DIR] [NO_INSTALL] SOURCES...)
#
# Builds a packlab plugin: a MODULE library named TARGET.packlab.so, linked with packlab::core.
# In the packlab tree it lands in the build's plugin folder (PACKLAB_PLUGIN_OUTPUT_DIR), where the
# build-tree packlab discovers it, and installs into <prefix>/lib/packlab/plugins. Out of tree
# (after find_package(packlab)) it lands in the current binary folder and installs into
# PACKLAB_PLUGIN_INSTALL_DIR (default: lib/packlab/plugins under CMAKE_INSTALL_PREFIX; set it to
# ${PACKLAB_PLUGIN_DIR} to install beside packlab's own plugins).
#   OUTPUT_DIRECTORY  put the .packlab.so there instead (tests use this for broken plugins)
#   NO_INSTALL        do not install it
# With no CMAKE_BUILD_TYPE (and a single-configuration generator) the plugin is optimised as in
# Release (-O3 -DNDEBUG), not built at CMake's default -O0.
function(packlab_add_plugin target)
  cmake_parse_arguments(PARSE_ARGV 1 _pl "NO_INSTALL" "OUTPUT_DIRECTORY" "")
  if(NOT _pl_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "packlab_add_plugin(${target}): no sources given")
  endif()
  add_library(${target} MODULE ${_pl_UNPARSED_ARGUMENTS})
  target_link_libraries(${target} PRIVATE packlab::core)
  set_target_properties(${target} PROPERTIES PREFIX "" SUFFIX ".packlab.so"
    CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON)
  # No build type set (CMake's default): CMake adds no optimisation at all, and a metric at -O0 is
  # several times slower. Build such a plugin as Release would (-O3 -DNDEBUG) instead.
  get_property(_pl_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
  if(NOT _pl_multi_config AND NOT CMAKE_BUILD_TYPE)
    target_compile_options(${target} PRIVATE -O3)
    target_compile_definitions(${target} PRIVATE NDEBUG)
  endif()
  if(_pl_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${_pl_OUTPUT_DIRECTORY}")
  elseif(DEFINED PACKLAB_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${PACKLAB_PLUGIN_OUTPUT_DIR}")
  endif()
  if(DEFINED PACKLAB_PLUGIN_OUTPUT_DIR)
    # In-tree: installed in <prefix>/lib/packlab/plugins, two levels below libpacklab_core.so.
    set_target_properties(${target} PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
  endif()
  if(NOT _pl_NO_INSTALL)
    if(NOT PACKLAB_PLUGIN_INSTALL_DIR)
      set(PACKLAB_PLUGIN_INSTALL_DIR "lib/packlab/plugins")
    endif()
    install(TARGETS ${target} LIBRARY DESTINATION "${PACKLAB_PLUGIN_INSTALL_DIR}")
  endif()
endfunction()
