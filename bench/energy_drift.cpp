// packlab_energy_drift: the energy error of an undamped run (bench/accuracy.sh, the time-step
// safety factor). Loads a plain scene (no [protocol]), places it like `packlab run` does (radii
// grown to full size at once when [start] radius_scale < 1), then runs the Engine for a fixed
// simulated time T (in units of the scene's reduced time sqrt(m_S / k_n,S)), so a smaller safety
// factor takes more steps. Every T / samples it records the total energy
//   E = strain energy(x_n) + kinetic energy of (v_{n-1/2} + v_{n+1/2}) / 2
// (velocities synchronised with the positions, as tests/physics/test_conservation.cpp does), and
// prints one JSON line:
//   {"safety": .., "time_step": .., "steps": .., "wall_s": .., "e0": .., "max_rel_error": ..,
//    "final_rel_error": .., "contacts": .., "unstable": false}
// max_rel_error = max_t |E(t) - E(0)| / E(0). A run that blows up (NaN/Inf, NumericalError) is
// reported with "unstable": true, not as a failure. wall_s is the whole run (steps and samples).
// Usage: packlab_energy_drift SCENE --time T [--samples M] [--set key=value ...]
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "packlab/engine.hpp"
#include "packlab/error.hpp"
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

namespace {

// E at the current positions; advances the engine by one step. The step may rebuild the
// neighbour list and so reorder the particles ([integrator] sort), hence the match by id.
double synchronised_energy(packlab::Engine& engine) {
    const double strain = engine.diagnostics().strain_energy;
    const packlab::State& s = engine.state();
    std::unordered_map<std::int64_t, std::array<double, 3>> before;
    before.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) before[s.id[i]] = {s.vx[i], s.vy[i], s.vz[i]};
    engine.run(1);
    double ke = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const auto& v = before.at(s.id[i]);
        const double ax = 0.5 * (v[0] + s.vx[i]), ay = 0.5 * (v[1] + s.vy[i]), az = 0.5 * (v[2] + s.vz[i]);
        ke += 0.5 * s.mass[i] * (ax * ax + ay * ay + az * az);
    }
    return ke + strain;
}

int usage() {
    std::cerr << "usage: packlab_energy_drift SCENE --time T [--samples M] [--set key=value ...]\n";
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
        setenv("OMP_WAIT_POLICY", "passive", 1);
        execv("/proc/self/exe", argv);
    }
    std::string scene_path;
    std::vector<std::string> sets;
    double total_time = 0.0;
    long samples = 50;
    for (int k = 1; k < argc; ++k) {
        const std::string a = argv[k];
        if (a == "--time" && k + 1 < argc) total_time = std::atof(argv[++k]);
        else if (a == "--samples" && k + 1 < argc) samples = std::atol(argv[++k]);
        else if (a == "--set" && k + 1 < argc) sets.emplace_back(argv[++k]);
        else if (!a.empty() && a[0] != '-' && scene_path.empty()) scene_path = a;
        else return usage();
    }
    if (scene_path.empty() || !(total_time > 0.0) || samples < 1) return usage();
    try {
        const packlab::Scene scene = packlab::load_scene(scene_path, sets);
        if (!scene.protocol_name.empty()) throw packlab::UserError(scene_path + ": a plain scene is needed, not a protocol");
        if (scene.engine.local_damping != 0.0 || scene.engine.viscous_damping != 0.0)
            throw packlab::UserError(scene_path + ": the scene is damped; the energy test needs [damping] local = 0");
        packlab::State state = packlab::initial_state(scene);
        packlab::Engine engine(scene.engine, std::move(state));
        if (scene.radius_scale < 1.0) {
            for (double& r : engine.state().radius) r /= scene.radius_scale;
            engine.radii_changed();
        }
        const double dt = engine.time_step();
        const auto total_steps = static_cast<long long>(std::ceil(total_time / dt));
        const long long every = std::max<long long>(2, total_steps / samples);
        const auto t0 = std::chrono::steady_clock::now();
        bool unstable = false;
        double e0 = 0.0, e_last = 0.0, max_err = 0.0;
        long long done = 0;
        try {
            e0 = synchronised_energy(engine);
            done = 1;
            e_last = e0;
            while (done < total_steps) {
                const long long chunk = std::min(every - 1, total_steps - done - 1);
                if (chunk > 0) engine.run(chunk);
                done += chunk;
                e_last = synchronised_energy(engine);
                done += 1;
                max_err = std::max(max_err, std::fabs(e_last - e0) / e0);
                if (!std::isfinite(e_last)) throw packlab::NumericalError("energy is not finite");
            }
        } catch (const packlab::NumericalError&) {
            unstable = true;
        }
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const packlab::Diagnostics d = engine.diagnostics();
        std::printf("{\"safety\": %.6g, \"time_step\": %.9g, \"steps\": %lld, \"wall_s\": %.6f, \"e0\": %.12g, "
                    "\"max_rel_error\": %.6g, \"final_rel_error\": %.6g, \"contacts\": %lld, \"particles\": %zu, "
                    "\"unstable\": %s}\n",
                    scene.engine.safety, dt, done, wall, e0, unstable ? -1.0 : max_err,
                    unstable ? -1.0 : std::fabs(e_last - e0) / e0, static_cast<long long>(d.contacts),
                    engine.state().size(), unstable ? "true" : "false");
    } catch (const packlab::UserError& e) {
        std::cerr << "packlab_energy_drift: error: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "packlab_energy_drift: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
