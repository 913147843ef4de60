# packlab_core: scene, state, neighbour lists, engine, packing I/O. No VTK, no Qt.
add_library(packlab_core
  src/state.cpp
  src/neighbor_list.cpp
  src/engine.cpp
  src/placement.cpp
  src/packing_io.cpp
  src/schema.cpp
  src/scene.cpp
  src/simulation.cpp
)
target_include_directories(packlab_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(packlab_core PUBLIC fmt::fmt OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
target_compile_definitions(packlab_core PRIVATE PACKLAB_VERSION="${PROJECT_VERSION}")
