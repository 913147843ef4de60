// The VEM's result stage (METHOD.md s.3.5): what a finished structure is checked for and what its
// run folder records, whichever engine made it (packlab's run or an imported LAMMPS run).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "packlab/error.hpp"
#include "packlab/json.hpp"
#include "packlab/simulation.hpp"
#include "packlab/version.hpp"
#include "vem_setup.hpp"

namespace packlab::protocols {

namespace fs = std::filesystem;

VemResult result_stage(ProtocolContext& ctx, const VemSetup& setup, const State& structure, const VemRecord& record,
                       std::vector<std::string>& warnings) {
    const Scene& scene = *ctx.scene;
    const VemParams& v = setup.v;
    const UnitSystem& u = setup.u;
    const PeriodicBox box(setup.config.box_edge);
    VemResult out;
    out.cn = coordination(structure, box, structural, record.contact_tolerance, 2.0);
    if (!std::isfinite(out.cn.mean_cn) || !std::isfinite(out.cn.mean_overlap))
        throw NumericalError("VEM: the final structure has non-finite values");
    // The method's validity limits on the overlaps (s.3.5).
    if (out.cn.mean_overlap > 0.02)
        warnings.push_back(fmt::format("mean structural overlap {:.3g} of d_S exceeds 2 %: beyond the method's limit "
                                       "(METHOD.md s.3.5); fewer voids or a lower target give a valid structure",
                                       out.cn.mean_overlap));
    if (out.cn.max_overlap > 0.05)
        warnings.push_back(fmt::format("maximum structural overlap {:.3g} of d_S exceeds 5 %: beyond the method's limit",
                                       out.cn.max_overlap));

    std::error_code ec;
    fs::create_directories(ctx.out_dir, ec);
    out.packing = packing_from_state(structure, setup.config.box_edge, u.length(), {"structural"}, {v.density_s});
    out.written = write_output_packings(scene, ctx.out_dir, out.packing);
    ctx.result = out.packing;

    std::string warn_json = "[";
    for (const auto& w : warnings) warn_json += (warn_json.size() > 1 ? ", " : "") + json_string(w);
    warn_json += "]";
    const std::string json = fmt::format(
        "{{\n  \"packlab_version\": {},\n  \"protocol\": \"vem\",\n  {}\"seed\": {},\n  \"scene_file\": {},\n"
        "  \"scene\": {},\n"
        "  \"result\": {{\"n_structural\": {}, \"cn\": {}, \"target_cn\": {}, \"target_reached\": {}, \"cycles\": {}, "
        "\"void_radius_rS\": {}, \"mean_overlap\": {}, \"max_overlap\": {}, \"strain_energy_J\": {}, "
        "\"box_edge_m\": {}}},\n"
        "  \"timings\": {},\n  \"warnings\": {}\n}}\n",
        json_string(version()), record.provenance, v.seed, json_string(scene.path), json_string(scene.normalised),
        structure.size(), json_number(out.cn.mean_cn), json_number(v.target_cn), record.reached ? "true" : "false",
        record.cycles, json_number(record.void_radius_rS), json_number(out.cn.mean_overlap),
        json_number(out.cn.max_overlap), json_number(0.5 * out.cn.strain_energy_factor * u.energy()),
        json_number(out.packing.box_edge), record.timings, warn_json);
    write_file_atomically((fs::path(ctx.out_dir) / "run.json").string(), json);
    write_file_atomically((fs::path(ctx.out_dir) / "scene.normalised.toml").string(), scene.normalised);
    return out;
}

}  // namespace packlab::protocols
