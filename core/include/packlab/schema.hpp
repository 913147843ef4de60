// Parameter schemas: every component declares its parameters (name, type, default, unit, range,
// doc); the schema validates a scene's TOML table and drives `packlab describe` and the GUI.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace toml { inline namespace v3 { class table; } }

namespace packlab {

enum class ParamType { real, integer, boolean, string, real_list, string_list };
std::string to_string(ParamType type);

using ParamValue = std::variant<double, std::int64_t, bool, std::string, std::vector<double>,
                                std::vector<std::string>>;

struct Param {
    std::string name{};
    ParamType type = ParamType::real;
    std::optional<ParamValue> default_value{};  // none = required
    std::string unit{};                         // SI unit as text ("m", "kg/m^3", "N/m", "1", "")
    std::optional<double> min{};                // inclusive bounds for real/integer (and list items)
    std::optional<double> max{};
    bool min_exclusive = false;                 // e.g. radius > 0
    bool max_exclusive = false;
    std::vector<std::string> choices{};         // allowed values for strings (empty = any)
    std::string doc{};
};

// The validated values of one table, defaults filled in. Getters throw std::logic_error for a
// name the schema does not declare (a programming error, not a user one).
class ParamSet {
public:
    double real(const std::string& name) const;
    std::int64_t integer(const std::string& name) const;
    bool boolean(const std::string& name) const;
    const std::string& string(const std::string& name) const;
    const std::vector<double>& real_list(const std::string& name) const;
    const std::vector<std::string>& string_list(const std::string& name) const;
    bool given(const std::string& name) const;   // true if the scene set it (not a default)
    void set(const std::string& name, ParamValue value, bool given);
    const std::map<std::string, ParamValue>& values() const { return m_values; }

private:
    std::map<std::string, ParamValue> m_values;
    std::map<std::string, bool> m_given;
};

class Schema {
public:
    Schema() = default;
    Schema(std::string component, std::string doc) : m_component(std::move(component)), m_doc(std::move(doc)) {}
    Schema& add(Param param);
    const std::string& component() const { return m_component; }
    const std::string& doc() const { return m_doc; }
    const std::vector<Param>& params() const { return m_params; }
    const Param* find(const std::string& name) const;

    // Validate `table` (the TOML table of this component, from file `file`) and return the values
    // with defaults filled in. `where` names the table in messages, e.g. "[damping]" or
    // "[[species]] #2". Throws UserError, one line:
    //   FILE:LINE: [damping] unknown key 'alpah'; allowed: local, viscous
    //   FILE:LINE: [damping] 'local' must be a real number, got string
    //   FILE:LINE: [damping] 'local' = 1.5 is out of range: allowed 0 <= local < 1
    //   FILE:LINE: [species] #1 missing required key 'radius' (real, m): the particle radius
    // Integers are accepted where reals are expected. Nested tables are only accepted for keys
    // the caller lists in `subtables` (they are left for the caller to validate).
    ParamSet validate(const toml::table& table, const std::string& file, const std::string& where,
                      const std::vector<std::string>& subtables = {}) const;

    // Human-readable listing of the parameters (name, type, default, unit, range, doc), one per line.
    std::string describe() const;

private:
    std::string m_component;
    std::string m_doc;
    std::vector<Param> m_params;
};

// Shorthands for declaring parameters (an empty default = required).
Param real_param(std::string name, std::optional<double> default_value, std::string unit, std::string doc,
                 std::optional<double> min = {}, std::optional<double> max = {}, bool min_exclusive = false,
                 bool max_exclusive = false);
Param integer_param(std::string name, std::optional<std::int64_t> default_value, std::string doc,
                    std::optional<double> min = {}, std::optional<double> max = {});
Param string_param(std::string name, std::optional<std::string> default_value, std::string doc,
                   std::vector<std::string> choices = {});
Param boolean_param(std::string name, bool default_value, std::string doc);

// "0 <= x < 1", "x > 0", "one of: a, b", "" for unbounded: used in messages and descriptions.
std::string describe_range(const Param& param);
std::string format_value(const ParamValue& value);

}  // namespace packlab
