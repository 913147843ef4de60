// The `packlab` command line on bad input: the real executable is run on small scenes written by
// each test into its own temporary folder. The contract: one line on stderr starting with
// "packlab: error: " that names the file (and line where one applies), the offending key and what
// is allowed; exit code 2; and nothing written (the -o folder is not created, and an existing
// folder's files are left byte-identical). Plus a valid tiny run, and the CLI's own parse errors.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;

namespace {

const std::string packlab_binary = PACKLAB_BINARY_DIR "/headless/packlab";

// A tiny valid scene, 20 lines (the comments give the line numbers). Tests that need a bad scene
// replace one line (with_line) or append lines starting at line 21 (appended).
const std::vector<std::string> tiny_lines = {
    "[scene]",                    //  1
    "name = \"tiny\"",            //  2
    "seed = 3",                   //  3
    "",                           //  4
    "[box]",                      //  5
    "volume_fraction = 0.1",      //  6
    "",                           //  7
    "[[species]]",                //  8
    "name = \"a\"",               //  9
    "radius = 1e-6",              // 10
    "density = 1000.0",           // 11
    "normal_stiffness = 1e3",     // 12
    "count = 20",                 // 13
    "",                           // 14
    "[[contact]]",                // 15
    "between = [\"a\", \"a\"]",   // 16
    "",                           // 17
    "[relax]",                    // 18
    "steps = 10",                 // 19
    "log_every = 5",              // 20
};

std::string join_lines(const std::vector<std::string>& lines) {
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    return text;
}

std::string tiny_scene() { return join_lines(tiny_lines); }

// The tiny scene with line `number` (1-based) replaced by `text` (which may hold several lines).
std::string with_line(int number, const std::string& text) {
    std::vector<std::string> lines = tiny_lines;
    lines.at(static_cast<std::size_t>(number - 1)) = text;
    return join_lines(lines);
}

// The tiny scene with `extra` appended; its first line is line 21.
std::string appended(const std::string& extra) { return tiny_scene() + extra; }

void write_file(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    ASSERT_TRUE(out.good()) << "cannot write " << path;
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) out.push_back(line);
    return out;
}

using packlab::testing::shell_quote;
using packlab::testing::slurp;

struct RunResult {
    int exit_code = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};

// Every file under a folder with its bytes, for "left byte-identical" checks.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? slurp(e.path()) : "<not a file>";
    return files;
}

class CliErrors : public ::testing::Test {
protected:
    void SetUp() override {
        std::string templ = (fs::temp_directory_path() / "packlab_cli_errors.XXXXXX").string();
        ASSERT_NE(mkdtemp(templ.data()), nullptr) << "mkdtemp failed";
        dir_ = templ;
        scene_ = dir_ / "scene.toml";
    }
    void TearDown() override {
        std::error_code ec;
        if (!dir_.empty()) fs::remove_all(dir_, ec);
    }

    fs::path file(const std::string& name) const { return dir_ / name; }
    std::string scene_path() const { return scene_.string(); }
    void write_scene(const std::string& text) { write_file(scene_, text); }

