// The rendering module (headless/render_module.hpp): the packlab executable links no rendering
// library, the module keeps the GLX shim's link order (RENDERING.md), commands that draw nothing run
// without the module, and a missing or broken module is one line naming the file, exit 4, with
// nothing drawn. (That the module draws exactly as before is test_render_cli's and the golden
// images' job: every `packlab render` there goes through it.)
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <regex>
#include <string>
#include <vector>

#include "../common/cli_harness.hpp"

namespace fs = std::filesystem;
using packlab::testing::fresh_dir;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

const fs::path build_packlab = fs::path(PACKLAB_BINARY_DIR) / "headless" / "packlab";
const fs::path build_module = fs::path(PACKLAB_BINARY_DIR) / "headless" / "libpacklab_render_module.so";
const std::string relax_scene = std::string(PACKLAB_SOURCE_DIR) + "/scenes/relax.toml";

// stdout of a shell command.
std::string command_output(const std::string& cmd) {
    std::string out;
    FILE* pipe = popen(cmd.c_str(), "r");
    if (pipe == nullptr) return out;
    std::array<char, 4096> buf{};
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
    pclose(pipe);
    return out;
}

// The DT_NEEDED entries of a binary, in link order.
std::vector<std::string> needed(const fs::path& file) {
    const std::string text = command_output("readelf -d " + shell_quote(file.string()));
    std::vector<std::string> names;
    const std::regex entry(R"(\(NEEDED\)\s+Shared library: \[([^\]]+)\])");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it)
        names.push_back((*it)[1]);
    return names;
}

bool is_rendering_library(const std::string& name) {
    static const std::regex rendering("vtk|OSMesa|glx_shim|GLEW|libGL|libOpenGL", std::regex::icase);
    return std::regex_search(name, rendering);
}

// `EXE ARGS` with no DISPLAY, output into DIR/stdout.txt and DIR/stderr.txt; the exit code.
int run(const fs::path& exe, const std::string& args, const fs::path& dir) {
    const std::string cmd = "env -u DISPLAY OMP_WAIT_POLICY=passive " + shell_quote(exe.string()) + " " + args +
                            " > " + shell_quote((dir / "stdout.txt").string()) + " 2> " +
                            shell_quote((dir / "stderr.txt").string());
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A copy of the build's packlab in its own folder, with no module beside it (it still finds
// libpacklab_core and the plugins of the build through its absolute build RPATH).
fs::path lone_packlab(const fs::path& dir) {
    fs::create_directories(dir / "bin");
    const fs::path exe = dir / "bin" / "packlab";
    fs::copy_file(build_packlab, exe, fs::copy_options::overwrite_existing);
    return exe;
}

std::string quick_relax(const fs::path& out) {
    return shell_quote(relax_scene) + " --set relax.steps=50 -o " + shell_quote(out.string());
}

std::size_t lines(const std::string& text) {
    std::size_t n = 0;
    for (char c : text) n += c == '\n';
    return n;
}

// The lines of `text` that packlab's own messages start ("packlab: ...").
std::size_t packlab_lines(const std::string& text) {
    std::size_t n = 0;
    std::istringstream rows(text);
    for (std::string row; std::getline(rows, row);) n += row.rfind("packlab:", 0) == 0;
    return n;
}

}  // namespace

TEST(RenderModule, PacklabItselfLinksNoRenderingLibrary) {
    // ldd: the whole closure, so a rendering library pulled in through libpacklab_core counts too.
    const std::string closure = command_output("ldd " + shell_quote(build_packlab.string()));
    ASSERT_NE(closure.find("libpacklab_core"), std::string::npos) << closure;
    std::istringstream rows(closure);
    // The library's name only (what comes before "=>"): a build folder's path may say "vtk" too.
    for (std::string row; std::getline(rows, row);) {
        std::istringstream fields(row);
        std::string name;
        fields >> name;
        EXPECT_FALSE(is_rendering_library(name)) << row;
    }
}

