// The rendering module's entry point: the table of drawing functions the packlab executable calls
// (render_module.hpp). Built into libpacklab_render_module.so only.
#include "packlab/plugin.hpp"  // PACKLAB_BUILD_TAG
#include "render_command.hpp"
#include "render_module.hpp"
#include "packlab/render/vtp_file.hpp"

extern "C" __attribute__((visibility("default"))) const packlab::headless::RenderModule* packlab_render_module() {
    namespace h = packlab::headless;
    static const h::RenderModule table{
        h::render_module_abi,     PACKLAB_BUILD_TAG " packlab " PACKLAB_RENDER_MODULE_VERSION,
        &h::render_command,       &h::write_run_report,
        &h::write_study_figures,  &h::write_study_report,
        &packlab::render::write_vtp, &packlab::render::write_run_vtp,
    };
    return &table;
}
