// Run folders through the real binary and the real plugins, as a user types the commands:
// `packlab run --resume DIR` (the README's form and the program's own hint) after SIGINT and
// SIGKILL at every kind of stage, the metrics of a run stopped after its protocol, one run per
// folder (refusal, --force, no stale files), the lock, the recorded states, thread counts, and
// I/O failures with their own exit code.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "../common/cli_harness.hpp"
#include "../common/process_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::Background;
using packlab::testing::Exit;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

fs::path fresh(const std::string& name) { return packlab::testing::fresh_dir("run_folder", name); }

const std::string quick = std::string(PACKLAB_SOURCE_DIR) + "/scenes/quick.toml";

// scenes/quick.toml made small enough for a test (300 + 300 particles, about 4 s). The last cycle
// is refined over all its 8 bisections, a wide stage to stop in: with 300 particles the CN moves
// in steps of 2/300, so the target 4.71 is never met within the tolerance 0.001.
const std::vector<std::string> small = {
    "--set", "protocol.n_structural=300", "--set", "protocol.n_void=300", "--set", "protocol.steps_per_cycle=1500",
    "--set", "protocol.blowup_relax_steps=800", "--set", "protocol.target_cn=4.71", "--set", "protocol.cn_tolerance=0.001",
    "--set", "protocol.refine_bisections=8"};

std::vector<std::string> run_args(const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"run", quick};
    a.insert(a.end(), small.begin(), small.end());
    a.insert(a.end(), {"-o", out.string(), "--no-report"});
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

std::string join_quoted(const std::vector<std::string>& args) {
    std::string s;
    for (const auto& a : args) s += " " + shell_quote(a);
    return s;
}

// Runs to the end (exit 0 expected by the caller) with stdout/stderr in `logs`.
int run_to_end(const std::vector<std::string>& args, const fs::path& logs) {
    return run_packlab(join_quoted(args), logs);
}

// The files every run of the quick scene writes that must be bit-identical between an
// uninterrupted run and a stopped-and-resumed one (history.csv differs in its wall-time column).
const std::vector<std::string> data_files = {"packing.packing", "packing.data", "packing.xyz", "results.json",
                                             "pore_size_exclusion_probability.csv", "voronoi_volumes.csv",
                                             "coordination_distribution.csv"};

// history.csv without its last column (wall seconds).
std::string history_without_wall(const fs::path& file) {
    std::istringstream in(slurp(file));
    std::string out;
    for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
}

std::string state_of(const fs::path& dir) {
    std::smatch m;
    const std::string json = slurp(dir / "run.json");
    return std::regex_search(json, m, std::regex("\"state\": \"([a-z]+)\"")) ? m[1].str() : "";
}

// Starts a run into `out`, stops it with SIGINT once its stderr shows `text`, expects exit 130.
void run_and_stop_at(const fs::path& out, const std::string& text, const fs::path& logs) {
    Background p(run_args(out), logs / "stopped.out", logs / "stopped.err");
    ASSERT_TRUE(p.wait_for(logs / "stopped.err", text)) << slurp(logs / "stopped.err");
    p.signal(SIGINT);
    ASSERT_EQ(p.wait().code, 130) << slurp(logs / "stopped.err");
}

struct Stop {
    std::string name;
    std::string wait_file;  // "stderr", "stdout" or a file in the run folder
    std::string wait_text;
    int signal;
    std::string log_says;  // what the stopped run's log says about where it stopped ("" for SIGKILL)
};

}  // namespace

