// The void expansion method: placement, blow-up, void-expansion cycles to a target coordination
// number, optional refinement of the last cycle, then the structural packing alone.
#include "vem.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <iostream>
#include <optional>

#include "packlab/coordination.hpp"
#include "packlab/engine.hpp"
#include "packlab/error.hpp"
#include "packlab/json.hpp"
#include "packlab/packing.hpp"
#include "packlab/placement.hpp"
#include "packlab/scene_run.hpp"
#include "packlab/simulation.hpp"
#include "packlab/plugin.hpp"
#include "packlab/units.hpp"
#include "packlab/version.hpp"
#include "vem_checkpoint.hpp"
#include "vem_setup.hpp"

namespace packlab::protocols {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Runs `steps` steps in chunks and checks `stop` between them, so that a stop request is honoured
// within a fraction of a second at any size. The chunks compute the same bits as one run
// (Engine::run keeps no state between calls). Returns false when stopped before the end.
bool run_unless_stopped(Engine& engine, std::int64_t steps, const std::function<bool()>& stop) {
    // About 5e5 particle-steps per chunk: ~15 ms at this engine's speed on one quiet core, ~60 ms
    // with the core shared five ways (2e6 took 0.15-0.35 s from Cancel to "Cancelled" in the GUI
    // at load 10 on 2 cores, bench/gui_cancel.sh); a call costs one O(N) refresh, nothing more.
    const auto n = static_cast<std::int64_t>(std::max<std::size_t>(engine.state().size(), 1));
    const std::int64_t chunk = std::clamp<std::int64_t>(500'000 / n, 10, 1000);
    for (std::int64_t done = 0; done < steps; done += chunk) {
        if (stop()) return false;
        engine.run(std::min(chunk, steps - done));
    }
    return true;
}

// Every particle of `species` gets radius r; masses and the time step follow.
void set_radius(Engine& engine, int species, double r) {
    State& s = engine.state();
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.species[i] == species) s.radius[i] = r;
    engine.radii_changed();
}

// The voids' common radius (all voids share it), or `none` when there are no voids.
double void_radius(const State& s, double none) {
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.species[i] == void_species) return s.radius[i];
    return none;
}

// The voids' density during one blow-up step with blowup_mass_scaling = "voids": their mass is raised
// to (k_n,V / k_n,S) times the current structural mass (never lowered). That is the smallest void mass
// at which no pair with a void has a shorter critical step sqrt(m_eff / K) than the structural pair:
// with series springs S-S has m_S/2 over k_S/2, V-V m_V/2 over k_V/2, and S-V m_S m_V/(m_S + m_V) over
// k_S k_V/(k_S + k_V); both void pairs reach the structure's m_S/k_S exactly when m_V/k_V = m_S/k_S.
// The structure, not the 1e-4-mass voids, then sets the step (about 31x at the last blow-up step).
double scaled_void_density(const EngineConfig& config, double structural_radius, double void_radius) {
    const SpeciesParams& s = config.species[structural];
    const SpeciesParams& v = config.species[void_species];
    const double wanted_mass = v.normal_stiffness / s.normal_stiffness * sphere_mass(structural_radius, s.density);
    return std::max(v.density, wanted_mass / sphere_mass(void_radius, 1.0));
}

const char* history_header =
    "stage,index,void_radius_rS,void_radius_m,cn,mean_overlap,max_overlap,strain_energy_J,kinetic_energy_J,steps,"
    "time_step_s,wall_s\n";


}  // namespace

double default_target_cn(double phi) { return 4.7 + (phi - 0.40) * (6.0 - 4.7) / (0.64 - 0.40); }

