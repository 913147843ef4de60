// The plain DEM job: start state, relaxation with a stop criterion, logs and packing output.
#include "packlab/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <numeric>
#include <ostream>

#include "packlab/error.hpp"
#include "packlab/placement.hpp"
#include "packlab/random.hpp"

namespace packlab {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const char* log_header = "stage,step,time_s,kinetic_energy_J,strain_energy_J,contacts,mean_overlap,max_overlap,"
                         "mean_unbalanced_force_N,wall_s\n";

std::string log_row(const Engine& engine, const Scene& scene, const std::string& stage, const Diagnostics& d,
                    double wall) {
    const UnitSystem& u = scene.units;
    return fmt::format("{},{},{},{},{},{},{},{},{},{:.3f}\n", stage, engine.steps_done(), engine.time() * u.time(),
                       d.kinetic_energy * u.energy(), d.strain_energy * u.energy(), d.contacts, d.mean_overlap,
                       d.max_overlap, d.mean_unbalanced * u.force(), wall);
}
}  // namespace

State initial_state(const Scene& scene) {
    const UnitSystem& u = scene.units;
    const EngineConfig& e = scene.engine;
    State state;
    if (!scene.start_packing.empty()) {
        // Read again rather than kept in the scene (Scene::start); the scene's checks of it hold
        // only if the file is still the one it read.
        const Packing p = read_packing(scene.start_packing, scene.start_box_edge);
        if (p.box_edge != scene.start.box_edge)
            throw UserError(fmt::format("{}: the box changed since the scene {} was read ({} then, {} now)",
                                        scene.start_packing, scene.path, scene.start.box_edge, p.box_edge));
        const double to_reduced = scene.length_unit / u.length();
        const int ns = static_cast<int>(e.species.size());
        for (const auto& q : p.particles) {
            if (q.species >= ns)
                throw UserError(fmt::format("{}: particle {} has species {} but the scene {} defines only {} species",
                                            scene.start_packing, q.id, q.species + 1, scene.path, ns));
            const double r = q.radius * to_reduced * scene.radius_scale;
            state.add(q.id, q.species, q.x * to_reduced, q.y * to_reduced, q.z * to_reduced, r,
                      sphere_mass(r, e.species[q.species].density));
        }
        // Positions may lie outside the box in the file; placement below needs them wrapped.
        const PeriodicBox wrap(e.box_edge);
        for (std::size_t i = 0; i < state.size(); ++i) {
            state.x[i] = wrap.wrap(state.x[i]); state.y[i] = wrap.wrap(state.y[i]); state.z[i] = wrap.wrap(state.z[i]);
        }
    }
    // Species counts place particles at random, into the start packing's gaps if there is one.
    const PeriodicBox box(e.box_edge);
    std::vector<PlacementRequest> requests;
    std::int64_t total = static_cast<std::int64_t>(state.size());
    // At the placement radius, of the random placements alone: a start packing only takes room
    // from them, so beyond the RSA limit they cannot succeed with or without one.
    double placed_volume = 0.0;
    std::vector<std::string> counts;
    for (std::size_t k = 0; k < e.species.size(); ++k) {
        const double r = e.species[k].radius * scene.radius_scale;
        requests.push_back({static_cast<int>(k), scene.species[k].count, r, sphere_mass(r, e.species[k].density)});
        total += scene.species[k].count;
        placed_volume += static_cast<double>(scene.species[k].count) * sphere_volume(r);
        if (scene.species[k].count > 0)
            counts.push_back(fmt::format("[[species]] '{}' count = {}", scene.species[k].name, scene.species[k].count));
    }
    if (counts.empty()) return state;
    // The plain job holds one engine, the state it is built from and the output packing.
    const bool rotation = std::any_of(e.laws.begin(), e.laws.end(), [](const PairLaw& l) { return l.friction > 0; });
    require_memory(total, 2, rotation, fmt::format("{}: {}", scene.path, fmt::join(counts, ", ")));
    const std::string hint = "place at a smaller radius ([start] radius_scale, the radii grow to full before the "
                             "relaxation), or give a larger box";
    const double fraction = placed_volume / box.volume();
    if (fraction > rsa_jamming_limit)
        throw UserError(fmt::format("{}: random placement cannot succeed: the particles would fill {:.3f} of the box "
                                    "at radius_scale {}, beyond the {} that random sequential addition can reach; {}",
                                    scene.path, fraction, scene.radius_scale, rsa_jamming_limit, hint));
    Random rng(scene.seed);
    try {
        place_random(state, box, requests, rng);
    } catch (const UserError& error) {
        throw UserError(fmt::format("{}: {}; {}", scene.path, error.what(), hint));
    }
    return state;
}

