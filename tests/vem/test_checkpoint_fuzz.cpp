// Checkpoints are data: truncated, bit-flipped, re-lengthed or crafted VEM checkpoints are loaded
// or refused with a UserError naming the file and the field (exit 2), never a crash or exit 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <signal.h>
#include <spawn.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

#include "../common/cli_harness.hpp"
#include "packlab/engine.hpp"
#include "packlab/error.hpp"
#include "vem_checkpoint.hpp"

extern char** environ;

namespace fs = std::filesystem;
using packlab::UserError;
using packlab::protocols::VemCheckpoint;
using packlab::protocols::checkpoint_checksum;
using packlab::protocols::decode_checkpoint;
using packlab::protocols::encode_checkpoint;
using packlab::testing::slurp;

namespace {

// 120 particles, frictionless (so the rotation columns are empty): a whole run takes ~0.4 s.
const char* tiny_scene = "[protocol]\nname = \"vem\"\nn_structural = 60\nn_void = 60\nvolume_fraction = 0.4\n"
                         "steps_per_cycle = 600\nblowup_steps = 3\nblowup_relax_steps = 300\nmax_cycles = 40\n";

struct StoppedRun {
    fs::path root;   // holds scene.toml and the run folder
    fs::path scene;
    fs::path folder; // the stopped run: its checkpoint.bin is resumable
    std::string checkpoint;
};

// Starts `packlab run SCENE -o DIR --no-report`, sends SIGINT as soon as the first checkpoint
// (the placement's) exists, and expects exit 130 with the checkpoint kept. Made once per process.
const StoppedRun& stopped_run() {
    static const StoppedRun run = [] {
        StoppedRun r;
        r.root = packlab::testing::fresh_dir("checkpoint_fuzz", "stopped");
        r.scene = r.root / "scene.toml";
        r.folder = r.root / "run";
        std::ofstream(r.scene) << tiny_scene;
        const std::string out = (r.root / "stopped.log").string();
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        posix_spawn_file_actions_adddup2(&actions, 1, 2);
        std::vector<std::string> args = {packlab::testing::packlab_executable(), "run", r.scene.string(), "-o",
                                         r.folder.string(), "--no-report"};
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        pid_t pid = 0;
        if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0)
            throw std::runtime_error("cannot start " + args[0]);
        posix_spawn_file_actions_destroy(&actions);
        int status = 0;
        for (;;) {
            if (fs::exists(r.folder / "checkpoint.bin")) {
                kill(pid, SIGINT);
                break;
            }
            if (waitpid(pid, &status, WNOHANG) == pid) break;  // ended before any checkpoint
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 130)
            throw std::runtime_error("the run to stop did not exit 130 after SIGINT (it may have finished first): " +
                                     slurp(out));
        r.checkpoint = slurp(r.folder / "checkpoint.bin");
        return r;
    }();
    return run;
}

// The checksum is the last 8 bytes, over everything before them: recompute it after a mutation
// so that the mutation reaches the length and domain validation instead of the checksum.
void reseal(std::string& bytes) {
    if (bytes.size() < 8) return;
    const std::uint64_t sum = checkpoint_checksum(std::string_view(bytes).substr(0, bytes.size() - 8));
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
}

// Offsets of every u64 length field (scene, history, 20 columns), from the format-2 layout.
std::vector<std::size_t> length_fields(const std::string& b) {
    auto u64 = [&](std::size_t at) {
        std::uint64_t v;
        std::memcpy(&v, b.data() + at, 8);
        return v;
    };
    std::vector<std::size_t> out;
    std::size_t at = b.find('\n') + 1;
    out.push_back(at);
    at += 8 + u64(at);       // scene
    at += 5 * 8;             // blowups_done, cycles_done, engine_time, engine_steps, wall_seconds
    out.push_back(at);
    at += 8 + u64(at) + 1;   // history, rotation flag
    for (int k = 0; k < 20; ++k) {
        out.push_back(at);
        at += 8 + u64(at) * (k == 18 ? 4 : 8);  // 18 double columns, species (int), id (int64)
    }
    EXPECT_EQ(at + 8, b.size()) << "the test's picture of the layout is out of date";
    return out;
}

// What decode_checkpoint did with a buffer: "" when it loaded, the UserError's message when it refused.
// Anything else (another exception, a crash) fails the test.
std::string outcome(const std::string& bytes) {
    try {
        decode_checkpoint(bytes, "DIR/checkpoint.bin");
        return "";
    } catch (const UserError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a UserError: " << e.what();
        return "not a UserError";
    }
}