Schema vem_schema() {
    Schema s("vem", "The void expansion method (Schenker, Filser and Gauckler 2009, 2010): void particles grown in "
                    "cycles push the structural particles into a connected porous packing. Defaults are the paper's "
                    "Table 1; see plugins/protocols/vem/README.md for the choices the papers leave open.");
    s.add(integer_param("n_structural", 8000, "structural particles N_S", 1))
        .add(integer_param("n_void", 1000,
                           "void particles N_V (fewer = more heterogeneous); at least 1: without voids nothing pushes "
                           "the structural particles together, so no target CN can be reached", 1))
        .add(real_param("volume_fraction", 0.40, "1", "structural volume fraction Phi_S (sets the box)", 0.0,
                        max_volume_fraction, true, true))
        .add(real_param("radius_structural", 2.5e-7, "m", "structural radius r_S", 0.0, {}, true))
        .add(real_param("density_structural", 3690.0, "kg/m^3", "structural density rho_S", 0.0, {}, true))
        .add(real_param("normal_stiffness_structural", 1e3, "N/m", "structural normal stiffness k_n,S", 0.0, {}, true))
        .add(real_param("shear_stiffness_structural", 1e-2, "N/m", "structural shear stiffness k_s,S (inert when friction = 0)", 0.0))
        .add(real_param("density_void", 369.0, "kg/m^3", "void density rho_V", 0.0, {}, true))
        .add(real_param("normal_stiffness_void", 1e2, "N/m", "void normal stiffness k_n,V", 0.0, {}, true))
        .add(real_param("shear_stiffness_void", 1e-2, "N/m", "void shear stiffness k_s,V (inert when friction = 0)", 0.0))
        .add(real_param("friction", 0.0, "1", "Coulomb friction mu of every contact (the paper: 0)", 0.0))
        .add(real_param("initial_void_radius", 0.1, "r_S", "initial void radius r_V0, also the growth per cycle", 0.0, 1.0, true))
        .add(integer_param("blowup_steps", 10, "blow-up steps m: structural particles start at r_S/(m+1)", 1, 1000))
        .add(string_param("blowup_relax", std::string("steps"), "relaxation after each blow-up step",
                          {"steps", "kinetic_energy", "unbalanced_force"}))
        .add(integer_param("blowup_relax_steps", 20000, "steps after each blow-up step (the largest number with a criterion), "
                           "counted at the time step of the voids' true mass", 0))
        .add(string_param("blowup_mass_scaling", std::string("none"),
                          "during the blow-up only: \"voids\" raises the void mass to (k_n,V / k_n,S) times the current "
                          "structural mass, so that the structure, not the 1e-4-mass voids, sets the time step, and each "
                          "blow-up step relaxes for the same simulated time as blowup_relax_steps steps at the true masses, "
                          "in fewer steps; the voids get their true mass back before the first cycle. \"none\" = the "
                          "paper's masses throughout",
                          {"none", "voids"}))
        .add(real_param("blowup_relax_tol", 1e-8, "1", "criterion: kinetic energy per particle / (k_n,S r_S^2), or mean unbalanced / mean contact force", 0.0, {}, true))
        .add(integer_param("steps_per_cycle", 20000, "steps after each void growth", 1))
        .add(integer_param("max_cycles", 500, "bound on the number of expansion cycles", 1))
        .add(real_param("target_cn", 0.0, "1", "structural coordination number to stop at; 0 = interpolated from (0.40, 4.7) to (0.64, 6.0)", 0.0, 12.0))
        .add(real_param("cn_tolerance", 0.0, "1", "> 0: bisect the last cycle's void radius until |CN - target| <= this", 0.0))
        .add(integer_param("refine_bisections", 8, "bound on the bisections of the last cycle", 1, 60))
        .add(real_param("contact_tolerance", 0.0, "d_S", "centre distance below r_i + r_j + this (times d_S) counts as a contact", 0.0, 0.5))
        .add(integer_param("seed", 1, "seed of the placement", 0))
        .add(integer_param("check_every", 100, "steps between relaxation-criterion checks", 1));
    return s;
}