Packing packing_from_state(const State& s, double box_edge, double length_unit,
                           std::vector<std::string> species_names, const std::vector<double>& densities) {
    const double L = length_unit;
    Packing p;
    p.box_edge = box_edge * L;
    p.species_names = std::move(species_names);
    std::vector<std::size_t> order(s.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.id[a] < s.id[b]; });
    for (std::size_t i : order)
        p.particles.push_back({s.id[i], s.species[i], s.x[i] * L, s.y[i] * L, s.z[i] * L, s.radius[i] * L,
                               densities[static_cast<std::size_t>(s.species[i])]});
    return p;
}

namespace {
Packing scene_packing(const State& state, double box_edge, const Scene& scene) {
    std::vector<std::string> names;
    std::vector<double> densities;
    for (const auto& sp : scene.species) {
        names.push_back(sp.name);
        densities.push_back(sp.density);
    }
    return packing_from_state(state, box_edge, scene.units.length(), names, densities);
}
}  // namespace

Packing to_packing(const Engine& engine, const Scene& scene) {
    return scene_packing(engine.state(), engine.box().edge(), scene);
}

std::vector<std::string> write_output_packings(const Scene& scene, const std::string& out_dir, const Packing& packing) {
    std::vector<std::string> written;
    for (const auto& f : scene.output_formats) {
        if (f == vtk_output_format) continue;  // the front end's, after the metrics (scene.hpp)
        const PackingFormat format = packing_format_from_name(f);
        const std::string file =
            (std::filesystem::path(out_dir) / (scene.output_name + packing_extension(format))).string();
        write_packing(file, packing, format);
        written.push_back(file);
    }
    return written;
}

StageReport relax(Engine& engine, const Scene& scene, std::string* log_csv, const ProgressFn& progress) {
    StageReport report{"relax", 0, 0, "step limit", {}};
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t start = engine.steps_done();
    const std::int64_t total = scene.relax_steps;
    const double n = static_cast<double>(std::max<std::size_t>(engine.state().size(), 1));
    std::int64_t done = 0;
    auto emit = [&](const Diagnostics& d) {
        if (log_csv) *log_csv += log_row(engine, scene, "relax", d, seconds_since(t0));
        if (progress) progress("relax", done, total, d, seconds_since(t0));
    };
    emit(engine.diagnostics());
    while (done < total) {
        const std::int64_t chunk = std::min({scene.check_every, total - done,
                                             scene.log_every - done % scene.log_every});
        engine.run(chunk);
        done += chunk;
        const bool log_now = done % scene.log_every == 0 || done == total;
        const bool check_now = done % scene.check_every == 0;
        if (!log_now && !check_now) continue;
        const Diagnostics d = engine.diagnostics();
        bool stop = false;
        if (check_now && scene.kinetic_energy_tol > 0 && d.kinetic_energy / n < scene.kinetic_energy_tol) {
            report.stop_reason = fmt::format("kinetic energy per particle below {}", scene.kinetic_energy_tol);
            stop = true;
        }
        if (check_now && scene.unbalanced_force_tol > 0 && d.contacts > 0 &&
            d.mean_unbalanced / d.mean_force < scene.unbalanced_force_tol) {
            report.stop_reason = fmt::format("unbalanced force ratio below {}", scene.unbalanced_force_tol);
            stop = true;
        }
        if (log_now || stop) emit(d);
        if (stop) break;
    }
    report.steps = engine.steps_done() - start;
    report.wall_seconds = seconds_since(t0);
    report.end = engine.diagnostics();
    return report;
}

