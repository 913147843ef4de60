// The VEM as a LAMMPS input deck (issue 16): `packlab export lammps` writes in.vem and start.data,
// LAMMPS (under MPI, on a cluster) runs them, and `packlab import lammps` reads final.data and
// vem_history.csv back into an ordinary run folder. The deck runs the same stages as vem.cpp from
// the same placement; what it cannot do is said where it is refused or warned about.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "packlab/coordination.hpp"
#include "packlab/error.hpp"
#include "packlab/json.hpp"
#include "packlab/packing.hpp"
#include "packlab/simulation.hpp"
#include "packlab/version.hpp"
#include "vem.hpp"
#include "vem_setup.hpp"

namespace fs = std::filesystem;

namespace packlab::protocols {

namespace {

constexpr const char* deck_file = "in.vem";
constexpr const char* start_file = "start.data";
constexpr const char* final_file = "final.data";
constexpr const char* deck_history_file = "vem_history.csv";

void require_lammps_engine(const std::string& engine) {
    if (engine != "lammps") throw UserError(fmt::format("the VEM exports to lammps only, not to '{}'", engine));
}

// What the deck cannot express, refused with the reason (before anything is written).
void refuse_inexpressible(const VemSetup& s, const Scene& scene) {
    const VemParams& v = s.v;
    if (v.friction > 0)
        throw UserError(fmt::format("{}: [protocol] friction = {}: the LAMMPS deck has no tangential contact law yet "
                                    "(the paper's VEM is frictionless)", scene.path, v.friction));
    if (v.blowup_relax != "steps")
        throw UserError(fmt::format("{}: [protocol] blowup_relax = \"{}\": the LAMMPS deck relaxes each blow-up step "
                                    "for blowup_relax_steps steps only (blowup_relax = \"steps\")", scene.path,
                                    v.blowup_relax));
    if (v.contact_tolerance > 0)
        throw UserError(fmt::format("{}: [protocol] contact_tolerance = {}: the deck counts contacts with LAMMPS's "
                                    "compute coord/atom, which cannot look beyond the contact distance",
                                    scene.path, v.contact_tolerance));
    if (s.config.laws.size() != 4 || std::any_of(s.config.laws.begin(), s.config.laws.end(),
                                                  [](const PairLaw& l) { return l.viscous_normal != 0.0; }))
        throw UserError(fmt::format("{}: viscous contact damping: the LAMMPS deck has the local and the global "
                                    "damping only", scene.path));
}

// A linear spring between two species in series, K = k_a k_b / (k_a + k_b) (vem.cpp's engine).
double series(double a, double b) { return a * b / (a + b); }

// The deck's time step for radii r_S and r_V, as the engine computes it (Engine::compute_time_step):
// the safety fraction of the smallest sqrt(m_eff / K) over the pair types, or the fixed step. The
// void density is a number, or a deck variable (the blow-up's mass scaling, `v_rhov`).
std::string time_step_expression(const VemSetup& s, const std::string& void_density) {
    const EngineConfig& c = s.config;
    if (c.fixed_time_step > 0) return fmt::format("{}", c.fixed_time_step);
    const double ks = c.species[0].normal_stiffness, kv = c.species[1].normal_stiffness;
    // m = rho 4/3 pi r^3 per species, with the radii as the variables rs and rv.
    const std::string ms = fmt::format("({}*v_rs^3)", c.species[0].density * 4.0 / 3.0 * pi);
    const std::string mv = fmt::format("({}*{}*v_rv^3)", void_density, 4.0 / 3.0 * pi);
    // LAMMPS formulas have no two-argument min: min(a, b) = a (a < b) + b (a >= b), logicals being 1 or 0.
    const auto min = [](const std::string& a, const std::string& b) {
        return fmt::format("({0}*({0}<{1})+{1}*({0}>={1}))", a, b);
    };
    const std::string ss = fmt::format("sqrt(0.5*{}/{})", ms, series(ks, ks));
    const std::string sv = fmt::format("sqrt({0}*{1}/({0}+{1})/{2})", ms, mv, series(ks, kv));
    const std::string vv = fmt::format("sqrt(0.5*{}/{})", mv, series(kv, kv));
    return fmt::format("{}*{}", c.safety, min(min(ss, sv), vv));
}

std::string deck(const VemSetup& s, const Scene& scene, const std::vector<std::string>& notes) {
    const VemParams& v = s.v;
    const EngineConfig& c = s.config;
    const double ks = c.species[0].normal_stiffness, kv = c.species[1].normal_stiffness;
    const double rho_s = c.species[0].density, rho_v = c.species[1].density;
    std::ostringstream d;
    d << fmt::format("# The void expansion method on LAMMPS, written by packlab {} from {}.\n", version(), scene.path);
    d << "# Run it in this folder:  mpirun -np N lmp -in in.vem     then:  packlab import lammps . -o RUN\n";
    d << "# Reduced units (lj): length r_S, mass m_S, stiffness k_n,S (packlab's, METHOD.md s.2).\n";
    for (const auto& n : notes) d << "# note: " << n << "\n";
    d << fmt::format(
        "units lj\natom_style sphere\natom_modify map array\nboundary p p p\ncomm_modify vel yes\nnewton off\n"
        "read_data {}\n"
        "group structural type 1\ngroup void type 2\n"
        "neighbor {} bin\nneigh_modify delay 0 every 1 check yes\n",
        start_file, c.skin);
    // Linear springs in series per pair type, no viscous part, no friction.
    d << "pair_style granular\n";
    d << fmt::format("pair_coeff 1 1 hooke {} 0.0 tangential linear_nohistory 0.0 0.0\n", series(ks, ks));
    d << fmt::format("pair_coeff 1 2 hooke {} 0.0 tangential linear_nohistory 0.0 0.0\n", series(ks, kv));
    d << fmt::format("pair_coeff 2 2 hooke {} 0.0 tangential linear_nohistory 0.0 0.0\n", series(kv, kv));
    d << "fix integrate all nve/sphere\n";
    // PFC local damping, F -= alpha |F| sign(v) per component, and the global viscous damping c m v,
    // added after the contact forces (fix addforce evaluates all three before it adds any).
    d << "# Local damping (PFC): F -= alpha |F| sign(v) per component; global viscous: F -= c m v.\n";
    for (const char* k : {"x", "y", "z"})
        d << fmt::format("variable damp_{0} atom -{1}*abs(f{0})*((v{0}>0)-(v{0}<0))-{2}*mass*v{0}\n", k,
                         c.local_damping, c.viscous_damping);
    d << "fix damping all addforce v_damp_x v_damp_y v_damp_z\n";
    // The structural CN: structural neighbours closer than the contact distance 2 r_S, redefined as
    // the blow-up grows r_S (coord/atom takes one cutoff, and no longer than the pair cutoff).
    const auto count_contacts = [](const std::string& contact_distance) {
        return fmt::format("compute coord structural coord/atom cutoff {} 1\ncompute cn structural reduce ave c_coord\n",
                           contact_distance);
    };
    d << count_contacts(fmt::format("{}", 2.0 / static_cast<double>(v.blowup_steps + 1)));
    d << "compute ke all ke\nthermo_style custom step dt c_cn c_ke\nthermo_modify norm no\n";
    d << fmt::format("variable rs equal {}\nvariable rv equal {}\nvariable dt equal {}\n",
                     1.0 / static_cast<double>(v.blowup_steps + 1), v.initial_void_radius,
                     time_step_expression(s, fmt::format("{}", rho_v)));
    d << fmt::format("print \"stage,index,void_radius_rS,cn,kinetic_energy,steps,time_step\" file {} screen no\n",
                     deck_history_file);
    // Blow-up: m steps of +r_S/(m+1) on every structural radius, each relaxed (s.3.2).
    d << "# Blow-up.\n";
    d << fmt::format("variable k loop {}\nlabel blowup\n", v.blowup_steps);
    d << fmt::format("variable rs equal (${{k}}+1)/{}\n", v.blowup_steps + 1);
    d << fmt::format("variable ds equal 2*v_rs\nset group structural diameter ${{ds}}\n"
                     "set group structural density {}\n", rho_s);
    d << "uncompute cn\nuncompute coord\n" << count_contacts("${ds}");
    if (v.blowup_mass_scaling == "voids") {
        // The voids' mass raised to (k_n,V / k_n,S) times the structural mass (never lowered), so the
        // structure sets the step; the simulated time of blowup_relax_steps steps at the true masses,
        // in ceil(steps x true dt / dt) steps (vem.cpp, scaled_void_density). Max(a, b) as min above.
        d << fmt::format("variable rhow equal {}*{}*v_rs^3/v_rv^3\n", kv / ks, rho_s);
        d << fmt::format("variable rhov equal {0}*({0}>=v_rhow)+v_rhow*({0}<v_rhow)\n", rho_v);
        d << "set group void density ${rhov}\n";
        d << fmt::format("variable dtb equal {}\n", time_step_expression(s, "v_rhov"));
        d << fmt::format("variable nb equal ceil({}*v_dt/v_dtb)\n", v.blowup_relax_steps);
        d << fmt::format("timestep ${{dtb}}\nthermo {}\nrun ${{nb}}\n", std::max<std::int64_t>(v.blowup_relax_steps, 1));
    } else {
        d << fmt::format("timestep ${{dt}}\nthermo {}\nrun {}\n", std::max<std::int64_t>(v.blowup_relax_steps, 1),
                         v.blowup_relax_steps);
    }
    d << "print \"blowup,${k},${rv},$(c_cn),$(c_ke),$(step),$(dt)\" append " << deck_history_file << " screen no\n";
    d << "next k\njump SELF blowup\n";
    // Expansion: cycle c sets r_V = (c + 1) r_V0, then steps_per_cycle steps, until the CN target (s.3.3-4).
    d << "# Void expansion cycles, to the structural CN target.\n";
    d << fmt::format("variable reached equal 0\nvariable c loop {}\nlabel cycle\n", v.max_cycles);
    d << fmt::format("variable rv equal (${{c}}+1)*{}\n", v.initial_void_radius);
    d << fmt::format("variable dv equal 2*v_rv\nset group void diameter ${{dv}}\nset group void density {}\n", rho_v);
    d << fmt::format("timestep ${{dt}}\nthermo {}\nrun {}\n", v.steps_per_cycle, v.steps_per_cycle);
    d << "print \"cycle,${c},${rv},$(c_cn),$(c_ke),$(step),$(dt)\" append " << deck_history_file << " screen no\n";
    d << fmt::format("if \"$(c_cn) >= {}\" then \"variable reached equal 1\" \"jump SELF expanded\"\n", v.target_cn);
    d << "next c\njump SELF cycle\nlabel expanded\n";
    // The result: the structural particles alone (s.3.5).
    d << "# The result: the voids deleted, the structure written.\n";
    d << "delete_atoms group void compress no\n";
    d << fmt::format("write_data {} nocoeff\n", final_file);
    d << fmt::format("print \"done,${{reached}},${{rv}},,,$(step),\" append {} screen no\n", deck_history_file);
    return d.str();
}

struct DeckRow {
    std::string stage;
    std::int64_t index = 0;
    double void_radius = 0, cn = 0, kinetic_energy = 0, time_step = 0;
    std::int64_t steps = 0;
    bool has_measures = false;
};

// vem_history.csv as the deck wrote it; UserError naming the file and line when it is not.
std::vector<DeckRow> read_deck_history(const fs::path& file) {
    std::istringstream in(read_text_file(file));
    std::string line;
    std::vector<DeckRow> rows;
    int n = 0;
    while (std::getline(in, line)) {
        if (++n == 1 || line.empty()) continue;
        std::vector<std::string> f;
        std::stringstream cells(line);
        for (std::string cell; std::getline(cells, cell, ',');) f.push_back(cell);
        while (f.size() < 7) f.emplace_back();
        DeckRow r;
        r.stage = f[0];
        try {
            r.index = std::stoll(f[1]);
            r.void_radius = std::stod(f[2]);
            r.steps = std::stoll(f[5]);
            r.has_measures = !f[3].empty();
            if (r.has_measures) {
                r.cn = std::stod(f[3]);
                r.kinetic_energy = std::stod(f[4]);
                r.time_step = std::stod(f[6]);
            }
        } catch (const std::exception&) {
            throw UserError(fmt::format("{}:{}: not a line the deck writes: {}", file.string(), n,
                                        printable_excerpt(line)));
        }
        if (!std::isfinite(r.cn) || !std::isfinite(r.void_radius))
            throw NumericalError(fmt::format("{}:{}: a non-finite value: the LAMMPS run went unstable", file.string(), n));
        rows.push_back(r);
    }
    if (rows.empty() || rows.back().stage != "done")
        throw UserError(fmt::format("{}: the LAMMPS run did not finish (no 'done' line): run the deck to its end, "
                                    "then import", file.string()));
    return rows;
}

// LAMMPS's "Total wall time: H:MM:SS" in its log, in seconds; 0 when absent.
double lammps_wall_seconds(const fs::path& log) {
    std::error_code ec;
    if (!fs::is_regular_file(log, ec)) return 0;
    const std::string text = read_text_file(log);
    const auto at = text.rfind("Total wall time: ");
    if (at == std::string::npos) return 0;
    int h = 0, m = 0, s = 0;
    if (std::sscanf(text.c_str() + at, "Total wall time: %d:%d:%d", &h, &m, &s) != 3) return 0;
    return h * 3600.0 + m * 60.0 + s;
}

}  // namespace

void Vem::export_to(const std::string& engine, ProtocolContext& ctx) {
    require_lammps_engine(engine);
    const Scene& scene = *ctx.scene;
    VemSetup setup = box_stage(ctx);
    refuse_inexpressible(setup, scene);
    std::vector<std::string> notes;
    if (setup.v.cn_tolerance > 0)
        notes.push_back(fmt::format(
            "no refinement: the deck stops at the first cycle whose CN reaches {:.4g}, so its CN lands up to one "
            "cycle's jump above the target (packlab bisects the last cycle to within cn_tolerance = {})",
            setup.v.target_cn, setup.v.cn_tolerance));
    notes.push_back("velocity Verlet (LAMMPS) instead of packlab's leapfrog: the same dynamics to O(dt^2), not the "
                    "same bits");
    State state;
    if (!placement_stage(setup, scene, state, [] { return false; }))
        throw UserError("the placement was interrupted");
    std::error_code ec;
    fs::create_directories(ctx.out_dir, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create the folder: {}", ctx.out_dir, ec.message()));
    // Reduced units in the data file: lengths in r_S, densities such that m_S = 1.
    const Packing start = packing_from_state(state, setup.config.box_edge, 1.0, {"structural", "void"},
                                             {setup.config.species[0].density, setup.config.species[1].density});
    write_packing((fs::path(ctx.out_dir) / start_file).string(), start, PackingFormat::lammps_data);
    write_file_atomically((fs::path(ctx.out_dir) / deck_file).string(), deck(setup, scene, notes));
    std::ostream& log = *ctx.log;
    for (const auto& n : notes) log << "note: " << n << "\n";
    log << fmt::format("wrote {} and {} in {} ({} structural and {} void particles, box edge {} r_S)\n", deck_file,
                       start_file, ctx.out_dir, setup.v.n_structural, setup.v.n_void, setup.config.box_edge);
}

namespace {
// The CN of the deck's last measured stage (NaN when it measured none).
double last_measured_cn(const std::vector<DeckRow>& rows) {
    for (auto r = rows.rbegin(); r != rows.rend(); ++r)
        if (r->has_measures) return r->cn;
    return std::nan("");
}
}  // namespace

void Vem::import_from(const std::string& engine, const std::string& from, ProtocolContext& ctx) {
    require_lammps_engine(engine);
    VemSetup setup = box_stage(ctx);
    const VemParams& v = setup.v;
    const UnitSystem& u = setup.u;
    const fs::path dir(from);
    const std::vector<DeckRow> rows = read_deck_history(dir / deck_history_file);
    const Packing reduced = read_packing((dir / final_file).string(), PackingFormat::lammps_data);
    if (std::abs(reduced.box_edge - setup.config.box_edge) > 1e-9 * setup.config.box_edge)
        throw UserError(fmt::format("{}: box edge {} r_S, but the scene's is {} r_S: the output of another scene",
                                    (dir / final_file).string(), reduced.box_edge, setup.config.box_edge));
    State structure;
    for (const auto& p : reduced.particles) {
        if (p.species != structural)
            throw UserError(fmt::format("{}: particle {} is of type {}: the deck writes structural particles (type 1) "
                                        "only", (dir / final_file).string(), p.id, p.species + 1));
        structure.add(p.id, structural, p.x, p.y, p.z, p.radius, sphere_mass(p.radius, setup.config.species[0].density));
    }
    if (static_cast<std::int64_t>(structure.size()) != v.n_structural)
        throw UserError(fmt::format("{}: {} structural particles, the scene has {}", (dir / final_file).string(),
                                    structure.size(), v.n_structural));
    const bool reached = rows.back().index == 1;
    VemRecord record;
    record.reached = reached;
    record.void_radius_rS = v.initial_void_radius;
    for (const auto& r : rows)
        if (r.stage == "cycle") {
            record.cycles = r.index;
            record.void_radius_rS = r.void_radius;
        }
    std::vector<std::string> warnings = setup.warnings;
    warnings.push_back("made by LAMMPS from packlab's exported deck: no refinement of the last cycle");
    if (!reached)
        warnings.push_back(fmt::format("the target CN {:.4g} was not reached within max_cycles = {} (LAMMPS's last CN "
                                       "{:.4g})", v.target_cn, v.max_cycles, last_measured_cn(rows)));
    record.provenance = fmt::format("\"engine\": \"lammps\",\n  \"imported_from\": {},\n  ",
                                    json_string(fs::absolute(dir).lexically_normal().string()));
    record.timings = fmt::format("{{\"wall_s\": {}, \"steps\": {}}}",
                                 json_number(lammps_wall_seconds(dir / "log.lammps")), rows.back().steps);
    const VemResult result = result_stage(ctx, setup, structure, record, warnings);
    // The deck's history in packlab's history.csv columns (those LAMMPS measured).
    std::string history = "stage,index,void_radius_rS,void_radius_m,cn,kinetic_energy_J,steps,time_step_s\n";
    for (const auto& r : rows)
        if (r.has_measures)
            history += fmt::format("{},{},{},{},{},{},{},{}\n", r.stage, r.index, r.void_radius,
                                   r.void_radius * u.length(), r.cn, r.kinetic_energy * u.energy(), r.steps,
                                   r.time_step * u.time());
    write_file_atomically((fs::path(ctx.out_dir) / "history.csv").string(), history);
    const CoordinationResult& cn = result.cn;
    const std::int64_t cycles = record.cycles;
    const std::vector<std::string>& written = result.written;
    std::ostream& log = *ctx.log;
    log << fmt::format("imported the LAMMPS run in {}: {} cycles, CN {:.4g} (target {:.4g}), mean overlap {:.4g} and "
                       "max {:.4g} of d_S\n", from, cycles, cn.mean_cn, v.target_cn, cn.mean_overlap, cn.max_overlap);
    for (const auto& w : warnings) log << "warning: " << w << "\n";
    for (const auto& f : written) log << "wrote " << f << "\n";
}

}  // namespace packlab::protocols
