// A packing as stored in files: box edge, and per particle a stable id, species index, centre, radius.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace packlab {

struct PackedParticle {
    std::int64_t id = 0;   // stable identifier (1-based in files written by packlab)
    int species = 0;       // 0-based index into Packing::species_names
    double x = 0, y = 0, z = 0;
    double radius = 0;
    double density = 0;    // 0 = not given by the file (native and XYZ formats); LAMMPS data gives it
};

// Lengths are in the file's own length unit (packlab writes SI metres unless the scene works in
// reduced units); readers do not convert. The box is the periodic cube [0, box_edge)^3.
struct Packing {
    double box_edge = 0;
    std::vector<std::string> species_names;  // may be empty: species are then named "1", "2", ...
    std::vector<PackedParticle> particles;
};

enum class PackingFormat { native, lammps_data, extended_xyz, xyzr_columns };

// Format from the file name: *.lammps/*.data -> LAMMPS data, *.xyz/*.extxyz -> extended XYZ,
// *.xyzr/*.txt -> plain columns, anything else (*.packing) -> native. Throws UserError if unknown.
PackingFormat packing_format_from_path(const std::string& path);
std::string to_string(PackingFormat format);
std::string packing_extension(PackingFormat format);  // ".packing", ".data", ".xyz", ".xyzr"
// The file name's extension in lower case, with its dot (".png"; "" when it has none): what
// every writer that picks a format from the name compares.
std::string lowercase_extension(const std::string& path);

PackingFormat packing_format_from_name(const std::string& name);  // "native", "lammps", "xyz", "xyzr"

// Readers throw UserError naming the file and line for anything corrupt or truncated.
// `box_edge` is needed (and only used) for the plain x y z r columns, which carry no box.
Packing read_packing(const std::string& path, PackingFormat format, double box_edge = 0.0);
Packing read_packing(const std::string& path, double box_edge = 0.0);  // format from the name

// Writers write to a temporary name beside the target and rename it into place, so a failed
// write never leaves a half-written file and never destroys an existing one.
void write_packing(const std::string& path, const Packing& packing, PackingFormat format);
void write_packing(const std::string& path, const Packing& packing);  // format from the name

// Input text as it may be quoted in an error message: bytes outside printable ASCII as \xNN, at
// most `max_bytes` of the input (then "..."). Every reader that echoes its input uses this.
std::string printable_excerpt(std::string_view text, std::size_t max_bytes = 60);

// Write `text` to `path` atomically (temporary file + rename). Throws UserError on failure.
void write_file_atomically(const std::string& path, const std::string& text);

// The whole file as bytes. UserError "PATH: cannot be read" when it cannot be opened.
std::string read_text_file(const std::string& path);

}  // namespace packlab
