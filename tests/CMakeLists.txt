# GoogleTest suites, one executable per file, registered with CTest under a label.
find_package(GTest REQUIRED)
find_package(GSL REQUIRED)
include(GoogleTest)

# packlab_add_test(NAME LABEL [EXTRA SOURCES...]): tests/<dir>/NAME.cpp linked with packlab_core.
function(packlab_add_test name label)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/${name}.cpp")
  if(NOT _src)
    message(FATAL_ERROR "packlab_add_test(${name}): no tests/*/${name}.cpp")
  endif()
  add_executable(${name} ${_src} ${ARGN})
  target_link_libraries(${name} PRIVATE packlab_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PACKLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PACKLAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name}
    PROPERTIES LABELS ${label} ENVIRONMENT "OMP_WAIT_POLICY=passive"
    DISCOVERY_TIMEOUT 60)
endfunction()

packlab_add_test(test_packing_io unit)
packlab_add_test(test_schema unit)
# The SDK's fit and unit helpers against analytic cases (erfc_fit, k_gamma, least_squares, frame_units).
packlab_add_test(test_sdk_helpers unit)
packlab_add_test(test_contact physics)
packlab_add_test(test_conservation physics)
packlab_add_test(test_neighbor_list physics)
# The cell list's pair and point queries against brute force (cell_grid.hpp).
packlab_add_test(test_cell_grid unit)
packlab_add_test(test_cli_errors cli)
add_dependencies(test_cli_errors packlab)
# Every metric's results.json and CSVs byte-identical on 1 and 3 threads (packlab analyze).
packlab_add_test(test_metric_threads cli)
add_dependencies(test_metric_threads packlab coordination density_fluctuation pore_size voronoi)
packlab_add_test(test_damping_and_threads physics)
packlab_add_test(test_force_kernels physics)
packlab_add_test(test_units_and_hard_cases physics)
packlab_add_test(test_vem vem)
target_compile_definitions(test_vem PRIVATE PACKLAB_PLUGIN_OUTPUT_DIR="${PACKLAB_PLUGIN_OUTPUT_DIR}")
add_dependencies(test_vem vem)

# Plugins (label plugins): real test plugins, good and deliberately broken (tests/plugins/fixtures).
add_subdirectory(plugins)
packlab_add_test(test_plugin_loader plugins)
add_dependencies(test_plugin_loader packlab_test_plugins)
target_compile_definitions(test_plugin_loader PRIVATE PACKLAB_TEST_PLUGIN_ROOT="${PACKLAB_TEST_PLUGIN_ROOT}")
packlab_add_test(test_plugin_cli plugins)
add_dependencies(test_plugin_cli packlab packlab_test_plugins)
target_compile_definitions(test_plugin_cli PRIVATE PACKLAB_TEST_PLUGIN_ROOT="${PACKLAB_TEST_PLUGIN_ROOT}")
packlab_add_test(test_metric_host plugins)
add_dependencies(test_metric_host packlab packlab_test_plugins)
target_compile_definitions(test_metric_host PRIVATE PACKLAB_TEST_PLUGIN_ROOT="${PACKLAB_TEST_PLUGIN_ROOT}")
if(TARGET packlab_render)  # packlab run writes a report only then
  target_compile_definitions(test_metric_host PRIVATE PACKLAB_HAVE_RENDER=1)
endif()
# Install into a temporary prefix, build plugins/examples/hello_protocol and hello_metric against it, run them.
add_test(NAME example_out_of_tree
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/plugins/example_out_of_tree.sh"
          "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}/plugins/examples/hello_protocol"
          "${PROJECT_SOURCE_DIR}/plugins/examples/hello_metric")