    // Run packlab with `args` (each quoted for the shell); stdout and stderr go to files.
    RunResult run(const std::vector<std::string>& args) {
        const fs::path out = dir_ / "captured.stdout", err = dir_ / "captured.stderr";
        std::string command = shell_quote(packlab_binary);
        for (const auto& a : args) command += " " + shell_quote(a);
        command += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
        const int status = std::system(command.c_str());
        RunResult r;
        if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
        else if (status != -1 && WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
        r.out = slurp(out);
        r.err = slurp(err);
        fs::remove(out);
        fs::remove(err);
        return r;
    }

    // The whole user-error contract, for a `packlab run SCENE -o DIR extra...` that must fail:
    // run once with a fresh -o folder (must not be created) and once with an existing folder
    // holding a file (must be left byte-identical, nothing added). Each run must exit 2 and print
    // exactly one stderr line, starting "packlab: error: " and containing every `needles` item.
    void expect_rejected(const std::vector<std::string>& extra, const std::vector<std::string>& needles) {
        for (const bool existing : {false, true}) {
            SCOPED_TRACE(existing ? "with an existing output folder" : "with a fresh output folder");
            const fs::path out = dir_ / (existing ? "existing_out" : "fresh_out");
            std::map<std::string, std::string> before;
            if (existing) {
                fs::create_directories(out / "sub");
                write_file(out / "keep.txt", "precious results\n");
                write_file(out / "packing.packing", "an older packing, not to be replaced\n");
                write_file(out / "sub" / "nested.csv", "a,b\n1,2\n");
                before = snapshot(out);
            }
            std::vector<std::string> args = {"run", scene_path(), "-o", out.string()};
            args.insert(args.end(), extra.begin(), extra.end());
            const RunResult r = run(args);
            EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
            const std::vector<std::string> lines = lines_of(r.err);
            EXPECT_EQ(lines.size(), 1u) << "expected exactly one stderr line, got:\n" << r.err;
            ASSERT_FALSE(lines.empty()) << "nothing on stderr";
            const std::string& line = lines.front();
            EXPECT_EQ(line.rfind("packlab: error: ", 0), 0u) << "stderr line: " << line;
            for (const auto& n : needles) EXPECT_NE(line.find(n), std::string::npos)
                << "the message should contain \"" << n << "\"; it is:\n" << line;
            if (existing) {
                EXPECT_EQ(snapshot(out), before) << "the existing output folder was changed";
            } else {
                EXPECT_FALSE(fs::exists(out)) << "the output folder was created: " << out;
            }
        }
    }

    // The scene path with ":LINE:", as in "/tmp/.../scene.toml:7:".
    std::string at_line(int line) const { return scene_path() + ":" + std::to_string(line) + ":"; }

    fs::path dir_;
    fs::path scene_;
};

// ---- the positive runs ------------------------------------------------------------------------

TEST_F(CliErrors, ValidTinySceneWritesAllOutputsAndListsFrictionlessEffects) {
    write_scene(tiny_scene());
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    for (const char* name : {"packing.packing", "stages.csv", "log.csv", "run.log", "scene.normalised.toml"}) {
        EXPECT_TRUE(fs::is_regular_file(out / name)) << name << " missing";
        EXPECT_GT(fs::file_size(out / name), 0u) << name << " is empty";
    }
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
    const std::string log = slurp(out / "run.log");
    EXPECT_NE(log.find("effects built"), std::string::npos) << log;
    EXPECT_NE(log.find("no shear springs"), std::string::npos) << log;
    EXPECT_EQ(log.find("shear spring K_s"), std::string::npos) << log;
    EXPECT_EQ(slurp(out / "packing.packing").rfind("# packlab packing 1\n", 0), 0u);
}

TEST_F(CliErrors, FrictionWithShearStiffnessBuildsShearSprings) {
    std::vector<std::string> lines = tiny_lines;
    lines[12] = "count = 20\nshear_stiffness = 1e2";                 // after line 13
    lines[15] = "between = [\"a\", \"a\"]\nfriction = 0.3";          // after line 16
    write_scene(join_lines(lines));
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << "stderr:\n" << r.err;
    const std::string log = slurp(out / "run.log");
    EXPECT_NE(log.find("shear spring"), std::string::npos) << log;
    EXPECT_EQ(log.find("no shear springs"), std::string::npos) << log;
}

TEST_F(CliErrors, FrictionWithoutShearStiffnessBuildsNoShearSprings) {
    write_scene(with_line(16, "between = [\"a\", \"a\"]\nfriction = 0.3"));
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "1"});
    ASSERT_EQ(r.exit_code, 0) << "stderr:\n" << r.err;
    const std::string log = slurp(out / "run.log");
    EXPECT_NE(log.find("no shear springs"), std::string::npos) << log;
    EXPECT_EQ(log.find("shear spring K_s"), std::string::npos) << log;
}

