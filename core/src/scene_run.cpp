#include "packlab/scene_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "packlab/analysis.hpp"
#include "packlab/error.hpp"
#include "packlab/result_io.hpp"
#include "packlab/packing.hpp"
#include "packlab/provenance.hpp"

namespace fs = std::filesystem;

namespace packlab {

namespace {

// Thrown from the plain job's progress callback when a stop is requested; never leaves run_scene.
struct PlainJobStopped {};

// The normalised scene without its first line, "# normalised scene: PATH".
std::string scene_definition(const std::string& normalised) {
    static const std::string comment = "# normalised scene: ";
    if (normalised.rfind(comment, 0) != 0) return normalised;
    const auto nl = normalised.find('\n');
    return nl == std::string::npos ? std::string() : normalised.substr(nl + 1);
}

// Another engine's output to import instead of running the protocol (import_scene).
struct ImportSource {
    std::string engine, from;
};

// The context a protocol runs in, for the scene's [protocol] and the folder it writes to.
ProtocolContext protocol_context(const Scene& scene, const Registry& registry, const std::string& out_dir,
                                 std::ostream* log) {
    ProtocolContext ctx;
    ctx.scene = &scene;
    ctx.params = &scene.protocol;
    ctx.registry = &registry;
    ctx.out_dir = out_dir;
    ctx.log = log;
    return ctx;
}

// The protocol boundary: packlab's own errors pass with their kind (and exit code); anything
// else is the plugin's fault, and the message says whose.
template <class Call>
void at_protocol_boundary(const Scene& scene, const Registry& registry, Call&& call) {
    try {
        call();
    } catch (const UserError&) {
        throw;
    } catch (const NumericalError&) {
        throw;
    } catch (const IoError&) {
        throw;
    } catch (const PluginError&) {
        throw;
    } catch (const std::exception& e) {
        throw PluginError(fmt::format("{}: failed: {}",
                                      component_origin(registry.require(ComponentKind::protocol, scene.protocol_name)),
                                      e.what()));
    } catch (...) {
        throw PluginError(fmt::format("{}: threw something that is not a std::exception",
                                      component_origin(registry.require(ComponentKind::protocol, scene.protocol_name))));
    }
}

// Runs the protocol, or imports another engine's run of it; returns false when it stopped on
// request, with `kept` what the protocol says its checkpoint holds (ProtocolContext::kept).
bool run_protocol(const Scene& scene, const Registry& registry, const std::string& scene_path,
                  const std::vector<std::string>& overrides, const RunFolder& folder, bool resume,
                  const SceneRunHooks& hooks, Packing& result, const ImportSource* import, std::string& kept) {
    const std::string& out_dir = folder.dir();
    std::unique_ptr<Protocol> protocol = registry.make_protocol(scene.protocol_name);
    if (!resume) {
        // A fresh run records what it ran, so that `--resume DIR` alone can continue it.
        for (const auto& s : overrides)
            if (s.find('\n') != std::string::npos)
                throw UserError(fmt::format("--set '{}': a value with a line break cannot be recorded for --resume; put "
                                            "it in the scene file", s));
        record_run(out_dir, scene_path, overrides);
    }
    ProtocolContext ctx = protocol_context(scene, registry, out_dir, hooks.log);
    ctx.resume_dir = resume ? out_dir : std::string();
    ctx.terminal = hooks.terminal;
    ctx.stop_requested = hooks.stop_requested;
    ctx.on_stage = hooks.on_stage;
    ctx.on_snapshot = hooks.on_snapshot;
    ctx.progress_log = hooks.progress_log;
    at_protocol_boundary(scene, registry, [&] {
        if (import)
            protocol->import_from(import->engine, import->from, ctx);
        else
            protocol->run(ctx);
    });
    if (ctx.interrupted) {
        kept = ctx.kept;
        return false;
    }
    result = std::move(ctx.result);
    return true;
}

// Resuming a run whose protocol finished: the packing it wrote, after checking that the scene
// is the one the run recorded.
Packing finished_protocol_packing(const Scene& scene, const std::string& out_dir) {
    const fs::path recorded = fs::path(out_dir) / "scene.normalised.toml";
    std::error_code ec;
    if (!fs::is_regular_file(recorded, ec))
        throw UserError(fmt::format("--resume {}: the run's protocol finished but {} is missing, so the run cannot be "
                                    "checked; start a new run", out_dir, recorded.string()));
    if (scene_definition(read_text_file(recorded.string())) != scene_definition(scene.normalised))
        throw UserError(fmt::format("--resume {}: the run was made with another scene (the scene or --set values "
                                    "differ from {})", out_dir, recorded.string()));
    const auto format = std::find_if(scene.output_formats.begin(), scene.output_formats.end(),
                                     [](const std::string& f) { return f != vtk_output_format; });
    if (format == scene.output_formats.end())
        throw UserError(fmt::format("--resume {}: the scene writes no packing file to compute the metrics on", out_dir));
    const fs::path packing = fs::path(out_dir) / (scene.output_name + packing_extension(packing_format_from_name(*format)));
    return read_packing(packing.string());
}

}  // namespace

std::string run_identity(const Scene& scene, const Registry* registry) {
    std::string text = scene_definition(scene.normalised);
    if (!registry) return text;
    auto component = [&](ComponentKind kind, const std::string& name) {
        if (const ComponentInfo* c = registry->find(kind, name))
            text += fmt::format("# {} {}: plugin {} {}\n", to_string(kind), name, c->plugin_id, c->plugin_version);
    };
    if (!scene.protocol_name.empty()) component(ComponentKind::protocol, scene.protocol_name);
    for (const auto& m : scene.metrics) component(ComponentKind::metric, m.name);
    return text;
}

namespace {

SceneRunOutcome run_stages(const Scene& scene, const Registry& registry, const std::string& scene_path,
                           const std::vector<std::string>& overrides, const RunFolder& folder, bool resume,
                           const SceneRunHooks& hooks, const ImportSource* import) {
    if (!hooks.log) throw std::logic_error("run_scene: no log stream");
    const std::string& out_dir = folder.dir();
    SceneRunOutcome outcome;
    const FolderContents& found = folder.found();
    if (resume && found.state == "finished") {
        outcome.already_finished = true;
        return outcome;
    }
    const bool protocol_done = resume && found.stage == "metrics";
    if (resume && scene.protocol_name.empty() && !protocol_done)
        throw UserError(fmt::format("--resume: scene {} runs no [protocol]; only protocol runs can be resumed",
                                    scene_path));
    auto stopped = [&](const char* stage) {
        folder.set_state("stopped", stage, "", outcome.kept);
        outcome.interrupted = true;
        return outcome;
    };
    std::string stage = "protocol";
    bool discarded = false;  // a refused fresh run removed its traces: record no state either
    try {
        if (protocol_done) {
            *hooks.log << "the run's protocol finished before it stopped: computing its metrics\n";
            outcome.packing = finished_protocol_packing(scene, out_dir);
        } else if (scene.protocol_name.empty()) {
            folder.set_state("running", stage);
            ProgressFn progress = hooks.progress;
            if (hooks.stop_requested)
                progress = [&hooks](const std::string& what, std::int64_t step, std::int64_t of, const Diagnostics& d,
                                    double wall) {
                    if (hooks.progress) hooks.progress(what, step, of, d, wall);
                    if (hooks.stop_requested->load()) throw PlainJobStopped{};
                };
            try {
                outcome.packing = run_plain_job(scene, out_dir, progress, *hooks.log);
            } catch (const PlainJobStopped&) {
                *hooks.log << "stopped on request: the plain job's packing was not written\n";
                return stopped("protocol");
            } catch (const UserError&) {
                // Refused before it wrote anything (memory, placement): leave no trace either.
                discarded = folder.discard();
                throw;
            }
        } else {
            folder.set_state("running", stage);
            try {
                if (!run_protocol(scene, registry, scene_path, overrides, folder, resume, hooks, outcome.packing, import,
                                  outcome.kept))
                    return stopped("protocol");
            } catch (const UserError&) {
                // Bad parameters are refused before the protocol writes anything: leave no trace either.
                if (!resume) discarded = folder.discard();
                throw;
            }
        }
        stage = "metrics";
        folder.set_state("running", stage);
        hooks.log->flush();  // the protocol's last lines reach a log file before the metrics' long wait
        // The metrics one at a time, with a stop point between them: a stop keeps the packing, and
        // --resume computes them all again from it.
        for (const auto& request : scene.metrics) {
            if (hooks.stop_requested && hooks.stop_requested->load()) {
                *hooks.log << "stopped on request before the metrics were done; the packing is complete\n";
                outcome.kept = "the packing";
                return stopped("metrics");
            }
            auto one = run_metrics(registry, outcome.packing, {request});
            for (auto& r : one) outcome.results.push_back(std::move(r));
        }
        // No scene path in it: a resumed run reads the folder's copy, and its results must be
        // the same bytes as an uninterrupted run's (run.json says what the run was).
        if (!scene.metrics.empty())
            write_results(out_dir, outcome.results, results_provenance_json(registry, scene.metrics));
        folder.set_state("finished");
    } catch (const std::exception& e) {
        std::error_code ec;
        if (!discarded && fs::is_directory(out_dir, ec)) {
            try {
                folder.set_state("failed", stage, e.what());
            } catch (const std::exception&) {
                // The folder cannot record it (disk full, removed): the error that caused it is the news.
            }
        }
        throw;
    }
    return outcome;
}

}  // namespace

SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const RunFolder& folder, bool resume,
                          const SceneRunHooks& hooks) {
    return run_stages(scene, registry, scene_path, overrides, folder, resume, hooks, nullptr);
}