set_tests_properties(example_out_of_tree PROPERTIES LABELS plugins TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive")
# docs/plugins.md's code blocks built out of tree against the installed package, its commands run.
add_test(NAME doc_plugins_md
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/plugins/doc_plugins_md.sh" "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
set_tests_properties(doc_plugins_md PROPERTIES LABELS plugins TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Metric plugins: each test loads its plugin through the loader from the build's plugin folder.
foreach(metric coordination density_fluctuation pore_size voronoi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/metrics/test_${metric}.cpp AND TARGET ${metric})
    packlab_add_test(test_${metric} metrics)
    target_compile_definitions(test_${metric} PRIVATE PACKLAB_PLUGIN_OUTPUT_DIR="${PACKLAB_PLUGIN_OUTPUT_DIR}")
    target_link_libraries(test_${metric} PRIVATE GSL::gsl)  # reference densities (gsl_ran_gamma_pdf)
    add_dependencies(test_${metric} ${metric})
    if(TARGET packlab_${metric}_core)  # a metric's internals in a static library (voronoi)
      target_link_libraries(test_${metric} PRIVATE packlab_${metric}_core)
    endif()
  endif()
endforeach()
# The four metrics through `packlab analyze` on a committed packing: invariants, and every scalar
# against golden results recorded before the register_metric port (a regression guard).
packlab_add_test(test_metric_golden metrics)
add_dependencies(test_metric_golden packlab pore_size density_fluctuation voronoi coordination)
packlab_add_test(test_vem_cli vem)
add_dependencies(test_vem_cli packlab vem)
packlab_add_test(test_kernel_cli vem)
add_dependencies(test_kernel_cli packlab vem)
packlab_add_test(test_analyze_cli cli)
add_dependencies(test_analyze_cli packlab pore_size density_fluctuation voronoi coordination)
packlab_add_test(test_run_folder cli)
add_dependencies(test_run_folder packlab vem pore_size density_fluctuation voronoi coordination)

# Headless rendering (label render): the OSMesa backend of headless/ and the `packlab render` CLI.
# These tests run with DISPLAY removed from their environment: nothing may need an X server.
if(TARGET packlab_headless_backend)
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonColor FiltersSources FiltersCore IOImage
    RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
    RenderingContext2D RenderingContextOpenGL2 ChartsCore ViewsContext2D InteractionStyle IOXML)
  function(packlab_add_headless_test name)
    add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/render/${name}.cpp ${ARGN})
    add_dependencies(${name} packlab_glx_shim)
    target_link_libraries(${name} PRIVATE "-Wl,--no-as-needed" "$<TARGET_FILE:packlab_glx_shim>" ${PACKLAB_OSMESA_LIBRARY}
      packlab_headless_backend packlab_core GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      PACKLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      PACKLAB_BINARY_DIR="${PROJECT_BINARY_DIR}")
    vtk_module_autoinit(TARGETS ${name} MODULES ${VTK_LIBRARIES})
    gtest_discover_tests(${name}
      PROPERTIES LABELS render ENVIRONMENT "OMP_WAIT_POLICY=passive" ENVIRONMENT_MODIFICATION "DISPLAY=unset:"
      DISCOVERY_TIMEOUT 60)
  endfunction()
  packlab_add_headless_test(test_offscreen)
  if(TARGET packlab_render)
    packlab_add_headless_test(test_render_cli)
    target_link_libraries(test_render_cli PRIVATE packlab_render ZLIB::ZLIB VTK::IOXMLParser)
    add_dependencies(test_render_cli packlab coordination pore_size density_fluctuation packlab_test_plugins)
    # --color-by a test plugin's per-particle series (tests/plugins/fixtures/metrics.cpp).
    target_compile_definitions(test_render_cli PRIVATE PACKLAB_TEST_PLUGIN_ROOT="${PACKLAB_TEST_PLUGIN_ROOT}")
    # The rendering module's boundary: readelf/ldd of the binaries and runs of a copy of packlab.
    packlab_add_test(test_render_module render)
    add_dependencies(test_render_module packlab)
    # packlab convert (.vtp read back with VTK's XML reader, the packing formats, refusals).
    packlab_add_test(test_convert_cli cli)
    target_link_libraries(test_convert_cli PRIVATE VTK::IOXML VTK::CommonDataModel)
    add_dependencies(test_convert_cli packlab voronoi)
    # [output] formats "vtk": a run's NAME.vtp, read back with VTK's XML reader.
    packlab_add_test(test_vtk_output cli)
    target_link_libraries(test_vtk_output PRIVATE VTK::IOXML VTK::CommonDataModel)
    add_dependencies(test_vtk_output packlab voronoi coordination)
  endif()
endif()

# Hard cases (label hard, issue 7): VEM at the method's limits, the engine at extreme parameters
# and boundaries, tessellations and fits on degenerate input. All run in CI (budget ~3 min).
packlab_add_test(test_hard_vem hard)
target_compile_definitions(test_hard_vem PRIVATE PACKLAB_PLUGIN_OUTPUT_DIR="${PACKLAB_PLUGIN_OUTPUT_DIR}")
add_dependencies(test_hard_vem vem)
packlab_add_test(test_hard_engine hard)
if(TARGET voronoi AND TARGET pore_size)
  packlab_add_test(test_hard_voronoi_fits hard)
  target_compile_definitions(test_hard_voronoi_fits PRIVATE PACKLAB_PLUGIN_OUTPUT_DIR="${PACKLAB_PLUGIN_OUTPUT_DIR}")
  target_link_libraries(test_hard_voronoi_fits PRIVATE packlab_voronoi_core)
  add_dependencies(test_hard_voronoi_fits voronoi pore_size)
endif()

# VEM checkpoints (issue 11): the reader on mutated buffers in-process, and resumes of mutated
# checkpoints through the packlab command.
packlab_add_test(test_checkpoint_fuzz cli)
target_link_libraries(test_checkpoint_fuzz PRIVATE packlab_vem_checkpoint)
add_dependencies(test_checkpoint_fuzz packlab vem)
# Bad input that used to crash, hang or lie (issue 11): the real binary with the real plugins.
packlab_add_test(test_bad_input cli)
add_dependencies(test_bad_input packlab vem coordination density_fluctuation)
# The study command (issue 12): study files and aggregates (unit), the real binary (cli).
packlab_add_test(test_study unit)
packlab_add_test(test_study_cli cli)
add_dependencies(test_study_cli packlab vem pore_size density_fluctuation voronoi coordination)
# The study's fits (issue 12): lines, the 1/k law of Fig. 6, Fig. 7's a extremes.
packlab_add_test(test_study_fits unit)
# The VEM exported to LAMMPS and run under MPI (issue 16), label scale: `mpirun -np 2 lmp` on a
# small scene (about a minute), imported back; needs Debian's lammps and openmpi-bin.
packlab_add_test(test_lammps_export scale)
add_dependencies(test_lammps_export packlab vem pore_size density_fluctuation voronoi coordination)
# A study through LAMMPS (issue 16), label scale: --engine lammps --np 1 and --decks-only + --resume,
# 4 LAMMPS runs of a few seconds each.
packlab_add_test(test_study_lammps scale)
add_dependencies(test_study_lammps packlab vem pore_size density_fluctuation voronoi coordination)
# bench/engines.sh (issue 16) at a toy size, both engines, as bench/README.md tells a user to run it.
add_test(NAME bench_engines_smoke
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/bench/engines_smoke.sh" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}")
set_tests_properties(bench_engines_smoke PROPERTIES LABELS scale TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive")
add_test(NAME bench_scaling_smoke
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/bench/scaling_smoke.sh" "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}")
set_tests_properties(bench_scaling_smoke PROPERTIES LABELS scale TIMEOUT 300
  ENVIRONMENT "OMP_WAIT_POLICY=passive")
