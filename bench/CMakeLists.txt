# Benchmarks: Google Benchmark on the peer workload (see bench/README.md).

# Helpers of bench/accuracy.sh (what accuracy costs in time); they need only packlab_core.
add_executable(packlab_accuracy_metric accuracy_metric.cpp)
target_link_libraries(packlab_accuracy_metric PRIVATE packlab_core)
add_executable(packlab_energy_drift energy_drift.cpp)
target_link_libraries(packlab_energy_drift PRIVATE packlab_core)

# packlab_bench is built only where Google Benchmark is installed (Debian: libbenchmark-dev);
# bench/peers.sh (packlab CLI against LAMMPS) needs only build/headless/packlab.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: packlab_bench is not built (install libbenchmark-dev)")
  return()
endif()

add_executable(packlab_bench engine_bench.cpp)
target_link_libraries(packlab_bench PRIVATE packlab_core benchmark::benchmark)
target_compile_definitions(packlab_bench PRIVATE
  PACKLAB_PEERS_DIR="${PROJECT_SOURCE_DIR}/../shared/bench/peers"
  PACKLAB_BENCH_SCENES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenes")

# The four DOH metrics on 8000 structural spheres of dense.data (bench/README.md).
add_executable(packlab_metrics_bench metrics_bench.cpp)
target_link_libraries(packlab_metrics_bench PRIVATE packlab_core benchmark::benchmark)
target_compile_definitions(packlab_metrics_bench PRIVATE
  PACKLAB_PEERS_DIR="${PROJECT_SOURCE_DIR}/../shared/bench/peers")

# Headless rendering speed (bench/README.md), linked like the packlab executable: the GLX shim
# first, then OSMesa, then VTK (see headless/CMakeLists.txt).
if(TARGET packlab_headless_backend AND TARGET packlab_render)
  find_package(VTK 9.1 REQUIRED COMPONENTS RenderingCore RenderingOpenGL2 RenderingContext2D ChartsCore ViewsContext2D)
  add_executable(packlab_render_bench render_bench.cpp)
  add_dependencies(packlab_render_bench packlab_glx_shim)
  target_include_directories(packlab_render_bench PRIVATE ${PROJECT_SOURCE_DIR}/headless)
  target_link_libraries(packlab_render_bench PRIVATE "-Wl,--no-as-needed" "$<TARGET_FILE:packlab_glx_shim>"
    ${PACKLAB_OSMESA_LIBRARY} packlab_headless_backend packlab_render packlab_core benchmark::benchmark)
  vtk_module_autoinit(TARGETS packlab_render_bench MODULES ${VTK_LIBRARIES})
endif()