// The README's `packlab run --resume DIR`, alone, after a stop in each kind of stage, gives the
// packing and the numbers of an uninterrupted run bit for bit, and is a real resume: it starts
// from the stage the checkpoint names (no placement, no blow-up step it had done), and removes
// the checkpoint at the end. Caught mutations: restarting from scratch on --resume (blow-up
// lines reappear on the resumed run's stderr); comparing the scene with its path comment (exit 2
// "belongs to another scene", as the bug report found).
TEST(RunFolder, ResumeAloneAfterAStopInEveryStageEqualsAnUninterruptedRun) {
    const fs::path root = fresh("resume");
    ASSERT_EQ(run_to_end(run_args(root / "whole"), root), 0) << slurp(root / "stderr.txt");
    ASSERT_EQ(state_of(root / "whole"), "finished") << slurp(root / "whole" / "run.json");

    const std::vector<Stop> stops = {
        {"sigint_cycle", "stderr", "VEM cycle 3 ", SIGINT, "interrupted"},
        {"sigkill_cycle", "stderr", "VEM cycle 4 ", SIGKILL, ""},
        {"sigint_blowup", "stderr", "VEM blow-up 2/10", SIGINT, "blow-up"},
        {"sigint_refine", "history.csv", "refine,1,", SIGINT, "while refining"},
    };
    for (const auto& stop : stops) {
        SCOPED_TRACE(stop.name);
        const fs::path dir = root / stop.name;
        fs::create_directories(dir);
        const fs::path out = dir / "run";
        {
            Background p(run_args(out), dir / "stdout.txt", dir / "stderr.txt");
            const fs::path watched = stop.wait_file == "stderr"   ? dir / "stderr.txt"
                                     : stop.wait_file == "stdout" ? dir / "stdout.txt"
                                                                  : out / stop.wait_file;
            ASSERT_TRUE(p.wait_for(watched, stop.wait_text)) << slurp(dir / "stderr.txt");
            p.signal(stop.signal);
            const Exit e = p.wait();
            if (stop.signal == SIGKILL) {
                ASSERT_TRUE(e.signalled);
                EXPECT_EQ(state_of(out), "running");  // it died without saying so
            } else {
                ASSERT_FALSE(e.signalled);
                ASSERT_EQ(e.code, 130) << slurp(dir / "stderr.txt");
                EXPECT_NE(slurp(dir / "stdout.txt").find(stop.log_says), std::string::npos) << slurp(dir / "stdout.txt");
                // The program's own hint, which the next step types.
                EXPECT_NE(slurp(dir / "stderr.txt").find("continue with: packlab run --resume " + out.string()),
                          std::string::npos)
                    << slurp(dir / "stderr.txt");
                EXPECT_EQ(state_of(out), "stopped");
                if (stop.name == "sigint_refine") {
                    // The refinement's trials are never checkpointed (plugins/protocols/vem/README.md):
                    // run.json says the checkpoint holds the cycle before the one that reached the
                    // target, the cycle row just before the first refine row of history.csv.
                    std::smatch m;
                    const std::string history = slurp(out / "history.csv");
                    ASSERT_TRUE(std::regex_search(history, m, std::regex("\ncycle,([0-9]+),[^\n]*\nrefine,1,"))) << history;
                    const std::string kept = "cycle " + std::to_string(std::stoi(m[1].str()) - 1);
                    EXPECT_NE(slurp(out / "run.json").find("\"kept\": \"" + kept + "\""), std::string::npos)
                        << kept << "\n" << slurp(out / "run.json");
                }
            }
        }
        ASSERT_TRUE(fs::exists(out / "checkpoint.bin"));
        // Move the folder and resume it from another working directory: paths do not define a run.
        const fs::path moved = dir / "moved";
        fs::rename(out, moved);
        fs::create_directories(dir / "elsewhere");
        {
            Background p({"run", "--resume", moved.string()}, dir / "resumed.out", dir / "resumed.err", dir / "elsewhere");
            const Exit e = p.wait();
            ASSERT_FALSE(e.signalled);
            ASSERT_EQ(e.code, 0) << slurp(dir / "resumed.err");
        }
        const std::string log = slurp(dir / "resumed.out"), err = slurp(dir / "resumed.err");
        EXPECT_NE(log.find("resuming after"), std::string::npos) << log;
        EXPECT_EQ(log.find("VEM: N_S ="), std::string::npos) << "the resumed run placed the particles again:\n" << log;
        if (stop.name != "sigint_blowup")
            EXPECT_EQ(err.find("VEM blow-up"), std::string::npos) << "the resumed run redid the blow-up:\n" << err;
        else
            EXPECT_EQ(err.find("VEM blow-up 1/10"), std::string::npos) << err;
        EXPECT_FALSE(fs::exists(moved / "checkpoint.bin"));
        EXPECT_EQ(state_of(moved), "finished");
        for (const auto& f : data_files) EXPECT_EQ(slurp(moved / f), slurp(root / "whole" / f)) << f;
        EXPECT_EQ(history_without_wall(moved / "history.csv"), history_without_wall(root / "whole" / "history.csv"));
        // The report of the resumed run (the README's command draws it) is there too.
        EXPECT_TRUE(fs::exists(moved / "index.html"));
    }
}