TEST(RenderModule, TheModuleLinksTheShimFirstThenOsmesaThenVtk) {
    // RENDERING.md: without the shim first GLEW fails and VTK segfaults; with libOpenGL before
    // libOSMesa the images come out blank.
    const auto names = needed(build_module);
    ASSERT_GE(names.size(), 3u);
    EXPECT_EQ(names[0], "libpacklab_glx_shim.so");
    EXPECT_EQ(names[1].rfind("libOSMesa.so", 0), 0u) << names[1];
    bool vtk = false;
    for (std::size_t k = 2; k < names.size(); ++k) {
        vtk = vtk || names[k].find("vtk") != std::string::npos;
        EXPECT_FALSE(names[k].find("libOpenGL") != std::string::npos || names[k].find("libGLX") != std::string::npos)
            << names[k] << " is linked directly; it must only come through VTK, after OSMesa";
    }
    EXPECT_TRUE(vtk);
}

TEST(RenderModule, ARunWithoutReportNeedsNoModule) {
    const fs::path dir = fresh_dir("render_module", "no_report");
    const fs::path exe = lone_packlab(dir);
    ASSERT_EQ(run(exe, "run " + quick_relax(dir / "out") + " --no-report", dir), 0) << slurp(dir / "stderr.txt");
    EXPECT_TRUE(fs::exists(dir / "out" / "packing.packing"));
    EXPECT_EQ(slurp(dir / "stderr.txt").find("rendering module"), std::string::npos);
}

TEST(RenderModule, AMissingModuleIsOneLineNamingItAndNothingIsDrawn) {
    const fs::path dir = fresh_dir("render_module", "missing");
    const fs::path exe = lone_packlab(dir);
    const fs::path png = dir / "slice.png", packing = dir / "two.xyzr";
    std::ofstream(packing) << "1 1 2 0.5\n3 3 2 0.5\n";  // x y z r, drawn fine by the build's own packlab
    ASSERT_EQ(run(build_packlab, "render slice " + shell_quote(packing.string()) + " --box 4 -o " +
                                     shell_quote((dir / "with_module.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    EXPECT_EQ(run(exe, "render slice " + shell_quote(packing.string()) + " --box 4 -o " + shell_quote(png.string()), dir),
              4);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_EQ(lines(err), 1u) << err;
    EXPECT_NE(err.find("the rendering module libpacklab_render_module.so is missing"), std::string::npos) << err;
    EXPECT_NE(err.find((dir / "bin" / "libpacklab_render_module.so").string()), std::string::npos) << err;
    EXPECT_NE(err.find((dir / "lib" / "packlab" / "libpacklab_render_module.so").string()), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(png));
}

TEST(RenderModule, ABrokenModuleIsNamedAndTheRunsDataStayComplete) {
    const fs::path dir = fresh_dir("render_module", "broken");
    const fs::path exe = lone_packlab(dir);
    const fs::path module = dir / "bin" / "libpacklab_render_module.so";
    std::ofstream(module) << "not a shared library\n";
    // The run report needs the module: exit 3 after the data, as for any report that cannot be drawn.
    EXPECT_EQ(run(exe, "run " + quick_relax(dir / "out"), dir), 3);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_NE(err.find("the run report could not be written"), std::string::npos) << err;
    EXPECT_NE(err.find("the rendering module " + module.string() + " cannot be loaded"), std::string::npos) << err;
    EXPECT_TRUE(fs::exists(dir / "out" / "packing.packing"));
    EXPECT_FALSE(fs::exists(dir / "out" / "index.html"));
}

TEST(RenderModule, AMissingModuleFailsOnlyTheVtkOutputInOneLine) {
    // [output] formats "vtk" is written through the module: without it the packing files and the
    // metrics are complete, and the .vtp is the one output missing, said in one line, exit 4.
    const fs::path dir = fresh_dir("render_module", "vtk");
    const fs::path exe = lone_packlab(dir);
    const fs::path out = dir / "out";
    EXPECT_EQ(run(exe, "run " + quick_relax(out) + " --set 'output.formats=[\"native\", \"vtk\", \"xyz\"]' --no-report", dir),
              4);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_EQ(packlab_lines(err), 1u) << err;  // the rest of stderr is the progress lines
    EXPECT_NE(err.find("[output] formats \"vtk\": " + (out / "packing.vtp").string() + " was not written"),
              std::string::npos)
        << err;
    EXPECT_NE(err.find("the rendering module libpacklab_render_module.so is missing"), std::string::npos) << err;
    EXPECT_TRUE(fs::exists(out / "packing.packing"));
    EXPECT_TRUE(fs::exists(out / "packing.xyz"));
    EXPECT_FALSE(fs::exists(out / "packing.vtp"));
    for (const auto& f : fs::directory_iterator(out))
        EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos) << f.path();
}
