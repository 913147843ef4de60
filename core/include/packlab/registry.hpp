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

// A plugin file found by scanning a folder that the loader refused: skipped with a warning, so
// that one broken file does not take every other plugin down with it.
struct RefusedPlugin {
    std::string file;
    std::string reason;  // the loader's whole one-line message, "plugin FILE: refused: WHAT"
};

// "metric 'pore_size' (plugin packlab.pore_size 1.0.0, /path/pore_size.packlab.so)": who to blame
// when a component misbehaves.
std::string component_origin(const ComponentInfo& info);

class Registry {
public:
    // Called by plugins from their register function. Throws std::runtime_error on a name clash
    // (the loader turns it into a refusal naming both plugins), and for a metric name that cannot
    // be a results.json key and a file name stem (empty, with '/', or "provenance").
    void add_protocol(const std::string& name, Schema schema, ProtocolFactory factory);
    void add_metric(const std::string& name, Schema schema, MetricFactory factory);

    const ComponentInfo* find(ComponentKind kind, const std::string& name) const;
    // As find, but throws UserError naming the components of that kind that are loaded.
    const ComponentInfo& require(ComponentKind kind, const std::string& name) const;
    std::vector<const ComponentInfo*> components() const;  // sorted by kind, then name
    const std::vector<PluginRecord>& plugins() const { return m_plugins; }

    // Throws UserError naming the known protocols if `name` is not registered, PluginError if
    // its factory makes no object.
    std::unique_ptr<Protocol> make_protocol(const std::string& name) const;
    // Throws UserError naming the known metrics if `name` is not registered, PluginError if its
    // factory makes no object.
    std::unique_ptr<Metric> make_metric(const std::string& name, const ParamSet& params) const;

    // Plugins refused while scanning folders; an unknown-component error lists them.
    void add_refused(RefusedPlugin refused) { m_refused.push_back(std::move(refused)); }
    const std::vector<RefusedPlugin>& refused() const { return m_refused; }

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
    std::vector<RefusedPlugin> m_refused;
    PluginRecord m_current;
    std::size_t m_current_first = 0;
};

}  // namespace packlab
