// `packlab list`, `packlab describe`, `--plugin` and the protocol path of `packlab run`, with the
// test plugins (tests/plugins/fixtures): the real executable, each test in its own folder.
#include <gtest/gtest.h>

#include "packlab/plugin_abi.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;

namespace {

const std::string packlab_binary = PACKLAB_BINARY_DIR "/headless/packlab";
const std::string root = PACKLAB_TEST_PLUGIN_ROOT;
std::string plugin(const std::string& rel) { return root + "/" + rel + ".packlab.so"; }

void write_file(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

using packlab::testing::shell_quote;
using packlab::testing::slurp;

struct RunResult {
    int exit_code = -1;
    std::string out, err;
};

const char* const noop_scene =
    "[scene]\n"
    "name = \"noop\"\n"
    "seed = 11\n"
    "\n"
    "[protocol]\n"
    "name = \"test_noop\"\n"
    "count = 3\n";

class PluginCli : public ::testing::Test {
protected:
    void SetUp() override {
        std::string templ = (fs::temp_directory_path() / "packlab_plugin_cli.XXXXXX").string();
        ASSERT_NE(mkdtemp(templ.data()), nullptr);
        dir_ = templ;
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path file(const std::string& name) const { return dir_ / name; }

    // Runs packlab with `args`; `env` is prepended to the command (e.g. "PACKLAB_PLUGIN_PATH=...").
    RunResult run(const std::vector<std::string>& args, const std::string& env = "", const std::string& cwd = "") {
        const fs::path out = dir_ / "captured.stdout", err = dir_ / "captured.stderr";
        std::string command = cwd.empty() ? "" : "cd " + shell_quote(cwd) + " && ";
        command += "env -u PACKLAB_PLUGIN_PATH " + env + " " + shell_quote(packlab_binary);
        for (const auto& a : args) command += " " + shell_quote(a);
        command += " >" + shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
        const int status = std::system(command.c_str());
        RunResult r;
        if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
        r.out = slurp(out);
        r.err = slurp(err);
        fs::remove(out);
        fs::remove(err);
        return r;
    }

    fs::path dir_;
};

bool contains(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

TEST_F(PluginCli, ListShowsComponentWithPluginIdAndVersion) {
    const RunResult r = run({"--plugin", plugin("good/good"), "list"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "protocols:")) << r.out;
    EXPECT_TRUE(contains(r.out, "test_noop")) << r.out;
    // The component's line names its plugin and version.
    std::istringstream lines(r.out);
    bool found = false;
    for (std::string line; std::getline(lines, line);)
        if (contains(line, "test_noop") && contains(line, "test.good") && contains(line, "1.0.0")) found = true;
    EXPECT_TRUE(found) << r.out;
    EXPECT_TRUE(contains(r.out, "plugins:")) << r.out;
    EXPECT_TRUE(contains(r.out, plugin("good/good"))) << r.out;
    EXPECT_TRUE(contains(r.out, "test plugin: the no-op protocol")) << r.out;
}

TEST_F(PluginCli, PluginOptionAfterTheSubcommand) {
    const RunResult r = run({"list", "--plugin", plugin("good/good"), "--plugin", plugin("other/other")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test_noop")) << r.out;
    EXPECT_TRUE(contains(r.out, "test_other")) << r.out;
}

TEST_F(PluginCli, PluginFileNameWithoutAFolder) {
    const RunResult r = run({"--plugin", "good.packlab.so", "list"}, "", root + "/good");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test_noop")) << r.out;
}

TEST_F(PluginCli, PluginPathIsScanned) {
    const RunResult r = run({"list"}, "PACKLAB_PLUGIN_PATH=" + shell_quote(root + "/other"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test_other")) << r.out;
}

TEST_F(PluginCli, ExplicitPluginWinsOverPluginPath) {
    const RunResult r = run({"--plugin", plugin("good_v2/good_v2"), "list"},
                            "PACKLAB_PLUGIN_PATH=" + shell_quote(root + "/good"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test.good 2.0.0")) << r.out;
    EXPECT_FALSE(contains(r.out, "test.good 1.0.0")) << r.out;
    EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(PluginCli, DescribeProtocol) {
    const RunResult r = run({"--plugin", plugin("good/good"), "describe", "protocol", "test_noop"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test.good 1.0.0")) << r.out;
    for (const char* needle : {"marker", "noop-ran.txt", "count", "integer", "count >= 0", "wait_for_stop"})
        EXPECT_TRUE(contains(r.out, needle)) << needle << " not in:\n" << r.out;
}

TEST_F(PluginCli, DescribeSceneSection) {
    const RunResult r = run({"describe", "scene", "damping"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* needle : {"damping", "local", "viscous", "1/s"})
        EXPECT_TRUE(contains(r.out, needle)) << needle << " not in:\n" << r.out;
}

TEST_F(PluginCli, DescribeUnknownsExit2ListingWhatExists) {
    RunResult r = run({"describe", "scene", "dampin"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "'dampin'") && contains(r.err, "damping") && contains(r.err, "integrator")) << r.err;
    r = run({"--plugin", plugin("good/good"), "describe", "protocol", "test_nop"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "'test_nop'") && contains(r.err, "test_noop")) << r.err;
    r = run({"describe", "gadget", "x"});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "'gadget'") && contains(r.err, "protocol") && contains(r.err, "scene")) << r.err;
    for (const RunResult* x : {&r}) EXPECT_EQ(std::count(x->err.begin(), x->err.end(), '\n'), 1) << x->err;
}

TEST_F(PluginCli, BadPluginOnTheCommandLineExits2WithOneLine) {
    for (const std::string name : {"bad_abi", "bad_size", "bad_api", "bad_minor", "bad_tag", "no_symbol", "clash", "throws"}) {
        const std::string f = plugin("broken/" + name);
        const RunResult r = run({"--plugin", plugin("good/good"), "--plugin", f, "list"});
        EXPECT_EQ(r.exit_code, 2) << name;
        EXPECT_EQ(r.err.rfind("packlab: error: plugin " + f + ": refused: ", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_TRUE(r.out.empty()) << r.out;
    }
    const RunResult r = run({"--plugin", plugin("broken/bad_api"), "list"});
    EXPECT_TRUE(contains(r.err, "API major 9, host has " + std::to_string(PACKLAB_API_MAJOR))) << r.err;
}

// Built with -D_GLIBCXX_USE_CXX11_ABI=0: the build-tag refusal the docs promise, not the dynamic
// loader's "undefined symbol" (which needs the tag read before the symbols resolve).
TEST_F(PluginCli, OtherStringAbiPluginGetsTheBuildTagMessage) {
    const std::string f = plugin("old_abi/old_abi");
    const RunResult r = run({"--plugin", f, "list"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err.rfind("packlab: error: plugin " + f + ": refused: build tag \"", 0), 0u) << r.err;
    EXPECT_TRUE(contains(r.err, "libstdc++-cxx11abi0")) << r.err;
    EXPECT_FALSE(contains(r.err, "undefined symbol")) << r.err;
}

// A broken file on PACKLAB_PLUGIN_PATH is skipped with a warning and listed as refused; the
// other plugins work. A clash refuses the plugin that came second (broken/clash, after good/).
TEST_F(PluginCli, BrokenFilesOnThePluginPathAreSkippedAndListedAsRefused) {
    const std::string path = "PACKLAB_PLUGIN_PATH=" + shell_quote(root + "/good:" + root + "/broken");
    const RunResult r = run({"list"}, path);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "test_noop")) << r.out;
    const std::size_t refused = r.out.find("refused:\n");
    ASSERT_NE(refused, std::string::npos) << r.out;
    const std::string listed = r.out.substr(refused);
    for (const std::string name : {"bad_abi", "bad_size", "bad_api", "bad_minor", "bad_tag", "no_symbol", "clash", "throws"}) {
        const std::string f = plugin("broken/" + name);
        EXPECT_TRUE(contains(listed, "  " + f + "\n    plugin " + f + ": refused: ")) << name << "\n" << listed;
        EXPECT_TRUE(contains(r.err, "packlab: warning: plugin " + f + ": refused: ")) << name << "\n" << r.err;
    }
    EXPECT_TRUE(contains(listed, "protocol 'test_noop' is already registered by plugin test.good 1.0.0")) << listed;
    // The protocol of the good plugin runs beside them.
    write_file(file("scene.toml"), noop_scene);
    const RunResult ran = run({"run", file("scene.toml").string(), "-o", file("out").string()}, path);
    ASSERT_EQ(ran.exit_code, 0) << ran.err;
    EXPECT_TRUE(contains(slurp(file("out") / "noop-ran.txt"), "ran test.good 1.0.0"));
}

// A command that needs a component of a refused plugin fails, and says which files were refused.
TEST_F(PluginCli, ACommandNeedingARefusedPluginNamesTheRefusedFiles) {
    write_file(file("scene.toml"), "[scene]\nname = \"x\"\n\n[protocol]\nname = \"test_clash_first\"\n");
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string()},
                            "PACKLAB_PLUGIN_PATH=" + shell_quote(root + "/good:" + root + "/broken"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    const std::string last = r.err.substr(r.err.rfind("packlab: error: "));
    EXPECT_TRUE(contains(last, "unknown protocol 'test_clash_first'")) << last;
    EXPECT_TRUE(contains(last, "refused plugins, which may hold it: ")) << last;
    EXPECT_TRUE(contains(last, plugin("broken/clash"))) << last;
    EXPECT_FALSE(fs::exists(file("out")));
}

TEST_F(PluginCli, BadPluginStopsARunBeforeItWritesAnything) {
    write_file(file("scene.toml"), noop_scene);
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string(), "--plugin",
                             plugin("good/good"), "--plugin", plugin("broken/bad_tag")});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "build tag")) << r.err;
    EXPECT_FALSE(fs::exists(file("out")));
}

TEST_F(PluginCli, ProtocolSceneRunsThroughTheProtocol) {
    write_file(file("scene.toml"), noop_scene);
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string(), "--plugin",
                             plugin("good/good"), "--set", "protocol.count=5"});
    ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
    EXPECT_TRUE(contains(r.out, "test_noop: ran")) << r.out;
    const std::string marker = slurp(file("out") / "noop-ran.txt");
    EXPECT_TRUE(contains(marker, "ran test.good 1.0.0")) << marker;
    EXPECT_TRUE(contains(marker, "count 5")) << marker;
    EXPECT_TRUE(contains(marker, "resume -")) << marker;
    EXPECT_TRUE(contains(marker, "seed 11")) << marker;
    // What --resume needs: the scene, byte for byte, and the overrides.
    EXPECT_EQ(slurp(file("out") / "scene.toml"), noop_scene);
    EXPECT_EQ(slurp(file("out") / "overrides.txt"), "protocol.count=5\n");
}

TEST_F(PluginCli, ResumeReadsTheSceneAndOverridesFromTheFolder) {
    write_file(file("scene.toml"), noop_scene);
    RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string(), "--plugin",
                       plugin("good/good"), "--set", "protocol.count=6"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    fs::remove(file("scene.toml"));  // the copy in out/ is what resumes
    fs::remove(file("out") / "noop-ran.txt");
    // A finished run is not run again: --resume says so and does nothing.
    r = run({"run", "--resume", file("out").string(), "--plugin", plugin("good/good")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "this run is finished")) << r.out;
    EXPECT_FALSE(fs::exists(file("out") / "noop-ran.txt"));
    // As packlab records a run stopped in its protocol (run.json's state), so that it resumes.
    write_file(file("out") / "run.json", "{\"state\": \"stopped\", \"stage\": \"protocol\"}\n");
    r = run({"run", "--resume", file("out").string(), "--plugin", plugin("good/good")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string marker = slurp(file("out") / "noop-ran.txt");
    EXPECT_TRUE(contains(marker, "count 6")) << marker;
    EXPECT_TRUE(contains(marker, "resume " + file("out").string())) << marker;
    EXPECT_EQ(slurp(file("out") / "scene.toml"), noop_scene);
}

TEST_F(PluginCli, ResumeErrors) {
    RunResult r = run({"run", "--resume", file("nowhere").string(), "--plugin", plugin("good/good")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "nowhere")) << r.err;
    fs::create_directories(file("empty"));
    r = run({"run", "--resume", file("empty").string(), "--plugin", plugin("good/good")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "scene.toml")) << r.err;
    r = run({"run", "--resume", file("empty").string(), "-o", file("other").string(), "--plugin", plugin("good/good")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(contains(r.err, "-o")) << r.err;
    EXPECT_FALSE(fs::exists(file("other")));
    r = run({"run", "--plugin", plugin("good/good")});
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_FALSE(r.err.empty());
}

TEST_F(PluginCli, ProtocolRefusingItsParametersLeavesNoFolder) {
    write_file(file("scene.toml"), noop_scene);
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string(), "--plugin",
                             plugin("good/good"), "--set", "protocol.refuse=true"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "refused its parameters")) << r.err;
    EXPECT_FALSE(fs::exists(file("out")));
}

TEST_F(PluginCli, BadProtocolParameterWritesNothing) {
    write_file(file("scene.toml"), noop_scene);
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string(), "--plugin",
                             plugin("good/good"), "--set", "protocol.count=-1"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "'count'")) << r.err;
    EXPECT_FALSE(fs::exists(file("out")));
}

TEST_F(PluginCli, UnknownProtocolWithoutThePluginExits2) {
    write_file(file("scene.toml"), noop_scene);
    const RunResult r = run({"run", file("scene.toml").string(), "-o", file("out").string()});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(contains(r.err, "unknown protocol 'test_noop'")) << r.err;
    EXPECT_FALSE(fs::exists(file("out")));
}

// Ctrl-C during a protocol run: the protocol sees stop_requested, finishes cleanly, exit 130.
TEST_F(PluginCli, InterruptRequestsAStop) {
    write_file(file("scene.toml"), std::string(noop_scene) + "wait_for_stop = true\n");
    const std::string out = file("out").string();
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const std::string scene = file("scene.toml").string(), good = plugin("good/good");
        const std::string log = file("log.txt").string();
        FILE* f = freopen(log.c_str(), "w", stdout);
        FILE* g = freopen(log.c_str(), "a", stderr);
        (void)f;
        (void)g;
        unsetenv("PACKLAB_PLUGIN_PATH");
        execl(packlab_binary.c_str(), "packlab", "run", scene.c_str(), "-o", out.c_str(), "--plugin", good.c_str(),
              static_cast<char*>(nullptr));
        _exit(127);
    }
    const fs::path marker = fs::path(out) / "noop-ran.txt";
    for (int i = 0; i < 1000 && !fs::exists(marker); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_TRUE(fs::exists(marker)) << slurp(file("log.txt"));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    kill(pid, SIGINT);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal: " << slurp(file("log.txt"));
    EXPECT_EQ(WEXITSTATUS(status), 130) << slurp(file("log.txt"));
    EXPECT_TRUE(contains(slurp(marker), "stopped\n")) << slurp(marker);
    EXPECT_FALSE(contains(slurp(marker), "not stopped")) << slurp(marker);
    EXPECT_TRUE(contains(slurp(file("log.txt")), "--resume")) << slurp(file("log.txt"));
}

}  // namespace