SceneRunOutcome import_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                             const std::vector<std::string>& overrides, const std::string& engine,
                             const std::string& from, const RunFolder& folder, const SceneRunHooks& hooks) {
    if (scene.protocol_name.empty())
        throw UserError(fmt::format("import: scene {} runs no [protocol]: there is no run of it to import", scene_path));
    const ImportSource source{engine, from};
    return run_stages(scene, registry, scene_path, overrides, folder, false, hooks, &source);
}

void export_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                  const std::string& engine, const std::string& out_dir, std::ostream& log) {
    if (scene.protocol_name.empty())
        throw UserError(fmt::format("export: scene {} runs no [protocol]: there is nothing to export", scene_path));
    std::unique_ptr<Protocol> protocol = registry.make_protocol(scene.protocol_name);
    ProtocolContext ctx = protocol_context(scene, registry, out_dir, &log);
    try {
        at_protocol_boundary(scene, registry, [&] { protocol->export_to(engine, ctx); });
    } catch (const UserError& e) {
        throw UserError(fmt::format("export {}: protocol {}: {}", engine, scene.protocol_name, e.what()));
    }
}

RecordedRun recorded_run(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw UserError(fmt::format("--resume {}: no such folder", dir));
    const fs::path scene = fs::path(dir) / resume_scene_file;
    if (!fs::is_regular_file(scene, ec))
        throw UserError(fmt::format("--resume {}: not a resumable run folder (no {})", dir, resume_scene_file));
    RecordedRun recorded;
    recorded.scene_path = scene.string();
    const fs::path overrides = fs::path(dir) / resume_overrides_file;
    if (fs::exists(overrides, ec)) {
        std::istringstream lines(read_text_file(overrides.string()));
        for (std::string line; std::getline(lines, line);)
            if (!line.empty()) recorded.overrides.push_back(line);
    }
    return recorded;
}

void record_run(const std::string& dir, const std::string& scene_path, const std::vector<std::string>& overrides) {
    std::string lines;
    for (const auto& o : overrides) lines += o + "\n";
    write_file_atomically((fs::path(dir) / resume_scene_file).string(), read_text_file(scene_path));
    write_file_atomically((fs::path(dir) / resume_overrides_file).string(), lines);
}

SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const std::string& out_dir, FolderMode mode,
                          const SceneRunHooks& hooks) {
    const RunFolder folder(out_dir, mode);
    return run_scene(scene, registry, scene_path, overrides, folder, mode == FolderMode::resume, hooks);
}

}  // namespace packlab
