# packlab_core: scene, state, neighbour lists, engine, packing I/O, registry, plugin loader. No VTK,
# no Qt. Shared: the executable and every plugin must use one copy of its code and statics.
add_library(packlab_core SHARED
  src/state.cpp
  src/cell_grid.cpp
  src/neighbor_list.cpp
  src/engine.cpp
  src/force_kernel.cpp
  src/simd_forces_avx2.cpp
  src/simd_forces_avx512.cpp
  src/placement.cpp
  src/packing_io.cpp
  src/schema.cpp
  src/scene.cpp
  src/simulation.cpp
  src/scene_run.cpp
  src/run_folder.cpp
  src/study.cpp
  src/study_toml.cpp
  src/study_reference.cpp
  src/study_results.cpp
  src/registry.cpp
  src/coordination.cpp
  src/version.cpp
  src/json.cpp
  src/metric.cpp
  src/result_io.cpp
  src/analysis.cpp
  src/result_check.cpp
  src/provenance.cpp
  src/plugin_loader.cpp
  src/least_squares.cpp
  src/erfc_fit.cpp
  src/k_gamma.cpp
  src/study_fits.cpp
)
# The vector force kernels are compiled for their instruction sets alone and chosen at run time
# (force_kernel.cpp), so the library stays portable. No fused multiply-add anywhere in the force
# and step code: the scalar and vector paths must round alike to give bit-identical results,
# whatever -march a build uses. (-Wno-maybe-uninitialized: g++ 12 warns inside its own
# intrinsic headers, whose _mm*_undefined_pd initialise a variable from itself.)
set_source_files_properties(src/simd_forces_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")
set_source_files_properties(src/simd_forces_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off;-Wno-maybe-uninitialized")
set_source_files_properties(src/engine.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
target_include_directories(packlab_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(packlab_core PUBLIC fmt::fmt OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
target_compile_definitions(packlab_core PRIVATE PACKLAB_VERSION="${PROJECT_VERSION}")
add_library(packlab::core ALIAS packlab_core)
set_target_properties(packlab_core PROPERTIES EXPORT_NAME core)
target_link_libraries(packlab_core PRIVATE ${CMAKE_DL_LIBS})
# run.json is patched (its state) with every other key kept: a JSON parser, header-only, private.
find_package(nlohmann_json REQUIRED)
target_link_libraries(packlab_core PRIVATE nlohmann_json::nlohmann_json)
# Nonlinear least squares (src/least_squares.cpp: the metrics' and the study's fits) and the k-gamma
# functions (src/k_gamma.cpp: lngamma, psi): GSL, private (no GSL type in a core header).
find_package(GSL REQUIRED)
target_link_libraries(packlab_core PRIVATE GSL::gsl)
# Where the loader looks by default (see default_plugin_dir() in src/plugin_loader.cpp): the
# build's plugin folder when this is the build tree's library, else <libdir>/packlab/plugins
# beside the installed library.
target_compile_definitions(packlab_core PRIVATE
  PACKLAB_PLUGIN_DIR="${PACKLAB_PLUGIN_OUTPUT_DIR}"
  PACKLAB_CORE_BUILD_DIR="$<TARGET_FILE_DIR:packlab_core>"
  PACKLAB_INSTALL_PLUGIN_SUBDIR="packlab/plugins")

install(TARGETS packlab_core EXPORT packlabTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/packlab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
