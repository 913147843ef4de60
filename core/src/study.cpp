#include "packlab/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/scene.hpp"
#include "study_toml.hpp"

namespace fs = std::filesystem;

namespace packlab {

using namespace study_toml;

namespace {

// For folder names: the key's last part and the value, with nothing a path cannot hold.
std::string label_of(const std::vector<std::pair<std::string, std::string>>& values) {
    std::string label;
    for (const auto& [key, value] : values) {
        const auto dot = key.rfind('.');
        std::string part = (dot == std::string::npos ? key : key.substr(dot + 1)) + "=" + value;
        for (char& c : part)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '=' || c == '+'))
                c = '-';
        label += (label.empty() ? "" : "_") + part;
    }
    return label.empty() ? "base" : label;
}

// One [[figure]], checked against the study's keys and fits read before it.
StudyFigureSpec figure_spec(const toml::table& f, const Study& study, const std::string& path) {
    StudyFigureSpec spec;
    spec.line = line_of(f);
    const int line = spec.line;
    refuse_unknown(f, {"name", "title", "x", "y", "by", "inverse_y", "normalise", "fit", "log_x", "log_y", "series",
                       "where", "width", "height"},
                   path, "[[figure]]");
    auto text = [&](const char* key) {
        const toml::node* n = f.get(key);
        if (!n) return std::string();
        if (!n->is_string() || n->as_string()->get().empty())
            throw UserError(fmt::format("{}:{}: [[figure]] {} must be a non-empty string", path, line_of(*n), key));
        return n->as_string()->get();
    };
    auto flag = [&](const char* key) {
        const toml::node* n = f.get(key);
        if (n && !n->is_boolean())
            throw UserError(fmt::format("{}:{}: [[figure]] {} must be true or false", path, line_of(*n), key));
        return n && n->as_boolean()->get();
    };
    auto is_key = [&](const std::string& key) {
        return std::find(study.keys.begin(), study.keys.end(), key) != study.keys.end();
    };
    spec.name = text("name");
    if (spec.name.empty() || spec.name.find_first_of("/\\.") != std::string::npos)
        throw UserError(fmt::format("{}:{}: [[figure]] needs name = \"...\", a plain file name without extension "
                                    "(it becomes figures/NAME.png)", path, line));
    if (std::any_of(study.figures.begin(), study.figures.end(), [&](const auto& g) { return g.name == spec.name; }))
        throw UserError(fmt::format("{}:{}: [[figure]] name '{}' appears twice", path, line, spec.name));
    spec.title = text("title");
    spec.x = text("x");
    spec.y = text("y");
    spec.by = text("by");
    spec.normalise = text("normalise");
    spec.fit = text("fit");
    spec.series = text("series");
    spec.inverse_y = flag("inverse_y");
    spec.log_x = flag("log_x");
    spec.log_y = flag("log_y");
    for (const char* key : {"width", "height"})
        if (const toml::node* n = f.get(key)) {
            const auto v = n->value<std::int64_t>();
            if (!n->is_integer() || !v || *v < 16 || *v > 8192)
                throw UserError(fmt::format("{}:{}: [[figure]] {} must be an integer from 16 to 8192 (pixels)", path,
                                            line_of(*n), key));
            (std::string(key) == "width" ? spec.width : spec.height) = static_cast<int>(*v);
        }
    if (const toml::node* where = f.get("where")) {
        if (!where->is_table())
            throw UserError(fmt::format("{}:{}: [[figure]] where must be a table, e.g. where = "
                                        "{{\"protocol.volume_fraction\" = 0.4}}", path, line_of(*where)));
        for (const auto& a : assignments(*where->as_table(), path, "[[figure]] where")) {
            if (!is_key(a.key))
                throw UserError(fmt::format("{}:{}: [[figure]] where key '{}' is not a key of the sweep or the points",
                                            path, a.line, a.key));
            spec.where.emplace_back(a.key, a.value);
        }
    }
    if (!spec.series.empty()) {
        const auto slash = spec.series.find('/');
        if (slash == std::string::npos || slash == 0 || slash + 1 == spec.series.size())
            throw UserError(fmt::format("{}:{}: [[figure]] series = \"{}\" must be \"METRIC/SERIES\", e.g. "
                                        "\"pore_size/exclusion_probability\"", path, line, spec.series));
        for (const auto& [key, given] : {std::pair<const char*, bool>{"x", !spec.x.empty()}, {"y", !spec.y.empty()},
                                         {"by", !spec.by.empty()}, {"fit", !spec.fit.empty()},
                                         {"inverse_y", f.get("inverse_y") != nullptr},
                                         {"normalise", !spec.normalise.empty()}, {"log_x", f.get("log_x") != nullptr},
                                         {"log_y", f.get("log_y") != nullptr}})
            if (given)
                throw UserError(fmt::format("{}:{}: [[figure]] {} is for figures of scalars (x and y), not with "
                                            "series: a series is drawn with its own axes and fits", path, line, key));
        return spec;
    }
    if (spec.x.empty() || spec.y.empty())
        throw UserError(fmt::format("{}:{}: [[figure]] needs x = \"...\" and y = \"...\" (scalars over the points) "
                                    "or series = \"METRIC/SERIES\"", path, line));
    if (!spec.by.empty() && !is_key(spec.by))
        throw UserError(fmt::format("{}:{}: [[figure]] by = \"{}\" is not a key of the sweep or the points", path,
                                    line, spec.by));
    if (!spec.normalise.empty() && spec.normalise != "max")
        throw UserError(fmt::format("{}:{}: [[figure]] normalise = \"{}\": allowed \"max\" (each curve divided by "
                                    "its largest y)", path, line, printable_excerpt(spec.normalise)));
    if (!spec.fit.empty()) {
        const auto it = std::find_if(study.fits.begin(), study.fits.end(), [&](const auto& g) { return g.name == spec.fit; });
        if (it == study.fits.end())
            throw UserError(fmt::format("{}:{}: [[figure]] fit = \"{}\" is no [[fit]] of the study (a [[fit]] is "
                                        "declared before the figures that draw it)", path, line, spec.fit));
        // The fit's curves must be this figure's: a_extremes' lines are a against its `by` (Phi_S).
        const bool extremes = it->model == "a_extremes";
        const std::string fit_x = extremes ? it->by : it->x;
        const bool fit_inverse = it->inverse_y || it->model == "inverse_k_law";
        const bool same = fit_x == spec.x && it->y == spec.y && (extremes || fit_inverse == spec.inverse_y) &&
                          (extremes || it->by == spec.by);
        if (!same)
            throw UserError(fmt::format("{}:{}: [[figure]] fit = \"{}\" relates {}{} to {}{}; the figure plots {}{} "
                                        "against {}{}", path, line, spec.fit, fit_inverse && !extremes ? "1/" : "",
                                        it->y, fit_x, extremes || it->by.empty() ? "" : " by " + it->by,
                                        spec.inverse_y ? "1/" : "", spec.y, spec.x,
                                        spec.by.empty() ? "" : " by " + spec.by));
    }
    return spec;
}

}  // namespace

