#include "packlab/run_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <toml++/toml.h>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"

namespace fs = std::filesystem;

namespace packlab {

namespace {

// Every fixed name a run (protocol or plain job), its report or `packlab analyze` writes.
const std::set<std::string>& fixed_names() {
    static const std::set<std::string> names = {
        "scene.toml", "overrides.txt", "checkpoint.bin", "history.csv", "run.json", "results.json",
        "scene.normalised.toml", "log.csv", "stages.csv", "run.log", "index.html", "slice.png",
        "vem_history.png", lock_file};
    return names;
}

// The file's bytes, or "" when it is missing or unreadable: what the folder's state readers need
// (a missing run.json or results.json is a state, not an error).
std::string slurp(const fs::path& p) {
    try {
        return read_text_file(p.string());
    } catch (const UserError&) {
        return {};
    }
}

// The base name of the packing files, from the recorded scene's [output] (default "packing").
std::set<std::string> packing_stems(const fs::path& dir) {
    std::set<std::string> stems = {"packing"};
    for (const char* recorded : {"scene.normalised.toml", "scene.toml"}) {
        std::error_code ec;
        if (!fs::is_regular_file(dir / recorded, ec)) continue;
        try {
            const toml::table t = toml::parse_file((dir / recorded).string());
            if (auto name = t["output"]["name"].value<std::string>()) stems.insert(*name);
        } catch (const std::exception&) {
            // A damaged record names no packing: only the default name is recognised.
        }
    }
    return stems;
}

// The metrics results.json names (every top-level key but the provenance).
std::vector<std::string> result_metrics(const fs::path& dir) {
    std::vector<std::string> metrics;
    std::error_code ec;
    if (!fs::is_regular_file(dir / "results.json", ec)) return metrics;
    const auto j = nlohmann::json::parse(slurp(dir / "results.json"), nullptr, false);
    if (!j.is_object()) return metrics;
    for (const auto& [key, value] : j.items())
        if (key != "provenance" && value.is_object()) metrics.push_back(key);
    return metrics;
}

bool has_suffix(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_series_file(const std::string& name, const std::vector<std::string>& metrics) {
    if (!has_suffix(name, ".csv") && !has_suffix(name, ".png")) return false;
    return std::any_of(metrics.begin(), metrics.end(), [&](const std::string& m) { return name.rfind(m + "_", 0) == 0; });
}

// write_file_atomically's temporaries: NAME.tmp.PID.
bool is_atomic_temporary(const std::string& name) {
    const auto at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 >= name.size()) return false;
    return std::all_of(name.begin() + static_cast<std::ptrdiff_t>(at + 5), name.end(),
                       [](char c) { return c >= '0' && c <= '9'; });
}

nlohmann::ordered_json read_run_json(const fs::path& dir) {
    std::error_code ec;
    if (!fs::is_regular_file(dir / run_json_file, ec)) return nlohmann::ordered_json::object();
    auto j = nlohmann::ordered_json::parse(slurp(dir / run_json_file), nullptr, false);
    return j.is_object() ? j : nlohmann::ordered_json::object();
}

// Whether some process holds DIR's lock now (a probe that takes and drops it at once).
bool lock_is_held(const fs::path& dir) {
    const int fd = ::open((dir / lock_file).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
    ::close(fd);  // closing drops the probe's lock, if it took it
    return held;
}

FolderContents inspect(const fs::path& dir, bool probe_lock) {
    FolderContents c;
    std::error_code ec;
    c.exists = fs::is_directory(dir, ec);
    if (!c.exists) return c;
    const auto stems = packing_stems(dir);
    const auto metrics = result_metrics(dir);
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        const std::string name = it->path().filename().string();
        const std::string stem = it->path().stem().string(), ext = it->path().extension().string();
        const bool packing = stems.count(stem) && (ext == ".packing" || ext == ".data" || ext == ".xyz" || ext == ".xyzr" ||
                                                     ext == ".vtp");
        if (fixed_names().count(name) || packing || is_series_file(name, metrics) || is_atomic_temporary(name))
            c.packlab_files.push_back(name);
    }
    std::sort(c.packlab_files.begin(), c.packlab_files.end());
    const auto run = read_run_json(dir);
    if (run.contains("state") && run["state"].is_string()) c.state = run["state"].get<std::string>();
    if (run.contains("stage") && run["stage"].is_string()) c.stage = run["stage"].get<std::string>();
    if (run.contains("kept") && run["kept"].is_string()) c.kept = run["kept"].get<std::string>();
    c.stale = probe_lock && c.state == "running" && !lock_is_held(dir);
    return c;
}

// Files that say nothing about a run on their own: the lock (left by any writer) and the scene
// records, which may be the user's own scene kept in the folder. A replaced run keeps them too:
// the new run overwrites the records, and removing the scene being run would lose it.
bool is_bystander(const std::string& name) {
    return name == lock_file || name == "scene.toml" || name == "overrides.txt";
}

void remove_files(const fs::path& dir, const std::vector<std::string>& names) {
    for (const auto& n : names) {
        if (is_bystander(n)) continue;
        std::error_code ec;
        fs::remove(dir / n, ec);
        if (ec) throw IoError(fmt::format("{}: cannot remove the previous run's file: {}", (dir / n).string(), ec.message()));
    }
}

void require_folder_path(const std::string& dir) {
    if (dir.empty()) throw UserError("the output folder has an empty name");
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw UserError(fmt::format("{}: is a file, not a folder; give a folder for the outputs", dir));
}

void create_folder(const std::string& dir) {
    std::error_code ec;
    if (fs::is_directory(dir, ec)) return;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create the output folder: {}", dir, ec.message()));
}

}  // namespace

std::string FolderContents::describe() const {
    // The files that say what the run is come first; the lock file says nothing.
    std::vector<std::string> names;
    for (const char* key : {"run.json", "checkpoint.bin", "results.json"})
        if (std::find(packlab_files.begin(), packlab_files.end(), key) != packlab_files.end()) names.push_back(key);
    for (const auto& f : packlab_files)
        if (f != lock_file && std::find(names.begin(), names.end(), f) == names.end()) names.push_back(f);
    std::string files;
    const std::size_t shown = std::min<std::size_t>(names.size(), 5);
    for (std::size_t k = 0; k < shown; ++k) files += (k ? ", " : "") + names[k];
    if (names.size() > shown) files += fmt::format(" and {} more", names.size() - shown);
    std::string what = state.empty() ? "a packlab run" : fmt::format("a {} packlab run", stale ? "stopped" : state);
    if (state.empty() && !packlab_files.empty() &&
        std::all_of(packlab_files.begin(), packlab_files.end(), [](const std::string& f) {
            return f == "results.json" || has_suffix(f, ".csv") || has_suffix(f, ".png") || f == lock_file;
        }))
        what = "packlab results";
    return fmt::format("{} ({})", what, files);
}

bool FolderContents::holds_run() const {
    return std::any_of(packlab_files.begin(), packlab_files.end(), [](const std::string& f) { return !is_bystander(f); });
}

FolderContents inspect_folder(const std::string& dir) { return inspect(dir, true); }

std::vector<std::string> results_files(const std::string& dir) {
    std::vector<std::string> out;
    const auto metrics = result_metrics(dir);
    std::error_code ec;
    if (fs::is_regular_file(fs::path(dir) / "results.json", ec)) out.push_back("results.json");
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (it->is_regular_file(ec) && is_series_file(name, metrics)) out.push_back(name);
    }
    std::sort(out.begin(), out.end());
    return out;
}

