// Loading *.packlab.so plugins. The versioned C entry point is checked field by field, in the
// order its layout makes safe (ABI number first: it says how to read the rest), before any C++
// object crosses the boundary. Every refusal is one line: "plugin FILE: refused: WHAT".
// The file is opened with lazy binding, so that a plugin built against another C++ standard
// library ABI (whose functions name symbols the host does not have) still opens far enough for
// its build tag to be read and refused with the build-tag message, not an "undefined symbol".
#include "packlab/plugin_loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <system_error>

#include "packlab/error.hpp"
#include "packlab/plugin.hpp"  // PACKLAB_BUILD_TAG as the host was built
#include "packlab/plugin_abi.h"

#ifndef PACKLAB_PLUGIN_DIR
#define PACKLAB_PLUGIN_DIR ""
#endif
#ifndef PACKLAB_CORE_BUILD_DIR
#define PACKLAB_CORE_BUILD_DIR ""
#endif
#ifndef PACKLAB_INSTALL_PLUGIN_SUBDIR
#define PACKLAB_INSTALL_PLUGIN_SUBDIR "packlab/plugins"
#endif

namespace fs = std::filesystem;

namespace packlab {
namespace {

// Handles of kept plugins stay open for the life of the process: their code backs the factories,
// vtables and schemas in the registry. They are deliberately never closed.
std::mutex g_handles_mutex;
std::vector<void*>& kept_handles() {
    static auto* handles = new std::vector<void*>();  // leaked on purpose: no close at exit
    return *handles;
}

const char* text_or_null(const char* s) { return s ? s : "(null)"; }

[[noreturn]] void refuse(const std::string& file, const std::string& what) {
    throw UserError(fmt::format("plugin {}: refused: {}", file, what));
}

std::string one_line(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s;
}

// A plugin opened and whose entry point passed every version check; nothing registered yet.
struct Opened {
    void* handle = nullptr;
    const packlab_plugin_info* info = nullptr;
};

void close_quietly(void* handle) {
    if (handle) dlclose(handle);
}

Opened open_and_check(const std::string& file) {
    std::error_code ec;
    if (!fs::exists(file, ec)) refuse(file, "cannot be opened: no such file");
    if (fs::is_directory(file, ec)) refuse(file, "cannot be opened: it is a directory");
    // dlopen searches the library path for a name without a slash; a plugin is always a file.
    const std::string open_path = file.find('/') == std::string::npos ? "./" + file : file;
    dlerror();
    void* handle = dlopen(open_path.c_str(), RTLD_LAZY | RTLD_LOCAL);
    if (!handle) {
        const char* err = dlerror();
        refuse(file, fmt::format("cannot be opened: {}", one_line(err ? err : "unknown dlopen error")));
    }
    dlerror();
    void* sym = dlsym(handle, PACKLAB_PLUGIN_QUERY_SYMBOL);
    if (!sym) {
        close_quietly(handle);
        refuse(file, "no symbol " PACKLAB_PLUGIN_QUERY_SYMBOL " (not a packlab plugin?)");
    }
    packlab_plugin_query_fn query;
    static_assert(sizeof(query) == sizeof(sym));
    std::memcpy(&query, &sym, sizeof(query));
    const packlab_plugin_info* info = query();
    if (!info) {
        close_quietly(handle);
        refuse(file, PACKLAB_PLUGIN_QUERY_SYMBOL "() returned no plugin info");
    }
    // Only the first two fields are read until both are known to match the host's layout.
    const std::uint32_t abi = info->abi_version;
    if (abi != PACKLAB_PLUGIN_ABI_VERSION) {
        close_quietly(handle);
        refuse(file, fmt::format("ABI version {}, host expects {}", abi, PACKLAB_PLUGIN_ABI_VERSION));
    }
    const std::uint32_t size = info->struct_size;
    if (size != sizeof(packlab_plugin_info)) {
        close_quietly(handle);
        refuse(file, fmt::format("struct size {}, host expects {}", size, sizeof(packlab_plugin_info)));
    }
    if (info->api_major != PACKLAB_API_MAJOR) {
        const std::uint32_t major = info->api_major;
        close_quietly(handle);
        refuse(file, fmt::format("API major {}, host has {} (API {}.{})", major, PACKLAB_API_MAJOR, PACKLAB_API_MAJOR,
                                 PACKLAB_API_MINOR));
    }
    if (info->api_minor > PACKLAB_API_MINOR) {
        // Built against a newer packlab: it may call what this one does not have.
        const std::uint32_t minor = info->api_minor;
        close_quietly(handle);
        refuse(file, fmt::format("API {}.{} is newer than the host's API {}.{} (the plugin needs a newer packlab)",
                                 PACKLAB_API_MAJOR, minor, PACKLAB_API_MAJOR, PACKLAB_API_MINOR));
    }
    const std::string tag = text_or_null(info->build_tag);
    if (tag != PACKLAB_BUILD_TAG) {
        close_quietly(handle);
        refuse(file, fmt::format("build tag \"{}\", host \"{}\"", tag, PACKLAB_BUILD_TAG));
    }
    if (!info->id || !*info->id) {
        close_quietly(handle);
        refuse(file, "the plugin has no id");
    }
    if (!info->register_components) {
        close_quietly(handle);
        refuse(file, "the plugin has no register_components function");
    }
    return {handle, info};
}

// Registers the components of a checked plugin, or refuses (closing it) without keeping any.
void register_opened(const std::string& file, const Opened& opened, Registry& registry) {
    const packlab_plugin_info& info = *opened.info;
    const std::string id = info.id;
    if (const PluginRecord* other = registry.plugin(id)) {
        close_quietly(opened.handle);
        refuse(file, fmt::format("id '{}' is already loaded from {}", id, other->file));
    }
    PluginRecord record;
    record.id = id;
    record.version = text_or_null(info.version);
    record.summary = info.summary ? info.summary : "";
    record.file = file;
    registry.begin_plugin(record);
    char message[1024] = {0};
    int rc = 0;
    try {
        rc = info.register_components(reinterpret_cast<packlab_registry*>(&registry), message, sizeof message);
    } catch (const std::exception& e) {  // the contract says never; a hand-written entry point may
        rc = 1;
        std::snprintf(message, sizeof message, "%s", e.what());
    } catch (...) {
        rc = 1;
        std::snprintf(message, sizeof message, "unknown exception");
    }
    if (rc != 0) {
        message[sizeof message - 1] = '\0';
        registry.end_plugin(false);  // drop its components (their code is in the plugin) before closing
        close_quietly(opened.handle);
        refuse(file, fmt::format("register failed: {}", one_line(*message ? message : "no message")));
    }
    registry.end_plugin(true);
    std::lock_guard<std::mutex> lock(g_handles_mutex);
    kept_handles().push_back(opened.handle);
}

std::string real_path(const std::string& file) {
    std::error_code ec;
    const fs::path p = fs::canonical(file, ec);
    return ec ? fs::absolute(file, ec).lexically_normal().string() : p.string();
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The *.packlab.so files of a folder, sorted by name.
std::vector<std::string> scan_dir(const fs::path& dir) {
    std::vector<std::string> files;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!ends_with(name, ".packlab.so") || name == ".packlab.so") continue;
        std::error_code ec2;
        if (!fs::is_regular_file(it->path(), ec2)) continue;  // follows symbolic links
        files.push_back(it->path().string());
    }
    std::sort(files.begin(), files.end());
    return files;
}

// The folder holding libpacklab_core.so itself (empty when it cannot be told).
std::string core_library_dir() {
    Dl_info dl{};
    if (dladdr(reinterpret_cast<void*>(&default_plugin_dir), &dl) == 0 || !dl.dli_fname) return {};
    std::error_code ec;
    const fs::path lib = fs::canonical(dl.dli_fname, ec);
    return ec ? std::string() : lib.parent_path().string();
}

}  // namespace

