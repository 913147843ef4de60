#include "packlab/scene_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "packlab/analysis.hpp"
#include "packlab/error.hpp"
#include "packlab/result_io.hpp"

namespace fs = std::filesystem;

namespace packlab {

namespace {

std::string read_whole_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: cannot be read", path));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Thrown from the plain job's progress callback when a stop is requested; never leaves run_scene.
struct PlainJobStopped {};

SceneRunOutcome run_protocol(const Scene& scene, const Registry& registry, const std::string& scene_path,
                             const std::vector<std::string>& overrides, const std::string& out_dir, bool resume,
                             const SceneRunHooks& hooks) {
    std::unique_ptr<Protocol> protocol = registry.make_protocol(scene.protocol_name);
    // A fresh run records what it ran, so that `--resume DIR` alone can continue it. Written only
    // now that the scene is valid; removed again if the protocol refuses its parameters and the
    // folder holds nothing else.
    const std::vector<fs::path> ours = {fs::path(out_dir) / resume_scene_file, fs::path(out_dir) / resume_overrides_file};
    std::vector<fs::path> created;  // of ours, those that did not exist before
    bool created_dir = false;
    if (!resume) {
        for (const auto& s : overrides)
            if (s.find('\n') != std::string::npos)
                throw UserError(fmt::format("--set '{}': a value with a line break cannot be recorded for --resume; put "
                                            "it in the scene file", s));
        const std::string scene_bytes = read_whole_file(scene_path);
        std::string overrides_text;
        for (const auto& s : overrides) overrides_text += s + "\n";
        std::error_code ec;
        if (!fs::exists(out_dir, ec)) {
            if (!fs::create_directories(out_dir, ec) || ec)
                throw UserError(fmt::format("{}: cannot create the output folder: {}", out_dir, ec.message()));
            created_dir = true;
        }
        for (const auto& p : ours)
            if (!fs::exists(p, ec)) created.push_back(p);
        write_file_atomically(ours[0].string(), scene_bytes);
        write_file_atomically(ours[1].string(), overrides_text);
    }
    ProtocolContext ctx;
    ctx.scene = &scene;
    ctx.params = &scene.protocol;
    ctx.registry = &registry;
    ctx.out_dir = out_dir;
    ctx.resume_dir = resume ? out_dir : std::string();
    ctx.log = hooks.log;
    ctx.terminal = hooks.terminal;
    ctx.stop_requested = hooks.stop_requested;
    ctx.on_stage = hooks.on_stage;
    ctx.on_snapshot = hooks.on_snapshot;
    try {
        protocol->run(ctx);
    } catch (const UserError&) {
        // Bad parameters are refused before the protocol writes anything: leave no trace either.
        std::error_code ec;
        std::size_t others = 0;
        for (fs::directory_iterator it(out_dir, ec), end; !ec && it != end; it.increment(ec))
            if (std::find(ours.begin(), ours.end(), it->path()) == ours.end()) ++others;
        if (!resume && !ec && others == 0) {
            for (const auto& p : created) fs::remove(p, ec);
            if (created_dir) fs::remove(out_dir, ec);
        }
        throw;
    }
    SceneRunOutcome outcome;
    outcome.interrupted = ctx.interrupted || (hooks.stop_requested && hooks.stop_requested->load());
    if (!outcome.interrupted) outcome.packing = std::move(ctx.result);
    return outcome;
}

}  // namespace

SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const std::string& out_dir, bool resume,
                          const SceneRunHooks& hooks) {
    if (!hooks.log) throw std::logic_error("run_scene: no log stream");
    SceneRunOutcome outcome;
    if (scene.protocol_name.empty()) {
        if (resume)
            throw UserError(fmt::format("--resume: scene {} runs no [protocol]; only protocol runs can be resumed",
                                        scene_path));
        ProgressFn progress = hooks.progress;
        if (hooks.stop_requested)
            progress = [&hooks](const std::string& stage, std::int64_t step, std::int64_t of, const Diagnostics& d,
                                double wall) {
                if (hooks.progress) hooks.progress(stage, step, of, d, wall);
                if (hooks.stop_requested->load()) throw PlainJobStopped{};
            };
        try {
            outcome.packing = run_plain_job(scene, out_dir, progress, *hooks.log);
        } catch (const PlainJobStopped&) {
            *hooks.log << "stopped on request: the plain job's packing was not written\n";
            outcome.interrupted = true;
            return outcome;
        }
    } else {
        outcome = run_protocol(scene, registry, scene_path, overrides, out_dir, resume, hooks);
        if (outcome.interrupted) return outcome;
    }
    if (!scene.metrics.empty()) {
        outcome.results = run_metrics(registry, outcome.packing, scene.metrics);
        write_results(out_dir, outcome.results);
    }
    return outcome;
}

}  // namespace packlab
