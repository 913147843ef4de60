// The plugin loader against real plugins built by the test suite (tests/plugins/fixtures): a good
// one loads and its protocol runs; each deliberately broken one is refused with one line naming
// the file and both sides' values, and registers nothing; discovery order and de-duplication.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "packlab/error.hpp"
#include "packlab/plugin.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/protocol.hpp"
#include "packlab/registry.hpp"

namespace fs = std::filesystem;

namespace {

const std::string root = PACKLAB_TEST_PLUGIN_ROOT;
std::string plugin(const std::string& rel) { return root + "/" + rel + ".packlab.so"; }

// The refusal message of load_plugin (fails the test if it loads).
std::string refusal(const std::string& file, packlab::Registry& registry) {
    try {
        packlab::load_plugin(file, registry);
    } catch (const packlab::UserError& e) {
        return e.what();
    }
    ADD_FAILURE() << file << " was not refused";
    return {};
}

// Refused with "plugin FILE: refused: ..." on one line, containing `needle`; nothing kept.
void expect_refused(const std::string& file, const std::string& needle) {
    packlab::Registry registry;
    const std::string msg = refusal(file, registry);
    EXPECT_EQ(msg.rfind("plugin " + file + ": refused: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << "expected '" << needle << "' in: " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    EXPECT_TRUE(registry.components().empty()) << msg;
    EXPECT_TRUE(registry.plugins().empty()) << msg;
}

// Sets (or unsets, for nullptr) an environment variable for one scope.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : m_name(name) {
        if (const char* old = getenv(name)) m_old = old, m_had = true;
        if (value) setenv(name, value, 1);
        else unsetenv(name);
    }
    ~ScopedEnv() {
        if (m_had) setenv(m_name.c_str(), m_old.c_str(), 1);
        else unsetenv(m_name.c_str());
    }

private:
    std::string m_name, m_old;
    bool m_had = false;
};

const packlab::PluginRecord* record_of(const packlab::Registry& r, const std::string& id) { return r.plugin(id); }

TEST(PluginLoader, GoodPluginRegistersItsProtocol) {
    packlab::Registry registry;
    packlab::load_plugin(plugin("good/good"), registry);
    const packlab::ComponentInfo* info = registry.find(packlab::ComponentKind::protocol, "test_noop");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->plugin_id, "test.good");
    EXPECT_EQ(info->plugin_version, "1.0.0");
    EXPECT_EQ(info->plugin_file, plugin("good/good"));
    ASSERT_NE(info->schema.find("marker"), nullptr);
    ASSERT_EQ(registry.plugins().size(), 1u);
    EXPECT_EQ(registry.plugins()[0].summary, "test plugin: the no-op protocol");
}

TEST(PluginLoader, GoodPluginsProtocolRuns) {
    packlab::Registry registry;
    packlab::load_plugin(plugin("good/good"), registry);
    auto protocol = registry.make_protocol("test_noop");
    ASSERT_NE(protocol, nullptr);
    std::string templ = (fs::temp_directory_path() / "packlab_plugin_run.XXXXXX").string();
    ASSERT_NE(mkdtemp(templ.data()), nullptr);
    packlab::Scene scene;
    packlab::ParamSet params;
    params.set("marker", std::string("m.txt"), false);
    params.set("count", std::int64_t{7}, true);
    params.set("wait_for_stop", false, false);
    params.set("refuse", false, false);
    packlab::ProtocolContext ctx;
    ctx.scene = &scene;
    ctx.params = &params;
    ctx.registry = &registry;
    ctx.out_dir = templ;
    protocol->run(ctx);
    std::ifstream in(fs::path(templ) / "m.txt");
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "ran test.good 1.0.0");
    fs::remove_all(templ);
}

TEST(PluginLoader, RefusesMissingFile) {
    expect_refused(root + "/nowhere.packlab.so", "cannot be opened: no such file");
}

TEST(PluginLoader, RefusesAFileThatIsNoSharedLibrary) {
    std::string templ = (fs::temp_directory_path() / "packlab_plugin_text.XXXXXX").string();
    ASSERT_NE(mkdtemp(templ.data()), nullptr);
    const std::string file = templ + "/text.packlab.so";
    std::ofstream(file) << "I am not an ELF file\n";
    expect_refused(file, "cannot be opened: ");
    fs::remove_all(templ);
}

TEST(PluginLoader, RefusesNoSymbol) {
    expect_refused(plugin("broken/no_symbol"), "no symbol packlab_plugin_query (not a packlab plugin?)");
}

TEST(PluginLoader, RefusesAbiVersion) {
    expect_refused(plugin("broken/bad_abi"),
                   "ABI version 2, host expects " + std::to_string(PACKLAB_PLUGIN_ABI_VERSION));
}

TEST(PluginLoader, RefusesStructSize) {
    expect_refused(plugin("broken/bad_size"),
                   "struct size 40, host expects " + std::to_string(sizeof(packlab_plugin_info)));
}

