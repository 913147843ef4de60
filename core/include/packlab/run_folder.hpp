// A run folder: one run per folder, an exclusive lock for the run's lifetime, and the run's state
// recorded in run.json ("state": running | stopped | finished | failed), so that a reader (the
// GUI, a study, `packlab analyze`) knows what it is looking at. The policy is the same for the
// CLI and the GUI: a fresh run refuses a folder that holds a packlab run unless it replaces it
// (--force), which removes only the files packlab writes; --resume continues.
#pragma once
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace packlab {

inline constexpr const char* run_json_file = "run.json";
inline constexpr const char* lock_file = ".packlab.lock";

enum class FolderMode {
    fresh,    // a new run: refuse a folder that holds a packlab run
    replace,  // a new run: remove the previous run's outputs first (--force)
    resume,   // continue the run in the folder
};

// What a folder holds, as far as packlab is concerned.
struct FolderContents {
    bool exists = false;
    // Names (not paths) of the files packlab writes found there, sorted. The scene records
    // (scene.toml, overrides.txt) are among them, but alone they are no run: a user may keep the
    // scene in the folder it runs into.
    std::vector<std::string> packlab_files;
    std::string state;                       // run.json's "state", or "" when there is none
    std::string stage;                       // run.json's "stage" ("protocol", "metrics"), or ""
    std::string kept;                        // run.json's "kept" (a stopped run: what it resumes after), or ""
    bool stale = false;  // state "running" but no process holds the lock: it died without saying so
    bool holds_run() const;
    // One phrase for messages: "a finished run (run.json, packing.packing, ...)".
    std::string describe() const;
};

// The names packlab writes into a run or results folder, found in `dir`: the fixed names of run
// folders, the packings named by the recorded scene's [output], each metric's series files named
// in results.json, and the temporary files of interrupted atomic writes.
FolderContents inspect_folder(const std::string& dir);

// Only the analysis outputs of `dir`: results.json and the series files it names.
std::vector<std::string> results_files(const std::string& dir);

// An exclusive lock (flock) on DIR/.packlab.lock for as long as the object lives. The file holds
// the holder's PID, so a second writer is told who holds it (UserError, exit 2).
class FolderLock {
public:
    explicit FolderLock(const std::string& dir);
    ~FolderLock();
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;

private:
    int m_fd = -1;
};

// Opens `dir` for a run in `mode`: refuses a path that is a file; creates the folder when it is
// missing (not for resume); takes the lock; applies the folder policy (UserError saying what is
// there and how to proceed; with replace, removes the previous run's files). Holds the lock until
// destroyed.
class RunFolder {
public:
    RunFolder(const std::string& dir, FolderMode mode);
    const std::string& dir() const { return m_dir; }
    bool created() const { return m_created; }  // the folder did not exist before
    // What the folder held when it was opened (for resume: the state to continue from).
    const FolderContents& found() const { return m_found; }
    // Records the run's state in run.json, keeping every other key (a protocol's result among
    // them). `stage` says where a run stopped or failed; `error` why it failed.
    // `kept` (stopped runs) is what the folder keeps to resume from, e.g. "cycle 4".
    void set_state(const std::string& state, const std::string& stage = "", const std::string& error = "",
                   const std::string& kept = "") const;
    // A fresh run refused before it wrote its outputs (bad parameters, too little memory): removes
    // the traces this run left (run.json, and the lock file and scene records when they were not
    // there before) and the folder when the run made it and it is empty again. Does nothing, and
    // returns false, when the run wrote anything else.
    bool discard() const;

private:
    bool m_created = false;
    std::string m_dir;
    std::set<std::string> m_preexisting;  // every file name in the folder when it was opened
    FolderContents m_found;
    std::optional<FolderLock> m_lock;
};

// For `packlab analyze -o DIR`: creates `dir` if needed and refuses one that already holds
// results (or a run) unless `force`, which removes the previous results.json and its series files
// (never a run's packing or data). Call it once everything is computed, so that a refusal writes
// nothing.
void prepare_results_folder(const std::string& dir, bool force);

}  // namespace packlab
