# GoogleTest suites, one executable per file, registered with CTest under a label.
find_package(GTest REQUIRED)
include(GoogleTest)

# packlab_add_test(NAME LABEL [EXTRA SOURCES...]): tests/<dir>/NAME.cpp linked with packlab_core.
function(packlab_add_test name label)
  file(GLOB_RECURSE _src CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*/${name}.cpp")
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
packlab_add_test(test_contact physics)
packlab_add_test(test_conservation physics)
packlab_add_test(test_neighbor_list physics)
packlab_add_test(test_cli_errors cli)
add_dependencies(test_cli_errors packlab)
packlab_add_test(test_damping_and_threads physics)
packlab_add_test(test_units_and_hard_cases physics)
