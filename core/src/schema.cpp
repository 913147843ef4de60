// Parameter schemas: declaration, validation of TOML tables, and human-readable descriptions.
#include "packlab/schema.hpp"

#include "packlab/error.hpp"
#include "packlab/packing.hpp"  // printable_excerpt

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace packlab {

namespace {

// "a real number" etc.: what a parameter of this type must be, for messages.
std::string expected_phrase(ParamType type) {
    switch (type) {
    case ParamType::real: return "a real number";
    case ParamType::integer: return "an integer";
    case ParamType::boolean: return "a boolean";
    case ParamType::string: return "a string";
    case ParamType::real_list: return "a list of real numbers";
    case ParamType::string_list: return "a list of strings";
    }
    return "?";
}

// Which variant alternative holds values of this type.
std::size_t variant_index(ParamType type) {
    switch (type) {
    case ParamType::real: return 0;
    case ParamType::integer: return 1;
    case ParamType::boolean: return 2;
    case ParamType::string: return 3;
    case ParamType::real_list: return 4;
    case ParamType::string_list: return 5;
    }
    return std::variant_npos;
}

std::string quote(std::string_view text) {
    std::string out = "\"";
    for (char c : text) {
        switch (c) {
        case '"': out += "\\\""; break;
        case '\\': out += "\\\\"; break;
        case '\n': out += "\\n"; break;
        case '\t': out += "\\t"; break;
        case '\r': out += "\\r"; break;
        default:
            if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
                out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(c)));
            else
                out += c;
        }
    }
    out += '"';
    return out;
}

std::string format_real(double value) { return fmt::format("{}", value); }

// A TOML float as the user would write it: keeps ".0" so 3.0 does not read as the integer 3.
std::string format_toml_float(double value) {
    std::string text = format_real(value);
    if (std::isfinite(value) && text.find_first_of(".eE") == std::string::npos) text += ".0";
    return text;
}

// "string", "real number 3.5", "integer 3", "boolean true", "table", ...: what a TOML node is.
std::string describe_node(const toml::node& node) {
    switch (node.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return fmt::format("integer {}", node.as_integer()->get());
    case toml::node_type::floating_point:
        return "real number " + format_toml_float(node.as_floating_point()->get());
    case toml::node_type::boolean: return node.as_boolean()->get() ? "boolean true" : "boolean false";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    case toml::node_type::none: break;
    }
    return "nothing";
}

std::string join(const std::vector<std::string>& items, std::string_view separator) {
    std::string out;
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i > 0) out += separator;
        out += items[i];
    }
    return out;
}

bool in_range(const Param& param, double value) {
    if (std::isnan(value)) return false;
    if (param.min) {
        if (param.min_exclusive ? !(value > *param.min) : !(value >= *param.min)) return false;
    }
    if (param.max) {
        if (param.max_exclusive ? !(value < *param.max) : !(value <= *param.max)) return false;
    }
    return true;
}

bool is_choice(const Param& param, const std::string& value) {
    return param.choices.empty() ||
           std::find(param.choices.begin(), param.choices.end(), value) != param.choices.end();
}

// Builds "FILE:LINE: WHERE " prefixes (LINE omitted when unknown, i.e. 0).
class Reporter {
public:
    Reporter(const std::string& file, const std::string& where) : m_file(file), m_where(where) {}

    [[noreturn]] void fail(std::uint32_t line, const std::string& message) const {
        std::string text = m_file;
        if (line > 0) text += fmt::format(":{}", line);
        text += ": ";
        if (!m_where.empty()) text += m_where + " ";
        text += message;
        throw UserError(text);
    }

private:
    const std::string& m_file;
    const std::string& m_where;
};

std::uint32_t line_of(const toml::node& node) { return node.source().begin.line; }

// The allowed range, then what the parameter is (its doc), so a refusal carries the reason for
// the bound as `describe` shows it.
std::string allowed_range_text(const Param& param) {
    std::string range = describe_range(param);
    if (range.empty()) range = "any finite number";
    if (!param.doc.empty()) range += fmt::format(" ({})", param.doc);
    return range;
}

[[noreturn]] void fail_type(const Reporter& report, std::uint32_t line, const Param& param,
                            const std::string& got) {
    report.fail(line, fmt::format("'{}' must be {}, got {}", param.name, expected_phrase(param.type), got));
}

// A number node as a double, for real parameters and real_list items (integers accepted).
std::optional<double> number_of(const toml::node& node) {
    if (const auto* f = node.as_floating_point()) return f->get();
    if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
    return std::nullopt;
}