TEST(PluginLoader, RefusesApiMajor) {
    expect_refused(plugin("broken/bad_api"), "API major 9, host has " + std::to_string(PACKLAB_API_MAJOR) + " (API " +
                                                 std::to_string(PACKLAB_API_MAJOR) + "." +
                                                 std::to_string(PACKLAB_API_MINOR) + ")");
}

TEST(PluginLoader, RefusesANewerApiMinor) {
    const std::string major = std::to_string(PACKLAB_API_MAJOR) + ".";
    expect_refused(plugin("broken/bad_minor"), "API " + major + std::to_string(PACKLAB_API_MINOR + 1) +
                                                   " is newer than the host's API " + major +
                                                   std::to_string(PACKLAB_API_MINOR));
}

// good.cpp built with -D_GLIBCXX_USE_CXX11_ABI=0: its functions name the old std::string ABI's
// symbols, which the host lacks. The build tag must be read (and refused) before they resolve.
TEST(PluginLoader, RefusesTheOtherStringAbiByItsBuildTag) {
    expect_refused(plugin("old_abi/old_abi"), "build tag \"" PACKLAB_COMPILER_TAG "/libstdc++-cxx11abi0/double" +
                                                  std::to_string(sizeof(double)) + "\", host \"" PACKLAB_BUILD_TAG "\"");
}

TEST(PluginLoader, RefusesBuildTag) {
    expect_refused(plugin("broken/bad_tag"),
                   "build tag \"gcc-11/libstdc++-cxx11abi0/double8\", host \"" PACKLAB_BUILD_TAG "\"");
}

TEST(PluginLoader, RefusesAFailingRegisterAndKeepsNothing) {
    expect_refused(plugin("broken/throws"), "register failed: deliberate failure while registering");
}

TEST(PluginLoader, RefusesDuplicateIdNamingTheOtherFile) {
    packlab::Registry registry;
    packlab::load_plugin(plugin("good/good"), registry);
    const std::string msg = refusal(plugin("good_dup/good_dup"), registry);
    EXPECT_EQ(msg, "plugin " + plugin("good_dup/good_dup") + ": refused: id 'test.good' is already loaded from " +
                       plugin("good/good"));
    EXPECT_EQ(registry.plugins().size(), 1u);
    EXPECT_EQ(registry.components().size(), 1u);
}