void Vem::run(ProtocolContext& ctx) {
    namespace fs = std::filesystem;
    const auto t0 = std::chrono::steady_clock::now();
    const Scene& scene = *ctx.scene;
    std::ostream& log = *ctx.log;
    // The per-stage lines (CN, ETA): packlab's stderr, packlab-gui's log pane.
    std::ostream& progress_log = ctx.progress_log ? *ctx.progress_log : std::cerr;
    VemSetup setup = box_stage(ctx);
    const VemParams& v = setup.v;
    const UnitSystem& u = setup.u;
    const EngineConfig& config = setup.config;
    std::vector<std::string>& warnings = setup.warnings;

    const std::string checkpoint_path = (fs::path(ctx.out_dir) / "checkpoint.bin").string();
    std::optional<Engine> engine;
    VemCheckpoint progress;
    // What defines the run, without paths: a resume from DIR/scene.toml, from another working
    // directory or after the folder moved is the same run.
    const std::string identity = run_identity(scene, ctx.registry);
    progress.scene = identity;
    progress.history_csv = history_header;
    const std::function<bool()> stop_now = [&] { return ctx.stop_requested && ctx.stop_requested->load(); };
    // A run stopped during the placement has neither a checkpoint nor a history: nothing was done,
    // so its resume is a start from the placement (the program's hint tells the user to resume).
    std::error_code exists_ec;
    const bool nothing_done = !fs::exists(checkpoint_path, exists_ec) &&
                              !fs::exists(fs::path(ctx.out_dir) / "history.csv", exists_ec);
    const bool fresh_start = ctx.resume_dir.empty() || nothing_done;
    if (!ctx.resume_dir.empty() && nothing_done)
        log << "no checkpoint and no history: the run stopped before its first stage; starting from the placement\n";
    if (!fresh_start) {
        progress = load_checkpoint(checkpoint_path);
        if (progress.scene != identity)
            throw UserError(fmt::format("{}: the checkpoint belongs to another scene (the scene or --set values "
                                        "changed since it was written)", checkpoint_path));
        // The file's columns are checked on load; what only the scene knows is checked here: the
        // particle counts of each species and the stage reached.
        const auto count = [&](int species) {
            return std::count(progress.state.species.begin(), progress.state.species.end(), species);
        };
        if (count(structural) != v.n_structural || count(void_species) != v.n_void)
            throw UserError(fmt::format("{} is corrupt: it holds {} structural and {} void particles, the scene {} and {}",
                                        checkpoint_path, count(structural), count(void_species), v.n_structural,
                                        v.n_void));
        if (progress.blowups_done > v.blowup_steps || progress.cycles_done > v.max_cycles ||
            (progress.cycles_done > 0 && progress.blowups_done != v.blowup_steps))
            throw UserError(fmt::format("{} is corrupt: blowups_done = {} and cycles_done = {} are not a stage of this "
                                        "scene (blowup_steps = {}, max_cycles = {})", checkpoint_path,
                                        progress.blowups_done, progress.cycles_done, v.blowup_steps, v.max_cycles));
        engine.emplace(config, progress.state);
        engine->set_clock(progress.engine_time, progress.engine_steps);
        log << fmt::format("resuming after {} blow-up steps and {} cycles\n", progress.blowups_done, progress.cycles_done);
    } else {
        State state;
        const bool placed = placement_stage(setup, scene, state, stop_now);
        if (!placed) {
            log << "interrupted during the placement: no checkpoint was written (run the scene again to start over)\n";
            ctx.interrupted = true;
            return;
        }
        engine.emplace(config, std::move(state));
    }
    std::error_code ec;
    fs::create_directories(ctx.out_dir, ec);
    if (ec) throw UserError(fmt::format("{}: cannot create the output folder: {}", ctx.out_dir, ec.message()));
    if (fresh_start) {
        log << fmt::format("VEM: N_S = {}, N_V = {}, Phi_S = {}, box edge {} r_S ({} m), target CN {:.4g}\n",
                           v.n_structural, v.n_void, v.volume_fraction, config.box_edge, config.box_edge * u.length(),
                           v.target_cn);
        log << "effects built:\n";
        for (const auto& e : engine->effects()) log << "  - " << e << "\n";
    }

    const double wall_before = progress.wall_seconds;
    auto wall = [&] { return wall_before + seconds_since(t0); };
    auto measure = [&](const Engine& e) {
        return coordination(e.state(), e.box(), structural, v.contact_tolerance * 2.0, 2.0);
    };
    auto add_row = [&](const std::string& stage, std::int64_t index, const Engine& e, const CoordinationResult& cn) {
        const double void_r = void_radius(e.state(), v.initial_void_radius);
        // Structural strain energy: K_SS = 1/2 (reduced, two unit springs in series) times sum delta^2/2.
        const double strain = 0.5 * cn.strain_energy_factor * u.energy();
        progress.history_csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{:.3f}\n", stage, index, void_r,
                                            void_r * u.length(), cn.mean_cn, cn.mean_overlap, cn.max_overlap, strain,
                                            e.diagnostics().kinetic_energy * u.energy(), e.steps_done(),
                                            e.time_step() * u.time(), wall());
        write_file_atomically((fs::path(ctx.out_dir) / "history.csv").string(), progress.history_csv);
    };
    auto checkpoint = [&](const Engine& e) {
        progress.state = e.state();
        progress.engine_time = e.time();
        progress.engine_steps = e.steps_done();
        progress.wall_seconds = wall();
        save_checkpoint(checkpoint_path, progress);
    };
    auto show = [&](const std::string& line) {
        if (ctx.terminal) progress_log << "\r\033[K" << line << std::flush;
        else progress_log << line << "\n";
    };
    auto interrupted = [&](const std::string& where) {
        if (ctx.terminal) progress_log << "\n";
        // What the checkpoint on disk holds, from its own counts (a refinement trial or a stage in
        // progress is never in it), in on_stage's words: the host tells the user what was kept.
        ctx.kept = progress.cycles_done > 0    ? fmt::format("cycle {}", progress.cycles_done)
                   : progress.blowups_done > 0 ? fmt::format("blowup {}", progress.blowups_done)
                                               : std::string("placement");
        log << fmt::format("interrupted {}: the checkpoint is complete; continue with: packlab run --resume {}\n",
                           where, ctx.out_dir);
        ctx.interrupted = true;
    };
    // For the progress estimate only: the CN jumps when structure and voids together approach
    // random close packing, Phi_S + N_V 4/3 pi r_V^3 / L^3 ~ 0.64, which gives an expected count.
    const double box_volume = std::pow(config.box_edge, 3);
    const double r_jam = std::cbrt(std::max(0.64 - v.volume_fraction, 0.0) * box_volume /
                                   (static_cast<double>(v.n_void) * 4.0 / 3.0 * pi));
    const auto expected_cycles =
        std::min<std::int64_t>(v.max_cycles, static_cast<std::int64_t>(std::ceil(r_jam / v.initial_void_radius)));
    // The fraction done, counted in steps: blow-up steps of blowup_relax_steps, cycles and
    // refinement trials of steps_per_cycle. The cycles' count is the estimate above until the
    // target is reached, then the refinement's trials (at most refine_bisections) are what is
    // left; past the estimate, with the target not reached, nobody knows: -1 (a busy bar).
    const double blowup_work = static_cast<double>(v.blowup_steps * v.blowup_relax_steps);
    const double cycle_work = static_cast<double>(v.steps_per_cycle);
    const std::int64_t refine_trials = v.cn_tolerance > 0 ? v.refine_bisections : 0;
    const auto fraction_done = [&](std::int64_t blowups, std::int64_t cycles, bool target_reached,
                                   std::int64_t trials) {
        if (!target_reached && cycles > 0 && cycles >= expected_cycles) return -1.0;
        const std::int64_t all_cycles = target_reached ? cycles : std::max(cycles, expected_cycles);
        const double total = blowup_work + cycle_work * static_cast<double>(all_cycles + refine_trials);
        const double done = static_cast<double>(blowups * v.blowup_relax_steps) +
                            cycle_work * static_cast<double>(cycles + trials);
        return total > 0.0 ? std::min(1.0, done / total) : 0.0;
    };
    auto snapshot = [&](const std::string& what, double fraction, const Engine& e) {
        if (!ctx.on_snapshot) return;
        StageSnapshot shot;
        shot.what = what;
        shot.fraction = fraction;
        shot.state = packing_from_state(e.state(), e.box().edge(), u.length(), {"structural", "void"},
                                        {v.density_s, v.density_v});
        ctx.on_snapshot(shot);
    };
    if (fresh_start) {
        // A checkpoint of the placement, so that a stop during the first blow-up step can resume.
        checkpoint(*engine);
        snapshot("placement", 0.0, *engine);
    }

    // Blow-up: m steps of +r_S/(m+1) on every structural radius, each followed by relaxation.
    const bool mass_scaling = v.blowup_mass_scaling == "voids";
    const double n_particles = static_cast<double>(engine->state().size());
    for (std::int64_t k = progress.blowups_done + 1; k <= v.blowup_steps; ++k) {
        const double structural_radius = static_cast<double>(k + 1) / static_cast<double>(v.blowup_steps + 1);
        std::int64_t relax_steps = v.blowup_relax_steps;
        if (mass_scaling) {
            // The step at the true masses first: it fixes the simulated time this blow-up step relaxes.
            engine->set_species_density(void_species, config.species[void_species].density);
            set_radius(*engine, structural, structural_radius);
            const double true_step = engine->time_step();
            engine->set_species_density(void_species, scaled_void_density(config, structural_radius,
                                                                           void_radius(engine->state(), 1.0)));
            relax_steps = static_cast<std::int64_t>(
                std::ceil(static_cast<double>(v.blowup_relax_steps) * true_step / engine->time_step()));
            log << fmt::format("blow-up step {}: void mass scaled x{:.4g}, time step {:.4g} s instead of {:.4g} s: {} "
                               "steps instead of {}\n", k,
                               engine->config().species[void_species].density / config.species[void_species].density,
                               engine->time_step() * u.time(), true_step * u.time(), relax_steps, v.blowup_relax_steps);
        } else {
            set_radius(*engine, structural, structural_radius);
        }
        const auto stopped_in_blowup = [&] {
            return interrupted(fmt::format("during blow-up step {} (discarded; the checkpoint holds step {})", k, k - 1));
        };
        if (v.blowup_relax == "steps") {
            if (!run_unless_stopped(*engine, relax_steps, stop_now)) return stopped_in_blowup();
        } else {
            for (std::int64_t done = 0; done < relax_steps; done += v.check_every) {
                if (!run_unless_stopped(*engine, std::min(v.check_every, relax_steps - done), stop_now))
                    return stopped_in_blowup();
                const Diagnostics d = engine->diagnostics();
                const bool calm = v.blowup_relax == "kinetic_energy"
                                      ? d.kinetic_energy / n_particles < v.blowup_relax_tol
                                      : d.contacts > 0 && d.mean_unbalanced / d.mean_force < v.blowup_relax_tol;
                if (calm) break;
            }
        }
        progress.blowups_done = k;
        add_row("blowup", k, *engine, measure(*engine));
        checkpoint(*engine);
        show(fmt::format("VEM blow-up {}/{}  {:.0f} s", k, v.blowup_steps, wall()));
        if (ctx.on_stage) ctx.on_stage(fmt::format("blowup {}", k));
        snapshot(fmt::format("blowup {}", k), fraction_done(k, 0, false, 0), *engine);
        if (stop_now()) return interrupted(fmt::format("after blow-up step {}", k));
    }
    if (ctx.terminal) progress_log << "\n";
    // Mass scaling is for the blow-up only: the cycles run at the voids' true mass.
    if (mass_scaling) engine->set_species_density(void_species, config.species[void_species].density);

    // Void expansion: cycle c adds r_V0 to the voids placed at r_V0, so r_V = (c + 1) r_V0; then
    // steps_per_cycle steps, until the structural CN reaches the target (s.3.3-4). Radii are set
    // as exact multiples so no rounding accumulates.
    bool reached = false;
    CoordinationResult last = measure(*engine);
    std::int64_t cycle = progress.cycles_done;
    const double cycles_start_wall = wall();
    const std::int64_t cycles_start = cycle;
    while (!reached && cycle < v.max_cycles) {
        const Engine before = *engine;
        ++cycle;
        set_radius(*engine, void_species, static_cast<double>(cycle + 1) * v.initial_void_radius);
        if (!run_unless_stopped(*engine, v.steps_per_cycle, stop_now))
            return interrupted(fmt::format("during cycle {} (discarded; the checkpoint holds cycle {})", cycle, cycle - 1));
        last = measure(*engine);
        add_row("cycle", cycle, *engine, last);
        const double per_cycle = (wall() - cycles_start_wall) / static_cast<double>(cycle - cycles_start);
        const std::string eta = cycle < expected_cycles
                                    ? fmt::format("ETA ~{:.0f} s", per_cycle * static_cast<double>(expected_cycles - cycle))
                                    : std::string("ETA: any cycle now");
        show(fmt::format("VEM cycle {}  r_V {:.3g} r_S  CN {:.3f} -> {:.3f}  {:.1f} s/cycle  {}", cycle,
                         static_cast<double>(cycle + 1) * v.initial_void_radius, last.mean_cn, v.target_cn, per_cycle,
                         eta));
        if (ctx.on_stage) ctx.on_stage(fmt::format("cycle {}", cycle));
        const bool target_reached = last.mean_cn >= v.target_cn;
        const bool refining = target_reached && v.cn_tolerance > 0 && last.mean_cn - v.target_cn > v.cn_tolerance;
        snapshot(fmt::format("cycle {}", cycle),
                 fraction_done(v.blowup_steps, cycle, target_reached, refining ? 0 : refine_trials), *engine);
        if (target_reached) {
            reached = true;
            // Refinement: the CN jumps within one cycle, so whole r_V0 steps overshoot. Bisect the
            // void radius of this cycle, each trial run from the state before it.
            if (v.cn_tolerance > 0 && last.mean_cn - v.target_cn > v.cn_tolerance) {
                double lo = static_cast<double>(cycle) * v.initial_void_radius;
                double hi = static_cast<double>(cycle + 1) * v.initial_void_radius;
                std::optional<Engine> best;
                CoordinationResult best_cn = last;
                for (std::int64_t b = 1; b <= v.refine_bisections; ++b) {
                    Engine trial = before;
                    const double mid = 0.5 * (lo + hi);
                    set_radius(trial, void_species, mid);
                    // Stopped while refining: the last checkpoint is the cycle before this one, so a
                    // resumed run repeats this cycle and its refinement exactly.
                    if (!run_unless_stopped(trial, v.steps_per_cycle, stop_now))
                        return interrupted(fmt::format("while refining cycle {} (the checkpoint holds cycle {})",
                                                       cycle, cycle - 1));
                    const CoordinationResult cn = measure(trial);
                    add_row("refine", b, trial, cn);
                    show(fmt::format("VEM refine {}/{}  r_V {:.4g} r_S  CN {:.3f} -> {:.3f} +- {}", b,
                                     v.refine_bisections, mid, cn.mean_cn, v.target_cn, v.cn_tolerance));
                    if (ctx.on_stage) ctx.on_stage(fmt::format("refine {}", b));
                    snapshot(fmt::format("refine {}", b), fraction_done(v.blowup_steps, cycle, true, b), trial);
                    if (cn.mean_cn >= v.target_cn) {
                        hi = mid;
                        // The smallest radius that reaches the target is the refined result.
                        best.emplace(std::move(trial));
                        best_cn = cn;
                        if (cn.mean_cn - v.target_cn <= v.cn_tolerance) break;
                    } else {
                        lo = mid;
                    }
                }
                if (best) {
                    engine.emplace(std::move(*best));
                    last = best_cn;
                }
            }
            break;
        }
        progress.cycles_done = cycle;
        checkpoint(*engine);
        if (stop_now()) return interrupted(fmt::format("after cycle {}", cycle));
    }
    if (ctx.terminal) progress_log << "\n";

    // The result: delete the voids; the structural particles are the microstructure (s.3.5).
    const std::size_t logged_warnings = warnings.size();  // the ones before the run, logged already
    // The last cycle must last at least one structural contact, pi sqrt(m_eff / K) with m_eff = m_S / 2 and
    // K = k_n,S / 2, which is pi in reduced units (m_S = k_n,S = 1), or the structure cannot respond to the
    // last growth: light or stiff voids can set a time step far below the structure's own (METHOD.md s.2).
    const double last_stage_time = static_cast<double>(v.steps_per_cycle) * engine->time_step();
    const double contact_duration = pi;
    if (cycle > 0 && last_stage_time < contact_duration)
        warnings.push_back(fmt::format(
            "the last cycle lasted {:.3g} s ({} steps of {:.3g} s), less than one structural contact ({:.3g} s): the "
            "time step is set by the voids (light or stiff), so the structure had no time to relax and its CN and "
            "overlaps are not those of a relaxed packing; raise steps_per_cycle (or initial_void_radius)",
            last_stage_time * u.time(), v.steps_per_cycle, engine->time_step() * u.time(),
            contact_duration * u.time()));
    if (!reached)
        warnings.push_back(fmt::format("the target CN {:.4g} was not reached: the cycle limit max_cycles = {} was hit "
                                       "at CN {:.4g} (raise max_cycles, or add voids)", v.target_cn, v.max_cycles,
                                       last.mean_cn));
    if (v.cn_tolerance > 0 && reached && last.mean_cn - v.target_cn > v.cn_tolerance)
        warnings.push_back(fmt::format("refinement ended at CN {:.4g}, outside target {:.4g} +- {} after {} bisections",
                                       last.mean_cn, v.target_cn, v.cn_tolerance, v.refine_bisections));
    if (engine->diagnostics().non_finite > 0) throw NumericalError("VEM: the final structure has non-finite values");
    const State& all = engine->state();
    State structure;
    for (std::size_t i = 0; i < all.size(); ++i)
        if (all.species[i] == structural)
            structure.add(all.id[i], structural, all.x[i], all.y[i], all.z[i], all.radius[i], all.mass[i]);
    const double total_wall = wall();
    VemRecord record;
    record.reached = reached;
    record.cycles = cycle;
    record.void_radius_rS = void_radius(all, 0.0);
    record.contact_tolerance = v.contact_tolerance * 2.0;
    std::string plugins = "[";
    if (ctx.registry)
        for (const auto& p : ctx.registry->plugins())
            plugins += fmt::format("{}{{\"id\": {}, \"version\": {}, \"file\": {}}}", plugins.size() > 1 ? ", " : "",
                                   json_string(p.id), json_string(p.version), json_string(p.file));
    plugins += "]";
    record.provenance = fmt::format("\"force_kernel\": {},\n  \"plugins\": {},\n  ",
                                    json_string(force_kernel_name(engine->force_kernel())), plugins);
    record.timings = fmt::format(
        "{{\"wall_s\": {}, \"steps\": {}, \"particle_steps_per_s\": {}}}", json_number(total_wall),
        engine->steps_done(),
        json_number(static_cast<double>(engine->steps_done()) * n_particles / std::max(total_wall, 1e-9)));
    const VemResult result = result_stage(ctx, setup, structure, record, warnings);
    const CoordinationResult& final_cn = result.cn;
    const std::vector<std::string>& written = result.written;
    const double strain = 0.5 * final_cn.strain_energy_factor * u.energy();
    fs::remove(checkpoint_path, ec);  // finished: nothing left to resume

    log << fmt::format("VEM done: {} cycles, CN {:.4g} (target {:.4g}), mean overlap {:.4g} and max {:.4g} of d_S, "
                       "strain energy {:.4g} J, {:.1f} s\n", cycle, final_cn.mean_cn, v.target_cn,
                       final_cn.mean_overlap, final_cn.max_overlap, strain, total_wall);
    for (std::size_t k = logged_warnings; k < warnings.size(); ++k) log << "warning: " << warnings[k] << "\n";
    for (const auto& f : written) log << "wrote " << f << "\n";
    log << "outputs in " << ctx.out_dir << " (history.csv, run.json)\n";
}

}  // namespace packlab::protocols

namespace {
void register_vem(packlab::Registry& registry) {
    registry.add_protocol("vem", packlab::protocols::vem_schema(),
                          [] { return std::make_unique<packlab::protocols::Vem>(); });
}
}  // namespace

PACKLAB_PLUGIN("packlab.vem", "1.0.0", "the void expansion method: porous packings with a dialled heterogeneity",
               register_vem)
