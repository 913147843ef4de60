// The component registry: name -> schema + factory, per kind, filled by plugins at load time.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "packlab/schema.hpp"

namespace packlab {

class Protocol;
class Metric;

enum class ComponentKind { protocol, metric };
std::string to_string(ComponentKind kind);
ComponentKind component_kind_from_name(const std::string& name);  // "protocol", "metric"; UserError otherwise

using ProtocolFactory = std::function<std::unique_ptr<Protocol>()>;
// A metric is built from its validated parameters (the [[metric]] table or --metric defaults).
using MetricFactory = std::function<std::unique_ptr<Metric>(const ParamSet& params)>;

struct ComponentInfo {
    ComponentKind kind = ComponentKind::protocol;
    std::string name;
    Schema schema;               // validates the component's scene table ([protocol], [[metric]])
    std::string plugin_id;       // filled in by the registry from the plugin being loaded
    std::string plugin_version;
    std::string plugin_file;
};

struct PluginRecord {
    std::string id, version, summary, file;
};

class Registry {
public:
    // Called by plugins from their register function. Throws std::runtime_error on a name clash
    // (the loader turns it into a refusal naming both plugins).
    void add_protocol(const std::string& name, Schema schema, ProtocolFactory factory);
    void add_metric(const std::string& name, Schema schema, MetricFactory factory);

    const ComponentInfo* find(ComponentKind kind, const std::string& name) const;
    // As find, but throws UserError naming the components of that kind that are loaded.
    const ComponentInfo& require(ComponentKind kind, const std::string& name) const;
    std::vector<const ComponentInfo*> components() const;  // sorted by kind, then name
    const std::vector<PluginRecord>& plugins() const { return m_plugins; }

    // Throws UserError naming the known protocols if `name` is not registered.
    std::unique_ptr<Protocol> make_protocol(const std::string& name) const;
    // Throws UserError naming the known metrics if `name` is not registered.
    std::unique_ptr<Metric> make_metric(const std::string& name, const ParamSet& params) const;

    // For the loader: the plugin whose components are being registered now, and its record.
    void begin_plugin(const PluginRecord& plugin);
    void end_plugin(bool keep);  // keep = false drops the components the plugin registered
    const PluginRecord* plugin(const std::string& id) const;

private:
    struct Entry {
        ComponentInfo info;
        ProtocolFactory make_protocol;
        MetricFactory make_metric;
    };
    Entry& add_entry(ComponentKind kind, const std::string& name, Schema schema);
    const Entry& entry(ComponentKind kind, const std::string& name) const;
    std::vector<Entry> m_entries;
    std::vector<PluginRecord> m_plugins;
    PluginRecord m_current;
    std::size_t m_current_first = 0;
};

}  // namespace packlab