ParamValue convert(const Param& param, const toml::node& node, const Reporter& report) {
    const std::uint32_t line = line_of(node);
    switch (param.type) {
    case ParamType::real: {
        const std::optional<double> value = number_of(node);
        if (!value) fail_type(report, line, param, describe_node(node));
        if (!std::isfinite(*value) || !in_range(param, *value))
            report.fail(line, fmt::format("'{}' = {} is out of range: allowed {}", param.name,
                                          format_real(*value), allowed_range_text(param)));
        return *value;
    }
    case ParamType::integer: {
        const auto* value = node.as_integer();
        if (!value) fail_type(report, line, param, describe_node(node));
        const std::int64_t v = value->get();
        if (!in_range(param, static_cast<double>(v)))
            report.fail(line, fmt::format("'{}' = {} is out of range: allowed {}", param.name, v,
                                          allowed_range_text(param)));
        return v;
    }
    case ParamType::boolean: {
        const auto* value = node.as_boolean();
        if (!value) fail_type(report, line, param, describe_node(node));
        return value->get();
    }
    case ParamType::string: {
        const auto* value = node.as_string();
        if (!value) fail_type(report, line, param, describe_node(node));
        std::string text = value->get();
        if (!is_choice(param, text))
            report.fail(line, fmt::format("'{}' = {} is not allowed: one of {}", param.name, quote(text),
                                          join(param.choices, ", ")));
        return text;
    }
    case ParamType::real_list: {
        const auto* array = node.as_array();
        if (!array) fail_type(report, line, param, describe_node(node));
        std::vector<double> values;
        values.reserve(array->size());
        for (std::size_t i = 0; i < array->size(); ++i) {
            const toml::node& item = *array->get(i);
            const std::uint32_t item_line = line_of(item) > 0 ? line_of(item) : line;
            const std::optional<double> value = number_of(item);
            if (!value)
                fail_type(report, item_line, param,
                          fmt::format("array with {} at index {}", describe_node(item), i));
            if (!std::isfinite(*value) || !in_range(param, *value))
                report.fail(item_line, fmt::format("'{}'[{}] = {} is out of range: allowed {}", param.name, i,
                                                   format_real(*value), allowed_range_text(param)));
            values.push_back(*value);
        }
        return values;
    }
    case ParamType::string_list: {
        const auto* array = node.as_array();
        if (!array) fail_type(report, line, param, describe_node(node));
        std::vector<std::string> values;
        values.reserve(array->size());
        for (std::size_t i = 0; i < array->size(); ++i) {
            const toml::node& item = *array->get(i);
            const std::uint32_t item_line = line_of(item) > 0 ? line_of(item) : line;
            const auto* value = item.as_string();
            if (!value)
                fail_type(report, item_line, param,
                          fmt::format("array with {} at index {}", describe_node(item), i));
            std::string text = value->get();
            if (!is_choice(param, text))
                report.fail(item_line, fmt::format("'{}'[{}] = {} is not allowed: one of {}", param.name, i,
                                                   quote(text), join(param.choices, ", ")));
            values.push_back(std::move(text));
        }
        return values;
    }
    }
    throw std::logic_error("packlab::Schema: unknown parameter type");
}

// Why a declared default is not valid for its own parameter, or "" if it is.
std::string default_problem(const Param& param, const ParamValue& value) {
    if (value.index() != variant_index(param.type))
        return fmt::format("default {} is not {}", format_value(value), expected_phrase(param.type));
    // A default may sit on an exclusive bound: it then means "not given" (e.g. [box]
    // volume_fraction = 0: use the edge), a value the user cannot write.
    const auto on_exclusive_bound = [&](double v) {
        return (param.min && param.min_exclusive && v == *param.min) ||
               (param.max && param.max_exclusive && v == *param.max);
    };
    const auto check_real = [&](double v) {
        return std::isfinite(v) && (in_range(param, v) || on_exclusive_bound(v));
    };
    switch (param.type) {
    case ParamType::real:
        if (!check_real(std::get<double>(value))) return "default is out of range";
        break;
    case ParamType::integer:
        if (!check_real(static_cast<double>(std::get<std::int64_t>(value)))) return "default is out of range";
        break;
    case ParamType::real_list:
        for (double v : std::get<std::vector<double>>(value))
            if (!check_real(v)) return "default has an item out of range";
        break;
    case ParamType::string:
        if (!is_choice(param, std::get<std::string>(value))) return "default is not one of the choices";
        break;
    case ParamType::string_list:
        for (const std::string& v : std::get<std::vector<std::string>>(value))
            if (!is_choice(param, v)) return "default has an item that is not one of the choices";
        break;
    case ParamType::boolean: break;
    }
    return "";
}

