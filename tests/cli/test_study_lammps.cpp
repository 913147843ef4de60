// A study whose runs go through LAMMPS (issue 16): `packlab study --engine lammps --np N`, and the
// cluster path, `--decks-only` then the decks run by the loop docs/lammps.md gives, then
// `--resume`. What only the feature produces: run folders that LAMMPS made (run.json "engine":
// "lammps"), aggregated by the study; and a resume that imports finished decks without starting
// LAMMPS again (the deck's LAMMPS log is the one the loop wrote, byte for byte).
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::fresh_dir;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

// scenes/quick.toml at 150 + 150 particles and 200 steps a cycle: a few seconds of LAMMPS on one
// rank. The physics of the deck is checked by test_lammps_export; this is the plumbing.
std::string study_file(const fs::path& dir) {
    const fs::path f = dir / "study.toml";
    std::ofstream(f) << "[study]\nname = \"lmp\"\nscene = \"" << PACKLAB_SOURCE_DIR
                     << "/scenes/quick.toml\"\nseeds = [1, 2]\n\n[sweep]\n\"protocol.n_structural\" = [150]\n"
                        "\"protocol.n_void\" = [150]\n\"protocol.steps_per_cycle\" = [200]\n"
                        "\"protocol.blowup_relax_steps\" = [100]\n";
    return f.string();
}

nlohmann::json json_of(const fs::path& file) { return nlohmann::json::parse(slurp(file)); }

void expect_lammps_runs(const fs::path& study) {
    const auto j = json_of(study / "study.json");
    ASSERT_EQ(j.at("points").size(), 1u);
    EXPECT_EQ(j.at("points")[0].at("runs").size(), 2u) << j.dump();
    for (const char* run : {"base-s1", "base-s2"}) {
        const auto r = json_of(study / "runs" / run / "run.json");
        EXPECT_EQ(r.at("state"), "finished");
        EXPECT_EQ(r.at("engine"), "lammps");
        EXPECT_TRUE(fs::exists(study / "runs" / run / "results.json"));
    }
}

class StudyLammps : public ::testing::Test {
protected:
    void SetUp() override {
        // CI runs as root; Open MPI refuses root without these (docs/lammps.md).
        ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
        ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    }
};

}  // namespace

TEST_F(StudyLammps, EachRunGoesThroughMpirunAndTheStudyAggregatesThem) {
    const fs::path root = fresh_dir("study_lammps", "engine");
    const fs::path out = root / "out";
    ASSERT_EQ(run_packlab("study " + shell_quote(study_file(root)) + " -o " + shell_quote(out.string()) +
                              " --engine lammps --np 1 --no-report",
                          root),
              0)
        << slurp(root / "stderr.txt") << slurp(out / "logs" / "base-s1.log");
    expect_lammps_runs(out);
    EXPECT_NE(slurp(out / "logs" / "base-s1.log").find("mpirun -np 1 lmp -in in.vem"), std::string::npos);
    EXPECT_EQ(slurp(out / "engine.txt"), "lammps 1\n");
    // A resume keeps the engine and cannot switch it.
    EXPECT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --engine other", root), 2);
    EXPECT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --threads 2", root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("with --engine give the MPI ranks per run with --np"), std::string::npos)
        << slurp(root / "stderr.txt");
}

TEST_F(StudyLammps, DecksOnlyThenTheDocumentedLoopThenResumeImportsWithoutRunningAgain) {
    const fs::path root = fresh_dir("study_lammps", "decks");
    const fs::path out = root / "out";
    ASSERT_EQ(run_packlab("study " + shell_quote(study_file(root)) + " -o " + shell_quote(out.string()) +
                              " --engine lammps --np 1 --decks-only --no-report",
                          root),
              0)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("2 decks listed in"), std::string::npos) << slurp(root / "stdout.txt");
    EXPECT_FALSE(fs::exists(out / "runs" / "base-s1" / "run.json"));  // nothing ran
    const std::string decks = slurp(out / "decks.txt");
    EXPECT_NE(decks.find((out / "runs" / "base-s1" / "lammps").string()), std::string::npos) << decks;
    // The loop of docs/lammps.md, as a user without a scheduler types it.
    const std::string loop = "cd " + shell_quote(root.string()) +
                             " && while read -r d; do (cd \"$d\" && mpirun -np 1 lmp -in in.vem < /dev/null > lmp.out "
                             "2>&1); done < " + shell_quote((out / "decks.txt").string());
    ASSERT_EQ(std::system(("bash -c " + shell_quote(loop)).c_str()), 0);
    const std::string log_before = slurp(out / "runs" / "base-s1" / "lammps" / "log.lammps");
    ASSERT_NE(log_before.find("Total wall time"), std::string::npos) << log_before;
    ASSERT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --no-report", root), 0)
        << slurp(root / "stderr.txt") << slurp(out / "logs" / "base-s1.log");
    expect_lammps_runs(out);
    EXPECT_NE(slurp(out / "logs" / "base-s1.log").find("LAMMPS finished this deck already"), std::string::npos)
        << slurp(out / "logs" / "base-s1.log");
    EXPECT_EQ(slurp(out / "runs" / "base-s1" / "lammps" / "log.lammps"), log_before);  // not run again
}

// One run: a folder holding a run is refused without --force, and bad --engine / --np values
// are one-line refusals that write nothing.
TEST_F(StudyLammps, RunWithEngineRefusals) {
    const fs::path root = fresh_dir("study_lammps", "refusals");
    const std::string quick = shell_quote(std::string(PACKLAB_SOURCE_DIR) + "/scenes/quick.toml");
    EXPECT_EQ(run_packlab("run " + quick + " -o " + shell_quote((root / "a").string()) + " --engine gromacs", root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("unknown engine 'gromacs'"), std::string::npos) << slurp(root / "stderr.txt");
    EXPECT_FALSE(fs::exists(root / "a"));
    EXPECT_EQ(run_packlab("run " + quick + " -o " + shell_quote((root / "a").string()) + " --np 2", root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("--np is the MPI ranks of --engine lammps"), std::string::npos);
    EXPECT_EQ(run_packlab("run --resume " + shell_quote(root.string()) + " --engine lammps", root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("a LAMMPS deck has no checkpoint"), std::string::npos)
        << slurp(root / "stderr.txt");
}
