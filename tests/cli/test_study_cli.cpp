// `packlab study` through the real binary and the real plugins: a small study of the quick
// scene runs every point x seed into ordinary run folders and aggregates them; stopped part-way
// it resumes with `packlab study --resume DIR` (the program's hint) without running finished
// runs again; a finished study re-run does nothing; a bad key is refused before anything runs.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../common/cli_harness.hpp"
#include "../common/process_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::Background;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

const std::string quick = std::string(PACKLAB_SOURCE_DIR) + "/scenes/quick.toml";

// 2 points x 2 seeds of the quick scene at 150 + 150 or 300 particles, about 2 s a run.
std::string tiny_study(const std::string& extra_sweep = "") {
    return "[study]\nname = \"tiny\"\nscene = \"" + quick + "\"\nseeds = [1, 2]\n[sweep]\n"
           "\"protocol.n_void\" = [150, 300]\n\"protocol.n_structural\" = [150]\n"
           "\"protocol.steps_per_cycle\" = [800]\n\"protocol.blowup_relax_steps\" = [400]\n" + extra_sweep;
}

int count_of(const std::string& text, const std::string& what) {
    int n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

TEST(StudyCli, AStoppedStudyResumesWithoutRerunningFinishedRunsAndAggregates) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "resume");
    // With a reference file of published values (here made up: CN 4.5 at N_V = 150) and a table
    // that shows the CN: the table gains its _paper column, from the folder's recorded copy of the
    // reference, which the resume below reads after the original is gone.
    std::string text = tiny_study("[[table]]\nname = \"cn\"\nrows = \"protocol.n_void\"\ncolumns = [\"vem.cn\"]\n");
    text.replace(text.find("[sweep]"), 0, "reference = \"ref.toml\"\n");
    std::ofstream(root / "tiny.toml") << text;
    std::ofstream(root / "ref.toml") << "[[value]]\ntable = \"made up\"\nwhere = {\"protocol.n_void\" = 150}\n\"vem.cn\" = 4.5\n";
    const fs::path out = root / "out";
    {
        Background p({"study", (root / "tiny.toml").string(), "-o", out.string(), "--no-report"}, root / "a.out",
                     root / "a.err");
        ASSERT_TRUE(p.wait_for(root / "a.err", " 1 done")) << slurp(root / "a.err");
        p.signal(SIGINT);
        const auto e = p.wait();
        ASSERT_FALSE(e.signalled);
        EXPECT_EQ(e.code, 130) << slurp(root / "a.err");
    }
    EXPECT_NE(slurp(root / "a.err").find("continue with: packlab study --resume " + out.string()), std::string::npos)
        << slurp(root / "a.err");
    int finished_before = 0;
    for (const auto& d : fs::directory_iterator(out / "runs"))
        if (slurp(d.path() / "run.json").find("\"state\": \"finished\"") != std::string::npos) ++finished_before;
    ASSERT_GE(finished_before, 1);
    ASSERT_LT(finished_before, 4);
    // The stopped study's report marks the runs not finished (the runs table's rows of class
    // "error"; this study has no fits, whose failed rows are marked so too).
    const std::string html = slurp(out / "index.html");
    EXPECT_EQ(count_of(html, "<tr class=\"error\">"), 4 - finished_before) << html;
    EXPECT_NE(html.find(fmt::format("4 runs, {} finished", finished_before)), std::string::npos) << html;
    // Each run's log records every start of it ("threads:" opens every packlab run).
    auto starts = [&] {
        int n = 0;
        for (const auto& f : fs::directory_iterator(out / "logs")) n += count_of(slurp(f.path()), "threads: ");
        return n;
    };
    const int starts_before = starts();
    fs::remove(root / "ref.toml");
    ASSERT_TRUE(fs::is_regular_file(out / "reference.toml"));

    ASSERT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --no-report", root), 0)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find(std::to_string(finished_before) + " finished before, " +
                                              std::to_string(4 - finished_before) + " to run"),
              std::string::npos)
        << slurp(root / "stdout.txt");
    // Only the unfinished runs started again.
    EXPECT_EQ(starts() - starts_before, 4 - finished_before);
    const std::string json = slurp(out / "study.json");
    EXPECT_EQ(count_of(json, "\"n\": 2"), 2) << json;  // both points aggregated over both seeds
    EXPECT_NE(json.find("\"protocol.n_void\": 150"), std::string::npos) << json;
    EXPECT_NE(json.find("\"pore_size.a\""), std::string::npos);
    EXPECT_NE(json.find("\"vem.cn\""), std::string::npos);
    const std::string cn_table = slurp(out / "cn.csv");
    EXPECT_EQ(cn_table.substr(0, cn_table.find('\n')), "protocol.n_void,n,vem.cn,vem.cn_sd,vem.cn_paper,vem.cn_vs_paper");
    EXPECT_NE(cn_table.find("\n150,2,"), std::string::npos) << cn_table;
    EXPECT_NE(cn_table.find(",4.5,"), std::string::npos) << cn_table;   // the published value, at N_V = 150 only
    EXPECT_NE(cn_table.find("\n300,2,"), std::string::npos) << cn_table;
    EXPECT_EQ(cn_table.substr(cn_table.find("\n300,2,")).find("4.5"), std::string::npos) << cn_table;
    // Each run is an ordinary run folder: analyze takes its packing.
    EXPECT_EQ(run_packlab("analyze " + shell_quote((out / "runs" / "n_void=150-s1" / "packing.packing").string()) +
                              " --metric coordination -o " + shell_quote((root / "a").string()),
                          root),
              0)
        << slurp(root / "stderr.txt");

    // A finished study run again does nothing.
    ASSERT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --no-report", root), 0);
    EXPECT_NE(slurp(root / "stdout.txt").find("4 finished before, 0 to run"), std::string::npos)
        << slurp(root / "stdout.txt");
    EXPECT_EQ(starts() - starts_before, 4 - finished_before);
    // A new study into the same folder is refused, with the way on.
    std::ofstream(root / "ref.toml") << "[[value]]\ntable = \"made up\"\nwhere = {\"protocol.n_void\" = 150}\n\"vem.cn\" = 4.5\n";
    EXPECT_EQ(run_packlab("study " + shell_quote((root / "tiny.toml").string()) + " -o " + shell_quote(out.string()), root),
              2);
    EXPECT_NE(slurp(root / "stderr.txt").find("holds a study already"), std::string::npos) << slurp(root / "stderr.txt");
}

