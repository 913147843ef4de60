#include "study_toml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"

namespace packlab::study_toml {

int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

// A scalar as the TOML literal `--set` takes: 1000, 0.4, "text", true.
std::string literal(const toml::node& node, const std::string& where) {
    if (!node.is_value() || node.is_date() || node.is_time() || node.is_date_time())
        throw UserError(fmt::format("{}: expected a number, a string or a boolean", where));
    // Numbers in their shortest exact form (0.4, not toml++'s 0.40000000000000002): they name folders.
    if (const auto* f = node.as_floating_point()) return fmt::format("{}", f->get());
    if (const auto* i = node.as_integer()) return fmt::format("{}", i->get());
    std::ostringstream s;
    node.visit([&](const auto& v) { s << v; });
    return s.str();
}

// A table of "section.key" = value, as in [[sweep.except]] and [[points]].
std::vector<Located> assignments(const toml::table& t, const std::string& path, const std::string& what) {
    std::vector<Located> out;
    std::vector<std::pair<std::string, const toml::node*>> entries;  // in the file's order
    for (const auto& [k, node] : t) entries.emplace_back(std::string(k.str()), &node);
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& x, const auto& y) { return line_of(*x.second) < line_of(*y.second); });
    for (const auto& [key, node_ptr] : entries) {
        const toml::node& node = *node_ptr;
        if (key.find('.') == std::string::npos)
            throw UserError(fmt::format("{}:{}: {} key '{}' must name a scene value as \"section.key\", e.g. "
                                        "\"protocol.n_void\" (quoted)", path, line_of(node), what, key));
        out.push_back({key, literal(node, fmt::format("{}:{}: {} '{}'", path, line_of(node), what, key)), line_of(node)});
    }
    return out;
}

// A key written as [[NAME]] tables: its array, or a UserError naming the line.
const toml::array& tables_of(const toml::node& node, const std::string& name, const std::string& path) {
    const toml::array* list = node.as_array();
    if (!list || !list->is_array_of_tables())
        throw UserError(fmt::format("{}:{}: {} must be written as [[{}]] tables", path, line_of(node), name, name));
    return *list;
}

void refuse_unknown(const toml::table& t, const std::set<std::string>& allowed, const std::string& path,
                    const std::string& where) {
    for (const auto& [k, node] : t)
        if (!allowed.count(std::string(k.str()))) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            throw UserError(fmt::format("{}:{}: unknown key '{}' in {}; allowed: {}", path, line_of(node),
                                        printable_excerpt(k.str()), where, list));
        }
}

}  // namespace packlab::study_toml
