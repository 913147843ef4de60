// Finding and loading the rendering module (render_module.hpp) the first time something is drawn.
#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "packlab/error.hpp"
#include "packlab/plugin.hpp"  // PACKLAB_BUILD_TAG
#include "render_module.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

std::string one_line(std::string text) {
    for (char& c : text)
        if (c == '\n' || c == '\r') c = ' ';
    return text;
}

// Beside the executable (the build tree puts both in build/headless), then the install's
// <libdir>/packlab relative to <bindir> (PACKLAB_RENDER_MODULE_FROM_BINDIR, e.g. "../lib/packlab").
std::vector<fs::path> candidate_files() {
    std::error_code ec;
    const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
    return {exe_dir / render_module_file,
            (exe_dir / PACKLAB_RENDER_MODULE_FROM_BINDIR / render_module_file).lexically_normal()};
}

const RenderModule& load() {
    const std::vector<fs::path> candidates = candidate_files();
    fs::path file;
    for (const auto& c : candidates) {
        std::error_code ec;
        if (fs::exists(c, ec)) {
            file = c;
            break;
        }
    }
    const std::string why_needed = "drawing (packlab render, the run report, study figures) and .vtp files need it; rebuild "
                                   "(target packlab_render_module) or reinstall packlab";
    if (file.empty())
        throw IoError(fmt::format("the rendering module {} is missing (looked for {} and {}); {}", render_module_file,
                                  candidates[0].string(), candidates[1].string(), why_needed));
    // RTLD_LOCAL: VTK, OSMesa and the GLX shim stay in the module's own lookup scope, where the
    // shim comes first (its first NEEDED entry), as RENDERING.md requires.
    dlerror();
    void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
        const char* err = dlerror();
        throw IoError(fmt::format("the rendering module {} cannot be loaded: {}; {}", file.string(),
                                  one_line(err ? err : "unknown dlopen error"), why_needed));
    }
    dlerror();
    void* symbol = dlsym(handle, render_module_entry);
    if (symbol == nullptr)
        throw IoError(fmt::format("the rendering module {} has no entry point {}: not a packlab rendering module; {}",
                                  file.string(), render_module_entry, why_needed));
    const auto entry = reinterpret_cast<const RenderModule* (*)()>(symbol);
    const RenderModule* module = entry();
    const std::string host_tag = PACKLAB_BUILD_TAG " packlab " PACKLAB_RENDER_MODULE_VERSION;
    if (module == nullptr || module->abi != render_module_abi || module->build_tag == nullptr ||
        host_tag != module->build_tag)
        throw IoError(fmt::format("the rendering module {} is from another build (abi {}, \"{}\"; this packlab: abi "
                                  "{}, \"{}\"); {}",
                                  file.string(), module ? module->abi : -1,
                                  module && module->build_tag ? module->build_tag : "", render_module_abi, host_tag,
                                  why_needed));
    return *module;  // never unloaded: VTK's statics live until exit
}

}  // namespace

const RenderModule& render_module() {
    // Loaded once; a failed load is retried (and fails the same way) on the next call.
    static std::mutex mutex;
    static const RenderModule* loaded = nullptr;
    const std::lock_guard<std::mutex> lock(mutex);
    if (loaded == nullptr) loaded = &load();
    return *loaded;
}

}  // namespace packlab::headless
