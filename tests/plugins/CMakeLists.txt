# Test plugins, real *.packlab.so built with the test suite, some deliberately broken. Each
# scenario has its own folder under build/tests/plugins/ (never the build's plugin folder, which
# every packlab run scans). None is installed.
set(_root "${CMAKE_CURRENT_BINARY_DIR}")
set(PACKLAB_TEST_PLUGIN_ROOT "${_root}" PARENT_SCOPE)
set(_fixtures "${CMAKE_CURRENT_SOURCE_DIR}/fixtures")
set(_targets "")

# _test_plugin(TARGET FILE_NAME DIR SOURCE [DEFINITIONS...]): DIR/FILE_NAME.packlab.so
function(_test_plugin target file_name dir source)
  packlab_add_plugin(${target} "${_fixtures}/${source}" OUTPUT_DIRECTORY "${_root}/${dir}" NO_INSTALL)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${file_name})
  if(ARGN)
    target_compile_definitions(${target} PRIVATE ${ARGN})
  endif()
endfunction()

_test_plugin(tplug_good good good good.cpp)
_test_plugin(tplug_good_v2 good_v2 good_v2 good.cpp TEST_PLUGIN_VERSION="2.0.0")
_test_plugin(tplug_good_dup good_dup good_dup good.cpp)             # test.good again, another file
_test_plugin(tplug_dup_a a_good dup_dir good.cpp)                    # two files, one id, one folder
_test_plugin(tplug_dup_b b_good dup_dir good.cpp TEST_PLUGIN_VERSION="1.0.1")
_test_plugin(tplug_other other other other.cpp)
_test_plugin(tplug_no_symbol no_symbol broken no_symbol.cpp)
_test_plugin(tplug_bad_abi bad_abi broken bad_fields.cpp BAD_ABI)
_test_plugin(tplug_bad_size bad_size broken bad_fields.cpp BAD_SIZE)
_test_plugin(tplug_bad_api bad_api broken bad_fields.cpp BAD_API)
_test_plugin(tplug_bad_minor bad_minor broken bad_fields.cpp BAD_MINOR)
_test_plugin(tplug_bad_tag bad_tag broken bad_fields.cpp BAD_TAG)
_test_plugin(tplug_clash clash broken clash.cpp)
_test_plugin(tplug_throws throws broken throws.cpp)
_test_plugin(tplug_metrics metrics metrics metrics.cpp)
# good.cpp built with the other std::string ABI: it must get the build-tag refusal, which needs
# the tag read before the loader resolves its (old-ABI) symbols.
_test_plugin(tplug_old_abi old_abi old_abi good.cpp TEST_PLUGIN_ID="test.old_abi" _GLIBCXX_USE_CXX11_ABI=0)

add_custom_target(packlab_test_plugins DEPENDS
  tplug_good tplug_good_v2 tplug_good_dup tplug_dup_a tplug_dup_b tplug_other tplug_no_symbol
  tplug_bad_abi tplug_bad_size tplug_bad_api tplug_bad_minor tplug_bad_tag tplug_clash tplug_throws tplug_metrics tplug_old_abi)