// A crafted checkpoint: decoded, changed, encoded again (so with a valid checksum).
std::string crafted(const std::function<void(VemCheckpoint&)>& change) {
    VemCheckpoint c = decode_checkpoint(stopped_run().checkpoint, "checkpoint.bin");
    change(c);
    return encode_checkpoint(c);
}

std::size_t stopped_run_size() { return decode_checkpoint(stopped_run().checkpoint, "checkpoint.bin").state.size(); }

struct NamedCase {
    std::string name;
    std::string bytes;
    std::string expected;  // in the message, after "checkpoint.bin is corrupt: "
};

std::vector<NamedCase> named_cases() {
    const std::string& good = stopped_run().checkpoint;
    std::vector<NamedCase> cases;
    // Flipped bits, the checksum left as written: offsets in the header, the columns and the end.
    for (std::size_t at : {std::size_t{30}, std::size_t{5000}, good.size() / 2, good.size() - 100}) {
        std::string b = good;
        b[at] = static_cast<char>(b[at] ^ 0x10);
        cases.push_back({"bit flip at " + std::to_string(at), b, "checksum mismatch"});
    }
    const std::size_t n = stopped_run_size();
    cases.push_back({"short force column", crafted([](VemCheckpoint& c) { c.state.fx.resize(3); }),
                     "column fx has 3 values, expected " + std::to_string(n)});
    cases.push_back({"rotation column without the flag", crafted([](VemCheckpoint& c) { c.state.wz.resize(3); }),
                     "column wz has 3 values, expected 0"});
    cases.push_back({"species 9", crafted([](VemCheckpoint& c) { c.state.species[5] = 9; }), "species[5] = 9"});
    cases.push_back({"species -3", crafted([](VemCheckpoint& c) { c.state.species[6] = -3; }), "species[6] = -3"});
    cases.push_back({"NaN position", crafted([](VemCheckpoint& c) { c.state.y[4] = std::nan(""); }),
                     "y[4] = nan (must be finite)"});
    cases.push_back({"r = -1", crafted([](VemCheckpoint& c) { c.state.radius[17] = -1; }),
                     "radius[17] = -1 (must be > 0)"});
    return cases;
}

}  // namespace

// In-process, a few hundred mutations of a real checkpoint: each loads or throws UserError.
// Raw mutations must all be refused (the checksum); resealed ones reach the validation.
TEST(CheckpointFuzz, MutatedBuffersLoadOrThrowUserError) {
    const std::string& good = stopped_run().checkpoint;
    ASSERT_EQ(outcome(good), "");
    const std::vector<std::size_t> lengths = length_fields(good);
    const std::uint64_t n = decode_checkpoint(good, "checkpoint.bin").state.size();
    std::mt19937_64 rng(20261211);
    auto below = [&](std::size_t bound) { return static_cast<std::size_t>(rng() % bound); };
    int raw_refused = 0, raw = 0, resealed_loaded = 0, resealed_domain = 0, resealed_column = 0;
    for (int k = 0; k < 600; ++k) {
        std::string b = good;
        const int kind = k % 4;
        const bool seal = (k / 4) % 2 == 1;
        if (kind == 0) {
            b.resize(below(k % 16 == 0 ? 40 : good.size()));  // some cut inside the magic line or the header
        } else if (kind == 1) {
            const std::size_t at = below(good.size() - 8);  // not in the checksum: resealing would undo it
            b[at] = static_cast<char>(b[at] ^ (1 << below(8)));
        } else if (kind == 2) {
            const std::uint64_t values[] = {0, 1, 3, n - 1, n + 1, 1u << 20, std::uint64_t{1} << 61, rng()};
            const std::size_t at = lengths[below(lengths.size())];
            std::uint64_t v = values[below(std::size(values))];
            std::uint64_t old;
            std::memcpy(&old, b.data() + at, 8);
            if (v == old) v = old + 1;
            std::memcpy(b.data() + at, &v, 8);
        } else {
            // A column made shorter or longer with its length field to match: the file still parses,
            // so only the column-length validation can refuse it.
            const std::size_t field = 2 + below(20);  // a column, not the scene or history string
            const std::size_t at = lengths[field], size = field == 20 ? 4 : 8;
            std::uint64_t old;
            std::memcpy(&old, b.data() + at, 8);
            std::uint64_t v = below(n + 4);
            if (v == old) v = old + 1;
            std::string values = b.substr(at + 8, std::min(old, v) * size);
            values.resize(v * size, '\0');
            b = b.substr(0, at) + std::string(8, '\0') + values + b.substr(at + 8 + old * size);
            std::memcpy(b.data() + at, &v, 8);
        }
        if (seal) reseal(b);
        const std::string what = outcome(b);
        if (!seal) {
            ++raw;
            raw_refused += what.find("DIR/checkpoint.bin is corrupt: ") == 0;
            continue;
        }
        // A resealed buffer passes the checksum, so whatever refuses it is the validation.
        EXPECT_EQ(what.find("checksum"), std::string::npos) << what;
        if (what.empty()) ++resealed_loaded;
        else if (what.find("] = ") != std::string::npos) ++resealed_domain;        // e.g. radius[17] = -1
        else if (what.find(" values, expected ") != std::string::npos) ++resealed_column;  // a column's length
        // A changed length shifts every field after it or gives a column of the wrong length.
        if (kind >= 2) {
            EXPECT_NE(what, "") << "a rewritten length field was accepted (case " << k << ")";
        }
    }
    EXPECT_EQ(raw_refused, raw);
    // Both validations (values, column lengths) were reached, and flips of harmless bits (say a
    // position's last mantissa bit) load.
    EXPECT_GT(resealed_domain, 0);
    EXPECT_GT(resealed_column, 0);
    EXPECT_GT(resealed_loaded, 0);
}