std::vector<StudyRun> Study::runs() const {
    std::vector<StudyRun> out;
    for (std::size_t p = 0; p < points.size(); ++p)
        for (const auto seed : seeds) {
            StudyRun r;
            r.point = p;
            r.seed = seed;
            r.folder = fmt::format("runs/{}-s{}", points[p].label, seed);
            for (const auto& [key, value] : points[p].values) r.overrides.push_back(key + "=" + value);
            for (const auto& key : seed_keys) r.overrides.push_back(fmt::format("{}={}", key, seed));
            out.push_back(std::move(r));
        }
    return out;
}

Study load_study(const std::string& path, const Registry* registry, const std::string& scene_path,
                 const std::string& reference_path) {
    std::error_code ec;
    if (fs::is_directory(path, ec))
        throw UserError(fmt::format("{}: is a folder, not a study file{}", path,
                                    fs::is_regular_file(fs::path(path) / "study.toml", ec)
                                        ? fmt::format(" (it holds a study: to continue it, packlab study --resume {})", path)
                                        : std::string()));
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        if (!fs::exists(path, ec)) throw UserError(fmt::format("{}: no such study file", path));
        throw UserError(fmt::format("{}:{}:{}: not valid TOML: {}", path, e.source().begin.line,
                                    e.source().begin.column, e.description()));
    }
    refuse_unknown(root, {"study", "sweep", "points", "fit", "table", "figure"}, path, "the study file");
    const toml::table* head = root["study"].as_table();
    if (!head) throw UserError(fmt::format("{}: needs a [study] table with scene = \"...\" and seeds = [...]", path));
    refuse_unknown(*head, {"name", "scene", "seeds", "reference"}, path, "[study]");

    Study study;
    study.path = path;
    study.name = head->get("name") ? head->get("name")->value_or(std::string()) : fs::path(path).stem().string();
    if (study.name.empty())
        throw UserError(fmt::format("{}:{}: [study] name must be a non-empty string", path, line_of(*head->get("name"))));
    const toml::node* scene = head->get("scene");
    if (!scene || !scene->is_string())
        throw UserError(fmt::format("{}:{}: [study] needs scene = \"...\": the base scene, relative to the study file",
                                    path, line_of(*head)));
    study.scene_path = !scene_path.empty()
                           ? scene_path
                           : (fs::path(path).parent_path() / scene->as_string()->get()).lexically_normal().string();
    if (!fs::is_regular_file(study.scene_path, ec))
        throw UserError(fmt::format("{}:{}: [study] scene: {} is not a file", path, line_of(*scene), study.scene_path));
    if (const toml::node* reference = head->get("reference")) {
        if (!reference->is_string())
            throw UserError(fmt::format("{}:{}: [study] reference must be a file name (published values to compare "
                                        "with, relative to the study file)", path, line_of(*reference)));
        const std::string file =
            !reference_path.empty()
                ? reference_path
                : (fs::path(path).parent_path() / reference->as_string()->get()).lexically_normal().string();
        if (!fs::is_regular_file(file, ec))
            throw UserError(fmt::format("{}:{}: [study] reference: {} is not a file", path, line_of(*reference), file));
        study.reference = load_study_reference(file);
    }
    const toml::node* seeds = head->get("seeds");
    const toml::array* seed_list = seeds ? seeds->as_array() : nullptr;
    if (!seed_list || seed_list->empty())
        throw UserError(fmt::format("{}:{}: [study] needs seeds = [1, 2, ...] (one run per seed and point)", path,
                                    line_of(seeds ? *seeds : static_cast<const toml::node&>(*head))));
    for (const auto& s : *seed_list) {
        const auto v = s.value<std::int64_t>();
        if (!s.is_integer() || !v || *v < 0)
            throw UserError(fmt::format("{}:{}: [study] seeds must be integers >= 0", path, line_of(s)));
        if (std::find(study.seeds.begin(), study.seeds.end(), *v) != study.seeds.end())
            throw UserError(fmt::format("{}:{}: [study] seed {} appears twice", path, line_of(s), *v));
        study.seeds.push_back(*v);
    }

    std::map<std::string, int> line_of_key;  // where each key was given, for the messages
    auto note_key = [&](const std::string& key, int line) {
        if (std::find(study.keys.begin(), study.keys.end(), key) == study.keys.end()) study.keys.push_back(key);
        line_of_key.emplace(key, line);
    };
    std::vector<std::pair<std::vector<std::pair<std::string, std::string>>, int>> points;  // values, line

    if (const toml::node* sweep_node = root.get("sweep")) {
        const toml::table* sweep = sweep_node->as_table();
        if (!sweep) throw UserError(fmt::format("{}:{}: [sweep] must be a table", path, line_of(*sweep_node)));
        std::vector<std::pair<std::string, std::vector<std::string>>> axes;
        std::vector<std::vector<Located>> excepts;
        // In the file's order (toml++ iterates a table sorted by key): the first key varies slowest.
        std::vector<std::pair<std::string, const toml::node*>> entries;
        for (const auto& [k, node] : *sweep) entries.emplace_back(std::string(k.str()), &node);
        std::stable_sort(entries.begin(), entries.end(),
                         [](const auto& x, const auto& y) { return line_of(*x.second) < line_of(*y.second); });
        for (const auto& [key, node_ptr] : entries) {
            const toml::node& node = *node_ptr;
            if (key == "except") {
                for (const auto& t : tables_of(node, "sweep.except", path)) excepts.push_back(assignments(*t.as_table(), path, "[[sweep.except]]"));
                continue;
            }
            if (key.find('.') == std::string::npos)
                throw UserError(fmt::format("{}:{}: [sweep] key '{}' must name a scene value as \"section.key\", e.g. "
                                            "\"protocol.n_void\" (quoted)", path, line_of(node), printable_excerpt(key)));
            const toml::array* values = node.as_array();
            if (!values || values->empty())
                throw UserError(fmt::format("{}:{}: [sweep] \"{}\" must be a non-empty list of values", path,
                                            line_of(node), key));
            std::vector<std::string> literals;
            for (const auto& v : *values) {
                std::string l = literal(v, fmt::format("{}:{}: [sweep] \"{}\"", path, line_of(v), key));
                if (std::find(literals.begin(), literals.end(), l) != literals.end())
                    throw UserError(fmt::format("{}:{}: [sweep] \"{}\" lists {} twice", path, line_of(v), key, l));
                literals.push_back(std::move(l));
            }
            note_key(key, line_of(node));
            axes.emplace_back(key, std::move(literals));
        }
        for (const auto& e : excepts)
            for (const auto& a : e)
                if (std::none_of(axes.begin(), axes.end(), [&](const auto& axis) { return axis.first == a.key; }))
                    throw UserError(fmt::format("{}:{}: [[sweep.except]] key '{}' is not swept", path, a.line, a.key));
        // The product, the first key varying slowest.
        if (!axes.empty()) {
            std::vector<std::size_t> at(axes.size(), 0);
            while (true) {
                std::vector<std::pair<std::string, std::string>> values;
                for (std::size_t k = 0; k < axes.size(); ++k) values.emplace_back(axes[k].first, axes[k].second[at[k]]);
                const bool skipped = std::any_of(excepts.begin(), excepts.end(), [&](const std::vector<Located>& e) {
                    return std::all_of(e.begin(), e.end(), [&](const Located& a) {
                        return std::find(values.begin(), values.end(), std::make_pair(a.key, a.value)) != values.end();
                    });
                });
                if (!skipped) points.emplace_back(std::move(values), line_of(*sweep_node));
                std::size_t k = axes.size();
                while (k > 0 && ++at[k - 1] == axes[k - 1].second.size()) at[--k] = 0;
                if (k == 0) break;
            }
        }
    }
    if (const toml::node* list_node = root.get("points")) {
        for (const auto& t : tables_of(*list_node, "points", path)) {
            std::vector<std::pair<std::string, std::string>> values;
            for (const auto& a : assignments(*t.as_table(), path, "[[points]]")) {
                note_key(a.key, a.line);
                values.emplace_back(a.key, a.value);
            }
            points.emplace_back(std::move(values), line_of(t));
        }
    }
    if (const toml::node* fit_node = root.get("fit")) {
        for (const auto& t : tables_of(*fit_node, "fit", path)) {
            const toml::table& f = *t.as_table();
            refuse_unknown(f, {"name", "model", "x", "y", "by", "inverse_y"}, path, "[[fit]]");
            auto text = [&](const char* key, bool required) {
                const toml::node* n = f.get(key);
                if (!n) {
                    if (required)
                        throw UserError(fmt::format("{}:{}: [[fit]] needs {} = \"...\"", path, line_of(f), key));
                    return std::string();
                }
                if (!n->is_string())
                    throw UserError(fmt::format("{}:{}: [[fit]] {} must be a string", path, line_of(*n), key));
                return n->as_string()->get();
            };
            StudyFitSpec spec;
            spec.name = text("name", true);
            spec.model = text("model", true);
            spec.x = text("x", true);
            spec.y = text("y", true);
            spec.by = text("by", false);
            if (const toml::node* inv = f.get("inverse_y")) {
                if (!inv->is_boolean())
                    throw UserError(fmt::format("{}:{}: [[fit]] inverse_y must be true or false", path, line_of(*inv)));
                spec.inverse_y = inv->as_boolean()->get();
            }
            const int line = line_of(f);
            if (spec.model != "line" && spec.model != "inverse_k_law" && spec.model != "a_extremes")
                throw UserError(fmt::format("{}:{}: [[fit]] model '{}': allowed line, inverse_k_law, a_extremes", path,
                                            line, printable_excerpt(spec.model)));
            if (spec.inverse_y && spec.model != "line")
                throw UserError(fmt::format("{}:{}: [[fit]] inverse_y is for model = \"line\" (inverse_k_law fits 1/y "
                                            "already)", path, line));
            if (spec.model == "a_extremes" && spec.by.empty())
                throw UserError(fmt::format("{}:{}: [[fit]] a_extremes needs by = \"...\": the key whose values are "
                                            "the volume fractions (e.g. \"protocol.volume_fraction\")", path, line));
            if (!spec.by.empty() && std::find(study.keys.begin(), study.keys.end(), spec.by) == study.keys.end())
                throw UserError(fmt::format("{}:{}: [[fit]] by = \"{}\" is not a key of the sweep or the points", path,
                                            line, spec.by));
            if (std::any_of(study.fits.begin(), study.fits.end(), [&](const auto& g) { return g.name == spec.name; }))
                throw UserError(fmt::format("{}:{}: [[fit]] name '{}' appears twice", path, line, spec.name));
            study.fits.push_back(std::move(spec));
        }
    }
    if (const toml::node* table_node = root.get("table")) {
        for (const auto& t : tables_of(*table_node, "table", path)) {
            const toml::table& f = *t.as_table();
            const int line = line_of(f);
            refuse_unknown(f, {"name", "rows", "where", "columns"}, path, "[[table]]");
            StudyTableSpec spec;
            const auto name = f["name"].value<std::string>();
            const auto rows = f["rows"].value<std::string>();
            if (!name || name->empty() || name->find('/') != std::string::npos || name->find('.') != std::string::npos)
                throw UserError(fmt::format("{}:{}: [[table]] needs name = \"...\", a plain file name without extension",
                                            path, line));
            if (!rows) throw UserError(fmt::format("{}:{}: [[table]] needs rows = \"section.key\"", path, line));
            spec.name = *name;
            spec.rows = *rows;
            if (std::find(study.keys.begin(), study.keys.end(), spec.rows) == study.keys.end())
                throw UserError(fmt::format("{}:{}: [[table]] rows = \"{}\" is not a key of the sweep or the points", path,
                                            line, spec.rows));
            if (const toml::node* where = f.get("where")) {
                if (!where->is_table())
                    throw UserError(fmt::format("{}:{}: [[table]] where must be a table, e.g. where = "
                                                "{{\"protocol.volume_fraction\" = 0.4}}", path, line_of(*where)));
                for (const auto& a : assignments(*where->as_table(), path, "[[table]] where"))
                    spec.where.emplace_back(a.key, a.value);
            }
            const toml::array* columns = f["columns"].as_array();
            if (!columns || columns->empty())
                throw UserError(fmt::format("{}:{}: [[table]] needs columns = [\"METRIC.NAME\", ...]", path, line));
            for (const auto& c : *columns) {
                if (!c.is_string())
                    throw UserError(fmt::format("{}:{}: [[table]] columns must be strings", path, line_of(c)));
                spec.columns.push_back(c.as_string()->get());
            }
            if (std::any_of(study.tables.begin(), study.tables.end(), [&](const auto& g) { return g.name == spec.name; }))
                throw UserError(fmt::format("{}:{}: [[table]] name '{}' appears twice", path, line, spec.name));
            study.tables.push_back(std::move(spec));
        }
    }
    if (const toml::node* figure_node = root.get("figure"))
        for (const auto& t : tables_of(*figure_node, "figure", path))
            study.figures.push_back(figure_spec(*t.as_table(), study, path));
    if (points.empty())
        throw UserError(fmt::format("{}: the study has no points: give a [sweep] of \"section.key\" = [values] or "
                                    "[[points]] tables (every point of the product may have been skipped by "
                                    "[[sweep.except]])", path));
    // Folder names carry only the keys whose value differs between points: a key swept over one
    // value is the same for every run and would only lengthen every name.
    std::set<std::string> varying;
    for (const auto& key : study.keys) {
        std::set<std::string> seen;
        for (const auto& pt : points) {
            const auto it = std::find_if(pt.first.begin(), pt.first.end(), [&](const auto& kv) { return kv.first == key; });
            seen.insert(it == pt.first.end() ? std::string("(base)") : it->second);
        }
        if (seen.size() > 1) varying.insert(key);
    }
    for (auto& [values, line] : points) {
        SweepPoint p;
        p.values = std::move(values);
        std::vector<std::pair<std::string, std::string>> named;
        for (const auto& kv : p.values)
            if (varying.count(kv.first)) named.push_back(kv);
        p.label = label_of(named);
        const bool twice = std::any_of(study.points.begin(), study.points.end(),
                                       [&](const SweepPoint& q) { return q.label == p.label; });
        if (twice) throw UserError(fmt::format("{}:{}: the point {} appears twice", path, line, p.label));
        study.points.push_back(std::move(p));
    }

    if (registry) {
        // The base scene decides the seed keys; then every run's scene is loaded as it will run.
        const Scene base = load_scene(study.scene_path, {}, registry);
        if (!base.protocol_name.empty())
            if (const ComponentInfo* c = registry->find(ComponentKind::protocol, base.protocol_name))
                if (c->schema.find("seed")) study.seed_keys.push_back("protocol.seed");
        for (const auto& run : study.runs()) {
            try {
                load_scene(study.scene_path, run.overrides, registry);
            } catch (const UserError& e) {
                // Name the study's line of the first key the message mentions, else the point's.
                int line = 0;
                for (const auto& [key, value] : study.points[run.point].values)
                    if (line == 0 && std::string(e.what()).find(key) != std::string::npos) line = line_of_key[key];
                throw UserError(line > 0 ? fmt::format("{}:{}: {}", path, line, e.what())
                                         : fmt::format("{}: point {}: {}", path, study.points[run.point].label, e.what()));
            }
        }
    }
    return study;
}

}  // namespace packlab