void load_plugin(const std::string& file, Registry& registry) {
    const Opened opened = open_and_check(file);
    register_opened(file, opened, registry);
}

std::string default_plugin_dir() {
    // The build tree's libpacklab_core.so uses the build's plugin folder; an installed one (or a
    // relocated install) looks beside itself: <prefix>/lib/libpacklab_core.so -> <prefix>/lib/packlab/plugins.
    const std::string here = core_library_dir();
    const std::string build_core = PACKLAB_CORE_BUILD_DIR;
    if (!here.empty() && !build_core.empty()) {
        std::error_code ec;
        const fs::path build = fs::canonical(build_core, ec);
        if (!ec && build.string() == here) return PACKLAB_PLUGIN_DIR;
    }
    if (!here.empty()) return (fs::path(here) / PACKLAB_INSTALL_PLUGIN_SUBDIR).string();
    return PACKLAB_PLUGIN_DIR;
}

void discover_plugins(const std::vector<std::string>& explicit_files, Registry& registry) {
    // Sources in order: 0 = the explicit files, then one per PACKLAB_PLUGIN_PATH folder, then the
    // default folder. An id seen in an earlier source wins; the same id twice in one source is an
    // error; the same real file reached twice is loaded once.
    struct Source {
        std::vector<std::string> files;
    };
    std::vector<Source> sources;
    sources.push_back({explicit_files});
    if (const char* env = std::getenv("PACKLAB_PLUGIN_PATH")) {
        std::string path = env;
        std::size_t start = 0;
        while (start <= path.size()) {
            const std::size_t colon = std::min(path.find(':', start), path.size());
            const std::string dir = path.substr(start, colon - start);
            start = colon + 1;
            if (dir.empty()) continue;
            std::error_code ec;
            if (!fs::is_directory(dir, ec)) {
                std::cerr << fmt::format("packlab: warning: PACKLAB_PLUGIN_PATH folder '{}' does not exist; skipped\n", dir);
                continue;
            }
            sources.push_back({scan_dir(dir)});
        }
    }
    {
        const std::string dir = default_plugin_dir();
        std::error_code ec;
        if (!dir.empty() && fs::is_directory(dir, ec)) sources.push_back({scan_dir(dir)});
    }

    std::set<std::string> seen_files;
    for (const PluginRecord& p : registry.plugins()) seen_files.insert(real_path(p.file));
    std::map<std::string, std::size_t> id_source;  // id -> source it was loaded from (this call)
    for (std::size_t s = 0; s < sources.size(); ++s) {
        for (const std::string& file : sources[s].files) {
            const std::string real = real_path(file);
            if (seen_files.count(real)) continue;
            seen_files.insert(real);
            try {
                const Opened opened = open_and_check(file);
                const std::string id = opened.info->id;
                if (registry.plugin(id)) {
                    const auto found = id_source.find(id);
                    // Loaded before this call, or from an earlier source: that one wins.
                    if (found == id_source.end() || found->second < s) {
                        close_quietly(opened.handle);
                        continue;
                    }
                }
                register_opened(file, opened, registry);  // refuses a duplicate id within one source
                id_source[id] = s;
            } catch (const UserError& e) {
                // A file the user named is an error; one found by scanning a folder is skipped, so
                // that it takes no other plugin down with it. A command that needs it fails then,
                // and its unknown-component message lists the refused files.
                if (s == 0) throw;
                std::cerr << fmt::format("packlab: warning: {}; skipped\n", e.what());
                registry.add_refused({file, e.what()});
            }
        }
    }
}

}  // namespace packlab
