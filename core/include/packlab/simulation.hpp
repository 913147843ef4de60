// The plain DEM job of a scene: build the particles (placement or a packing file), relax them,
// write the packing and the logs. Later protocols (VEM) reuse these pieces.
#pragma once
#include <functional>
#include <string>

#include "packlab/engine.hpp"
#include "packlab/packing.hpp"
#include "packlab/scene.hpp"

namespace packlab {

// The particles the scene starts from, in reduced units, at their placement radius (a fraction
// radius_scale of full): the start packing's, then each species' count placed at random without
// overlaps (into the packing's gaps when there is one). Throws UserError for an unreadable or inconsistent start packing.
State initial_state(const Scene& scene);

// The state as a packing file in SI units (metres), sorted by id.
Packing to_packing(const Engine& engine, const Scene& scene);
// The same for any state: lengths times `length_unit` (m per reduced length); `densities` per
// species index (SI) go into the file.
Packing packing_from_state(const State& state, double box_edge, double length_unit,
                           std::vector<std::string> species_names, const std::vector<double>& densities);

// DIR/<[output] name>.<ext> for every [output] format of the scene; returns the files written.
std::vector<std::string> write_output_packings(const Scene& scene, const std::string& out_dir, const Packing& packing);

struct StageReport {
    std::string stage;
    std::int64_t steps = 0;
    double wall_seconds = 0;
    std::string stop_reason;
    Diagnostics end;
};

// One line of progress: called every log_every steps with the step count and the diagnostics.
using ProgressFn = std::function<void(const std::string& stage, std::int64_t step, std::int64_t of,
                                      const Diagnostics& d, double wall_seconds)>;

// Relax with the scene's criterion; every log_every steps appends a row to `log_csv` (may be
// null) and calls `progress` (may be empty).
StageReport relax(Engine& engine, const Scene& scene, std::string* log_csv, const ProgressFn& progress);

// The whole plain job into `out_dir` (created if needed): packing files, stages.csv, log.csv,
// run.log, scene.normalised.toml. Output files are written atomically.
// Returns the final packing (SI), for the scene's metrics.
Packing run_plain_job(const Scene& scene, const std::string& out_dir, const ProgressFn& progress, std::ostream& log);

}  // namespace packlab