TEST(PluginLoader, RefusesComponentClashNamingTheOtherPluginAndKeepsNothing) {
    packlab::Registry registry;
    packlab::load_plugin(plugin("good/good"), registry);
    const std::string file = plugin("broken/clash");
    const std::string msg = refusal(file, registry);
    EXPECT_EQ(msg.rfind("plugin " + file + ": refused: register failed: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("protocol 'test_noop' is already registered by plugin test.good 1.0.0"), std::string::npos)
        << msg;
    EXPECT_NE(msg.find(plugin("good/good")), std::string::npos) << msg;
    // test_clash_first, registered before the clash, is dropped too; test.good is untouched.
    EXPECT_EQ(registry.find(packlab::ComponentKind::protocol, "test_clash_first"), nullptr);
    ASSERT_EQ(registry.components().size(), 1u);
    EXPECT_EQ(registry.components()[0]->plugin_id, "test.good");
    EXPECT_EQ(registry.plugins().size(), 1u);
    EXPECT_EQ(registry.make_protocol("test_noop") != nullptr, true);
}

TEST(PluginLoader, ARefusedPluginCanBeFollowedByGoodOnes) {
    packlab::Registry registry;
    EXPECT_THROW(packlab::load_plugin(plugin("broken/throws"), registry), packlab::UserError);
    packlab::load_plugin(plugin("good/good"), registry);
    packlab::load_plugin(plugin("other/other"), registry);
    EXPECT_EQ(registry.plugins().size(), 2u);
    EXPECT_EQ(registry.find(packlab::ComponentKind::protocol, "test_partial"), nullptr);
}

// ---- discovery ------------------------------------------------------------------------------------

bool has_protocol(const packlab::Registry& r, const std::string& name) {
    return r.find(packlab::ComponentKind::protocol, name) != nullptr;
}

TEST(PluginDiscovery, DefaultDirIsTheBuildsPluginFolder) {
    EXPECT_EQ(fs::weakly_canonical(packlab::default_plugin_dir()), fs::weakly_canonical(PACKLAB_BINARY_DIR "/plugins-out"));
}

TEST(PluginDiscovery, ScansPluginPathFolders) {
    const std::string path = root + "/good:" + root + "/other";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    packlab::discover_plugins({}, registry);
    EXPECT_TRUE(has_protocol(registry, "test_noop"));
    EXPECT_TRUE(has_protocol(registry, "test_other"));
    ASSERT_NE(record_of(registry, "test.good"), nullptr);
    EXPECT_EQ(record_of(registry, "test.good")->file, plugin("good/good"));
}

TEST(PluginDiscovery, ExplicitFileWinsOverPluginPath) {
    const std::string path = root + "/good";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    packlab::discover_plugins({plugin("good_v2/good_v2")}, registry);
    ASSERT_NE(record_of(registry, "test.good"), nullptr);
    EXPECT_EQ(record_of(registry, "test.good")->version, "2.0.0");
    EXPECT_EQ(registry.find(packlab::ComponentKind::protocol, "test_noop")->plugin_version, "2.0.0");
}

TEST(PluginDiscovery, EarlierPluginPathFolderWins) {
    const std::string path = root + "/good_v2:" + root + "/good";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    packlab::discover_plugins({}, registry);
    ASSERT_NE(record_of(registry, "test.good"), nullptr);
    EXPECT_EQ(record_of(registry, "test.good")->version, "2.0.0");
}

TEST(PluginDiscovery, SameIdTwiceInOneFolderRefusesTheSecondAndKeepsTheFirst) {
    const std::string path = root + "/dup_dir";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    testing::internal::CaptureStderr();
    packlab::discover_plugins({}, registry);
    const std::string err = testing::internal::GetCapturedStderr();
    // Sorted by name: a_good loads, b_good is refused, with a warning.
    const std::string why = "plugin " + plugin("dup_dir/b_good") + ": refused: id 'test.good' is already loaded from " +
                            plugin("dup_dir/a_good");
    ASSERT_EQ(registry.refused().size(), 1u);
    EXPECT_EQ(registry.refused()[0].file, plugin("dup_dir/b_good"));
    EXPECT_EQ(registry.refused()[0].reason, why);
    EXPECT_EQ(err, "packlab: warning: " + why + "; skipped\n");
    ASSERT_NE(record_of(registry, "test.good"), nullptr);
    EXPECT_EQ(record_of(registry, "test.good")->file, plugin("dup_dir/a_good"));
}

TEST(PluginDiscovery, SameIdTwiceOnTheCommandLineIsAnError) {
    ScopedEnv env("PACKLAB_PLUGIN_PATH", nullptr);
    packlab::Registry registry;
    EXPECT_THROW(packlab::discover_plugins({plugin("good/good"), plugin("good_v2/good_v2")}, registry),
                 packlab::UserError);
}

TEST(PluginDiscovery, SameFileReachedTwiceLoadsOnce) {
    const std::string path = root + "/good:" + root + "/good";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    const std::string relative = fs::relative(plugin("good/good")).string();
    packlab::discover_plugins({plugin("good/good"), relative}, registry);
    EXPECT_NE(record_of(registry, "test.good"), nullptr);
}

// One broken file must not take the others down: each is skipped with a warning and recorded,
// and the good plugins of the same and later folders load.
TEST(PluginDiscovery, BrokenPluginsInAScannedFolderAreSkippedAndRecorded) {
    const std::string path = root + "/good:" + root + "/broken:" + root + "/other";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    testing::internal::CaptureStderr();
    packlab::discover_plugins({}, registry);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_TRUE(has_protocol(registry, "test_other"));
    // In a name clash the plugin that came second is the one refused: test_noop stays test.good's.
    ASSERT_TRUE(has_protocol(registry, "test_noop"));
    EXPECT_EQ(registry.find(packlab::ComponentKind::protocol, "test_noop")->plugin_id, "test.good");
    EXPECT_EQ(registry.find(packlab::ComponentKind::protocol, "test_clash_first"), nullptr);
    std::set<std::string> refused;
    for (const auto& r : registry.refused()) {
        refused.insert(fs::path(r.file).filename().string());
        EXPECT_EQ(r.reason.rfind("plugin " + r.file + ": refused: ", 0), 0u) << r.reason;
        EXPECT_NE(err.find("packlab: warning: " + r.reason + "; skipped\n"), std::string::npos) << err;
    }
    for (const char* name : {"bad_abi", "bad_api", "bad_minor", "bad_size", "bad_tag", "clash", "no_symbol", "throws"})
        EXPECT_EQ(refused.count(std::string(name) + ".packlab.so"), 1u) << name << "\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), static_cast<long>(registry.refused().size())) << err;
}

TEST(PluginDiscovery, MissingPluginPathFolderWarnsOnly) {
    const std::string path = root + "/no_such_folder:" + root + "/other";
    ScopedEnv env("PACKLAB_PLUGIN_PATH", path.c_str());
    packlab::Registry registry;
    testing::internal::CaptureStderr();
    packlab::discover_plugins({}, registry);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("warning"), std::string::npos) << err;
    EXPECT_NE(err.find(root + "/no_such_folder"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_TRUE(has_protocol(registry, "test_other"));
}

TEST(PluginDiscovery, ExplicitFileErrorsAreFatal) {
    ScopedEnv env("PACKLAB_PLUGIN_PATH", nullptr);
    packlab::Registry registry;
    EXPECT_THROW(packlab::discover_plugins({plugin("broken/bad_api")}, registry), packlab::UserError);
}

}  // namespace
