// `packlab convert IN -o OUT`: a packing file into another format, chosen by OUT's extension: the
// packing formats (.packing, .data, .xyz, .xyzr) or VTK XML PolyData (.vtp, for ParaView; written
// by the rendering module, which holds VTK).
#pragma once
#include <string>

namespace CLI {
class App;
}

namespace packlab::headless {

struct ConvertArgs {
    std::string input, output;
    std::string results;  // results.json whose per-particle series become .vtp point arrays
    double box = 0.0;     // for plain x y z r input
};

CLI::App* add_convert_command(CLI::App& app, ConvertArgs& args);

// UserError for an unknown extension, an unreadable input or a missing output folder, before
// anything is written; the output is written atomically (an existing OUT stays as it was on error).
int convert_command(const ConvertArgs& args);

}  // namespace packlab::headless
