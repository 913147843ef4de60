// Reading the study file's TOML (study.cpp) and its reference file (study_reference.cpp) the same
// way: values as the literals `--set` takes, "section.key" assignments in the file's order, and
// one-line errors naming the file and line.
#pragma once
#include <set>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace packlab::study_toml {

int line_of(const toml::node& node);

// A scalar as the TOML literal `--set` takes: 1000, 0.4, "text", true. Numbers in their shortest
// exact form (0.4, not 0.40000000000000002), so that 0.40 and 0.4 match. UserError (prefixed
// with `where`) for a table, an array or a date.
std::string literal(const toml::node& node, const std::string& where);

struct Located {
    std::string key, value;
    int line = 0;
};

// A table of "section.key" = value (as in [[sweep.except]], [[points]], where = {...}), in the
// file's order. UserError for a key without a section.
std::vector<Located> assignments(const toml::table& t, const std::string& path, const std::string& what);

// A key written as [[NAME]] tables: its array, or a UserError naming the line.
const toml::array& tables_of(const toml::node& node, const std::string& name, const std::string& path);

// UserError naming the first key of `t` not in `allowed` (with the list of those allowed).
void refuse_unknown(const toml::table& t, const std::set<std::string>& allowed, const std::string& path,
                    const std::string& where);

}  // namespace packlab::study_toml
