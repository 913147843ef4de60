// Scene loading: TOML -> validated components -> Scene (SI) -> EngineConfig (reduced units).
#include "packlab/scene.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "packlab/error.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene_run.hpp"

namespace packlab {

namespace {

Param real(std::string name, double def, std::string unit, std::string doc, std::optional<double> min = {},
           std::optional<double> max = {}, bool min_excl = false, bool max_excl = false) {
    return real_param(std::move(name), def, std::move(unit), std::move(doc), min, max, min_excl, max_excl);
}
Param required_real(std::string name, std::string unit, std::string doc, double min, bool min_excl) {
    return real_param(std::move(name), std::nullopt, std::move(unit), std::move(doc), min, {}, min_excl);
}
Param integer(std::string name, std::int64_t def, std::string doc, std::optional<double> min = {}) {
    return integer_param(std::move(name), def, std::move(doc), min);
}
Param text(std::string name, std::optional<std::string> def, std::string doc, std::vector<std::string> choices = {}) {
    return string_param(std::move(name), std::move(def), std::move(doc), std::move(choices));
}
Param boolean(std::string name, bool def, std::string doc) { return boolean_param(std::move(name), def, std::move(doc)); }

// Largest volume fraction of equal spheres (FCC, pi / sqrt(18)): no packing can exceed it.
constexpr double max_volume_fraction = 0.7404804896930610;

std::vector<Schema> make_schemas() {
    std::vector<Schema> s;
    s.emplace_back("scene", "Run-wide settings.");
    s.back().add(text("name", std::string(""), "a label for the run"))
        .add(integer("seed", 1, "seed of every random stream of the run", 0))
        .add(integer("threads", 0, "OpenMP threads; 0 = all cores (results are bit-identical for any count)", 0));
    s.emplace_back("box", "The periodic cubic box. Give edge, or volume_fraction of the placed particles, or neither when [start] packing gives the box.");
    // Defaults on the exclusive bound 0 mean "not given": 0 itself cannot be written.
    s.back().add(real("edge", 0, "m", "box edge; default (not given): from volume_fraction or the start packing", 0.0,
                      {}, true))
        .add(real("volume_fraction", 0, "1", "solid volume fraction of the placed particles at full radius; default "
                  "(not given): use edge", 0.0, max_volume_fraction, true));
    s.emplace_back("species", "A kind of particle ([[species]], one table each; the first sets the reduced units).");
    s.back().add(text("name", std::nullopt, "the species name, used by [[contact]] between"))
        .add(required_real("radius", "m", "particle radius", 0.0, true))
        .add(required_real("density", "kg/m^3", "material density", 0.0, true))
        .add(required_real("normal_stiffness", "N/m", "normal stiffness k_n of one particle (a contact uses k_i k_j / (k_i + k_j))", 0.0, true))
        .add(real("shear_stiffness", 0, "N/m", "shear stiffness k_s (used only with friction)", 0.0))
        .add(integer("count", 0, "particles of this species to place at random", 0));
    s.emplace_back("contact", "A contact law between two species ([[contact]]); pairs without one never interact.");
    {
        Param between;
        between.name = "between"; between.type = ParamType::string_list;
        between.doc = "the two species names, e.g. [\"structural\", \"void\"]";
        s.back().add(between)
            .add(real("friction", 0, "1", "Coulomb friction coefficient mu; > 0 with shear stiffness builds shear springs", 0.0))
            .add(real("viscous_normal", 0, "1/s", "normal viscous damping gamma_n: F = -gamma_n m_eff v_n", 0.0));
    }
    s.emplace_back("damping", "Damping of the particle motion.");
    s.back().add(real("local", 0.7, "1", "PFC local damping alpha: F -= alpha |F| sign(v) per component", 0.0, 1.0, false, true))
        .add(real("viscous", 0, "1/s", "global viscous damping c: F -= c m v", 0.0));
    s.emplace_back("integrator", "Central differences (leapfrog) and the neighbour list.");
    s.back().add(real("safety", 0.2, "1", "time step = safety x min over pair types of sqrt(m_eff / K_n)", 0.0, 1.0, true))
        .add(real("time_step", 0, "s", "fixed time step; 0 = automatic", 0.0))
        .add(real("skin", 0.2, "r_S", "Verlet skin in units of the first species' radius", 0.0, {}, true))
        .add(boolean("sort", true, "sort particles by cell at each neighbour rebuild (speed only)"))
        // Measured on 2 cores (OMP_WAIT_POLICY=passive, as packlab sets it), scenes/quick.toml at
        // 2000 steps per cycle: 2000 particles took the same time on 1 and 2 threads, 4000 ran
        // 1.6x faster on 2, and 108 particles took 11x longer on 2 (1e6 undamped steps).
        .add(integer("parallel_threshold", 2000,
                     "below this many particles the engine runs on one thread (speed only: results are "
                     "bit-identical for any thread count); 0 = always on every thread", 0));
    s.emplace_back("start", "Where the particles come from: a packing file, or random placement.");
    s.back().add(text("packing", std::string(""), "packing file to start from (relative to the scene file); empty = random placement"))
        .add(real("box_edge", 0, "file length unit", "box edge for a plain x y z r file", 0.0))
        .add(real("length_unit", 1.0, "m", "metres per length unit of the packing file", 0.0, {}, true))
        .add(real("radius_scale", 1.0, "1", "place at this fraction of the radius; radii grow to full before relaxing", 0.0, 1.0, true));
    s.emplace_back("relax", "The relaxation stage: damped DEM until a step count or a criterion.");
    s.back().add(integer("steps", 10000, "largest number of steps", 0))
        .add(real("kinetic_energy_tol", 0, "k_n,S r_S^2", "stop when the mean kinetic energy per particle falls below this; 0 = off", 0.0))
        .add(real("unbalanced_force_tol", 0, "1", "stop when mean |F_i| / mean contact force falls below this; 0 = off", 0.0))
        .add(integer("check_every", 100, "steps between criterion checks", 1))
        .add(integer("log_every", 1000, "steps between log rows and progress lines", 1));
    s.emplace_back("output", "What the run writes.");
    {
        Param formats;
        formats.name = "formats"; formats.type = ParamType::string_list;
        formats.default_value = std::vector<std::string>{"native"};
        formats.choices = {"native", "lammps", "xyz", "xyzr", vtk_output_format};
        formats.doc = "packing formats to write; \"vtk\" adds NAME.vtp (VTK PolyData for ParaView, with the metrics' "
                      "per-particle series)";
        s.back().add(formats).add(text("name", std::string("packing"), "base name of the packing files"));
    }
    return s;
}

const Schema& schema(const std::string& component) {
    for (const auto& s : scene_schemas())
        if (s.component() == component) return s;
    throw std::logic_error("no scene schema " + component);
}

// One table of the normalised scene: its header, any extra lines, then key = value lines.
void emit_table(std::ostream& out, const std::string& header, const ParamSet& set, const std::string& extra = "") {
    out << header << "\n" << extra;
    for (const auto& [k, v] : set.values()) out << k << " = " << format_value(v) << "\n";
    out << "\n";
}

int line_of(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

const Schema& protocol_schema(const Registry* registry, const std::string& name, const std::string& where) {
    if (!registry) throw UserError(fmt::format("{}: [protocol] needs the plugin registry (no plugins loaded)", where));
    try {
        return registry->require(ComponentKind::protocol, name).schema;
    } catch (const UserError& e) {
        throw UserError(fmt::format("{}: {}", where, e.what()));
    }
}

void apply_override(toml::table& root, const std::string& assignment, const Registry* registry) {
    toml::table single;  // {KEY: value}, the last part of the key path
    const std::vector<std::string> path = parse_assignment(assignment, single);
    const std::string key = fmt::format("{}", fmt::join(path, "."));
    const toml::node& value = *single.get(path.back());
    // Check the override on its own first, so a mistake is reported against --set, not the file.
    const std::string where = "--set " + key;
    {
        const auto& schemas = scene_schemas();
        const auto found = std::find_if(schemas.begin(), schemas.end(),
                                        [&](const Schema& s) { return s.component() == path.front(); });
        // Every section's keys are plain values: a deeper path names a table that is not there.
        const auto too_deep = [&](const std::string& section) {
            return UserError(fmt::format("{}: the key path is too deep: '{}' is not a table in [{}], whose keys are "
                                         "plain values; expected {}.KEY=VALUE", where, path[1], section, section));
        };
        if (path.size() < 2)
            throw UserError(fmt::format("{}: expected SECTION.KEY=VALUE, e.g. relax.steps=500 or protocol.n_void=500",
                                        where));
        if (path.front() == "protocol") {
            if (path.size() != 2) throw too_deep("protocol");
            if (path[1] != "name") {
                const toml::node* name = root["protocol"]["name"].node();
                if (!name || !name->is_string())
                    throw UserError(fmt::format("{}: the scene has no [protocol] name", where));
                protocol_schema(registry, name->as_string()->get(), where).validate(single, where, "[protocol]");
            }
        } else if (path.front() == "metric") {
            throw UserError(fmt::format("{}: arrays of tables such as [[metric]] cannot be overridden; edit the scene",
                                        where));
        } else if (found == schemas.end()) {
            std::vector<std::string> names;
            for (const auto& s : schemas) names.push_back(s.component());
            throw UserError(fmt::format("{}: unknown section '{}'; allowed: {}", where, path.front(),
                                        fmt::join(names, ", ")));
        }
        else if (found->component() == "species" || found->component() == "contact")
            throw UserError(fmt::format("{}: arrays of tables such as [[{}]] cannot be overridden; edit the scene",
                                        where, found->component()));
        else if (path.size() != 2)
            throw too_deep(path.front());
        else {
            found->validate(single, where, fmt::format("[{}]", path.front()));
        }
    }
    toml::table* table = &root;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        toml::node* next = table->get(path[k]);
        if (!next) {
            table->insert(path[k], toml::table{});
            next = table->get(path[k]);
        }
        if (!next->is_table())
            throw UserError(fmt::format("--set {}: '{}' is not a table in the scene (arrays of tables such as "
                                        "[[species]] cannot be overridden)", key, path[k]));
        table = next->as_table();
    }
    table->insert_or_assign(path.back(), value);
}

// A .vtp is written only, never read: a run folder must still hold a packing that a resume, the
// GUI and `packlab analyze` can read.
void require_packing_beside_vtk(const Scene& scene, const std::string& path) {
    const auto& f = scene.output_formats;
    if (std::find(f.begin(), f.end(), vtk_output_format) != f.end() &&
        std::all_of(f.begin(), f.end(), [](const std::string& x) { return x == vtk_output_format; }))
        throw UserError(fmt::format("{}: [output] formats = [\"vtk\"]: the .vtp is written beside a packing file, not "
                                    "instead of one (packlab cannot read a .vtp back); add one of \"native\", "
                                    "\"lammps\", \"xyz\", \"xyzr\"", path));
}

}  // namespace

std::string vtk_output_path(const Scene& scene, const std::string& out_dir) {
    const auto& f = scene.output_formats;
    if (std::find(f.begin(), f.end(), vtk_output_format) == f.end()) return {};
    return (std::filesystem::path(out_dir) / (scene.output_name + ".vtp")).string();
}

std::string vtk_output_not_written(const std::string& vtp, const std::string& why, const std::string& out_dir) {
    return fmt::format("[output] formats \"vtk\": {} was not written: {}; the run's other outputs in {} are complete",
                       vtp, why, out_dir);
}

std::vector<std::string> parse_assignment(const std::string& assignment, toml::table& into) {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UserError(fmt::format("--set '{}': expected KEY=VALUE, e.g. relax.steps=500", assignment));
    std::string key = assignment.substr(0, eq);
    const std::string value = assignment.substr(eq + 1);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    toml::table parsed;
    try {
        parsed = toml::parse("value = " + value, std::string_view{"--set " + key});
    } catch (const toml::parse_error& e) {
        throw UserError(fmt::format("--set {}: '{}' is not a TOML value ({}); quote strings: key='\"text\"'", key,
                                    value, e.description()));
    }
    std::vector<std::string> path;
    std::stringstream parts(key);
    for (std::string part; std::getline(parts, part, '.');) path.push_back(part);
    if (path.empty()) throw UserError(fmt::format("--set '{}': expected KEY=VALUE, e.g. relax.steps=500", assignment));
    into.insert_or_assign(path.back(), *parsed.get("value"));
    return path;
}

const std::vector<Schema>& scene_schemas() {
    static const std::vector<Schema> schemas = make_schemas();
    return schemas;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides, const Registry* registry) {
    // A folder reads as an empty file, which would be reported as a scene without species.
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
        const bool holds_run = std::filesystem::is_regular_file(std::filesystem::path(path) / resume_scene_file, ec);
        throw UserError(fmt::format("{}: is a folder, not a scene file{}", path,
                                    holds_run ? fmt::format(" (it holds a packlab run: to continue it, packlab run "
                                                            "--resume {})", path)
                                              : std::string("; give the scene's .toml file")));
    }
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        const auto& where = e.source().begin;
        if (!std::filesystem::exists(path)) throw UserError(fmt::format("{}: no such scene file", path));
        throw UserError(fmt::format("{}:{}:{}: not valid TOML: {}", path, where.line, where.column, e.description()));
    }
    for (const auto& o : overrides) apply_override(root, o, registry);

    static const std::vector<std::string> sections = {"scene", "box", "species", "contact", "damping",
                                                      "integrator", "start", "relax", "output", "protocol", "metric"};
    for (auto&& [key, node] : root) {
        const std::string k(key.str());
        if (std::find(sections.begin(), sections.end(), k) == sections.end())
            throw UserError(fmt::format("{}:{}: unknown section '{}'; allowed: {}", path, line_of(node), printable_excerpt(k),
                                        fmt::join(sections, ", ")));
        const bool array = (k == "species" || k == "contact" || k == "metric");
        if (array && !node.is_array_of_tables())
            throw UserError(fmt::format("{}:{}: '{}' must be written as [[{}]] tables", path, line_of(node), k, k));
        if (!array && !node.is_table())
            throw UserError(fmt::format("{}:{}: '{}' must be a table, written [{}]", path, line_of(node), k, k));
    }
    auto table_or_empty = [&](const char* name) -> const toml::table& {
        static const toml::table empty;
        const toml::table* t = root[name].as_table();
        return t ? *t : empty;
    };
    auto section = [&](const char* name) { return schema(name).validate(table_or_empty(name), path, fmt::format("[{}]", name)); };

    Scene scene;
    scene.path = path;
    const ParamSet meta = section("scene");
    scene.name = meta.string("name");
    scene.seed = static_cast<std::uint64_t>(meta.integer("seed"));
    scene.threads = static_cast<int>(meta.integer("threads"));

    // [[metric]] tables: the metrics to compute on the final packing, each validated now.
    std::string metrics_normalised;
    if (const toml::array* metrics = root["metric"].as_array()) {
        for (std::size_t k = 0; k < metrics->size(); ++k) {
            const toml::table& t = *(*metrics)[k].as_table();
            const toml::node* name = t.get("name");
            if (!name || !name->is_string())
                throw UserError(fmt::format("{}:{}: [[metric]] #{} needs name = \"...\" (the metric to compute)", path,
                                            line_of(t), k + 1));
            const std::string metric = name->as_string()->get();
            if (!registry)
                throw UserError(fmt::format("{}:{}: [[metric]] needs the plugin registry (no plugins loaded)", path,
                                            line_of(*name)));
            const ComponentInfo* info = nullptr;
            try {
                info = &registry->require(ComponentKind::metric, metric);
            } catch (const UserError& e) {
                throw UserError(fmt::format("{}:{}: {}", path, line_of(*name), e.what()));
            }
            // Validated in place, 'name' skipped: a copy of a toml++ table loses its source lines.
            scene.metrics.push_back(
                {metric, info->schema.validate(t, path, fmt::format("[[metric]] #{}", k + 1), {"name"})});
            std::ostringstream m;
            emit_table(m, "[[metric]]", scene.metrics.back().params, fmt::format("name = {}\n", format_value(metric)));
            metrics_normalised += m.str();
        }
    }

    if (const toml::table* protocol = root["protocol"].as_table()) {
        // A protocol defines its own particles and stages: the plain job's sections do not apply.
        for (const char* plain : {"species", "contact", "box", "start", "relax"})
            if (const toml::node* n = root[plain].node())
                throw UserError(fmt::format("{}:{}: [{}] is not used when the scene runs a [protocol] (it defines its "
                                            "own particles and stages); remove it", path, line_of(*n), plain));
        const toml::node* name = protocol->get("name");
        if (!name || !name->is_string())
            throw UserError(fmt::format("{}:{}: [protocol] needs name = \"...\" (the protocol to run)", path,
                                        line_of(*protocol)));
        scene.protocol_name = name->as_string()->get();
        const std::string where = fmt::format("{}:{}", path, line_of(*name));
        // Validated in place, 'name' skipped: a copy of a toml++ table loses its source lines, and
        // the messages their line numbers.
        scene.protocol =
            protocol_schema(registry, scene.protocol_name, where).validate(*protocol, path, "[protocol]", {"name"});
        scene.damping = section("damping");
        scene.integrator = section("integrator");
        const ParamSet output = section("output");
        scene.output_formats = output.string_list("formats");
        scene.output_name = output.string("name");
        require_packing_beside_vtk(scene, path);
        std::ostringstream norm;
        norm << "# normalised scene: " << path << "\n";
        auto emit = [&](const std::string& header, const ParamSet& set, const std::string& extra = "") {
            emit_table(norm, header, set, extra);
        };
        emit("[scene]", meta);
        emit("[protocol]", scene.protocol, fmt::format("name = {}\n", format_value(scene.protocol_name)));
        emit("[damping]", scene.damping);
        emit("[integrator]", scene.integrator);
        emit("[output]", output);
        scene.normalised = norm.str() + metrics_normalised;
        return scene;
    }

    const toml::array* species = root["species"].as_array();
    if (!species || species->empty())
        throw UserError(fmt::format("{}: the scene defines no [[species]]; at least one is needed", path));
    std::set<std::string> names;
    for (std::size_t k = 0; k < species->size(); ++k) {
        const toml::table& t = *(*species)[k].as_table();
        const ParamSet p = schema("species").validate(t, path, fmt::format("[[species]] #{}", k + 1));
        SceneSpecies s{p.string("name"), p.real("radius"), p.real("density"), p.real("normal_stiffness"),
                       p.real("shear_stiffness"), p.integer("count")};
        if (!names.insert(s.name).second)
            throw UserError(fmt::format("{}:{}: [[species]] #{} repeats the name '{}'", path, line_of(t), k + 1, s.name));
        scene.species.push_back(s);
    }
    const SceneSpecies& ref = scene.species.front();
    scene.units = UnitSystem(ref.radius, sphere_mass(ref.radius, ref.density), ref.normal_stiffness);
    const UnitSystem& u = scene.units;

    EngineConfig& e = scene.engine;
    // Reduced values are ratios to the reference species (density: rho / (m_S / r_S^3) =
    // (rho / rho_S) * 3 / (4 pi)), so the reduced problem has the same bits whatever the SI scale.
    for (const auto& s : scene.species)
        e.species.push_back({s.name, s.radius / ref.radius, (s.density / ref.density) * (3.0 / (4.0 * pi)),
                             s.normal_stiffness / ref.normal_stiffness, s.shear_stiffness / ref.normal_stiffness});
    const int ns = static_cast<int>(scene.species.size());
    e.laws.assign(static_cast<std::size_t>(ns * ns), PairLaw{});
    auto species_index = [&](const std::string& name, const toml::node& where) {
        for (int k = 0; k < ns; ++k)
            if (scene.species[k].name == name) return k;
        std::vector<std::string> known;
        for (const auto& s : scene.species) known.push_back(s.name);
        throw UserError(fmt::format("{}:{}: [[contact]] names species '{}', which is not defined; defined: {}", path,
                                    line_of(where), name, fmt::join(known, ", ")));
    };
    const toml::array* contacts = root["contact"].as_array();
    if (!contacts || contacts->empty())
        throw UserError(fmt::format("{}: the scene defines no [[contact]]: particles would pass through each other. "
                                    "Add e.g. [[contact]] between = [\"{}\", \"{}\"]", path, ref.name, ref.name));
    for (std::size_t k = 0; k < contacts->size(); ++k) {
        const toml::table& t = *(*contacts)[k].as_table();
        const ParamSet p = schema("contact").validate(t, path, fmt::format("[[contact]] #{}", k + 1));
        const auto& between = p.string_list("between");
        const toml::node& where = t["between"].node() ? *t["between"].node() : static_cast<const toml::node&>(t);
        if (between.size() != 2)
            throw UserError(fmt::format("{}:{}: [[contact]] #{} 'between' must name exactly two species, got {}", path,
                                        line_of(where), k + 1, between.size()));
        const int a = species_index(between[0], where), b = species_index(between[1], where);
        if (e.law(a, b).present)
            throw UserError(fmt::format("{}:{}: [[contact]] #{} repeats the pair {}-{}", path, line_of(where), k + 1,
                                        between[0], between[1]));
        PairLaw law{true, p.real("friction"), p.real("viscous_normal") / u.rate()};
        e.law(a, b) = law;
        e.law(b, a) = law;
    }

    const ParamSet damping = scene.damping = section("damping");
    e.local_damping = damping.real("local");
    e.viscous_damping = damping.real("viscous") / u.rate();
    const ParamSet integ = scene.integrator = section("integrator");
    e.safety = integ.real("safety");
    e.fixed_time_step = integ.real("time_step") / u.time();
    e.skin = integ.real("skin");
    e.sort_spatially = integ.boolean("sort");
    e.parallel_threshold = integ.integer("parallel_threshold");

    const ParamSet start = section("start");
    scene.start_packing = start.string("packing");
    if (!scene.start_packing.empty() && std::filesystem::path(scene.start_packing).is_relative())
        scene.start_packing = (std::filesystem::path(path).parent_path() / scene.start_packing).lexically_normal().string();
    scene.start_box_edge = start.real("box_edge");
    scene.length_unit = start.real("length_unit");
    scene.radius_scale = start.real("radius_scale");

    if (!scene.start_packing.empty()) {
        scene.start = read_packing(scene.start_packing, scene.start_box_edge);
        for (const auto& q : scene.start.particles)
            if (q.species >= ns)
                throw UserError(fmt::format("{}: particle {} has species {} (0-based) but the scene {} defines only {} "
                                            "species", scene.start_packing, q.id, q.species, path, ns));
        scene.start.particles = std::vector<PackedParticle>();  // checked; initial_state reads them
    }

    const ParamSet box = section("box");
    scene.box_edge = box.real("edge");
    scene.volume_fraction = box.real("volume_fraction");
    std::int64_t to_place = 0;
    double placed_volume = 0.0;  // reduced units
    for (const auto& s : e.species) {
        const std::int64_t count = scene.species[static_cast<std::size_t>(&s - e.species.data())].count;
        to_place += count;
        placed_volume += static_cast<double>(count) * sphere_volume(s.radius);
    }
    // "FILE:LINE" of the [box] table, or just "FILE" when the scene has none.
    const std::string box_at = root["box"].node() ? fmt::format("{}:{}", path, line_of(*root["box"].node())) : path;
    if (scene.box_edge > 0 && scene.volume_fraction > 0)
        throw UserError(fmt::format("{}: [box] gives both edge and volume_fraction; give one", box_at));
    if (scene.volume_fraction > 0) {
        if (to_place == 0)
            throw UserError(fmt::format("{}: [box] volume_fraction needs particles to place ([[species]] count)",
                                        box_at));
        e.box_edge = std::cbrt(placed_volume / scene.volume_fraction);
        scene.box_edge = e.box_edge * u.length();
    } else {
        e.box_edge = scene.box_edge / u.length();
    }
    if (!scene.start_packing.empty()) {
        if (scene.volume_fraction > 0)
            throw UserError(fmt::format("{}: [box] volume_fraction cannot be used with [start] packing: the file "
                                        "gives the box", box_at));
        const double file_edge = scene.start.box_edge * scene.length_unit;
        if (scene.box_edge > 0 && std::fabs(scene.box_edge - file_edge) > 1e-9 * file_edge)
            throw UserError(fmt::format("{}: [box] edge = {} m disagrees with the box of {} ({} m); omit [box] "
                                        "to use the file's", box_at, scene.box_edge, scene.start_packing,
                                        file_edge));
        scene.box_edge = file_edge;
        e.box_edge = scene.start.box_edge * (scene.length_unit / u.length());
    } else {
        if (to_place == 0)
            throw UserError(fmt::format("{}: nothing to simulate: no [start] packing and every [[species]] count is 0", path));
        if (scene.box_edge <= 0)
            throw UserError(fmt::format("{}: the box is not defined: give [box] edge or volume_fraction", path));
        const double fraction = placed_volume / std::pow(e.box_edge, 3);
        if (fraction > max_volume_fraction)
            throw UserError(fmt::format("{}: [box] edge = {} m is too small: the particles would fill {:.3f} of "
                                        "the box, more than any sphere packing can ({:.4f}); enlarge edge or give "
                                        "volume_fraction instead", box_at, scene.box_edge, fraction,
                                        max_volume_fraction));
    }

    const ParamSet relax = section("relax");
    scene.relax_steps = relax.integer("steps");
    scene.kinetic_energy_tol = relax.real("kinetic_energy_tol");
    scene.unbalanced_force_tol = relax.real("unbalanced_force_tol");
    scene.check_every = relax.integer("check_every");
    scene.log_every = relax.integer("log_every");
    const ParamSet output = section("output");
    scene.output_formats = output.string_list("formats");
    scene.output_name = output.string("name");
    require_packing_beside_vtk(scene, path);
    if (scene.output_name.empty() || scene.output_name.find('/') != std::string::npos)
        throw UserError(fmt::format("{}: [output] name must be a plain file name", path));

    // The normalised scene: every component with its defaults, for provenance.
    std::ostringstream norm;
    norm << "# normalised scene: " << path << "\n";
    auto emit = [&](const std::string& header, const ParamSet& set) { emit_table(norm, header, set); };
    emit("[scene]", meta);
    emit("[box]", box);
    for (std::size_t k = 0; k < species->size(); ++k)
        emit("[[species]]", schema("species").validate(*(*species)[k].as_table(), path, "[[species]]"));
    for (std::size_t k = 0; k < contacts->size(); ++k)
        emit("[[contact]]", schema("contact").validate(*(*contacts)[k].as_table(), path, "[[contact]]"));
    emit("[damping]", damping);
    emit("[integrator]", integ);
    emit("[start]", start);
    emit("[relax]", relax);
    emit("[output]", output);
    scene.normalised = norm.str() + metrics_normalised;
    return scene;
}

}  // namespace packlab