template <typename T>
const T& get_as(const std::map<std::string, ParamValue>& values, const std::string& name, ParamType type) {
    const auto it = values.find(name);
    if (it == values.end()) throw std::logic_error(fmt::format("packlab::ParamSet: no parameter '{}'", name));
    const T* value = std::get_if<T>(&it->second);
    if (!value)
        throw std::logic_error(fmt::format("packlab::ParamSet: parameter '{}' is not {}", name, expected_phrase(type)));
    return *value;
}

}  // namespace

std::string to_string(ParamType type) {
    switch (type) {
    case ParamType::real: return "real";
    case ParamType::integer: return "integer";
    case ParamType::boolean: return "boolean";
    case ParamType::string: return "string";
    case ParamType::real_list: return "real list";
    case ParamType::string_list: return "string list";
    }
    return "?";
}

// ---- ParamSet ----------------------------------------------------------------------------------

double ParamSet::real(const std::string& name) const { return get_as<double>(m_values, name, ParamType::real); }

std::int64_t ParamSet::integer(const std::string& name) const {
    return get_as<std::int64_t>(m_values, name, ParamType::integer);
}

bool ParamSet::boolean(const std::string& name) const { return get_as<bool>(m_values, name, ParamType::boolean); }

const std::string& ParamSet::string(const std::string& name) const {
    return get_as<std::string>(m_values, name, ParamType::string);
}

const std::vector<double>& ParamSet::real_list(const std::string& name) const {
    return get_as<std::vector<double>>(m_values, name, ParamType::real_list);
}

const std::vector<std::string>& ParamSet::string_list(const std::string& name) const {
    return get_as<std::vector<std::string>>(m_values, name, ParamType::string_list);
}

bool ParamSet::given(const std::string& name) const {
    const auto it = m_given.find(name);
    if (it == m_given.end()) throw std::logic_error(fmt::format("packlab::ParamSet: no parameter '{}'", name));
    return it->second;
}

void ParamSet::set(const std::string& name, ParamValue value, bool given) {
    m_values.insert_or_assign(name, std::move(value));
    m_given.insert_or_assign(name, given);
}

// ---- Schema ------------------------------------------------------------------------------------

Schema& Schema::add(Param param) {
    const auto fail = [&](const std::string& why) {
        throw std::logic_error(fmt::format("packlab::Schema '{}': parameter '{}': {}", m_component, param.name, why));
    };
    if (param.name.empty()) fail("empty name");
    if (find(param.name)) fail("declared twice");
    const bool numeric = param.type == ParamType::real || param.type == ParamType::integer ||
                         param.type == ParamType::real_list;
    const bool textual = param.type == ParamType::string || param.type == ParamType::string_list;
    if ((param.min || param.max) && !numeric) fail("bounds on a non-numeric parameter");
    if (!param.choices.empty() && !textual) fail("choices on a non-string parameter");
    if ((param.min && std::isnan(*param.min)) || (param.max && std::isnan(*param.max))) fail("NaN bound");
    if (param.min && param.max && *param.min > *param.max) fail("min > max");
    if (param.default_value) {
        // `.default_value = 1` for a real parameter lands in the int64 alternative: store it as double.
        if (param.type == ParamType::real) {
            if (const auto* i = std::get_if<std::int64_t>(&*param.default_value))
                param.default_value = static_cast<double>(*i);
        }
        const std::string problem = default_problem(param, *param.default_value);
        if (!problem.empty()) fail(problem);
    }
    m_params.push_back(std::move(param));
    return *this;
}

const Param* Schema::find(const std::string& name) const {
    for (const Param& param : m_params)
        if (param.name == name) return &param;
    return nullptr;
}

ParamSet Schema::validate(const toml::table& table, const std::string& file, const std::string& where,
                          const std::vector<std::string>& subtables) const {
    const Reporter report(file, where);

    // Visit keys in file order so the first problem reported is the first one in the file
    // (toml::table itself iterates in key order).
    struct Entry {
        const toml::key* key;
        const toml::node* node;
        std::uint32_t line;
        std::uint32_t column;
    };
    std::vector<Entry> entries;
    for (const auto& [key, node] : table) {
        const toml::source_region& region = node.source().begin.line > 0 ? node.source() : key.source();
        entries.push_back({&key, &node, region.begin.line, region.begin.column});
    }
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    });

    ParamSet result;
    for (const Entry& entry : entries) {
        const std::string name(entry.key->str());
        if (std::find(subtables.begin(), subtables.end(), name) != subtables.end()) continue;
        const Param* param = find(name);
        if (!param) {
            std::vector<std::string> allowed;
            for (const Param& p : m_params) allowed.push_back(p.name);
            allowed.insert(allowed.end(), subtables.begin(), subtables.end());
            report.fail(entry.line, fmt::format("unknown key '{}'; allowed: {}", printable_excerpt(name),
                                                allowed.empty() ? std::string("(none)") : join(allowed, ", ")));
        }
        result.set(name, convert(*param, *entry.node, report), true);
    }

    for (const Param& param : m_params) {
        if (result.values().count(param.name)) continue;
        if (!param.default_value) {
            const std::string unit = param.unit.empty() ? std::string() : ", " + param.unit;
            report.fail(line_of(table), fmt::format("missing required key '{}' ({}{}): {}", param.name,
                                                    to_string(param.type), unit, param.doc));
        }
        result.set(param.name, *param.default_value, false);
    }
    return result;
}