// [box] is documented: "give edge, or volume_fraction ..., or neither when [start] packing gives the box".
TEST_F(CliErrors, StartPackingGivesTheBoxWhenBoxIsOmitted) {
    write_file(file("start.packing"),
               "# packlab packing 1\nbox_edge 1e-5\nspecies 1 a\nparticles 2\n# id species x y z r\n"
               "1 0 2e-6 2e-6 2e-6 1e-6\n2 0 6e-6 6e-6 6e-6 1e-6\n");
    std::vector<std::string> lines = tiny_lines;
    lines[4] = "";             // no [box]
    lines[5] = "";
    lines[12] = "count = 0";   // every particle comes from the packing
    write_scene(join_lines(lines) + "\n[start]\npacking = \"start.packing\"\n");
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "1"});
    EXPECT_EQ(r.exit_code, 0) << "stderr:\n" << r.err;
    EXPECT_TRUE(fs::is_regular_file(out / "packing.packing"));
}

TEST_F(CliErrors, PlainXyzrStartWithBoxEdgeRuns) {
    write_file(file("start.xyzr"), "# x y z r\n2e-6 2e-6 2e-6 1e-6\n6e-6 6e-6 6e-6 1e-6\n");
    std::vector<std::string> lines = tiny_lines;
    lines[5] = "edge = 1e-5";
    lines[12] = "count = 0";
    write_scene(join_lines(lines) + "\n[start]\npacking = \"start.xyzr\"\nbox_edge = 1e-5\n");
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "1"});
    EXPECT_EQ(r.exit_code, 0) << "stderr:\n" << r.err;
    EXPECT_TRUE(fs::is_regular_file(out / "packing.packing"));
}

// ---- the scene file ---------------------------------------------------------------------------

TEST_F(CliErrors, MissingSceneFile) {
    // scene.toml is never written.
    expect_rejected({}, {scene_path(), "no such"});
}

TEST_F(CliErrors, MalformedToml) {
    write_scene(with_line(11, "density = = 1000.0"));
    expect_rejected({}, {at_line(11), "TOML"});
}

TEST_F(CliErrors, MalformedTomlUnterminatedString) {
    write_scene(with_line(9, "name = \"a"));
    expect_rejected({}, {at_line(9), "TOML"});
}

TEST_F(CliErrors, UnknownSection) {
    write_scene(appended("\n[dampnig]\nlocal = 0.5\n"));  // header on line 22
    expect_rejected({}, {at_line(22), "dampnig", "allowed", "damping"});
}

TEST_F(CliErrors, SectionWrittenAsWrongKindOfTable) {
    write_scene(with_line(15, "[contact]"));  // must be [[contact]]
    expect_rejected({}, {at_line(15), "contact", "[[contact]]"});
}

TEST_F(CliErrors, UnknownKey) {
    write_scene(with_line(20, "log_evry = 5"));
    expect_rejected({}, {at_line(20), "log_evry", "allowed", "log_every"});
}

TEST_F(CliErrors, UnknownKeyInSpecies) {
    write_scene(with_line(13, "cuont = 20"));
    expect_rejected({}, {at_line(13), "cuont", "[[species]]", "count"});
}

TEST_F(CliErrors, WrongTypeInteger) {
    write_scene(with_line(19, "steps = \"ten\""));
    expect_rejected({}, {at_line(19), "'steps'", "an integer", "string"});
}

TEST_F(CliErrors, WrongTypeReal) {
    write_scene(with_line(10, "radius = \"big\""));
    expect_rejected({}, {at_line(10), "'radius'", "a real number"});
}

TEST_F(CliErrors, WrongTypeStringList) {
    write_scene(with_line(16, "between = \"a\""));
    expect_rejected({}, {at_line(16), "'between'", "a list of strings"});
}

TEST_F(CliErrors, OutOfRangeValue) {
    write_scene(appended("\n[damping]\nlocal = 1.5\n"));  // line 23
    expect_rejected({}, {at_line(23), "'local'", "1.5", "out of range", "allowed"});
}

TEST_F(CliErrors, NegativeRadius) {
    write_scene(with_line(10, "radius = -1e-6"));
    expect_rejected({}, {at_line(10), "'radius'", "allowed", "radius > 0"});
}

