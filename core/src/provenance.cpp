// results.json's provenance (see provenance.hpp).
#include "packlab/provenance.hpp"

#include <cerrno>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <type_traits>
#define XXH_INLINE_ALL  // header-only: no library to link, and nothing exported from the core
#include <xxhash.h>

#include "packlab/error.hpp"
#include "packlab/json.hpp"
#include "packlab/version.hpp"

namespace packlab {

namespace {

std::string json_of(const ParamValue& value) {
    return std::visit(
        [](const auto& v) -> std::string {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, double>) return json_number(v);
            else if constexpr (std::is_same_v<T, std::int64_t>) return std::to_string(v);
            else if constexpr (std::is_same_v<T, bool>) return v ? "true" : "false";
            else if constexpr (std::is_same_v<T, std::string>) return json_string(v);
            else if constexpr (std::is_same_v<T, std::vector<double>>) {
                std::string out = "[";
                for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + json_number(v[k]);
                return out + "]";
            } else {
                std::string out = "[";
                for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + json_string(v[k]);
                return out + "]";
            }
        },
        value);
}

}  // namespace

std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(fmt::format("{}: cannot be read to hash it: {}", path, std::strerror(errno)));
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    std::vector<char> buffer(1 << 16);
    while (in) {
        in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        if (in.gcount() > 0) XXH3_64bits_update(&state, buffer.data(), static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) throw IoError(fmt::format("{}: read failed while hashing it", path));
    return fmt::format("xxh3-64:{:016x}", static_cast<unsigned long long>(XXH3_64bits_digest(&state)));
}

std::string results_provenance_json(const Registry& registry, const std::vector<Scene::MetricRequest>& requests,
                                    const std::string& extra_members) {
    std::string out = fmt::format("{{\"packlab_version\": {}", json_string(version()));
    if (!extra_members.empty()) out += ", " + extra_members;
    out += ", \"metrics\": {";
    for (std::size_t k = 0; k < requests.size(); ++k) {
        const ComponentInfo& info = registry.require(ComponentKind::metric, requests[k].name);
        std::string params;
        for (const auto& [key, value] : requests[k].params.values())
            params += (params.empty() ? "" : ", ") + fmt::format("{}: {}", json_string(key), json_of(value));
        out += fmt::format("{}{}: {{\"plugin\": {}, \"plugin_version\": {}, \"plugin_file\": {}, "
                           "\"plugin_file_hash\": {}, \"parameters\": {{{}}}}}",
                           k ? ", " : "", json_string(info.name), json_string(info.plugin_id),
                           json_string(info.plugin_version), json_string(info.plugin_file),
                           json_string(file_hash(info.plugin_file)), params);
    }
    return out + "}}";
}

}  // namespace packlab