// Ctrl-C while the metrics run: the packing is kept, the run is recorded as stopped in its
// metrics, and --resume computes only the metrics (no protocol stage) into the same results as
// an uninterrupted run. Before: the stop was ignored, the checkpoint removed and no results.json
// could ever be made. Caught mutation: removing the stop point between metrics (exit 0 instead
// of 130).
TEST(RunFolder, AStopDuringTheMetricsKeepsThePackingAndResumeFinishesThem) {
    const fs::path root = fresh("metrics");
    // The quick scene with a slow pore_size (1e7 samples, about a second), so that a stop lands in it.
    std::string scene = slurp(quick);
    scene = std::regex_replace(scene, std::regex("samples = 1000000"), "samples = 10000000");
    ASSERT_NE(scene.find("samples = 10000000"), std::string::npos);
    std::ofstream(root / "slow_metrics.toml") << scene;
    auto args = [&](const fs::path& out) {
        std::vector<std::string> a = run_args(out);
        a[1] = (root / "slow_metrics.toml").string();
        return a;
    };
    ASSERT_EQ(run_to_end(args(root / "whole"), root), 0) << slurp(root / "stderr.txt");
    const fs::path out = root / "run";
    {
        Background p(args(out), root / "stopped.out", root / "stopped.err");
        ASSERT_TRUE(p.wait_for(root / "stopped.out", "VEM done")) << slurp(root / "stopped.err");
        p.signal(SIGINT);
        const Exit e = p.wait();
        ASSERT_FALSE(e.signalled);
        ASSERT_EQ(e.code, 130) << slurp(root / "stopped.err") << slurp(root / "stopped.out");
    }
    EXPECT_EQ(state_of(out), "stopped");
    EXPECT_NE(slurp(out / "run.json").find("\"stage\": \"metrics\""), std::string::npos) << slurp(out / "run.json");
    EXPECT_NE(slurp(out / "run.json").find("\"kept\": \"the packing\""), std::string::npos) << slurp(out / "run.json");
    EXPECT_NE(slurp(out / "run.json").find("\"target_reached\": true"), std::string::npos);  // the protocol's result kept
    EXPECT_FALSE(fs::exists(out / "results.json"));
    EXPECT_EQ(slurp(out / "packing.packing"), slurp(root / "whole" / "packing.packing"));

    ASSERT_EQ(run_packlab("run --resume " + shell_quote(out.string()), root), 0) << slurp(root / "stderr.txt");
    const std::string log = slurp(root / "stdout.txt");
    EXPECT_NE(log.find("computing its metrics"), std::string::npos) << log;
    EXPECT_EQ(log.find("resuming after"), std::string::npos) << log;  // no protocol stage ran
    EXPECT_EQ(state_of(out), "finished");
    EXPECT_EQ(slurp(out / "results.json"), slurp(root / "whole" / "results.json"));
}

// --resume on a finished run says so and changes nothing (before: "no checkpoint to resume from").
TEST(RunFolder, ResumeOfAFinishedRunSaysItIsFinished) {
    const fs::path root = fresh("finished");
    ASSERT_EQ(run_to_end(run_args(root / "run"), root), 0) << slurp(root / "stderr.txt");
    const std::string before = slurp(root / "run" / "run.json");
    ASSERT_EQ(run_packlab("run --resume " + shell_quote((root / "run").string()), root), 0) << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("this run is finished"), std::string::npos) << slurp(root / "stdout.txt");
    EXPECT_EQ(slurp(root / "run" / "run.json"), before);
}

