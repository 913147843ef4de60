// A registry holding some of this build's plugins (from its plugin folder), for in-process tests.
#pragma once
#include <initializer_list>
#include <string>

#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"

#ifndef PACKLAB_PLUGIN_OUTPUT_DIR
#error "define PACKLAB_PLUGIN_OUTPUT_DIR (the build's plugin folder) for this test"
#endif

namespace packlab::test {

// load_plugins({"voronoi", "pore_size"}) loads voronoi.packlab.so and pore_size.packlab.so.
inline Registry load_plugins(std::initializer_list<const char*> names) {
    Registry registry;
    for (const char* name : names)
        load_plugin(std::string(PACKLAB_PLUGIN_OUTPUT_DIR) + "/" + name + ".packlab.so", registry);
    return registry;
}

}  // namespace packlab::test
