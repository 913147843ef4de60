// Shared by the tests that run the packlab executable: fresh folders, running it, reading files.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace packlab::testing {

namespace fs = std::filesystem;

inline const std::string& packlab_executable() {
    static const std::string path = std::string(PACKLAB_BINARY_DIR) + "/headless/packlab";
    return path;
}

// An empty folder under the temporary directory, unique to this process and `suite`.
inline fs::path fresh_dir(const std::string& suite, const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("packlab_" + suite + "_" + std::to_string(::getpid())) / name;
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

// Runs `packlab ARGS` with no DISPLAY; stdout and stderr go to DIR/stdout.txt and DIR/stderr.txt.
// Returns the exit code (-1 if it did not exit normally).
inline int run_packlab(const std::string& args, const fs::path& dir) {
    const std::string cmd = "env -u DISPLAY " + packlab_executable() + " " + args + " > " +
                            shell_quote((dir / "stdout.txt").string()) + " 2> " + shell_quote((dir / "stderr.txt").string());
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace packlab::testing
