// The VEM on LAMMPS (issue 16): `packlab export lammps` writes a deck that `mpirun -np 2 lmp` runs,
// and `packlab import lammps` turns its output into a run folder, as the program's own hints say.
// What only the feature produces: a structure made by another engine that reaches the CN target,
// whose contacts packlab counts exactly as LAMMPS counted them, and whose a and k lie within the
// spread of packlab's own runs of the same scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::fresh_dir;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

const std::string quick = std::string(PACKLAB_SOURCE_DIR) + "/scenes/quick.toml";
// scenes/quick.toml at 150 + 150 particles and 800 steps a cycle (400 per blow-up step): about a
// minute for LAMMPS on 2 ranks (its atom-style damping variables are slow), seconds for packlab.
const std::string small = "--set protocol.n_structural=150 --set protocol.n_void=150 "
                          "--set protocol.steps_per_cycle=800 --set protocol.blowup_relax_steps=400";

nlohmann::json json_of(const fs::path& file) { return nlohmann::json::parse(slurp(file)); }

double scalar(const nlohmann::json& results, const char* metric, const char* name) {
    return results.at(metric).at(name).at("value").get<double>();
}

}  // namespace

TEST(LammpsExport, TheDeckRunsUnderMpiAndImportsAsARunFolderLikePacklabsOwn) {
    const fs::path root = fresh_dir("lammps_export", "deck");
    const fs::path deck = root / "deck";
    // With the .vtp among the outputs, which the import writes as a run does (docs/lammps.md).
    ASSERT_EQ(run_packlab("export lammps " + shell_quote(quick) + " -o " + shell_quote(deck.string()) + " " + small +
                              " --set 'output.formats=[\"native\", \"vtk\"]'",
                          root),
              0)
        << slurp(root / "stderr.txt");
    const std::string hint = slurp(root / "stdout.txt");
    EXPECT_NE(hint.find("mpirun -np 2 lmp -in in.vem"), std::string::npos) << hint;
    EXPECT_NE(hint.find("no refinement"), std::string::npos) << hint;  // what the deck cannot do is said
    // As the hint says, as root (CI) with Open MPI's permission to.
    const std::string mpirun = "cd " + shell_quote(deck.string()) +
                               " && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe "
                               "-np 2 lmp -in in.vem > lmp.out 2>&1";
    ASSERT_EQ(std::system(mpirun.c_str()), 0) << "mpirun -np 2 lmp failed (LAMMPS and Open MPI come from "
                                                 "scripts/install-deps.sh):\n" << slurp(deck / "lmp.out");
    const fs::path run = root / "run";
    ASSERT_EQ(run_packlab("import lammps " + shell_quote(deck.string()) + " -o " + shell_quote(run.string()), root), 0)
        << slurp(root / "stderr.txt");
    EXPECT_TRUE(fs::exists(run / "packing.vtp"));
    EXPECT_NE(slurp(root / "stdout.txt").find("wrote " + (run / "packing.vtp").string()), std::string::npos)
        << slurp(root / "stdout.txt");

    const auto run_json = json_of(run / "run.json");
    EXPECT_EQ(run_json.at("state"), "finished");
    EXPECT_EQ(run_json.at("engine"), "lammps");
    const double target = run_json.at("result").at("target_cn").get<double>();
    ASSERT_TRUE(run_json.at("result").at("target_reached").get<bool>());
    // The deck stops at the first cycle whose CN (LAMMPS's coord/atom) reaches the target. packlab's
    // coordination metric on the imported packing must count the same contacts: the last CN the
    // deck reported, to the digits it printed.
    const auto results = json_of(run / "results.json");
    const double cn = scalar(results, "coordination", "cn");
    EXPECT_GE(cn, target);
    const std::string history = slurp(run / "history.csv");
    const auto last_line = history.substr(history.rfind('\n', history.size() - 2) + 1);
    std::vector<std::string> cells;
    std::stringstream row(last_line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    ASSERT_GE(cells.size(), 5u) << history;
    EXPECT_EQ(cells[0], "cycle") << history;
    EXPECT_NEAR(std::stod(cells[4]), cn, 1e-9) << history;
    // An ordinary run folder: analyze takes its packing.
    EXPECT_EQ(run_packlab("analyze " + shell_quote((run / "packing.packing").string()) + " --metric coordination -o " +
                              shell_quote((root / "a").string()),
                          root),
              0)
        << slurp(root / "stderr.txt");

    // packlab's own runs of the same scene, 3 seeds: LAMMPS's structure is one more realisation, so
    // its a and k lie within 3 standard deviations of their mean (sd * sqrt(1 + 1/3), the spread of
    // one realisation about a 3-seed mean; a wrong stiffness, damping or time step in the deck
    // moves them further: at this size a falls by about 0.05 per unit of CN).
    for (const char* name : {"a", "k"}) {
        std::vector<double> ours;
        for (int seed = 1; seed <= 3; ++seed) {
            const fs::path own = root / ("own" + std::to_string(seed));
            if (!fs::exists(own / "results.json")) {
                ASSERT_EQ(run_packlab("run " + shell_quote(quick) + " -o " + shell_quote(own.string()) + " " + small +
                                          " --set protocol.seed=" + std::to_string(seed) + " --no-report",
                                      root),
                          0)
                    << slurp(root / "stderr.txt");
            }
            const auto r = json_of(own / "results.json");
            ours.push_back(std::string(name) == "a" ? scalar(r, "pore_size", "a") : scalar(r, "voronoi", "k"));
        }
        const double mean = (ours[0] + ours[1] + ours[2]) / 3;
        double ss = 0;
        for (double v : ours) ss += (v - mean) * (v - mean);
        const double sd = std::sqrt(ss / 2);
        const double theirs = std::string(name) == "a" ? scalar(results, "pore_size", "a") : scalar(results, "voronoi", "k");
        EXPECT_LE(std::abs(theirs - mean), 3 * sd * std::sqrt(1 + 1.0 / 3))
            << name << ": LAMMPS " << theirs << ", packlab " << ours[0] << " " << ours[1] << " " << ours[2];
    }
}

// What the deck cannot express is refused in one line, and nothing is written.
TEST(LammpsExport, ASceneTheDeckCannotExpressIsRefused) {
    const fs::path root = fresh_dir("lammps_export", "refused");
    EXPECT_EQ(run_packlab("export lammps " + shell_quote(quick) + " -o " + shell_quote((root / "d").string()) +
                              " --set protocol.friction=0.5",
                          root),
              2);
    EXPECT_NE(slurp(root / "stderr.txt").find("friction = 0.5: the LAMMPS deck has no tangential contact law yet"),
              std::string::npos)
        << slurp(root / "stderr.txt");
    EXPECT_FALSE(fs::exists(root / "d" / "in.vem"));
    EXPECT_EQ(run_packlab("export gromacs " + shell_quote(quick) + " -o " + shell_quote((root / "d").string()), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("unknown engine 'gromacs'; known: lammps"), std::string::npos);
    // A scene without a [protocol] has nothing to export (checked in export_scene, scene_run.cpp).
    const std::string relax = std::string(PACKLAB_SOURCE_DIR) + "/scenes/relax.toml";
    EXPECT_EQ(run_packlab("export lammps " + shell_quote(relax) + " -o " + shell_quote((root / "p").string()), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("runs no [protocol]: there is nothing to export"), std::string::npos)
        << slurp(root / "stderr.txt");
    EXPECT_FALSE(fs::exists(root / "p" / "scene.toml"));
    // An import of a folder LAMMPS has not finished in names what is missing.
    ASSERT_EQ(run_packlab("export lammps " + shell_quote(quick) + " -o " + shell_quote((root / "e").string()) + " " + small,
                          root),
              0);
    EXPECT_EQ(run_packlab("import lammps " + shell_quote((root / "e").string()) + " -o " +
                              shell_quote((root / "r").string()),
                          root),
              2);
    EXPECT_NE(slurp(root / "stderr.txt").find("vem_history.csv: cannot be read"), std::string::npos)
        << slurp(root / "stderr.txt");
}