TEST(CheckpointFuzz, NamedCasesNameTheFieldInProcess) {
    for (const NamedCase& c : named_cases())
        EXPECT_EQ(outcome(c.bytes).find("DIR/checkpoint.bin is corrupt: " + c.expected), 0u)
            << c.name << ": " << outcome(c.bytes);
    auto refused = [](const std::function<void(VemCheckpoint&)>& change) { return outcome(crafted(change)); };
    EXPECT_NE(refused([](VemCheckpoint& c) {
                  c.state.enable_rotation();
                  c.state.ty.resize(5);
              }).find("column ty has 5 values, expected " + std::to_string(stopped_run_size()) +
                      " (one per particle: the rotation flag is set)"),
              std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.state.inv_mass[2] *= 2; }).find("inv_mass[2] = "), std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.state.mass[2] = 0; }).find("mass[2] = 0 (must be > 0)"), std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.state.id[3] = c.state.id[4]; }).find("occurs more than once"),
              std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.state.id[3] = -1; }).find("id[3] = -1 (must be >= 0)"), std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.state.vz[1] = INFINITY; }).find("vz[1] = inf (must be finite)"),
              std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.cycles_done = -2; }).find("cycles_done = -2 (must be >= 0)"),
              std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.engine_time = NAN; }).find("engine_time = nan"), std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.engine_steps = -1; }).find("engine_steps = -1"), std::string::npos);
    EXPECT_NE(refused([](VemCheckpoint& c) { c.blowups_done = -1; }).find("blowups_done = -1"), std::string::npos);
}

