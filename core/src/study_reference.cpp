#include "packlab/study_reference.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "packlab/error.hpp"
#include "study_toml.hpp"

namespace fs = std::filesystem;

namespace packlab {

using namespace study_toml;

StudyReference load_study_reference(const std::string& path) {
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        std::error_code ec;
        if (!fs::exists(path, ec)) throw UserError(fmt::format("{}: no such reference file", path));
        throw UserError(fmt::format("{}:{}:{}: not valid TOML: {}", path, e.source().begin.line, e.source().begin.column,
                                    e.description()));
    }
    refuse_unknown(root, {"reference", "value"}, path, "the reference file");
    StudyReference ref;
    ref.path = path;
    if (const toml::node* head = root.get("reference")) {
        if (!head->is_table()) throw UserError(fmt::format("{}:{}: [reference] must be a table", path, line_of(*head)));
        refuse_unknown(*head->as_table(), {"source"}, path, "[reference]");
        ref.source = (*head->as_table())["source"].value_or(std::string());
    }
    const toml::node* values = root.get("value");
    if (!values) throw UserError(fmt::format("{}: has no [[value]] tables: nothing to compare with", path));
    for (const auto& t : tables_of(*values, "value", path)) {
        const toml::table& v = *t.as_table();
        const int line = line_of(v);
        const auto table = v["table"].value<std::string>();
        if (!table || table->empty())
            throw UserError(fmt::format("{}:{}: [[value]] needs table = \"...\": where in the source the values are "
                                        "(e.g. \"Table 2\")", path, line));
        const toml::node* where = v.get("where");
        if (!where || !where->is_table() || where->as_table()->empty())
            throw UserError(fmt::format("{}:{}: [[value]] needs where = {{\"section.key\" = value, ...}}: the study "
                                        "point the values belong to", path, line));
        std::vector<std::pair<std::string, std::string>> point;
        for (const auto& a : assignments(*where->as_table(), path, "[[value]] where")) point.emplace_back(a.key, a.value);
        std::size_t scalars = 0;
        for (const auto& [k, node] : v) {
            const std::string key(k.str());
            if (key == "table" || key == "where") continue;
            if (key.find('.') == std::string::npos)
                throw UserError(fmt::format("{}:{}: [[value]] key '{}' must name a study scalar as \"METRIC.NAME\" "
                                            "(quoted), e.g. \"pore_size.a\"", path, line_of(node), key));
            const auto number = node.value<double>();
            if (!(node.is_floating_point() || node.is_integer()) || !number || !std::isfinite(*number))
                throw UserError(fmt::format("{}:{}: [[value]] \"{}\" must be a finite number", path, line_of(node), key));
            if (std::any_of(ref.values.begin(), ref.values.end(), [&](const ReferenceValue& r) {
                    return r.scalar == key && r.where == point;
                }))
                throw UserError(fmt::format("{}:{}: [[value]] \"{}\" is given twice for the same point", path,
                                            line_of(node), key));
            ref.values.push_back({point, key, *number, *table, line_of(node)});
            ++scalars;
        }
        if (scalars == 0)
            throw UserError(fmt::format("{}:{}: [[value]] gives no values (\"METRIC.NAME\" = number)", path, line));
    }
    return ref;
}

const ReferenceValue* reference_value(const StudyReference& reference,
                                      const std::vector<std::pair<std::string, std::string>>& point,
                                      const std::string& scalar) {
    for (const auto& r : reference.values)
        if (r.scalar == scalar && std::all_of(r.where.begin(), r.where.end(), [&](const auto& w) {
                return std::find(point.begin(), point.end(), w) != point.end();
            }))
            return &r;
    return nullptr;
}

ReferenceComparison compare_with_reference(double published, double mean, double sd, std::size_t n) {
    ReferenceComparison c;
    c.published = published;
    if (n < 2) {
        c.verdict = "seed noise unknown (one seed)";
        return c;
    }
    if (!(sd > 0)) {
        c.verdict = "seed noise unknown (no spread over the seeds)";
        return c;
    }
    c.z = (mean - published) / (sd * std::sqrt(1.0 + 1.0 / static_cast<double>(n)));
    c.verdict = fmt::format("{} seed noise (z = {:+.1f})", std::abs(*c.z) > 2 ? "beyond" : "within", *c.z);
    return c;
}

}  // namespace packlab