// A bad key or value is refused like --set, naming the study file's line, before anything runs.
TEST(StudyCli, ABadSweepValueIsRefusedBeforeAnythingRuns) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "bad");
    std::ofstream(root / "bad.toml") << tiny_study("\"protocol.volume_fraction\" = [0.4, 0.9]\n");
    EXPECT_EQ(run_packlab("study " + shell_quote((root / "bad.toml").string()) + " -o " + shell_quote((root / "out").string()),
                          root),
              2);
    const std::string err = slurp(root / "stderr.txt");
    EXPECT_NE(err.find("bad.toml:10: --set protocol.volume_fraction"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(root / "out"));
}

// The studies shipped in studies/ validate (every run's scene loads with its values) and have the
// paper's shape: Table 2's 7 points at Phi_S = 0.40 and Table 3's 12, times the seeds.
TEST(StudyCli, TheShippedStudiesValidateWithThePapersShape) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "shipped");
    ASSERT_EQ(run_packlab("study " + std::string(PACKLAB_SOURCE_DIR) + "/studies/paper.toml --list", root), 0)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("19 points x 3 seeds = 57 runs"), std::string::npos) << slurp(root / "stdout.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("runs/volume_fraction=0.6_n_void=16000-s3"), std::string::npos);
    ASSERT_EQ(run_packlab("study " + std::string(PACKLAB_SOURCE_DIR) + "/studies/quick.toml --list", root), 0)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("19 points x 2 seeds = 38 runs"), std::string::npos) << slurp(root / "stdout.txt");
    EXPECT_EQ(std::distance(fs::directory_iterator(root), fs::directory_iterator()), 2);  // only the two logs
}