std::string Schema::describe() const {
    std::string out = m_component;
    if (!m_doc.empty()) out += (out.empty() ? "" : ": ") + m_doc;
    out += '\n';
    if (m_params.empty()) {
        out += "  (no parameters)\n";
        return out;
    }

    std::vector<std::vector<std::string>> rows;
    rows.push_back({"name", "type", "default", "unit", "range", "doc"});
    for (const Param& param : m_params) {
        rows.push_back({param.name, to_string(param.type),
                        param.default_value ? format_value(*param.default_value) : "required",
                        param.unit.empty() ? "-" : param.unit,
                        describe_range(param).empty() ? "-" : describe_range(param), param.doc});
    }
    std::vector<std::size_t> widths(rows.front().size(), 0);
    for (const auto& row : rows)
        for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
    for (const auto& row : rows) {
        std::string line = " ";
        for (std::size_t c = 0; c < row.size(); ++c) {
            line += ' ';
            if (c + 1 < row.size())
                line += fmt::format("{:<{}}", row[c], widths[c]) + " ";
            else
                line += row[c];
        }
        while (!line.empty() && line.back() == ' ') line.pop_back();
        out += line + '\n';
    }
    return out;
}

// ---- free functions ----------------------------------------------------------------------------

std::string describe_range(const Param& param) {
    if (!param.choices.empty()) return "one of: " + join(param.choices, ", ");
    const std::string& name = param.name;
    if (param.min && param.max)
        return fmt::format("{} {} {} {} {}", format_real(*param.min), param.min_exclusive ? "<" : "<=", name,
                           param.max_exclusive ? "<" : "<=", format_real(*param.max));
    if (param.min) return fmt::format("{} {} {}", name, param.min_exclusive ? ">" : ">=", format_real(*param.min));
    if (param.max) return fmt::format("{} {} {}", name, param.max_exclusive ? "<" : "<=", format_real(*param.max));
    return "";
}

std::string format_value(const ParamValue& value) {
    struct Visitor {
        std::string operator()(double v) const { return format_real(v); }
        std::string operator()(std::int64_t v) const { return fmt::format("{}", v); }
        std::string operator()(bool v) const { return v ? "true" : "false"; }
        std::string operator()(const std::string& v) const { return quote(v); }
        std::string operator()(const std::vector<double>& v) const {
            std::vector<std::string> items;
            for (double x : v) items.push_back(format_real(x));
            return "[" + join(items, ", ") + "]";
        }
        std::string operator()(const std::vector<std::string>& v) const {
            std::vector<std::string> items;
            for (const std::string& x : v) items.push_back(quote(x));
            return "[" + join(items, ", ") + "]";
        }
    };
    return std::visit(Visitor{}, value);
}

Param real_param(std::string name, std::optional<double> default_value, std::string unit, std::string doc,
                 std::optional<double> min, std::optional<double> max, bool min_exclusive, bool max_exclusive) {
    Param p;
    p.name = std::move(name);
    p.type = ParamType::real;
    if (default_value) p.default_value = *default_value;
    p.unit = std::move(unit);
    p.min = min;
    p.max = max;
    p.min_exclusive = min_exclusive;
    p.max_exclusive = max_exclusive;
    p.doc = std::move(doc);
    return p;
}

Param integer_param(std::string name, std::optional<std::int64_t> default_value, std::string doc,
                    std::optional<double> min, std::optional<double> max) {
    Param p;
    p.name = std::move(name);
    p.type = ParamType::integer;
    if (default_value) p.default_value = *default_value;
    p.unit = "1";
    p.min = min;
    p.max = max;
    p.doc = std::move(doc);
    return p;
}

Param string_param(std::string name, std::optional<std::string> default_value, std::string doc,
                   std::vector<std::string> choices) {
    Param p;
    p.name = std::move(name);
    p.type = ParamType::string;
    if (default_value) p.default_value = *default_value;
    p.choices = std::move(choices);
    p.doc = std::move(doc);
    return p;
}

Param boolean_param(std::string name, bool default_value, std::string doc) {
    Param p;
    p.name = std::move(name);
    p.type = ParamType::boolean;
    p.default_value = default_value;
    p.doc = std::move(doc);
    return p;
}

}  // namespace packlab
