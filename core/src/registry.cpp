// The component registry.
#include "packlab/registry.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>

#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/protocol.hpp"

namespace packlab {

std::string to_string(ComponentKind kind) { return kind == ComponentKind::protocol ? "protocol" : "metric"; }

ComponentKind component_kind_from_name(const std::string& name) {
    if (name == "protocol") return ComponentKind::protocol;
    if (name == "metric") return ComponentKind::metric;
    throw UserError(fmt::format("unknown component kind '{}'; kinds: protocol, metric", name));
}

std::string component_origin(const ComponentInfo& info) {
    return fmt::format("{} '{}' (plugin {} {}, {})", to_string(info.kind), info.name, info.plugin_id,
                       info.plugin_version, info.plugin_file);
}

Registry::Entry& Registry::add_entry(ComponentKind kind, const std::string& name, Schema schema) {
    if (const ComponentInfo* other = find(kind, name))
        throw std::runtime_error(fmt::format("{} '{}' is already registered by plugin {} {} ({})", to_string(kind), name,
                                             other->plugin_id, other->plugin_version, other->plugin_file));
    Entry e;
    e.info.kind = kind;
    e.info.name = name;
    e.info.schema = std::move(schema);
    e.info.plugin_id = m_current.id;
    e.info.plugin_version = m_current.version;
    e.info.plugin_file = m_current.file;
    m_entries.push_back(std::move(e));
    return m_entries.back();
}

void Registry::add_protocol(const std::string& name, Schema schema, ProtocolFactory factory) {
    add_entry(ComponentKind::protocol, name, std::move(schema)).make_protocol = std::move(factory);
}

void Registry::add_metric(const std::string& name, Schema schema, MetricFactory factory) {
    // The name keys results.json (beside "provenance") and starts the series' file names.
    if (name.empty() || name.find('/') != std::string::npos || name == "provenance")
        throw std::runtime_error(fmt::format("metric name '{}' is not allowed (it must be non-empty, without '/', and "
                                             "not \"provenance\")", name));
    add_entry(ComponentKind::metric, name, std::move(schema)).make_metric = std::move(factory);
}

const ComponentInfo* Registry::find(ComponentKind kind, const std::string& name) const {
    for (const auto& e : m_entries)
        if (e.info.kind == kind && e.info.name == name) return &e.info;
    return nullptr;
}

std::vector<const ComponentInfo*> Registry::components() const {
    std::vector<const ComponentInfo*> out;
    for (const auto& e : m_entries) out.push_back(&e.info);
    std::sort(out.begin(), out.end(), [](const ComponentInfo* a, const ComponentInfo* b) {
        return a->kind != b->kind ? a->kind < b->kind : a->name < b->name;
    });
    return out;
}

const Registry::Entry& Registry::entry(ComponentKind kind, const std::string& name) const {
    for (const auto& e : m_entries)
        if (e.info.kind == kind && e.info.name == name) return e;
    std::vector<std::string> known;
    for (const auto& e : m_entries)
        if (e.info.kind == kind) known.push_back(e.info.name);
    // The component may live in a plugin that was refused: say so, or the user hunts for it.
    std::string refused;
    for (const auto& r : m_refused) refused += (refused.empty() ? "" : ", ") + r.file;
    throw UserError(fmt::format("unknown {} '{}'; loaded: {}{}", to_string(kind), name,
                                known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")),
                                refused.empty() ? std::string()
                                                : fmt::format(" (refused plugins, which may hold it: {}; `packlab list` "
                                                              "says why)", refused)));
}

const ComponentInfo& Registry::require(ComponentKind kind, const std::string& name) const {
    return entry(kind, name).info;
}

std::unique_ptr<Protocol> Registry::make_protocol(const std::string& name) const {
    const Entry& e = entry(ComponentKind::protocol, name);
    auto made = e.make_protocol ? e.make_protocol() : nullptr;
    if (!made) throw PluginError(component_origin(e.info) + ": its factory made no object (returned nullptr)");
    return made;
}

std::unique_ptr<Metric> Registry::make_metric(const std::string& name, const ParamSet& params) const {
    const Entry& e = entry(ComponentKind::metric, name);
    auto made = e.make_metric ? e.make_metric(params) : nullptr;
    if (!made) throw PluginError(component_origin(e.info) + ": its factory made no object (returned nullptr)");
    return made;
}

void Registry::begin_plugin(const PluginRecord& plugin) {
    m_current = plugin;
    m_current_first = m_entries.size();
}

void Registry::end_plugin(bool keep) {
    if (keep) m_plugins.push_back(m_current);
    else m_entries.erase(m_entries.begin() + static_cast<std::ptrdiff_t>(m_current_first), m_entries.end());
    m_current = PluginRecord{};
}

const PluginRecord* Registry::plugin(const std::string& id) const {
    for (const auto& p : m_plugins)
        if (p.id == id) return &p;
    return nullptr;
}

}  // namespace packlab