// Ctrl-C at a terminal goes to the study's whole process group. The runs are in groups of their
// own, so each gets exactly one stop request (the study's) and stops cleanly: run.json says
// "stopped", not "running". Before, the runs shared the study's group, got the terminal's SIGINT
// and the study's, took the second as "kill now" and died without recording it.
TEST(StudyCli, CtrlCAtTheTerminalStopsEveryRunCleanly) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "ctrl_c");
    // 3000 + 3000 particles: a run honours a stop between chunks of about 0.1 s, so the study's
    // forwarded signal reaches it while it still runs (with tiny runs the first signal ends
    // them before the second arrives, and the test could not tell).
    std::ofstream(root / "tiny.toml") << "[study]\nname = \"big\"\nscene = \"" + quick + "\"\nseeds = [1, 2]\n[sweep]\n"
                                         "\"protocol.n_void\" = [3000]\n\"protocol.n_structural\" = [3000]\n"
                                         "\"protocol.blowup_relax_steps\" = [2000]\n";
    const fs::path out = root / "out";
    {
        Background p({"study", (root / "tiny.toml").string(), "-o", out.string(), "--no-report"}, root / "a.out",
                     root / "a.err", fs::current_path(), true);
        // Both runs of the first wave are under way once a blow-up line is in each log.
        auto both_running = [&] {
            int n = 0;
            if (fs::is_directory(out / "logs"))
                for (const auto& f : fs::directory_iterator(out / "logs")) n += slurp(f.path()).find("VEM blow-up 1/") != std::string::npos;
            return n >= 2;
        };
        // Up to 3 min: under the sanitizers a blow-up step of 6000 particles takes tens of seconds.
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
        while (!both_running() && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ASSERT_TRUE(both_running()) << slurp(root / "a.err");
        p.signal_group(SIGINT);
        const auto e = p.wait();
        ASSERT_FALSE(e.signalled);
        EXPECT_EQ(e.code, 130) << slurp(root / "a.err");
    }
    int stopped = 0;
    for (const auto& d : fs::directory_iterator(out / "runs")) {
        const std::string json = slurp(d.path() / "run.json");
        EXPECT_EQ(json.find("\"state\": \"running\""), std::string::npos) << d.path() << ": " << json;
        stopped += json.find("\"state\": \"stopped\"") != std::string::npos;
    }
    EXPECT_GE(stopped, 1);
}

namespace {

// Width and height from a PNG's IHDR chunk (bytes 16-23, big-endian); {0, 0} when the file does
// not start with the PNG signature and an IHDR.
std::pair<int, int> png_size(const fs::path& file) {
    const std::string b = slurp(file);
    if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0) return {0, 0};
    auto be32 = [&](std::size_t at) {
        int v = 0;
        for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(b[at + k]);
        return v;
    };
    return {be32(16), be32(20)};
}

// The tiny study with a fit, a table and two figures: 1/k against N_V with the fitted line, and
// the pore-size series averaged over the seeds.
std::string tiny_study_with_figures(const std::string& figures_extra = "") {
    return tiny_study() +
           "[[fit]]\nname = \"k_line\"\nmodel = \"line\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\ninverse_y = true\n"
           "[[table]]\nname = \"t\"\nrows = \"protocol.n_void\"\ncolumns = [\"pore_size.a\", \"voronoi.k\"]\n"
           "[[figure]]\nname = \"inv_k\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\ninverse_y = true\nfit = \"k_line\"\n"
           "width = 400\nheight = 300\n"
           "[[figure]]\nname = \"pores\"\nseries = \"pore_size/exclusion_probability\"\n" + figures_extra;
}

}  // namespace