TEST_F(CliErrors, OutputFormatNotAChoice) {
    write_scene(appended("\n[output]\nformats = [\"native\", \"vtu\"]\n"));  // line 23
    expect_rejected({}, {at_line(23), "'formats'", "vtu", "native", "lammps", "vtk"});
}

TEST_F(CliErrors, VolumeFractionAboveDensestPacking) {
    write_scene(with_line(6, "volume_fraction = 0.75"));
    expect_rejected({}, {at_line(6), "'volume_fraction'", "0.75", "0.7404"});
}

TEST_F(CliErrors, BoxEdgeTooSmallForTheParticles) {
    // 20 spheres of radius 1 um cannot fit a 3 um box (fraction ~3.1 > 0.7405).
    write_scene(with_line(6, "edge = 3e-6"));
    expect_rejected({}, {scene_path() + ":", "edge", "0.7405"});
}

TEST_F(CliErrors, BoxEdgeTooSmallNamesTheBoxLine) {
    write_scene(with_line(6, "edge = 3e-6"));
    const RunResult r = run({"run", scene_path(), "-o", file("out").string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    // [box] is on line 5, edge on line 6: either is a fair place to point at.
    EXPECT_TRUE(r.err.find(at_line(5)) != std::string::npos || r.err.find(at_line(6)) != std::string::npos)
        << r.err;
}

TEST_F(CliErrors, BothEdgeAndVolumeFraction) {
    write_scene(with_line(6, "volume_fraction = 0.1\nedge = 1e-4"));
    expect_rejected({}, {scene_path(), "edge", "volume_fraction"});
}

TEST_F(CliErrors, ContactNamesUnknownSpecies) {
    write_scene(with_line(16, "between = [\"a\", \"b\"]"));
    expect_rejected({}, {at_line(16), "'b'", "[[contact]]", "defined: a"});
}

TEST_F(CliErrors, ContactBetweenNeedsTwoSpecies) {
    write_scene(with_line(16, "between = [\"a\"]"));
    expect_rejected({}, {at_line(16), "between", "two"});
}

TEST_F(CliErrors, MissingRequiredKey) {
    write_scene(with_line(10, "# radius forgotten"));
    // The [[species]] table starts on line 8; the message points at it.
    expect_rejected({}, {at_line(8), "missing required key 'radius'", "[[species]]", "m"});
}

TEST_F(CliErrors, MissingContactBetween) {
    write_scene(with_line(16, "friction = 0.0"));
    expect_rejected({}, {scene_path(), "missing required key 'between'", "[[contact]]"});
}

TEST_F(CliErrors, NoSpecies) {
    std::vector<std::string> lines(tiny_lines.begin(), tiny_lines.begin() + 7);  // [scene], [box]
    lines.insert(lines.end(), tiny_lines.begin() + 17, tiny_lines.end());         // [relax]
    write_scene(join_lines(lines));
    expect_rejected({}, {scene_path(), "[[species]]"});
}

TEST_F(CliErrors, NoContact) {
    std::vector<std::string> lines = tiny_lines;
    lines[14] = "# no [[contact]]";  // line 15
    lines[15] = "";                  // line 16
    write_scene(join_lines(lines));
    expect_rejected({}, {scene_path(), "[[contact]]"});
}

TEST_F(CliErrors, RepeatedSpeciesName) {
    write_scene(appended("\n[[species]]\nname = \"a\"\nradius = 1e-6\ndensity = 1.0\nnormal_stiffness = 1.0\n"));
    expect_rejected({}, {scene_path() + ":", "repeats the name 'a'"});
}

// ---- the start packing named by [start] packing -----------------------------------------------

TEST_F(CliErrors, StartPackingMissing) {
    write_scene(appended("\n[start]\npacking = \"nowhere.packing\"\n"));
    expect_rejected({}, {file("nowhere.packing").string(), "not found"});
}

TEST_F(CliErrors, StartPackingIsADirectory) {
    fs::create_directories(file("dir.packing"));
    write_scene(appended("\n[start]\npacking = \"dir.packing\"\n"));
    expect_rejected({}, {file("dir.packing").string(), "directory"});
}

TEST_F(CliErrors, StartPackingCorruptNumber) {
    write_file(file("bad.packing"),
               "# packlab packing 1\nbox_edge 1e-5\nspecies 1 a\nparticles 2\n# id species x y z r\n"
               "1 0 2e-6 2e-6 2e-6 1e-6\n2 0 6e-6 six 6e-6 1e-6\n");  // line 7
    write_scene(appended("\n[start]\npacking = \"bad.packing\"\n"));
    expect_rejected({}, {file("bad.packing").string() + ":7:", "six", "number"});
}

TEST_F(CliErrors, StartPackingNotAPacking) {
    write_file(file("bad.packing"), "hello, I am a text file\n");
    write_scene(appended("\n[start]\npacking = \"bad.packing\"\n"));
    expect_rejected({}, {file("bad.packing").string() + ":1:", "# packlab packing 1"});
}

TEST_F(CliErrors, StartPackingTruncated) {
    write_file(file("short.packing"),
               "# packlab packing 1\nbox_edge 1e-5\nspecies 1 a\nparticles 3\n# id species x y z r\n"
               "1 0 2e-6 2e-6 2e-6 1e-6\n2 0 6e-6 6e-6 6e-6 1e-6\n");
    write_scene(appended("\n[start]\npacking = \"short.packing\"\n"));
    expect_rejected({}, {file("short.packing").string() + ":", "truncated", "3"});
}

TEST_F(CliErrors, StartPackingTruncatedMidLine) {
    write_file(file("cut.packing"),
               "# packlab packing 1\nbox_edge 1e-5\nspecies 1 a\nparticles 2\n# id species x y z r\n"
               "1 0 2e-6 2e-6 2e-6 1e-6\n2 0 6e-6 6e");  // cut off in the middle of line 7
    write_scene(appended("\n[start]\npacking = \"cut.packing\"\n"));
    expect_rejected({}, {file("cut.packing").string() + ":7:"});
}

TEST_F(CliErrors, StartPackingEmptyFile) {
    write_file(file("empty.packing"), "");
    write_scene(appended("\n[start]\npacking = \"empty.packing\"\n"));
    expect_rejected({}, {file("empty.packing").string()});
}

TEST_F(CliErrors, StartPackingSpeciesNotInScene) {
    write_file(file("two.packing"),
               "# packlab packing 1\nbox_edge 1e-5\nspecies 2 a b\nparticles 2\n# id species x y z r\n"
               "1 0 2e-6 2e-6 2e-6 1e-6\n2 1 6e-6 6e-6 6e-6 1e-6\n");
    write_scene(appended("\n[start]\npacking = \"two.packing\"\n"));
    expect_rejected({}, {file("two.packing").string(), "species"});
}

TEST_F(CliErrors, StartPackingUnknownExtension) {
    write_file(file("start.foo"), "1 2 3 4\n");
    write_scene(appended("\n[start]\npacking = \"start.foo\"\n"));
    expect_rejected({}, {file("start.foo").string(), ".foo", ".packing"});
}

TEST_F(CliErrors, StartCorruptLammpsData) {
    write_file(file("bad.data"), "LAMMPS data file\n\ntwo atoms\n");
    write_scene(appended("\n[start]\npacking = \"bad.data\"\n"));
    expect_rejected({}, {file("bad.data").string() + ":"});
}

TEST_F(CliErrors, StartCorruptExtendedXyz) {
    write_file(file("bad.xyz"), "3\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1\n"
                                "a 0.1 0.1 0.1 0.05\n");  // 3 declared, 1 given
    write_scene(appended("\n[start]\npacking = \"bad.xyz\"\n"));
    expect_rejected({}, {file("bad.xyz").string() + ":"});
}

TEST_F(CliErrors, PlainXyzrStartWithoutBox) {
    write_file(file("start.xyzr"), "# x y z r\n2e-6 2e-6 2e-6 1e-6\n6e-6 6e-6 6e-6 1e-6\n");
    std::vector<std::string> lines = tiny_lines;
    lines[5] = "edge = 1e-5";
    lines[12] = "count = 0";
    write_scene(join_lines(lines) + "\n[start]\npacking = \"start.xyzr\"\n");
    // The scene key that gives the box is [start] box_edge: the message must say so.
    expect_rejected({}, {file("start.xyzr").string(), "no box", "box_edge"});
}

TEST_F(CliErrors, PlainXyzrStartCorrupt) {
    write_file(file("start.xyzr"), "# x y z r\n2e-6 2e-6 2e-6 1e-6\n6e-6 6e-6 6e-6\n");  // line 3: 3 fields
    std::vector<std::string> lines = tiny_lines;
    lines[5] = "edge = 1e-5";
    lines[12] = "count = 0";
    write_scene(join_lines(lines) + "\n[start]\npacking = \"start.xyzr\"\nbox_edge = 1e-5\n");
    expect_rejected({}, {file("start.xyzr").string() + ":3:", "x y z r"});
}

// ---- --set overrides --------------------------------------------------------------------------

TEST_F(CliErrors, SetUnknownKey) {
    write_scene(tiny_scene());
    // Not in scene.toml: the message must point at the --set, not at a line of the file.
    expect_rejected({"--set", "relax.stepz=3"}, {"--set", "stepz", "allowed", "steps"});
}

TEST_F(CliErrors, SetUnknownSection) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "foo.bar=3"}, {"--set", "foo", "allowed", "relax"});
    const RunResult r = run({"run", scene_path(), "-o", file("out").string(), "--set", "foo.bar=3"});
    EXPECT_EQ(r.err.find(":0:"), std::string::npos) << "a line 0 is no line: " << r.err;
}

