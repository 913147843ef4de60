// Bad input that used to crash, hang or lie (issue 11), through the real `packlab` binary and
// the real plugins: each case must end in one "packlab: error: " line naming what and where,
// exit 2 and nothing written, and quickly. Commands that could allocate gigabytes without their
// fix run under a virtual-memory limit and a timeout, so a regression fails the test instead of
// the machine.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::packlab_executable;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

// A small VEM scene; tests change it with --set.
const char* vem_scene = R"([scene]
name = "bad-input"

[protocol]
name = "vem"
n_structural = 1000
n_void = 1000
volume_fraction = 0.40
steps_per_cycle = 100
blowup_relax_steps = 100
max_cycles = 2
seed = 1
)";

// A plain job scene with `extra` lines in its [[species]] table.
std::string plain_scene(const std::string& box_line, const std::string& count_line) {
    return "[scene]\nname = \"plain\"\n\n[box]\n" + box_line +
           "\n\n[[species]]\nname = \"a\"\nradius = 1e-6\ndensity = 1000.0\nnormal_stiffness = 1e3\n" + count_line +
           "\n\n[[contact]]\nbetween = [\"a\", \"a\"]\n\n[relax]\nsteps = 10\nlog_every = 5\n";
}

// A LAMMPS data file (atom_style sphere) with the given header lines and atom lines.
std::string lammps(const std::string& header, const std::string& atoms) {
    return "written by hand\n\n" + header + "0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n\nAtoms # sphere\n\n" + atoms;
}

struct RunResult {
    int exit_code = -1;
    std::string out, err;
    double seconds = 0;
};

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
}