FolderLock::FolderLock(const std::string& dir) {
    const fs::path path = fs::path(dir) / lock_file;
    m_fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (m_fd < 0) throw IoError(fmt::format("{}: cannot open the folder's lock file: {}", path.string(), std::strerror(errno)));
    if (::flock(m_fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string holder = slurp(path);
        ::close(m_fd);
        m_fd = -1;
        if (err == EWOULDBLOCK)
            throw UserError(fmt::format("{}: another packlab process (PID {}) is writing this folder; wait for it to "
                                        "end or stop it, or use another folder",
                                        dir, holder.empty() ? std::string("unknown") : holder));
        throw IoError(fmt::format("{}: cannot lock the folder: {}", path.string(), std::strerror(err)));
    }
    const std::string pid = std::to_string(::getpid());
    if (::ftruncate(m_fd, 0) != 0 || ::pwrite(m_fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        // The PID is only for the message another writer gets; the lock itself holds.
    }
}

FolderLock::~FolderLock() {
    if (m_fd >= 0) ::close(m_fd);  // releases the lock; the file stays (removing it would race a new writer)
}

RunFolder::RunFolder(const std::string& dir, FolderMode mode) : m_dir(dir) {
    require_folder_path(dir);
    std::error_code ec;
    if (mode == FolderMode::resume) {
        if (!fs::is_directory(dir, ec)) throw UserError(fmt::format("--resume {}: no such folder", dir));
    } else {
        m_created = !fs::exists(dir, ec);
        create_folder(dir);
    }
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        m_preexisting.insert(it->path().filename().string());
    m_lock.emplace(m_dir);
    m_found = inspect(m_dir, false);
    // We hold the lock: a run.json still saying "running" is from a process that has ended.
    m_found.stale = m_found.state == "running";
    if (mode == FolderMode::fresh && m_found.holds_run()) {
        const bool finished = m_found.state == "finished";
        throw UserError(fmt::format(
            "{}: holds {}; {}write to another folder, or add --force to replace it (removes only packlab's files)",
            m_dir, m_found.describe(),
            finished ? "" : fmt::format("continue it with `packlab run --resume {}`, ", m_dir)));
    }
    if (mode == FolderMode::replace) {
        remove_files(m_dir, m_found.packlab_files);
        m_found = FolderContents{};
        m_found.exists = true;
    }
}

bool RunFolder::discard() const {
    const std::set<std::string> ours = {run_json_file, lock_file, "scene.toml", "overrides.txt"};
    std::error_code ec;
    // Only when the run wrote nothing else: a protocol that refused late keeps its traces whole.
    for (fs::directory_iterator it(m_dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (!ours.count(name) && !m_preexisting.count(name)) return false;
    }
    for (const auto& name : ours)
        if (name == run_json_file || !m_preexisting.count(name)) fs::remove(fs::path(m_dir) / name, ec);
    if (m_created && fs::is_empty(m_dir, ec)) fs::remove(m_dir, ec);
    return true;
}

void RunFolder::set_state(const std::string& state, const std::string& stage, const std::string& error,
                          const std::string& kept) const {
    auto j = read_run_json(m_dir);
    j["state"] = state;
    if (stage.empty()) j.erase("stage");
    else j["stage"] = stage;
    if (error.empty()) j.erase("error");
    else j["error"] = error;
    if (kept.empty()) j.erase("kept");
    else j["kept"] = kept;
    write_file_atomically((fs::path(m_dir) / run_json_file).string(), j.dump(2) + "\n");
}

void prepare_results_folder(const std::string& dir, bool force) {
    require_folder_path(dir);
    create_folder(dir);
    const FolderContents found = inspect(dir, true);
    if (!found.holds_run()) return;
    if (!force)
        throw UserError(fmt::format("{}: holds {}; write to another folder, or add --force to replace the previous "
                                    "results (removes results.json and its series files only)",
                                    dir, found.describe()));
    remove_files(fs::path(dir), results_files(dir));
}

}  // namespace packlab
