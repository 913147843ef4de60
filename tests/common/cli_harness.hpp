// Shared by the tests that run the packlab executable: fresh folders, running it, reading files.
#pragma once
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace packlab::testing {

namespace fs = std::filesystem;

inline const std::string& packlab_executable() {
    static const std::string path = std::string(PACKLAB_BINARY_DIR) + "/headless/packlab";
    return path;
}

// The per-process roots that fresh_dir made, removed when the process exits if every test passed.
// A failed test, or PACKLAB_KEEP_TEST_DIRS=1, keeps them (their paths are printed on stderr).
class TestDirRoots {
public:
    void add(const fs::path& root) {
        for (const auto& r : roots_)
            if (r == root) return;
        roots_.push_back(root);
    }
    ~TestDirRoots() {
        if (::getpid() != owner_) return;  // a forked child that exits normally leaves them alone
        const char* keep = std::getenv("PACKLAB_KEEP_TEST_DIRS");
        const bool keep_asked = keep && std::string(keep) == "1";
        // The UnitTest singleton is never destroyed, so it can be asked during static destruction.
        const bool failed = ::testing::UnitTest::GetInstance()->Failed();
        for (const auto& r : roots_) {
            if (keep_asked || failed) {
                std::fprintf(stderr, "packlab tests: kept %s (%s)\n", r.c_str(),
                             failed ? "a test failed" : "PACKLAB_KEEP_TEST_DIRS=1");
                continue;
            }
            std::error_code ec;
            fs::remove_all(r, ec);
        }
    }

private:
    std::vector<fs::path> roots_;
    pid_t owner_ = ::getpid();
};

inline TestDirRoots& test_dir_roots() {
    static TestDirRoots roots;
    return roots;
}

// An empty folder under the temporary directory, unique to this process and `suite`:
// TMPDIR/packlab_SUITE_PID/NAME. The whole TMPDIR/packlab_SUITE_PID is removed at exit unless a
// test failed or PACKLAB_KEEP_TEST_DIRS=1 (see TestDirRoots).
inline fs::path fresh_dir(const std::string& suite, const std::string& name) {
    const fs::path root = fs::temp_directory_path() / ("packlab_" + suite + "_" + std::to_string(::getpid()));
    test_dir_roots().add(root);
    const fs::path d = root / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

inline std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Single-quote for /bin/sh.
inline std::string shell_quote(const std::string& s) {
    std::string out = "'";
    for (char c : s) {
        if (c == '\'') out += "'\\''";
        else out += c;
    }
    return out + "'";
}

// Runs `packlab ARGS` with no DISPLAY (and ENV, "NAME=value ...", added to its environment);
// stdout and stderr go to DIR/stdout.txt and DIR/stderr.txt.
// Returns the exit code (-1 if it did not exit normally).
inline int run_packlab(const std::string& args, const fs::path& dir, const std::string& env = "") {
    const std::string cmd = "env -u DISPLAY " + env + " " + packlab_executable() + " " + args + " > " +
                            shell_quote((dir / "stdout.txt").string()) + " 2> " + shell_quote((dir / "stderr.txt").string());
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace packlab::testing