Packing run_plain_job(const Scene& scene, const std::string& out_dir, const ProgressFn& progress, std::ostream& log) {
    namespace fs = std::filesystem;
    // Everything that can fail on the user's input happens before the output folder is touched.
    State state = initial_state(scene);
    const std::size_t n = state.size();
    const double full_scale = 1.0 / scene.radius_scale;
    auto running = std::make_unique<Engine>(scene.engine, std::move(state));
    Engine& engine = *running;  // until the packing is taken out of it, below
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) throw UserError(fmt::format("{}: cannot create the output folder: {}", out_dir, ec.message()));

    const UnitSystem& u = scene.units;
    std::string run_log = fmt::format("packlab {} run of {}\n", PACKLAB_VERSION, scene.path);
    run_log += fmt::format("units: length {} m, mass {} kg, stiffness {} N/m, time {} s\n", u.length(), u.mass(),
                           u.stiffness(), u.time());
    run_log += fmt::format("particles: {} ({})\n", n, scene.start_packing.empty() ? "random sequential addition"
                                                                                 : "from " + scene.start_packing);
    run_log += "effects built:\n";
    for (const auto& eff : engine.effects()) run_log += "  - " + eff + "\n";
    log << run_log;

    std::string log_csv = log_header;
    std::string stages = "stage,steps,time_step_s,wall_s,particle_steps_per_s,stop_reason,kinetic_energy_J,"
                         "strain_energy_J,contacts,mean_overlap,max_overlap\n";
    if (scene.radius_scale < 1.0) {
        // Blow-up: every radius to full size at once; the relaxation stage removes the overlaps.
        for (double& r : engine.state().radius) r *= full_scale;
        engine.radii_changed();
        const std::string line = fmt::format("grew radii by {} to full size; time step now {} s\n", full_scale,
                                             engine.time_step() * u.time());
        run_log += line;
        log << line;
    }
    const StageReport r = relax(engine, scene, &log_csv, progress);
    const double rate = r.wall_seconds > 0 ? static_cast<double>(r.steps) * static_cast<double>(n) / r.wall_seconds : 0.0;
    stages += fmt::format("relax,{},{},{:.3f},{:.4g},{},{},{},{},{},{}\n", r.steps, engine.time_step() * u.time(),
                          r.wall_seconds, rate, r.stop_reason, r.end.kinetic_energy * u.energy(),
                          r.end.strain_energy * u.energy(), r.end.contacts, r.end.mean_overlap, r.end.max_overlap);
    const std::string summary = fmt::format(
        "relax: {} steps in {:.2f} s ({:.3g} particle-steps/s), stopped by {}; {} contacts, mean overlap {:.4g}, "
        "max overlap {:.4g} (fractions of the mean diameter), {} neighbour rebuilds\n",
        r.steps, r.wall_seconds, rate, r.stop_reason, r.end.contacts, r.end.mean_overlap, r.end.max_overlap,
        engine.rebuilds());
    run_log += summary;
    log << summary;

    // The engine's lists, records and the neighbour build's buffers (over half its memory) are
    // freed before the packing is copied out, so the end of a run does not add the packing on top
    // of the running engine's peak.
    const double box_edge = engine.box().edge();
    const State final_state = std::move(engine.state());
    running.reset();
    release_neighbor_build_buffers();
    const Packing packing = scene_packing(final_state, box_edge, scene);
    for (const auto& file : write_output_packings(scene, out_dir, packing)) run_log += "wrote " + file + "\n";
    write_file_atomically((fs::path(out_dir) / "log.csv").string(), log_csv);
    write_file_atomically((fs::path(out_dir) / "stages.csv").string(), stages);
    write_file_atomically((fs::path(out_dir) / "scene.normalised.toml").string(), scene.normalised);
    write_file_atomically((fs::path(out_dir) / "run.log").string(), run_log);
    log << "outputs in " << out_dir << "\n";
    return packing;
}

}  // namespace packlab
