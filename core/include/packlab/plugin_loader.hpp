// Loading *.packlab.so plugins: checks the versioned entry point before any C++ object crosses.
#pragma once
#include <string>
#include <vector>

#include "packlab/registry.hpp"

namespace packlab {

// Loads one plugin into `registry`. Throws UserError, one line naming the file and both sides'
// values, for: a file that cannot be opened, no packlab_plugin_query symbol, an ABI version,
// struct size, API major or build tag that differ from the host's, an API minor newer than the
// host's, an id already loaded, a component name already registered (naming the other plugin,
// which came first), or a failing register function.
void load_plugin(const std::string& file, Registry& registry);

// Discovery, in this order: the `explicit_files` (--plugin FILE), then every *.packlab.so in the
// directories of PACKLAB_PLUGIN_PATH (colon-separated), then the build's or install's plugin
// folder (PACKLAB_PLUGIN_DIR, compiled in). A plugin id found again later in the order is
// skipped (the earlier one wins, so --plugin overrides an installed copy). A file given
// explicitly that fails to load is an error; a broken file found by scanning a folder is a
// one-line warning on stderr, recorded in registry.refused(), and skipped.
void discover_plugins(const std::vector<std::string>& explicit_files, Registry& registry);

// The folder compiled in as the default plugin location.
std::string default_plugin_dir();

}  // namespace packlab