// The figures the study file declares are PNGs of their declared size in DIR/figures/, drawn
// again by a --resume of the finished study; DIR/index.html links every figure, table, fit and
// run. (Seen failing with the figures' call removed from study_command.cpp: no figures/, no
// index.html.)
TEST(StudyCli, TheStudyDrawsItsFiguresAndWritesItsReport) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "figures");
    std::ofstream(root / "tiny.toml") << tiny_study_with_figures();
    const fs::path out = root / "out";
    ASSERT_EQ(run_packlab("study " + shell_quote((root / "tiny.toml").string()) + " -o " + shell_quote(out.string()) +
                              " --no-report",
                          root),
              0)
        << slurp(root / "stderr.txt");
    EXPECT_EQ(png_size(out / "figures" / "inv_k.png"), std::make_pair(400, 300)) << slurp(root / "stdout.txt");
    EXPECT_EQ(png_size(out / "figures" / "pores.png"), std::make_pair(800, 600)) << slurp(root / "stdout.txt");
    EXPECT_EQ(slurp(root / "stdout.txt").find("not drawn"), std::string::npos) << slurp(root / "stdout.txt");

    const std::string html = slurp(out / "index.html");
    EXPECT_NE(html.find("<img src=\"figures/inv_k.png\""), std::string::npos) << html;
    EXPECT_NE(html.find("<img src=\"figures/pores.png\""), std::string::npos);
    EXPECT_NE(html.find("id=\"table-t\""), std::string::npos);
    EXPECT_NE(html.find("<th>pore_size.a_sd</th>"), std::string::npos) << "the CSV's columns as the table's";
    EXPECT_NE(html.find("id=\"fit-k_line\""), std::string::npos);
    EXPECT_NE(html.find("<th>slope</th>"), std::string::npos);
    EXPECT_NE(html.find("<th>R^2</th>"), std::string::npos);
    for (const char* run : {"n_void=150-s1", "n_void=150-s2", "n_void=300-s1", "n_void=300-s2"})
        EXPECT_NE(html.find(std::string("<a href=\"runs/") + run + "/\">"), std::string::npos) << run;
    EXPECT_NE(html.find("base_scene.toml"), std::string::npos);
    EXPECT_EQ(html.find("http"), std::string::npos) << "self-contained: relative links only";
    EXPECT_EQ(html.find("<script"), std::string::npos);

    // A resume of the finished study runs nothing and draws the figures again.
    fs::remove(out / "figures" / "inv_k.png");
    ASSERT_EQ(run_packlab("study --resume " + shell_quote(out.string()) + " --no-report", root), 0)
        << slurp(root / "stderr.txt");
    EXPECT_NE(slurp(root / "stdout.txt").find("4 finished before, 0 to run"), std::string::npos);
    EXPECT_EQ(png_size(out / "figures" / "inv_k.png"), std::make_pair(400, 300)) << slurp(root / "stdout.txt");
}

// A bad [[figure]] is one line naming the study file and the [[figure]]'s line, exit 2, before
// anything runs.
TEST(StudyCli, ABadFigureIsRefusedWithItsLineBeforeAnythingRuns) {
    const fs::path root = packlab::testing::fresh_dir("study_cli", "bad_figure");
    const std::string good = tiny_study_with_figures();
    const int figure_line = static_cast<int>(std::count(good.begin(), good.end(), '\n')) + 1;
    const std::pair<std::string, std::string> cases[] = {
        {"[[figure]]\nname = \"f\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\nfit = \"nope\"\n",
         "[[figure]] fit = \"nope\" is no [[fit]] of the study"},
        {"[[figure]]\nname = \"f\"\nx = \"protocol.n_void\"\ny = \"voronoi.k\"\nfit = \"k_line\"\n",
         "[[figure]] fit = \"k_line\" relates 1/voronoi.k to protocol.n_void; the figure plots voronoi.k"},
        {"[[figure]]\nname = \"f\"\nseries = \"pore_size\"\n", "[[figure]] series = \"pore_size\" must be \"METRIC/SERIES\""},
        {"[[figure]]\nname = \"f\"\nseries = \"pore_size/exclusion_probability\"\nby = \"protocol.n_void\"\n",
         "[[figure]] by is for figures of scalars"},
        {"[[figure]]\nname = \"pores\"\nseries = \"pore_size/exclusion_probability\"\n", "[[figure]] name 'pores' appears twice"},
        {"[[figure]]\nname = \"f\"\nx = \"protocol.n_void\"\n", "[[figure]] needs x = \"...\" and y = \"...\""},
    };
    for (const auto& [figure, needle] : cases) {
        std::ofstream(root / "bad.toml") << tiny_study_with_figures(figure);
        EXPECT_EQ(run_packlab("study " + shell_quote((root / "bad.toml").string()) + " -o " +
                                  shell_quote((root / "out").string()),
                              root),
                  2)
            << figure;
        const std::string err = slurp(root / "stderr.txt");
        EXPECT_NE(err.find(fmt::format("bad.toml:{}: {}", figure_line, needle)), std::string::npos) << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_FALSE(fs::exists(root / "out"));
    }
    std::ofstream(root / "bad.toml") << tiny_study_with_figures("[[figure]]\nname = \"f\"\nx = \"protocol.n_void\"\n"
                                                                "y = \"voronoi.k\"\nwidth = 5\n");
    EXPECT_EQ(run_packlab("study " + shell_quote((root / "bad.toml").string()) + " --list", root), 2);
    EXPECT_NE(slurp(root / "stderr.txt").find(fmt::format("bad.toml:{}: [[figure]] width must be an integer from 16 to "
                                                          "8192", figure_line + 4)),
              std::string::npos)
        << slurp(root / "stderr.txt");
}
