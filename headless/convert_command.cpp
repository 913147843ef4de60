#include "convert_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "render_module.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

CLI::App* add_convert_command(CLI::App& app, ConvertArgs& args) {
    CLI::App* convert = app.add_subcommand(
        "convert", "convert a packing file: .packing, .data (LAMMPS), .xyz, .xyzr, or .vtp (VTK PolyData, ParaView)");
    convert->fallthrough();
    convert->add_option("packing", args.input, "packing file (native, LAMMPS data, extended XYZ, x y z r with --box)")
        ->required();
    convert->add_option("-o,--output", args.output, "the file to write; its extension picks the format")->required();
    convert->add_option("--box", args.box, "box edge, in the file's length unit, for plain x y z r input");
    convert->add_option("--results", args.results,
                        "results.json (of the run or of packlab analyze) whose per-particle series become point "
                        "arrays of a .vtp");
    return convert;
}

int convert_command(const ConvertArgs& a) {
    const std::string ext = lowercase_extension(a.output);
    const bool vtp = ext == ".vtp";
    if (!vtp) packing_format_from_path(a.output);  // refuses an unknown extension, naming the accepted ones
    if (!a.results.empty() && !vtp)
        throw UserError(fmt::format("--results {}: per-particle series go into a .vtp only (-o {})", a.results,
                                    a.output));
    std::error_code ec;
    if (fs::is_directory(a.output, ec)) throw UserError(fmt::format("-o {}: is a folder; give a file name", a.output));
    const fs::path parent = fs::path(a.output).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw UserError(fmt::format("-o {}: the folder {} does not exist", a.output, parent.string()));
    if (!fs::is_regular_file(a.input, ec)) throw UserError(fmt::format("{}: no such packing file", a.input));
    if (!a.results.empty() && !fs::is_regular_file(a.results, ec))
        throw UserError(fmt::format("--results {}: no such results file", a.results));
    const Packing packing = read_packing(a.input, a.box);
    if (vtp) render_module().write_vtp(packing, a.results, a.output);
    else write_packing(a.output, packing);
    std::cout << fmt::format("wrote {} ({} particles)\n", a.output, packing.particles.size());
    return 0;
}

}  // namespace packlab::headless
