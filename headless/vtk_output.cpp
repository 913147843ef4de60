// A run's NAME.vtp (vtk_output.hpp), through the rendering module.
#include "vtk_output.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "packlab/error.hpp"
#ifdef PACKLAB_HAVE_RENDER
#include "render_module.hpp"
#endif

namespace fs = std::filesystem;

namespace packlab::headless {

int write_vtk_output(const Scene& scene, const Packing& packing, const std::string& out_dir) {
    const std::string vtp = vtk_output_path(scene, out_dir);
    if (vtp.empty()) return 0;
    int code = 0;
    std::string why;
    try {
#ifdef PACKLAB_HAVE_RENDER
        render_module().write_run_vtp(scene, packing, out_dir);  // the one implementation (packlab-gui's too)
        std::cout << "wrote " << vtp << "\n";
        return 0;
#else
        (void)packing;
        throw IoError("this packlab was built without VTK (no rendering module)");
#endif
    } catch (const UserError& e) {
        code = exit_user_error;
        why = e.what();
    } catch (const NumericalError& e) {
        code = exit_numerical_error;
        why = e.what();
    } catch (const IoError& e) {
        code = exit_io_error;
        why = e.what();
    }
    std::cout.flush();
    std::cerr << fmt::format("packlab: error: {} (exit {})\n", vtk_output_not_written(vtp, why, out_dir), code);
    return code;
}

}  // namespace packlab::headless
