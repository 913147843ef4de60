# The void expansion method (METHOD.md s.3) as a protocol plugin: vem.packlab.so.
# Checkpoints carry an XXH3 checksum (Debian: libxxhash-dev); configuring fails here without it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH IMPORTED_TARGET libxxhash)
if(NOT XXHASH_FOUND)
  message(FATAL_ERROR "the VEM plugin needs xxHash (pkg-config libxxhash) for its checkpoint checksums: "
                      "install the Debian package libxxhash-dev (scripts/install-deps.sh does)")
endif()

# The checkpoint reader and writer in a static library, so that tests/vem/test_checkpoint_fuzz can
# feed it mutated buffers directly besides resuming the plugin through the packlab command.
add_library(packlab_vem_checkpoint STATIC vem_checkpoint.cpp)
set_target_properties(packlab_vem_checkpoint PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(packlab_vem_checkpoint PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(packlab_vem_checkpoint PUBLIC packlab::core PRIVATE PkgConfig::XXHASH)

packlab_add_plugin(vem vem.cpp vem_setup.cpp vem_result.cpp vem_lammps.cpp)
target_link_libraries(vem PRIVATE packlab_vem_checkpoint)
