# Benchmarks: Google Benchmark on the peer workload (see bench/README.md).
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
