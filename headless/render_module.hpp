// The rendering module (libpacklab_render_module.so): everything that draws (`packlab render`, the
// run report, a study's figures and report) or writes VTK files (.vtp), with VTK, OSMesa and the
// GLX shim linked in it, so
// that the packlab executable itself carries none of them (~80 MB of resident memory a run does
// not need). The executable loads the module on first use (render_module()); commands that draw
// nothing never load it.
//
// Both sides are built from the same sources in one build: the table below passes C++ types
// (and exceptions: UserError & co. thrown in the module reach the executable's handlers).
// abi and build_tag guard against a module left over from another build.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "packlab/scene.hpp"
#include "render_args.hpp"
#include "report.hpp"
#include "study_figures.hpp"
#include "study_report.hpp"

namespace packlab::headless {

// Raise when the table or any type it passes changes.
constexpr int render_module_abi = 4;  // 4: write_run_vtp

struct RenderModule {
    int abi;                // render_module_abi as the module was built
    const char* build_tag;  // PACKLAB_BUILD_TAG and the packlab version, as the module was built
    int (*render_command)(const std::string& subcommand, const RenderArgs& args);
    std::vector<std::string> (*write_run_report)(const ReportInput& input, std::ostream& log);
    std::vector<StudyFigureOutcome> (*write_study_figures)(const Study& study, const std::vector<PointSummary>& points,
                                                           const std::string& fits_json, const std::string& dir,
                                                           std::ostream& log);
    std::string (*write_study_report)(const StudyReportInput& input);
    void (*write_vtp)(const Packing& packing, const std::string& results_json, const std::string& vtp_path);
    std::string (*write_run_vtp)(const Scene& scene, const Packing& packing, const std::string& out_dir);
};

// The module's file name, and its one exported symbol (returns the table).
constexpr const char* render_module_file = "libpacklab_render_module.so";
constexpr const char* render_module_entry = "packlab_render_module";

// The loaded module (loaded on the first call; it stays loaded). Looked for beside the executable
// (the build tree) and then in the install's <libdir>/packlab. IoError naming the file when it is
// missing, cannot be loaded or is from another build; nothing has been drawn or written then.
const RenderModule& render_module();

}  // namespace packlab::headless

extern "C" const packlab::headless::RenderModule* packlab_render_module();