// The resume guards both ways: the scene given again with a changed --set is refused (exit 2,
// the checkpoint kept); the same scene and values are accepted.
TEST(RunFolder, ResumeWithAChangedSetIsRefusedAndTheSameOneAccepted) {
    const fs::path root = fresh("guard");
    const fs::path out = root / "run";
    ASSERT_NO_FATAL_FAILURE(run_and_stop_at(out, "VEM cycle 2 ", root));
    const std::string checkpoint = slurp(out / "checkpoint.bin");
    auto changed = run_args(out, {"--set", "protocol.seed=2"});
    changed.erase(std::find(changed.begin(), changed.end(), "-o"), std::find(changed.begin(), changed.end(), "-o") + 2);
    changed.insert(changed.end(), {"--resume", out.string()});
    EXPECT_EQ(run_to_end(changed, root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("belongs to another scene"), std::string::npos) << slurp(root / "stderr.txt");
    EXPECT_EQ(slurp(out / "checkpoint.bin"), checkpoint);
    auto same = run_args(out);
    same.erase(std::find(same.begin(), same.end(), "-o"), std::find(same.begin(), same.end(), "-o") + 2);
    same.insert(same.end(), {"--resume", out.string()});
    EXPECT_EQ(run_to_end(same, root), 0) << slurp(root / "stderr.txt");
    EXPECT_EQ(state_of(out), "finished");
}

// One run per folder: a new run into a folder holding a finished run, or a stopped one with its
// checkpoint, is refused (exit 2, one line saying what is there and how to go on) and the folder
// is left as it was; --force replaces the run, removing only packlab's files, so no old output
// (index.html, slice.png, an old metric's CSV) is left beside the new packing.
TEST(RunFolder, ANewRunRefusesAUsedFolderAndForceReplacesOnlyPacklabsFiles) {
    const fs::path root = fresh("policy");
    const fs::path out = root / "run";
    // A finished run with its report.
    std::vector<std::string> with_report = run_args(out);
    with_report.erase(std::find(with_report.begin(), with_report.end(), "--no-report"));
    ASSERT_EQ(run_to_end(with_report, root), 0) << slurp(root / "stderr.txt");
    ASSERT_TRUE(fs::exists(out / "index.html"));
    std::ofstream(out / "notes.txt") << "the user's own file\n";
    std::ofstream(out / "old_metric_series.csv") << "not packlab's: no metric of that name\n";
    std::ofstream(out / "voronoi_stale.csv") << "a series file of a metric in results.json\n";
    const std::string packing = slurp(out / "packing.packing");

    EXPECT_EQ(run_to_end(run_args(out, {"--set", "protocol.seed=5"}), root), 2);
    const std::string err = slurp(root / "stderr.txt");
    EXPECT_NE(err.find("holds a finished packlab run"), std::string::npos) << err;
    EXPECT_NE(err.find("--force"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_EQ(slurp(out / "packing.packing"), packing);

    ASSERT_EQ(run_to_end(run_args(out, {"--set", "protocol.seed=5", "--force"}), root), 0) << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(out / "packing.packing"), packing);
    EXPECT_FALSE(fs::exists(out / "index.html"));  // the old report (this run drew none)
    EXPECT_FALSE(fs::exists(out / "slice.png"));
    EXPECT_FALSE(fs::exists(out / "voronoi_stale.csv"));
    EXPECT_TRUE(fs::exists(out / "notes.txt"));
    EXPECT_TRUE(fs::exists(out / "old_metric_series.csv"));
    EXPECT_EQ(state_of(out), "finished");

    // A stopped run's checkpoint is not destroyed by a new run either.
    const fs::path stopped = root / "stopped";
    ASSERT_NO_FATAL_FAILURE(run_and_stop_at(stopped, "VEM blow-up 3/10", root));
    const std::string checkpoint = slurp(stopped / "checkpoint.bin");
    EXPECT_EQ(run_to_end(run_args(stopped, {"--set", "protocol.seed=9"}), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("holds a stopped packlab run"), std::string::npos)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stderr.txt").find("packlab run --resume " + stopped.string()), std::string::npos);
    EXPECT_EQ(slurp(stopped / "checkpoint.bin"), checkpoint);
}

// A second writer while a run holds the folder: exit 2 naming the holder's PID, and the running
// folder is not touched (before: the --resume ran to the end beside the original run).
TEST(RunFolder, ASecondWriterIsRefusedNamingTheHoldersPid) {
    const fs::path root = fresh("lock");
    const fs::path out = root / "run";
    Background p(run_args(out), root / "a.out", root / "a.err");
    ASSERT_TRUE(p.wait_for(root / "a.err", "VEM blow-up 1/10")) << slurp(root / "a.err");
    EXPECT_EQ(state_of(out), "running");
    EXPECT_EQ(run_packlab("run --resume " + shell_quote(out.string()), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("(PID " + std::to_string(p.pid()) + ")"), std::string::npos)
        << slurp(root / "stderr.txt");
    EXPECT_EQ(run_to_end(run_args(out, {"--force"}), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("another packlab process"), std::string::npos);
    p.signal(SIGINT);
    EXPECT_EQ(p.wait().code, 130);
}

// `packlab analyze -o DIR` follows the same policy: a second analysis into the folder is refused;
// --force replaces the previous results, and a metric not computed again leaves no CSV behind.
TEST(RunFolder, AnalyzeRefusesUsedResultsAndForceLeavesNoStaleSeries) {
    const fs::path root = fresh("analyze");
    const fs::path src = root / "p.packing";
    ASSERT_EQ(run_to_end(run_args(root / "run"), root), 0) << slurp(root / "stderr.txt");
    fs::copy_file(root / "run" / "packing.packing", src);
    const fs::path out = root / "a";
    ASSERT_EQ(run_packlab("analyze " + shell_quote(src.string()) + " -o " + shell_quote(out.string()), root), 0)
        << slurp(root / "stderr.txt");
    ASSERT_TRUE(fs::exists(out / "pore_size_exclusion_probability.csv"));
    const std::string results = slurp(out / "results.json");
    EXPECT_EQ(run_packlab("analyze " + shell_quote(src.string()) + " --metric coordination -o " +
                              shell_quote(out.string()), root),
              2);
    EXPECT_NE(slurp(root / "stderr.txt").find("--force"), std::string::npos) << slurp(root / "stderr.txt");
    EXPECT_EQ(slurp(out / "results.json"), results);
    ASSERT_EQ(run_packlab("analyze " + shell_quote(src.string()) + " --metric coordination --force -o " +
                              shell_quote(out.string()), root),
              0)
        << slurp(root / "stderr.txt");
    EXPECT_FALSE(fs::exists(out / "pore_size_exclusion_probability.csv"));
    EXPECT_TRUE(fs::exists(out / "coordination_distribution.csv"));
    EXPECT_EQ(slurp(out / "results.json").find("pore_size"), std::string::npos);
    // Analysing a run's packing into its own folder with --force keeps the run's data.
    ASSERT_EQ(run_packlab("analyze " + shell_quote((root / "run" / "packing.packing").string()) +
                              " --metric coordination --force -o " + shell_quote((root / "run").string()), root),
              0)
        << slurp(root / "stderr.txt");
    EXPECT_TRUE(fs::exists(root / "run" / "packing.packing"));
    EXPECT_TRUE(fs::exists(root / "run" / "history.csv"));
    EXPECT_FALSE(fs::exists(root / "run" / "voronoi_volumes.csv"));
}

// Thread counts: 1 up to 4 x the cores, or 0 for the default; anything else is exit 2 before a
// thread starts (before: --threads 100000 overflowed libgomp's stacks, -1 meant the default).
TEST(RunFolder, ThreadCountsOutOfRangeAreRefused) {
    const fs::path root = fresh("threads");
    for (const char* n : {"100000", "40000", "-1"}) {
        SCOPED_TRACE(n);
        EXPECT_EQ(run_to_end(run_args(root / "run", {"--threads", n}), root), 2);
        EXPECT_NE(slurp(root / "stderr.txt").find("--threads = " + std::string(n) + ": allowed 1 to"), std::string::npos)
            << slurp(root / "stderr.txt");
        EXPECT_FALSE(fs::exists(root / "run"));
    }
    std::ofstream(root / "t.toml") << std::regex_replace(slurp(quick), std::regex("name = \"quick\""),
                                                         "name = \"quick\"\nthreads = 99999");
    EXPECT_EQ(run_packlab("run " + shell_quote((root / "t.toml").string()) + " -o " + shell_quote((root / "run").string()),
                          root),
              2);
    EXPECT_NE(slurp(root / "stderr.txt").find("[scene] threads = 99999"), std::string::npos) << slurp(root / "stderr.txt");
}

// -o naming a file is bad input, said as such (before: "directory 'FILE' does not exist").
TEST(RunFolder, AnOutputPathThatIsAFileIsRefused) {
    const fs::path root = fresh("ofile");
    std::ofstream(root / "file.txt") << "x\n";
    EXPECT_EQ(run_to_end(run_args(root / "file.txt"), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("file.txt: is a file, not a folder"), std::string::npos)
        << slurp(root / "stderr.txt");
    EXPECT_EQ(slurp(root / "file.txt"), "x\n");
}

// A write the system refuses is an I/O error (exit 4) with the system's reason, not bad input,
// and the run records that it failed. The file-size limit (ulimit -f, with SIGXFSZ ignored so
// that write() returns EFBIG) stands in for a full disk: the same code path, without root.
TEST(RunFolder, AFailedWriteIsAnIoErrorWithTheSystemsReason) {
    const fs::path root = fresh("io");
    const fs::path out = root / "run";
    // 40 blocks of 512 bytes: run.json and the recorded scene fit, the first checkpoint (600
    // particles x 18 columns of doubles, about 90 kB) does not.
    const std::string cmd = "trap '' XFSZ; ulimit -f 40; env -u DISPLAY " + packlab::testing::packlab_executable() +
                            join_quoted(run_args(out)) + " > " + shell_quote((root / "o.txt").string()) + " 2> " +
                            shell_quote((root / "e.txt").string());
    const int status = std::system(("sh -c " + shell_quote(cmd)).c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 4) << slurp(root / "e.txt");
    EXPECT_NE(slurp(root / "e.txt").find("I/O error"), std::string::npos) << slurp(root / "e.txt");
    EXPECT_NE(slurp(root / "e.txt").find("File too large"), std::string::npos) << slurp(root / "e.txt");
    EXPECT_EQ(state_of(out), "failed") << slurp(out / "run.json");
}

// A user's scene kept in the folder it runs into is no run: the run goes ahead. A run the
// protocol refuses up front leaves that scene as it was and no trace of its own (run.json, the
// lock file). Seen failing when the scene records counted as a run (exit 2 "holds a packlab run")
// and when a refusal removed every recorded name (the user's scene.toml gone).
TEST(RunFolder, TheUsersSceneInTheFolderIsNoRunAndARefusalKeepsIt) {
    const fs::path root = fresh("own_scene");
    const fs::path dir = root / "study";
    fs::create_directories(dir);
    const std::string scene = slurp(quick);
    std::ofstream(dir / "scene.toml") << scene;
    auto args = run_args(dir, {"--set", "protocol.n_void=100000000"});
    args[1] = (dir / "scene.toml").string();
    EXPECT_EQ(run_to_end(args, root), 2);
    EXPECT_EQ(slurp(dir / "scene.toml"), scene);
    EXPECT_FALSE(fs::exists(dir / "run.json"));
    EXPECT_FALSE(fs::exists(dir / ".packlab.lock"));
    args = run_args(dir);
    args[1] = (dir / "scene.toml").string();
    ASSERT_EQ(run_to_end(args, root), 0) << slurp(root / "stderr.txt");
    EXPECT_EQ(slurp(dir / "scene.toml"), scene);
    EXPECT_EQ(state_of(dir), "finished");
}

// A run stopped during the placement has written only its records (scene.toml, overrides.txt,
// run.json "stopped") and no checkpoint. The program's hint says `--resume DIR`, so that must
// work: it starts from the placement and gives the uninterrupted run's packing (before: exit 2
// "no checkpoint to resume from"). The folder is made as the stop leaves it (a real stop in the
// placement needs millions of particles, whose resumed run would take minutes).
TEST(RunFolder, AResumeOfARunStoppedInThePlacementStartsFromThePlacement) {
    const fs::path root = fresh("placement");
    ASSERT_EQ(run_to_end(run_args(root / "whole"), root), 0) << slurp(root / "stderr.txt");
    const fs::path out = root / "stopped";
    fs::create_directories(out);
    fs::copy_file(root / "whole" / "scene.toml", out / "scene.toml");
    fs::copy_file(root / "whole" / "overrides.txt", out / "overrides.txt");
    std::ofstream(out / "run.json") << "{\n  \"state\": \"stopped\",\n  \"stage\": \"protocol\"\n}\n";
    ASSERT_EQ(run_packlab("run --resume " + shell_quote(out.string()), root), 0) << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("starting from the placement"), std::string::npos) << slurp(root / "stdout.txt");
    EXPECT_EQ(slurp(out / "packing.packing"), slurp(root / "whole" / "packing.packing"));
    EXPECT_EQ(state_of(out), "finished");
    // With a history but no checkpoint, stages were done and are lost: that is refused, not redone.
    const fs::path lost = root / "lost";
    fs::create_directories(lost);
    for (const char* f : {"scene.toml", "overrides.txt", "history.csv"}) fs::copy_file(root / "whole" / f, lost / f);
    std::ofstream(lost / "run.json") << "{\"state\": \"stopped\", \"stage\": \"protocol\"}\n";
    EXPECT_EQ(run_packlab("run --resume " + shell_quote(lost.string()), root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find("no checkpoint"), std::string::npos) << slurp(root / "stderr.txt");
}
