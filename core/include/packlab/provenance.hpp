// What made a results.json: packlab's version and, per metric, the plugin that computed it (id,
// version, file and the file's hash) and the parameters it ran with.
#pragma once
#include <string>
#include <vector>

#include "packlab/registry.hpp"
#include "packlab/scene.hpp"

namespace packlab {

// "xxh3-64:" and the 16 hex digits of the XXH3 64-bit hash of the file's bytes: tells two builds
// of one plugin version apart. IoError naming the file when it cannot be read.
std::string file_hash(const std::string& path);

// results.json's "provenance" object, one JSON object:
//   {"packlab_version": "...", EXTRA, "metrics": {"NAME": {"plugin": ID, "plugin_version": ...,
//    "plugin_file": ..., "plugin_file_hash": ..., "parameters": {KEY: VALUE, ...}}, ...}}
// `extra_members` is JSON text of further members ("\"packing\": \"a.xyz\", ...") or empty.
std::string results_provenance_json(const Registry& registry, const std::vector<Scene::MetricRequest>& requests,
                                    const std::string& extra_members = {});

}  // namespace packlab
