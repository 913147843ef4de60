// Shared by the tests that stop the packlab executable part-way: start it in the background,
// wait for a line of its output, send it a signal, collect its exit.
#pragma once
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "cli_harness.hpp"

namespace packlab::testing {

struct Exit {
    bool signalled = false;
    int code = -1;  // exit status, or the signal's number when signalled
};

// A packlab process started with `args` in `cwd`; stdout and stderr go to the files named.
class Background {
public:
    // `own_group`: the process leads a process group of its own, as a job started at a terminal
    // does, so that signal_group() reaches it and its group the way Ctrl-C would.
    Background(const std::vector<std::string>& args, const fs::path& out, const fs::path& err,
               const fs::path& cwd = fs::current_path(), bool own_group = false)
        : m_out(out), m_err(err) {
        m_pid = ::fork();
        if (m_pid == 0) {
            if (own_group) ::setpgid(0, 0);
            const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (o < 0 || e < 0 || ::dup2(o, 1) < 0 || ::dup2(e, 2) < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(127);
            ::unsetenv("DISPLAY");
            std::vector<char*> argv;
            std::string exe = packlab_executable();
            argv.push_back(exe.data());
            std::vector<std::string> copy = args;
            for (auto& a : copy) argv.push_back(a.data());
            argv.push_back(nullptr);
            ::execv(exe.c_str(), argv.data());
            ::_exit(127);
        }
    }
    ~Background() {
        if (m_pid > 0 && !m_reaped) {  // a failed test: never leave it running
            ::kill(m_pid, SIGKILL);
            ::waitpid(m_pid, nullptr, 0);
        }
    }
    Background(const Background&) = delete;
    Background& operator=(const Background&) = delete;

    pid_t pid() const { return m_pid; }

    // Waits until `file` contains `text` (true), or the process ended or `timeout` passed (false).
    bool wait_for(const fs::path& file, const std::string& text, std::chrono::seconds timeout = std::chrono::seconds(120)) {
        const auto end = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < end) {
            if (slurp(file).find(text) != std::string::npos) return true;
            int status = 0;
            if (!m_reaped && ::waitpid(m_pid, &status, WNOHANG) == m_pid) {
                m_reaped = true;
                m_status = status;
                return slurp(file).find(text) != std::string::npos;
            }
            if (m_reaped) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return false;
    }
    bool wait_for_stdout(const std::string& text) { return wait_for(m_out, text); }
    bool wait_for_stderr(const std::string& text) { return wait_for(m_err, text); }

    void signal(int sig) const {
        if (!m_reaped) ::kill(m_pid, sig);
    }
    // To its whole process group (started with own_group), as a terminal's Ctrl-C.
    void signal_group(int sig) const {
        if (!m_reaped) ::kill(-m_pid, sig);
    }

    Exit wait() {
        if (!m_reaped) {
            ::waitpid(m_pid, &m_status, 0);
            m_reaped = true;
        }
        Exit e;
        e.signalled = WIFSIGNALED(m_status);
        e.code = e.signalled ? WTERMSIG(m_status) : WEXITSTATUS(m_status);
        return e;
    }

private:
    fs::path m_out, m_err;
    pid_t m_pid = -1;
    bool m_reaped = false;
    int m_status = 0;
};

}  // namespace packlab::testing