class BadInput : public ::testing::Test {
protected:
    void SetUp() override {
        std::string templ = (fs::temp_directory_path() / "packlab_bad_input.XXXXXX").string();
        ASSERT_NE(mkdtemp(templ.data()), nullptr);
        dir_ = templ;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    fs::path write(const std::string& name, const std::string& text) {
        const fs::path p = dir_ / name;
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }

    // The 3 GB address-space limit is a safety net (a refusal that came after allocating would hit
    // it instead of eating the machine). AddressSanitizer reserves terabytes of shadow address
    // space at start and cannot run under it, so the sanitizer build goes without the net.
#if defined(__SANITIZE_ADDRESS__)
    static constexpr const char* address_limit = "";
#else
    static constexpr const char* address_limit = "ulimit -v 3000000; ";
#endif

    // `packlab ARGS` under a 3 GB address-space limit and a 60 s timeout (exit 124 if it hangs;
    // SIGKILL 5 s later, since packlab takes timeout's SIGTERM as a stop request).
    RunResult run(const std::vector<std::string>& args, const std::string& shell_prefix = "") {
        std::string command = shell_quote(packlab_executable());
        for (const auto& a : args) command += " " + shell_quote(a);
        return shell(shell_prefix + address_limit + "env -u DISPLAY timeout -k 5 60 " + command +
                     " > " + shell_quote((dir_ / "out.txt").string()) + " 2> " +
                     shell_quote((dir_ / "err.txt").string()) + " < /dev/null");
    }

    RunResult shell(const std::string& script) {
        const auto t0 = std::chrono::steady_clock::now();
        const int status = std::system(("sh -c " + shell_quote(script)).c_str());
        RunResult r;
        r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
        r.out = slurp(dir_ / "out.txt");
        r.err = slurp(dir_ / "err.txt");
        return r;
    }

    // The user-error contract: exit 2, one stderr line "packlab: error: ..." holding every needle
    // and none of `absent`, and no output folder.
    void expect_refused(const RunResult& r, const std::vector<std::string>& needles,
                        const std::vector<std::string>& absent = {}) {
        EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
        const auto lines = lines_of(r.err);
        ASSERT_EQ(lines.size(), 1u) << "expected one stderr line, got:\n" << r.err;
        EXPECT_EQ(lines[0].rfind("packlab: error: ", 0), 0u) << lines[0];
        for (const auto& n : needles) EXPECT_NE(lines[0].find(n), std::string::npos) << "no \"" << n << "\" in:\n" << lines[0];
        for (const auto& n : absent) EXPECT_EQ(lines[0].find(n), std::string::npos) << "\"" << n << "\" in:\n" << lines[0];
        EXPECT_FALSE(fs::exists(out_dir())) << "the output folder was created";
    }

    fs::path out_dir() const { return dir_ / "out"; }
    RunResult run_vem(const std::vector<std::string>& sets) {
        const fs::path scene = write("vem.toml", vem_scene);
        std::vector<std::string> args = {"run", scene.string(), "-o", out_dir().string(), "--no-report"};
        for (const auto& s : sets) args.insert(args.end(), {"--set", s});
        return run(args);
    }
    RunResult analyze(const fs::path& packing, const std::vector<std::string>& extra = {}) {
        std::vector<std::string> args = {"analyze", packing.string(), "--metric", "coordination", "-o",
                                         out_dir().string()};
        args.insert(args.end(), extra.begin(), extra.end());
        return run(args);
    }

    fs::path dir_;
};

// ---- 1. LAMMPS type counts the file cannot back, and narrowing conversions ------------------------

TEST_F(BadInput, LammpsTypeCountBeyondWhatTheFileHoldsIsRefusedWithoutBuildingNames) {
    // Without the bound: one name per declared type, 2e9 strings, a hang at gigabytes.
    const fs::path huge = write("huge.data", lammps("1 atoms\n2000000000 atom types\n", "1 1 1.0 1.0 5 5 5\n"));
    RunResult r = analyze(huge);
    expect_refused(r, {huge.string() + ":4:", "2000000000 atom types", "1 atoms and 0 Masses entries"});
    EXPECT_LT(r.seconds, 30);

    // No types line, an atom of type 2e9: the same names from the largest type.
    const fs::path typed = write("typed.data", lammps("1 atoms\n", "1 2000000000 1.0 1.0 5 5 5\n"));
    expect_refused(analyze(typed), {typed.string() + ":10:", "atom type is 2000000000"});

    // 2^32 + 1 wrapped to 1 through static_cast<int> and was accepted.
    const fs::path wrapped = write("wrapped.data", lammps("1 atoms\n4294967297 atom types\n", "1 1 1.0 1.0 5 5 5\n"));
    expect_refused(analyze(wrapped), {wrapped.string() + ":4:", "4294967297", "more than packlab can index"});
}

TEST_F(BadInput, LammpsTypesDescribedByMassesAreAccepted) {
    // Three types, two of them only in Masses: backed by the file, a valid packing.
    const fs::path ok = write("ok.data", lammps("2 atoms\n3 atom types\n", "1 1 1.0 1.0 2 2 2\n2 1 1.0 1.0 7 7 7\n") +
                                             "\nMasses\n\n1 1.0\n2 1.0\n3 1.0\n");
    const RunResult r = analyze(ok);
    EXPECT_EQ(r.exit_code, 0) << r.err;
}

// ---- 2. memory from a user's number, and placement as a stop point --------------------------------

TEST_F(BadInput, VemRefusesAParticleCountBeyondTheMachinesMemoryBeforeAllocating) {
    // Without the estimate this placed 1e9 particles, past 6 GB (here: the 3 GB limit, exit 1).
    const RunResult r = run_vem({"protocol.n_structural=1000000000"});
    expect_refused(r, {"vem.toml", "n_structural = 1000000000", "of memory", "more than this machine's"});
    EXPECT_LT(r.seconds, 30);
}

TEST_F(BadInput, PlainJobRefusesACountBeyondTheMachinesMemoryBeforeAllocating) {
    const fs::path scene = write("plain.toml", plain_scene("volume_fraction = 0.1", "count = 1000000000"));
    const RunResult r = run({"run", scene.string(), "-o", out_dir().string()});
    expect_refused(r, {"plain.toml", "'a' count = 1000000000", "of memory"});
}

TEST_F(BadInput, SigtermDuringVemPlacementStopsWithinASecondAndWritesNoCheckpoint) {
    // Placing 3e6 particles takes several seconds; the signal comes after one. Before placement
    // was a stop point, the run placed them all, built the engine and stopped in blow-up step 1
    // with a checkpoint (53 s for SIGINT in the issue).
    const fs::path scene = write("vem.toml", vem_scene);
    const std::string command = shell_quote(packlab_executable()) + " run " + shell_quote(scene.string()) + " -o " +
                                shell_quote(out_dir().string()) + " --no-report --set protocol.n_structural=3000000";
    const RunResult r = shell(std::string(address_limit) + command + " > " + shell_quote((dir_ / "out.txt").string()) +
                              " 2> " + shell_quote((dir_ / "err.txt").string()) +
                              " & pid=$!; sleep 1; kill -TERM $pid; wait $pid");
    EXPECT_EQ(r.exit_code, 130) << r.err << r.out;
    EXPECT_NE(r.out.find("interrupted during the placement"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out_dir() / "checkpoint.bin"));
    EXPECT_FALSE(fs::exists(out_dir() / "packing.packing"));
    EXPECT_LT(r.seconds, 10) << "the stop was not honoured promptly";
}

// ---- 3. placements that cannot succeed ----------------------------------------------------------------

TEST_F(BadInput, VemRefusesVoidsBeyondTheRsaLimitUpFrontWithAHintForVem) {
    const RunResult r = run_vem({"protocol.n_void=1000000000"});
    expect_refused(r, {"vem.toml", "n_void = 1000000000", "random sequential addition", "initial_void_radius",
                       "blowup_steps"},
                   {"radius_scale"});
    EXPECT_LT(r.seconds, 10);
}

TEST_F(BadInput, VemPlacementFailureGivesTheVemHintNotRadiusScale) {
    // 0.35 of the box: below the RSA limit, so placement is tried, but it jams first.
    const RunResult r = run_vem({"protocol.n_void=7000", "protocol.initial_void_radius=0.5"});
    expect_refused(r, {"vem.toml", "VEM placement", "random placement failed", "fewer voids (n_void)"},
                   {"radius_scale"});
}

TEST_F(BadInput, PlainJobRefusesAPlacementBeyondTheRsaLimitWithTheRadiusScaleHint) {
    const fs::path scene = write("plain.toml", plain_scene("volume_fraction = 0.5", "count = 200"));
    expect_refused(run({"run", scene.string(), "-o", out_dir().string()}),
                   {"plain.toml", "cannot succeed", "0.500 of the box", "[start] radius_scale"});
}

// ---- 4. reduced quantities ------------------------------------------------------------------------------

TEST_F(BadInput, VemRefusesAStiffnessWhoseReducedValuesUnderflow) {
    // Was exit 1 "internal error": the void-void contact stiffness underflowed to 0.
    expect_refused(run_vem({"protocol.normal_stiffness_structural=1e300"}),
                   {"vem.toml", "normal_stiffness_void / normal_stiffness_structural", "reduced units"});
    expect_refused(run_vem({"protocol.density_void=1e-300"}), {"density_void / density_structural"});
}

// ---- 5-9. scene messages ----------------------------------------------------------------------------------

TEST_F(BadInput, TypeErrorsInProtocolAndMetricTablesNameTheLine) {
    // The tables were validated as copies, which toml++ makes without their source lines.
    std::string text = vem_scene;
    text.replace(text.find("n_void = 1000"), 13, "n_void = \"many\"");  // line 7
    const fs::path scene = write("type1.toml", text);
    expect_refused(run({"run", scene.string(), "-o", out_dir().string()}),
                   {scene.string() + ":7: [protocol] 'n_void' must be an integer, got string"});
    const fs::path metric = write("type2.toml", std::string(vem_scene) + "\n[[metric]]\nname = \"coordination\"\n"
                                                                         "species = \"all\"\n");  // line 16
    expect_refused(run({"run", metric.string(), "-o", out_dir().string()}),
                   {metric.string() + ":16: [[metric]] #1 'species' must be an integer, got string"});
}

TEST_F(BadInput, AFolderAsTheSceneIsSaidToBeAFolder) {
    const fs::path folder = dir_ / "some-folder";
    fs::create_directories(folder);
    expect_refused(run({"run", folder.string(), "-o", out_dir().string()}), {folder.string(), "is a folder"},
                   {"[[species]]", "--resume"});
    // A run folder: the hint says how to continue it.
    write("some-folder/scene.toml", vem_scene);
    expect_refused(run({"run", folder.string(), "-o", out_dir().string()}),
                   {"is a folder", "packlab run --resume " + folder.string()});
}

TEST_F(BadInput, SetWithATooDeepKeyPathSaysSo) {
    expect_refused(run_vem({"protocol.a.b=1"}), {"--set protocol.a.b", "too deep", "'a' is not a table in [protocol]"},
                   {"unknown section"});
}

TEST_F(BadInput, BoxVolumeFractionZeroIsRefusedByTheSchemaWithTheRange) {
    const fs::path scene = write("plain.toml", plain_scene("volume_fraction = 0", "count = 20"));
    expect_refused(run({"run", scene.string(), "-o", out_dir().string()}),
                   {scene.string() + ":5: [box] 'volume_fraction' = 0 is out of range: allowed 0 < volume_fraction"},
                   {"not defined"});
    const fs::path edge = write("edge.toml", plain_scene("edge = 0", "count = 20"));
    expect_refused(run({"run", edge.string(), "-o", out_dir().string()}), {"'edge' = 0 is out of range: allowed edge > 0"});
}

TEST_F(BadInput, NVoidZeroIsRefusedByTheSchemaThatDescribeShows) {
    expect_refused(run_vem({"protocol.n_void=0"}), {"'n_void' = 0 is out of range: allowed n_void >= 1",
                                                    "without voids nothing pushes"});
    const RunResult d = run({"describe", "protocol", "vem"});
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_NE(d.out.find("n_void >= 1"), std::string::npos) << d.out;
}

// ---- 10-12. packing files and images ----------------------------------------------------------------------

TEST_F(BadInput, BoxOptionIsRefusedForFilesWithTheirOwnBox) {
    const fs::path native = write("p.packing", "# packlab packing 1\nbox_edge 10\nspecies 1 a\nparticles 2\n"
                                               "1 0 2 2 2 1\n2 0 6 6 6 1\n");
    expect_refused(analyze(native, {"--box", "20"}), {native.string(), "carries its own box", "--box"});
    // Plain columns still take it.
    const fs::path plain = write("p.xyzr", "2 2 2 1\n6 6 6 1\n");
    EXPECT_EQ(analyze(plain, {"--box", "10"}).exit_code, 0);
}

TEST_F(BadInput, RenderSliceRefusesATinyImage) {
    const fs::path native = write("p.packing", "# packlab packing 1\nbox_edge 10\nspecies 1 a\nparticles 2\n"
                                               "1 0 2 2 5 1\n2 0 6 6 5 1\n");
    const fs::path png = dir_ / "s.png";
    const RunResult r = run({"render", "slice", native.string(), "--width", "1", "--height", "1", "-o", png.string()});
    expect_refused(r, {"--width 1", "16 to"}, {"ERR|"});
    EXPECT_FALSE(fs::exists(png));
    expect_refused(run({"render", "slice", native.string(), "--height", "100000", "-o", png.string()}),
                   {"--height 100000"});
}

TEST_F(BadInput, BinaryBytesInAPackingAreEscapedInTheMessage) {
    // A NUL used to cut the message short and control bytes reached the terminal raw.
    static const char bytes[] = "title\n\x01\x02garb\0age\xff \x1b[31m\n";
    const fs::path junk = write("junk.data", std::string(bytes, sizeof bytes - 1));
    const RunResult r = analyze(junk);
    expect_refused(r, {junk.string() + ":2:", "\\x01\\x02garb\\x00age\\xFF \\x1B[31m"});
    for (const char c : r.err)
        EXPECT_TRUE(c == '\n' || (static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f))
            << "raw byte " << static_cast<int>(static_cast<unsigned char>(c)) << " in the message";
}

// ---- 13. metrics name the packing file -----------------------------------------------------------------------

// Disabled until headless/main.cpp's analyze_command passes the packing's path to run_metrics
// (its fourth argument, `source`); run_metrics prefixes it to every message.
TEST_F(BadInput, MetricRefusalsNameThePackingFile) {
    const fs::path one = write("one.packing", "# packlab packing 1\nbox_edge 10\nspecies 1 a\nparticles 1\n1 0 2 2 2 1\n");
    const RunResult r = run({"analyze", one.string(), "--metric", "density_fluctuation", "-o", out_dir().string()});
    expect_refused(r, {one.string() + ": metric density_fluctuation:", "need at least 2"});
    const fs::path none = write("none.packing", "# packlab packing 1\nbox_edge 10\nspecies 1 a\nparticles 0\n");
    expect_refused(analyze(none), {none.string() + ": the packing has no particles to measure"});
}

}  // namespace
