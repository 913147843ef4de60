// Shared by the tests that run the VEM protocol in-process: the plugin loaded once, one scene run
// with its outputs (packing, history.csv, run.json, log), and values read back from run.json.
// Needs PACKLAB_PLUGIN_OUTPUT_DIR (the build's plugin folder) defined for the test target.
#pragma once
#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_harness.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/protocol.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"
#include "plugin_registry.hpp"

namespace packlab::testing {

// A registry holding the VEM plugin of this build.
inline Registry& vem_registry() {
    static Registry r = test::load_plugins({"vem"});
    return r;
}

struct VemOutcome {
    Packing packing;   // read back from out/packing.packing (empty when interrupted)
    Packing result;    // ProtocolContext::result: the final packing in memory, exact bits
    std::string history;
    std::string run_json;
    std::string log;
    bool interrupted = false;
};

// `on_snapshot` (optional) sees every snapshot and may request a stop through the flag.
using SnapshotHook = std::function<void(const StageSnapshot&, std::atomic<bool>& stop)>;

// Writes `text` to DIR/scene.toml (unless resuming), runs it with outputs in DIR/out and returns
// what the run left. `stop_after_stage` > 0 requests a stop after that many finished stages.
inline VemOutcome run_vem_scene(const fs::path& dir, const std::string& text, bool resume = false,
                                int stop_after_stage = -1, const SnapshotHook& on_snapshot = {}) {
    const fs::path scene_path = dir / "scene.toml";
    if (!resume) std::ofstream(scene_path) << text;
    const Scene scene = load_scene(scene_path.string(), {}, &vem_registry());
    auto protocol = vem_registry().make_protocol(scene.protocol_name);
    std::atomic<bool> stop{false};
    std::ostringstream log;
    ProtocolContext ctx;
    ctx.scene = &scene;
    ctx.params = &scene.protocol;
    ctx.registry = &vem_registry();
    ctx.out_dir = (dir / "out").string();
    ctx.resume_dir = resume ? ctx.out_dir : "";
    ctx.log = &log;
    ctx.stop_requested = &stop;
    int stages = 0;
    ctx.on_stage = [&](const std::string&) {
        if (++stages == stop_after_stage) stop = true;
    };
    if (on_snapshot) ctx.on_snapshot = [&](const StageSnapshot& shot) { on_snapshot(shot, stop); };
    protocol->run(ctx);
    VemOutcome o;
    o.interrupted = ctx.interrupted;
    if (!o.interrupted) o.packing = read_packing((dir / "out" / "packing.packing").string());
    o.result = ctx.result;
    o.history = slurp(dir / "out" / "history.csv");
    o.run_json = slurp(dir / "out" / "run.json");
    o.log = log.str();
    return o;
}

// The number after "key": in run.json (the first occurrence); a test failure if it is missing.
inline double json_value(const std::string& json, const std::string& key) {
    const auto at = json.find("\"" + key + "\": ");
    EXPECT_NE(at, std::string::npos) << key;
    if (at == std::string::npos) return std::nan("");
    return std::stod(json.substr(at + key.size() + 4));
}

}  // namespace packlab::testing