TEST_F(CliErrors, SetWithoutEquals) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "relax.steps"}, {"--set", "relax.steps", "KEY=VALUE"});
}

TEST_F(CliErrors, SetWithEmptyKey) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "=5"}, {"--set", "KEY=VALUE"});
}

TEST_F(CliErrors, SetValueNotToml) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "relax.steps=ten"}, {"--set", "relax.steps", "ten", "TOML"});
}

TEST_F(CliErrors, SetIntoArrayOfTables) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "species.count=5"}, {"--set", "species.count", "[[species]]"});
}

TEST_F(CliErrors, SetWrongType) {
    write_scene(tiny_scene());
    // The bad value is on the command line, not on line 1 (or any line) of scene.toml.
    expect_rejected({"--set", "relax.steps=\"ten\""}, {"--set", "'steps'", "an integer"});
}

TEST_F(CliErrors, SetOutOfRange) {
    write_scene(tiny_scene());
    expect_rejected({"--set", "box.volume_fraction=0.9"}, {"--set", "'volume_fraction'", "0.9", "allowed"});
}

// ---- the command line itself ------------------------------------------------------------------

TEST_F(CliErrors, NoSubcommandExits2) {
    const RunResult r = run({});
    EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    EXPECT_FALSE(r.err.empty());
}

TEST_F(CliErrors, UnknownSubcommandExits2) {
    const RunResult r = run({"frobnicate"});
    EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    EXPECT_FALSE(r.err.empty());
}

TEST_F(CliErrors, UnknownOptionExits2AndWritesNothing) {
    write_scene(tiny_scene());
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--frobnicate"});
    EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    EXPECT_NE(r.err.find("--frobnicate"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliErrors, RunWithoutOutputFolderExits2) {
    write_scene(tiny_scene());
    const RunResult r = run({"run", scene_path()});
    EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    EXPECT_FALSE(r.err.empty());
}

TEST_F(CliErrors, BadThreadsValueExits2) {
    write_scene(tiny_scene());
    const fs::path out = file("out");
    const RunResult r = run({"run", scene_path(), "-o", out.string(), "--threads", "many"});
    EXPECT_EQ(r.exit_code, 2) << "stderr:\n" << r.err << "stdout:\n" << r.out;
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