TEST(CheckpointFuzz, AnOlderFormatIsRefusedInOneLine) {
    std::string old = stopped_run().checkpoint;
    old.replace(0, old.find('\n'), "packlab-vem-checkpoint 1");
    const std::string what = outcome(old);
    EXPECT_NE(what.find("DIR/checkpoint.bin: a checkpoint of another packlab version (format 1; this version reads "
                        "format 2)"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
    EXPECT_NE(outcome("PNG\r\n").find("not a packlab VEM checkpoint"), std::string::npos);
    // Cut inside the magic line: still ours, truncated.
    EXPECT_EQ(outcome(""), "DIR/checkpoint.bin is corrupt: truncated (0 bytes)");
    EXPECT_EQ(outcome(old.substr(0, 10)), "DIR/checkpoint.bin is corrupt: truncated (10 bytes)");
}

// The second line of defence: an Engine never indexes past a short column.
TEST(CheckpointFuzz, EngineRefusesColumnsOfDifferentLengths) {
    packlab::EngineConfig config;
    config.box_edge = 10;
    config.species.push_back({"a", 1.0, 1.0, 1.0, 0.0});
    config.laws.assign(1, packlab::PairLaw{true, 0.0, 0.0});
    packlab::State s;
    for (int i = 0; i < 4; ++i) s.add(i, 0, 2.5 * i, 1, 1, 1, 1);
    EXPECT_NO_THROW((void)packlab::Engine(config, s));
    packlab::State short_force = s;
    short_force.fx.resize(2);
    EXPECT_THROW((void)packlab::Engine(config, short_force), std::invalid_argument);
    packlab::State stray_rotation = s;
    stray_rotation.tx.resize(1);
    EXPECT_THROW((void)packlab::Engine(config, stray_rotation), std::invalid_argument);
}

namespace {
// Copies the stopped run into DIR/run, puts `bytes` in as its checkpoint.bin and resumes it with
// the explicit scene: `packlab run SCENE --resume DIR/run`. Returns the exit code (-1: a signal).
int resume_with(const std::string& bytes, const fs::path& dir) {
    const StoppedRun& r = stopped_run();
    fs::remove_all(dir / "run");
    fs::copy(r.folder, dir / "run", fs::copy_options::recursive);
    std::ofstream(dir / "run" / "checkpoint.bin", std::ios::binary | std::ios::trunc) << bytes;
    return packlab::testing::run_packlab("run " + r.scene.string() + " --resume " + (dir / "run").string() +
                                             " --no-report",
                                         dir);
}
}  // namespace

TEST(CheckpointFuzzCli, NamedCasesExitTwoNamingTheField) {
    const fs::path dir = packlab::testing::fresh_dir("checkpoint_fuzz", "named");
    // The control: the unchanged checkpoint resumes to the end and is removed.
    ASSERT_EQ(resume_with(stopped_run().checkpoint, dir), 0) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stdout.txt").find("resuming after"), std::string::npos);
    EXPECT_FALSE(fs::exists(dir / "run" / "checkpoint.bin"));
    for (const NamedCase& c : named_cases()) {
        EXPECT_EQ(resume_with(c.bytes, dir), 2) << c.name << ": " << slurp(dir / "stderr.txt");
        const std::string err = slurp(dir / "stderr.txt");
        EXPECT_NE(err.find((dir / "run" / "checkpoint.bin").string() + " is corrupt: " + c.expected), std::string::npos)
            << c.name << ": " << err;
    }
}

// A few dozen random mutations through the real binary: exit 0 or 2, never a signal or exit 1.
TEST(CheckpointFuzzCli, RandomMutationsResumeOrExitTwo) {
    const fs::path dir = packlab::testing::fresh_dir("checkpoint_fuzz", "random");
    const std::string& good = stopped_run().checkpoint;
    const std::vector<std::size_t> lengths = length_fields(good);
    std::mt19937_64 rng(7);
    int refused = 0;
    const int cases = 24;
    for (int k = 0; k < cases; ++k) {
        std::string b = good;
        std::string what;
        if (k % 3 == 0) {
            b.resize(rng() % good.size());
            what = "truncated to " + std::to_string(b.size());
        } else if (k % 3 == 1) {
            const std::size_t at = rng() % good.size();
            b[at] = static_cast<char>(b[at] ^ (1 << (rng() % 8)));
            what = "bit flip at " + std::to_string(at);
        } else {
            const std::size_t at = lengths[rng() % lengths.size()];
            std::uint64_t v = rng() % 256, old;
            std::memcpy(&old, b.data() + at, 8);
            if (v == old) ++v;
            std::memcpy(b.data() + at, &v, 8);
            if (k % 2 == 0) reseal(b);  // half of them reach the length validation
            what = "length field at " + std::to_string(at) + " = " + std::to_string(v);
        }
        const int code = resume_with(b, dir);
        EXPECT_TRUE(code == 0 || code == 2) << what << ": exit " << code << "\n" << slurp(dir / "stderr.txt");
        refused += code == 2;
    }
    // Every mutation here changes a checksummed byte or a column's length, so all are refused.
    EXPECT_EQ(refused, cases);
}

// What the file alone cannot tell, the VEM checks against the scene on resume: the particle count
// of each species and the stage reached. A resealed checkpoint with a void turned structural, or
// a cycle count beyond the scene's, passes the loader and must still be refused (exit 2) before
// it runs (before: it resumed into a packing of the wrong composition). Seen failing with the
// checks removed from vem.cpp (exit 0).
TEST(CheckpointFuzzCli, CountsAndStagesThatDisagreeWithTheSceneAreRefused) {
    const fs::path dir = packlab::testing::fresh_dir("checkpoint_fuzz", "scene_checks");
    const std::string swapped = crafted([](VemCheckpoint& c) {
        for (auto& s : c.state.species)
            if (s == 1) {
                s = 0;
                break;
            }
    });
    EXPECT_EQ(resume_with(swapped, dir), 2) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stderr.txt").find("structural and"), std::string::npos) << slurp(dir / "stderr.txt");
    const std::string beyond = crafted([](VemCheckpoint& c) { c.cycles_done = 1000000; });
    EXPECT_EQ(resume_with(beyond, dir), 2) << slurp(dir / "stderr.txt");
    EXPECT_NE(slurp(dir / "stderr.txt").find("cycles_done = 1000000"), std::string::npos) << slurp(dir / "stderr.txt");
}
