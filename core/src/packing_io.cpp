// Reading and writing packing files: native text, LAMMPS data (atom_style sphere), extended XYZ,
// and plain x y z r columns. See docs/packing-formats.md for the formats as implemented here.
#include "packlab/packing.hpp"

#include "packlab/error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#if defined(_WIN32)
#include <process.h>
#else
#include <fcntl.h>
#include <unistd.h>
#endif

namespace packlab {
namespace {

namespace fs = std::filesystem;

constexpr const char* native_magic = "# packlab packing 1";
constexpr const char* accepted_extensions = ".packing .data .lammps .xyz .extxyz .xyzr .txt";
constexpr double cube_tolerance = 1e-9;  // relative tolerance for "the box is a cube"

// ---------------------------------------------------------------------------------------------
// Small text helpers

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

bool is_blank(std::string_view s) { return trim(s).empty(); }

// A whole-line comment: first non-blank character is '#'.
bool is_comment(std::string_view s) {
    s = trim(s);
    return !s.empty() && s.front() == '#';
}

bool is_blank_or_comment(std::string_view s) { return is_blank(s) || is_comment(s); }

void split_into(std::string_view s, std::vector<std::string_view>& out) {
    out.clear();
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && is_space(s[i])) ++i;
        if (i >= s.size()) break;
        std::size_t j = i;
        while (j < s.size() && !is_space(s[j])) ++j;
        out.push_back(s.substr(i, j - i));
        i = j;
    }
}

std::vector<std::string_view> split(std::string_view s) {
    std::vector<std::string_view> out;
    split_into(s, out);
    return out;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

bool iequals(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i])))
            return false;
    }
    return true;
}

// A field or line quoted for an error message, as a clean excerpt (see printable_excerpt).
std::string quote(std::string_view s) { return fmt::format("'{}'", printable_excerpt(s)); }

// ---------------------------------------------------------------------------------------------
// The file as lines, with error reporting that names the file and line

class Source {
public:
    Source(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {
        std::size_t start = 0;
        while (start < text_.size()) {
            std::size_t end = text_.find('\n', start);
            if (end == std::string::npos) end = text_.size();
            std::string_view line(text_.data() + start, end - start);
            if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
            lines_.push_back(line);
            start = end + 1;
        }
    }

    const std::string& path() const { return path_; }
    std::size_t line_count() const { return lines_.size(); }
    // 0-based index
    std::string_view line(std::size_t index) const { return lines_[index]; }
    // Line number (1-based) to report for "the file ends here".
    std::size_t last_line_number() const { return std::max<std::size_t>(lines_.size(), 1); }

    [[noreturn]] void fail(std::size_t line_number, const std::string& what) const {
        throw UserError(fmt::format("{}:{}: {}", path_, line_number, what));
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw UserError(fmt::format("{}: {}", path_, what));
    }

private:
    std::string path_;
    std::string text_;
    std::vector<std::string_view> lines_;
};

Source load(const std::string& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (ec || !fs::exists(status)) {
        throw UserError(fmt::format("{}: cannot read packing: file not found", path));
    }
    if (fs::is_directory(status)) {
        throw UserError(fmt::format("{}: cannot read packing: is a directory, expected a file", path));
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw UserError(fmt::format("{}: cannot read packing: cannot open the file ({})", path,
                                    std::generic_category().message(errno)));
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) {
        throw UserError(fmt::format("{}: cannot read packing: read error", path));
    }
    return Source(path, std::move(buffer).str());
}

// ---------------------------------------------------------------------------------------------
// Field parsing

double parse_double(const Source& src, std::size_t line_number, std::string_view field,
                    std::string_view name) {
    std::string_view s = field;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    double value = 0;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(first, last, value);
    if (s.empty() || ptr != last || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
        src.fail(line_number, fmt::format("{} is {}, expected a number", name, quote(field)));
    }
    if (ec == std::errc::result_out_of_range) {
        // Underflow to (near) zero is harmless; overflow is not representable.
        errno = 0;
        const std::string copy(s);
        value = std::strtod(copy.c_str(), nullptr);
        if (!std::isfinite(value)) {
            src.fail(line_number, fmt::format("{} is {}, expected a finite number (out of range)",
                                              name, quote(field)));
        }
    }
    if (!std::isfinite(value)) {
        src.fail(line_number, fmt::format("{} is {}, expected a finite number", name, quote(field)));
    }
    return value;
}

std::int64_t parse_int(const Source& src, std::size_t line_number, std::string_view field,
                       std::string_view name) {
    std::string_view s = field;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    std::int64_t value = 0;
    const char* last = s.data() + s.size();
    auto [ptr, ec] = std::from_chars(s.data(), last, value);
    if (s.empty() || ptr != last || ec != std::errc()) {
        src.fail(line_number, fmt::format("{} is {}, expected an integer", name, quote(field)));
    }
    return value;
}

std::int64_t parse_count(const Source& src, std::size_t line_number, std::string_view field,
                         std::string_view name) {
    const std::int64_t n = parse_int(src, line_number, field, name);
    if (n < 0) {
        src.fail(line_number, fmt::format("{} is {}, expected a count >= 0", name, n));
    }
    return n;
}

double parse_positive(const Source& src, std::size_t line_number, std::string_view field,
                      std::string_view name) {
    const double v = parse_double(src, line_number, field, name);
    if (!(v > 0)) {
        src.fail(line_number, fmt::format("{} is {}, expected a value > 0", name, quote(field)));
    }
    return v;
}

void expect_fields(const Source& src, std::size_t line_number,
                   const std::vector<std::string_view>& fields, std::size_t expected,
                   std::string_view layout) {
    if (fields.size() != expected) {
        src.fail(line_number, fmt::format("expected {} fields ({}), found {}", expected, layout,
                                          fields.size()));
    }
}

// Duplicate-id detection that reports where the id was first seen.
class IdRegistry {
public:
    explicit IdRegistry(std::size_t expected) { first_line_.reserve(expected); }
    void add(const Source& src, std::size_t line_number, std::int64_t id) {
        auto [it, inserted] = first_line_.emplace(id, line_number);
        if (!inserted) {
            src.fail(line_number, fmt::format("duplicate particle id {} (first used on line {}); "
                                              "ids must be unique",
                                              id, it->second));
        }
    }

private:
    std::unordered_map<std::int64_t, std::size_t> first_line_;
};

std::size_t reserve_hint(std::int64_t declared, const Source& src) {
    return static_cast<std::size_t>(
        std::min<std::int64_t>(declared, static_cast<std::int64_t>(src.line_count())));
}

// ---------------------------------------------------------------------------------------------
// Native format

Packing read_native(const Source& src) {
    if (src.line_count() == 0 || trim(src.line(0)) != native_magic) {
        src.fail(1, fmt::format("not a packlab packing: the first line must be '{}'", native_magic));
    }
    Packing packing;
    std::vector<std::string_view> fields;
    std::size_t i = 1;

    // Next non-comment, non-blank line, or nullopt at the end of the file.
    auto next_content = [&]() -> std::optional<std::size_t> {
        while (i < src.line_count() && is_blank_or_comment(src.line(i))) ++i;
        if (i >= src.line_count()) return std::nullopt;
        return i++;
    };
    auto header_line = [&](std::string_view keyword, std::string_view layout) -> std::size_t {
        const auto index = next_content();
        if (!index) {
            src.fail(src.last_line_number(),
                     fmt::format("truncated: expected the header line '{}'", layout));
        }
        split_into(src.line(*index), fields);
        if (fields.front() != keyword) {
            src.fail(*index + 1, fmt::format("expected the header line '{}', found {}", layout,
                                             quote(trim(src.line(*index)))));
        }
        return *index + 1;
    };

    // box_edge L
    std::size_t ln = header_line("box_edge", "box_edge <edge>");
    expect_fields(src, ln, fields, 2, "box_edge <edge>");
    packing.box_edge = parse_positive(src, ln, fields[1], "box edge");

    // species C name...
    ln = header_line("species", "species <count> <name>...");
    if (fields.size() < 2) {
        src.fail(ln, "expected 'species <count> <name>...', found no count");
    }
    const std::int64_t species_count = parse_count(src, ln, fields[1], "species count");
    if (species_count < 1) {
        src.fail(ln, "species count is 0, expected at least 1 species");
    }
    if (species_count > std::numeric_limits<int>::max()) {
        src.fail(ln, fmt::format("species count is {}, more than packlab can index ({})", species_count,
                                 std::numeric_limits<int>::max()));
    }
    if (static_cast<std::int64_t>(fields.size()) - 2 != species_count) {
        src.fail(ln, fmt::format("species count is {} but {} names follow; expected "
                                 "'species <count>' and then exactly <count> names",
                                 species_count, fields.size() - 2));
    }
    for (std::size_t k = 2; k < fields.size(); ++k) packing.species_names.emplace_back(fields[k]);

    // particles N
    ln = header_line("particles", "particles <count>");
    expect_fields(src, ln, fields, 2, "particles <count>");
    const std::int64_t n = parse_count(src, ln, fields[1], "particle count");
    const std::size_t particles_line = ln;

    packing.particles.reserve(reserve_hint(n, src));
    IdRegistry ids(reserve_hint(n, src));
    while (static_cast<std::int64_t>(packing.particles.size()) < n) {
        const auto index = next_content();
        if (!index) {
            src.fail(src.last_line_number(),
                     fmt::format("truncated: expected {} particles, found {} (the count is "
                                 "declared on line {})",
                                 n, packing.particles.size(), particles_line));
        }
        ln = *index + 1;
        split_into(src.line(*index), fields);
        expect_fields(src, ln, fields, 6, "id species x y z r");
        PackedParticle p;
        p.id = parse_int(src, ln, fields[0], "id");
        const std::int64_t s = parse_int(src, ln, fields[1], "species");
        if (s < 0 || s >= species_count) {
            src.fail(ln, fmt::format("species is {}, expected an index from 0 to {} (the file "
                                     "declares {} species)",
                                     s, species_count - 1, species_count));
        }
        p.species = static_cast<int>(s);
        p.x = parse_double(src, ln, fields[2], "x");
        p.y = parse_double(src, ln, fields[3], "y");
        p.z = parse_double(src, ln, fields[4], "z");
        p.radius = parse_positive(src, ln, fields[5], "radius");
        ids.add(src, ln, p.id);
        packing.particles.push_back(p);
    }
    if (const auto extra = next_content()) {
        src.fail(*extra + 1, fmt::format("unexpected content after the {} particles declared on "
                                         "line {}: {}",
                                         n, particles_line, quote(trim(src.line(*extra)))));
    }
    return packing;
}

// ---------------------------------------------------------------------------------------------
// LAMMPS data, atom_style sphere

// LAMMPS strips everything from '#' to the end of a line.
std::string_view strip_hash_comment(std::string_view s) {
    const auto pos = s.find('#');
    if (pos != std::string_view::npos) s = s.substr(0, pos);
    return trim(s);
}

bool starts_with_letter(std::string_view s) {
    return !s.empty() && std::isalpha(static_cast<unsigned char>(s.front()));
}

bool looks_like_number(std::string_view s) {
    if (s.empty()) return false;
    const char c = s.front();
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
}

// Section names LAMMPS read_data knows (first word), or "... Coeffs" / "... Labels".
bool is_known_lammps_section(const std::vector<std::string_view>& words) {
    static const char* const names[] = {"Atoms",      "Velocities", "Masses",    "Ellipsoids",
                                        "Lines",      "Triangles",  "Bodies",    "Bonds",
                                        "Angles",     "Dihedrals",  "Impropers", "Extras"};
    if (words.empty()) return false;
    if (words.size() == 1) {
        return std::any_of(std::begin(names), std::end(names),
                           [&](const char* name) { return words[0] == name; });
    }
    return words.back() == "Coeffs" || words.back() == "Labels";
}

Packing read_lammps(const Source& src) {
    Packing packing;
    std::vector<std::string_view> fields;

    std::optional<std::int64_t> atom_count;
    std::optional<std::int64_t> type_count;
    std::size_t type_line = 0;
    struct Axis {
        double lo = 0, hi = 0;
        std::size_t line = 0;
        bool given = false;
    };
    Axis axes[3];
    const char* const axis_keys[3][2] = {{"xlo", "xhi"}, {"ylo", "yhi"}, {"zlo", "zhi"}};

    // Line 1 is the title (always skipped, like LAMMPS does). Then the header, until the first
    // section name.
    std::size_t i = 1;
    for (; i < src.line_count(); ++i) {
        const std::size_t ln = i + 1;
        const std::string_view content = strip_hash_comment(src.line(i));
        if (content.empty()) continue;
        split_into(content, fields);
        if (starts_with_letter(fields[0])) {  // first section
            if (!is_known_lammps_section(fields)) {
                src.fail(ln, fmt::format("unknown LAMMPS data section or header line {}; "
                                         "expected header lines such as '<N> atoms' or a "
                                         "section name such as 'Atoms'",
                                         quote(content)));
            }
            break;
        }
        if (fields.size() == 2 && fields[1] == "atoms") {
            atom_count = parse_count(src, ln, fields[0], "atom count");
        } else if (fields.size() == 3 && fields[1] == "atom" && fields[2] == "types") {
            type_count = parse_count(src, ln, fields[0], "atom type count");
            type_line = ln;
            if (*type_count > std::numeric_limits<int>::max()) {
                src.fail(ln, fmt::format("atom type count is {}, more than packlab can index ({})",
                                         *type_count, std::numeric_limits<int>::max()));
            }
        } else if (fields.size() == 6 && fields[3] == "xy" && fields[4] == "xz" &&
                   fields[5] == "yz") {
            for (int k = 0; k < 3; ++k) {
                const double tilt = parse_double(src, ln, fields[k], fields[3 + k]);
                if (tilt != 0.0) {
                    src.fail(ln, fmt::format("the box is not a cube: tilt factor {} is {}, "
                                             "expected 0 (packlab needs a periodic cube)",
                                             fields[3 + k], quote(fields[k])));
                }
            }
        } else {
            bool matched = false;
            for (int a = 0; a < 3; ++a) {
                if (fields.size() == 4 && fields[2] == axis_keys[a][0] &&
                    fields[3] == axis_keys[a][1]) {
                    axes[a].lo = parse_double(src, ln, fields[0], axis_keys[a][0]);
                    axes[a].hi = parse_double(src, ln, fields[1], axis_keys[a][1]);
                    axes[a].line = ln;
                    axes[a].given = true;
                    matched = true;
                }
            }
            if (!matched) {
                // Other LAMMPS header lines are "<count> <words...>" (bonds, bond types,
                // ellipsoids, extra bond per atom, ...): ignored. Anything else is an error.
                // A line naming a keyword handled above but malformed is an error too.
                static const char* const handled[] = {"atoms", "atom", "xlo", "xhi", "ylo",
                                                      "yhi",   "zlo",  "zhi", "xy",  "xz", "yz"};
                const bool count_line =
                    fields.size() >= 2 && looks_like_number(fields[0]) &&
                    std::all_of(fields.begin() + 1, fields.end(),
                                [](std::string_view w) {
                                    return starts_with_letter(w) &&
                                           std::none_of(std::begin(handled), std::end(handled),
                                                        [&](const char* h) { return w == h; });
                                });
                if (!count_line) {
                    src.fail(ln, fmt::format("unrecognised header line {}; expected lines such "
                                             "as '<N> atoms', '<T> atom types', '<lo> <hi> xlo "
                                             "xhi' or a section name such as 'Atoms'",
                                             quote(content)));
                }
                parse_double(src, ln, fields[0], "header count");
            }
        }
    }

    if (!atom_count) {
        src.fail("no '<N> atoms' line in the LAMMPS data header");
    }
    for (int a = 0; a < 3; ++a) {
        if (!axes[a].given) {
            src.fail(fmt::format("no '<lo> <hi> {} {}' line in the LAMMPS data header",
                                 axis_keys[a][0], axis_keys[a][1]));
        }
    }
    const double edge = axes[0].hi - axes[0].lo;
    if (!(edge > 0) || !std::isfinite(edge)) {
        src.fail(axes[0].line, fmt::format("box edge xhi - xlo is {}, expected a value > 0", edge));
    }
    for (int a = 1; a < 3; ++a) {
        const double e = axes[a].hi - axes[a].lo;
        if (std::fabs(e - edge) > cube_tolerance * edge ||
            std::fabs(axes[a].lo - axes[0].lo) > cube_tolerance * edge) {
            src.fail(axes[a].line,
                     fmt::format("the box is not a cube: {} {} is {} {}, but xlo xhi is {} {}; "
                                 "packlab needs equal lo values and equal edges",
                                 axis_keys[a][0], axis_keys[a][1], axes[a].lo, axes[a].hi,
                                 axes[0].lo, axes[0].hi));
        }
    }
    packing.box_edge = edge;

    const std::int64_t n = *atom_count;
    std::optional<std::size_t> atoms_line;
    packing.particles.reserve(reserve_hint(n, src));
    IdRegistry ids(reserve_hint(n, src));
    int max_type = 0;
    std::size_t max_type_line = 0;
    std::int64_t masses = 0;  // entries of the Masses section: types the file describes

    while (i < src.line_count()) {
        // src.line(i) is a section name line.
        const std::size_t section_ln = i + 1;
        const std::string_view raw = src.line(i);
        const std::string_view name_part = strip_hash_comment(raw);
        split_into(name_part, fields);
        if (!is_known_lammps_section(fields)) {
            src.fail(section_ln, fmt::format("unknown LAMMPS data section {}; expected 'Atoms' "
                                             "(other sections such as 'Velocities' are skipped)",
                                             quote(name_part)));
        }
        ++i;
        if (fields.size() == 1 && fields[0] == "Atoms") {
            if (atoms_line) {
                src.fail(section_ln,
                         fmt::format("second 'Atoms' section (the first is on line {})", *atoms_line));
            }
            atoms_line = section_ln;
            const auto hash = raw.find('#');
            if (hash != std::string_view::npos) {
                const auto hint = split(raw.substr(hash + 1));
                if (!hint.empty() && hint[0] != "sphere") {
                    src.fail(section_ln,
                             fmt::format("the Atoms section is for atom style {}; packlab reads "
                                         "only atom_style sphere (id type diameter density x y z "
                                         "[ix iy iz])",
                                         quote(hint[0])));
                }
            }
            while (static_cast<std::int64_t>(packing.particles.size()) < n) {
                const std::size_t ln = i + 1;
                if (i >= src.line_count()) {
                    src.fail(src.last_line_number(),
                             fmt::format("truncated: expected {} atoms, found {} (the Atoms "
                                         "section starts on line {})",
                                         n, packing.particles.size(), section_ln));
                }
                const std::string_view content = strip_hash_comment(src.line(i));
                if (content.empty()) {
                    ++i;
                    continue;
                }
                split_into(content, fields);
                if (starts_with_letter(fields[0])) {
                    src.fail(ln, fmt::format("truncated: expected {} atoms, found {} before {} "
                                             "(the Atoms section starts on line {})",
                                             n, packing.particles.size(), quote(content),
                                             section_ln));
                }
                if (fields.size() != 7 && fields.size() != 10) {
                    src.fail(ln, fmt::format("expected 7 fields (id type diameter density x y z) "
                                             "or 10 (with image flags ix iy iz), found {}",
                                             fields.size()));
                }
                PackedParticle p;
                p.id = parse_int(src, ln, fields[0], "atom id");
                const std::int64_t type = parse_int(src, ln, fields[1], "atom type");
                const std::int64_t type_limit =
                    type_count ? *type_count : std::numeric_limits<int>::max();
                if (type < 1 || type > type_limit) {
                    src.fail(ln, type_count ? fmt::format("atom type is {}, expected 1 to {} (the "
                                                          "header declares {} atom types)",
                                                          type, *type_count, *type_count)
                                            : fmt::format("atom type is {}, expected 1 to {}", type,
                                                          type_limit));
                }
                p.species = static_cast<int>(type - 1);
                if (type > max_type) {
                    max_type = static_cast<int>(type);
                    max_type_line = ln;
                }
                p.radius = parse_positive(src, ln, fields[2], "diameter") / 2;
                p.density = parse_positive(src, ln, fields[3], "density");
                p.x = parse_double(src, ln, fields[4], "x") - axes[0].lo;
                p.y = parse_double(src, ln, fields[5], "y") - axes[1].lo;
                p.z = parse_double(src, ln, fields[6], "z") - axes[2].lo;
                if (fields.size() == 10) {
                    parse_int(src, ln, fields[7], "image flag ix");
                    parse_int(src, ln, fields[8], "image flag iy");
                    parse_int(src, ln, fields[9], "image flag iz");
                }
                ids.add(src, ln, p.id);
                packing.particles.push_back(p);
                ++i;
            }
        }
        // Skip the rest of this section (or all of a skipped one) up to the next section name.
        const bool in_masses = fields.size() == 1 && fields[0] == "Masses";
        for (; i < src.line_count(); ++i) {
            const std::string_view content = strip_hash_comment(src.line(i));
            if (content.empty()) continue;
            split_into(content, fields);
            if (starts_with_letter(fields[0])) break;
            if (in_masses) ++masses;
            if (atoms_line && *atoms_line == section_ln) {
                src.fail(i + 1, fmt::format("more lines in the Atoms section (line {}) than the {} "
                                            "atoms declared in the header",
                                            section_ln, n));
            }
        }
    }

    if (n > 0 && !atoms_line) {
        src.fail(src.last_line_number(),
                 fmt::format("truncated: the header declares {} atoms but there is no 'Atoms' "
                             "section",
                             n));
    }
    // One species name is made per type, so the type count must be one the file can back: a type
    // is either used by an atom or described by a Masses entry. Without this bound a header of
    // "2000000000 atom types" builds two billion names (gigabytes) from one line.
    const std::int64_t backed = n + masses;
    if (type_count && *type_count > backed) {
        src.fail(type_line, fmt::format("the header declares {} atom types, but the file holds only {} "
                                        "atoms and {} Masses entries: at most {} types can be in use",
                                        *type_count, n, masses, backed));
    }
    if (!type_count && max_type > backed) {
        src.fail(max_type_line, fmt::format("atom type is {} with no '<T> atom types' header line, but the "
                                            "file holds only {} atoms and {} Masses entries: types must "
                                            "be numbered from 1 up to at most {}",
                                            max_type, n, masses, backed));
    }
    const auto types = static_cast<int>(type_count ? *type_count : max_type);
    for (int t = 1; t <= types; ++t) packing.species_names.push_back(std::to_string(t));
    return packing;
}

// ---------------------------------------------------------------------------------------------
// Extended XYZ

struct KeyValue {
    std::string key;
    std::string value;
};

// Parse the extended XYZ comment line: key=value pairs, values bare or in double quotes.
std::vector<KeyValue> parse_key_values(const Source& src, std::size_t ln, std::string_view s) {
    std::vector<KeyValue> out;
    std::size_t i = 0;
    auto read_token = [&](bool stop_at_equals) {
        std::string token;
        if (i < s.size() && s[i] == '"') {
            ++i;
            while (i < s.size() && s[i] != '"') {
                if (s[i] == '\\' && i + 1 < s.size()) ++i;
                token += s[i++];
            }
            if (i >= s.size()) {
                src.fail(ln, "unterminated double quote in the extended XYZ comment line");
            }
            ++i;  // closing quote
        } else {
            while (i < s.size() && !is_space(s[i]) && !(stop_at_equals && s[i] == '=')) {
                token += s[i++];
            }
        }
        return token;
    };
    while (true) {
        while (i < s.size() && is_space(s[i])) ++i;
        if (i >= s.size()) break;
        KeyValue kv;
        kv.key = read_token(true);
        if (i < s.size() && s[i] == '=') {
            ++i;
            kv.value = read_token(false);
        }
        if (kv.key.empty()) {
            // A stray '=' or quote; skip one character to make progress.
            if (i < s.size()) ++i;
            continue;
        }
        out.push_back(std::move(kv));
    }
    return out;
}

struct XyzColumns {
    std::size_t total = 0;
    std::size_t species = 0, pos = 0, radius = 0;
    std::optional<std::size_t> id;
};

XyzColumns parse_properties(const Source& src, std::size_t ln, const std::string& spec) {
    XyzColumns cols;
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const auto colon = spec.find(':', start);
        parts.push_back(spec.substr(start, colon == std::string::npos ? colon : colon - start));
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    const std::string expected =
        "expected Properties=name:type:columns:... with species:S:1, pos:R:3 and radius:R:1 (and "
        "optionally id:I:1)";
    if (parts.size() % 3 != 0) {
        src.fail(ln, fmt::format("malformed Properties={}; {}", quote(spec), expected));
    }
    std::optional<std::size_t> species, pos, radius;
    for (std::size_t k = 0; k < parts.size(); k += 3) {
        const std::string name = lower(parts[k]);
        const std::string type = lower(parts[k + 1]);
        std::int64_t width = 0;
        {
            const std::string& w = parts[k + 2];
            auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), width);
            // A column count beyond int range cannot match any line, and bounding it keeps the
            // running total below overflow.
            if (w.empty() || ec != std::errc() || ptr != w.data() + w.size() || width < 1 ||
                width > std::numeric_limits<int>::max()) {
                src.fail(ln, fmt::format("malformed Properties={}: column count {} of '{}' is not "
                                         "a positive integer; {}",
                                         quote(spec), quote(w), printable_excerpt(parts[k]), expected));
            }
        }
        auto require = [&](std::string_view want_type, std::int64_t want_width,
                           std::optional<std::size_t>& slot) {
            if (type != want_type || width != want_width) {
                src.fail(ln, fmt::format("Properties column '{}:{}:{}' has the wrong type or "
                                         "width, expected {}:{}:{}",
                                         parts[k], printable_excerpt(parts[k + 1]), parts[k + 2], name,
                                         static_cast<char>(std::toupper(
                                             static_cast<unsigned char>(want_type[0]))),
                                         want_width));
            }
            if (slot) {
                src.fail(ln, fmt::format("Properties lists '{}' twice", name));
            }
            slot = cols.total;
        };
        if (name == "species") {
            require("s", 1, species);
        } else if (name == "pos") {
            require("r", 3, pos);
        } else if (name == "radius") {
            require("r", 1, radius);
        } else if (name == "id") {
            require("i", 1, cols.id);
        } else if (type != "s" && type != "r" && type != "i" && type != "l") {
            src.fail(ln, fmt::format("Properties column '{}' has type '{}', expected S, R, I or L",
                                     printable_excerpt(parts[k]), printable_excerpt(parts[k + 1])));
        }
        cols.total += static_cast<std::size_t>(width);
    }
    if (!species || !pos || !radius) {
        const char* missing = !species ? "species" : !pos ? "pos" : "radius";
        src.fail(ln, fmt::format("Properties={} has no '{}' column; {}", quote(spec), missing,
                                 expected));
    }
    cols.species = *species;
    cols.pos = *pos;
    cols.radius = *radius;
    return cols;
}

Packing read_xyz(const Source& src) {
    Packing packing;
    std::vector<std::string_view> fields;

    if (src.line_count() == 0) {
        src.fail(1, "truncated: empty file; expected the atom count on line 1");
    }
    split_into(src.line(0), fields);
    if (fields.size() != 1) {
        src.fail(1, fmt::format("expected the atom count alone on line 1, found {}",
                                quote(trim(src.line(0)))));
    }
    const std::int64_t n = parse_count(src, 1, fields[0], "atom count");
    if (src.line_count() < 2) {
        src.fail(src.last_line_number(),
                 "truncated: expected the comment line with Lattice= and Properties= on line 2");
    }

    const auto kvs = parse_key_values(src, 2, src.line(1));
    const KeyValue* lattice = nullptr;
    const KeyValue* properties = nullptr;
    const KeyValue* origin = nullptr;
    for (const auto& kv : kvs) {
        if (iequals(kv.key, "lattice")) lattice = &kv;
        if (iequals(kv.key, "properties")) properties = &kv;
        if (iequals(kv.key, "origin")) origin = &kv;
    }
    if (!lattice) {
        src.fail(2, "no Lattice=\"L 0 0 0 L 0 0 0 L\" in the comment line; packlab needs the "
                    "periodic cube");
    }
    if (!properties) {
        src.fail(2, "no Properties= in the comment line; expected e.g. "
                    "Properties=species:S:1:pos:R:3:radius:R:1");
    }
    const auto lv = split(lattice->value);
    if (lv.size() != 9) {
        src.fail(2, fmt::format("Lattice has {} numbers, expected 9 (\"L 0 0 0 L 0 0 0 L\")",
                                lv.size()));
    }
    double m[9];
    for (int k = 0; k < 9; ++k) m[k] = parse_double(src, 2, lv[k], "Lattice entry");
    const double edge = m[0];
    if (!(edge > 0)) {
        src.fail(2, fmt::format("Lattice edge is {}, expected a value > 0", edge));
    }
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
            const double v = m[3 * r + c];
            const bool ok = r == c ? std::fabs(v - edge) <= cube_tolerance * edge
                                   : std::fabs(v) <= cube_tolerance * edge;
            if (!ok) {
                src.fail(2, fmt::format("the box is not a cube: Lattice=\"{}\", expected \"L 0 0 "
                                        "0 L 0 0 0 L\" with L > 0",
                                        printable_excerpt(lattice->value)));
            }
        }
    }
    packing.box_edge = edge;
    double shift[3] = {0, 0, 0};
    if (origin) {
        const auto ov = split(origin->value);
        if (ov.size() != 3) {
            src.fail(2, fmt::format("Origin has {} numbers, expected 3", ov.size()));
        }
        for (int k = 0; k < 3; ++k) shift[k] = parse_double(src, 2, ov[k], "Origin entry");
    }
    const XyzColumns cols = parse_properties(src, 2, properties->value);
    const std::string layout = fmt::format("as given by Properties={}", properties->value);

    packing.particles.reserve(reserve_hint(n, src));
    IdRegistry ids(reserve_hint(n, src));
    std::unordered_map<std::string, int> species_index;
    std::size_t i = 2;
    for (std::int64_t k = 0; k < n; ++k, ++i) {
        const std::size_t ln = i + 1;
        bool rest_blank = true;
        for (std::size_t j = i; j < src.line_count() && rest_blank; ++j) {
            rest_blank = is_blank(src.line(j));
        }
        if (i >= src.line_count() || rest_blank) {
            src.fail(std::min(ln, src.last_line_number()),
                     fmt::format("truncated: expected {} atoms (declared on line 1), found {}", n,
                                 k));
        }
        split_into(src.line(i), fields);
        expect_fields(src, ln, fields, cols.total, layout);
        PackedParticle p;
        const std::string name(fields[cols.species]);
        auto it = species_index.find(name);
        if (it == species_index.end()) {
            it = species_index.emplace(name, static_cast<int>(packing.species_names.size())).first;
            packing.species_names.push_back(name);
        }
        p.species = it->second;
        p.x = parse_double(src, ln, fields[cols.pos], "x") - shift[0];
        p.y = parse_double(src, ln, fields[cols.pos + 1], "y") - shift[1];
        p.z = parse_double(src, ln, fields[cols.pos + 2], "z") - shift[2];
        p.radius = parse_positive(src, ln, fields[cols.radius], "radius");
        p.id = cols.id ? parse_int(src, ln, fields[*cols.id], "id") : k + 1;
        ids.add(src, ln, p.id);
        packing.particles.push_back(p);
    }
    for (; i < src.line_count(); ++i) {
        if (!is_blank(src.line(i))) {
            src.fail(i + 1, fmt::format("unexpected content after the {} atoms declared on line 1 "
                                        "(files with several frames are not supported): {}",
                                        n, quote(trim(src.line(i)))));
        }
    }
    return packing;
}

// ---------------------------------------------------------------------------------------------
// Plain x y z r columns

Packing read_xyzr(const Source& src, double box_edge) {
    Packing packing;
    packing.box_edge = box_edge;
    std::vector<std::string_view> fields;
    for (std::size_t i = 0; i < src.line_count(); ++i) {
        const std::string_view line = src.line(i);
        if (is_blank_or_comment(line)) continue;
        const std::size_t ln = i + 1;
        split_into(line, fields);
        expect_fields(src, ln, fields, 4, "x y z r");
        PackedParticle p;
        p.id = static_cast<std::int64_t>(packing.particles.size()) + 1;
        p.species = 0;
        p.x = parse_double(src, ln, fields[0], "x");
        p.y = parse_double(src, ln, fields[1], "y");
        p.z = parse_double(src, ln, fields[2], "z");
        p.radius = parse_positive(src, ln, fields[3], "radius");
        packing.particles.push_back(p);
    }
    return packing;
}

// ---------------------------------------------------------------------------------------------
// Writers

// Check that the packing can be written and read back; return the number of species to declare.
int validate_for_writing(const std::string& path, const Packing& packing) {
    auto fail = [&](const std::string& what) -> void {
        throw UserError(fmt::format("{}: cannot write: {}", path, what));
    };
    if (!(packing.box_edge > 0) || !std::isfinite(packing.box_edge)) {
        fail(fmt::format("box edge is {}, expected a finite value > 0", packing.box_edge));
    }
    for (const auto& name : packing.species_names) {
        if (name.empty() || std::any_of(name.begin(), name.end(), is_space)) {
            fail(fmt::format("species name '{}' is empty or contains whitespace", name));
        }
    }
    int max_species = -1;
    std::unordered_map<std::int64_t, std::size_t> seen;
    seen.reserve(packing.particles.size());
    for (std::size_t k = 0; k < packing.particles.size(); ++k) {
        const auto& p = packing.particles[k];
        if (p.species < 0 || (!packing.species_names.empty() &&
                              p.species >= static_cast<int>(packing.species_names.size()))) {
            fail(fmt::format("particle id {} has species {}, expected 0 to {}", p.id, p.species,
                             packing.species_names.empty()
                                 ? std::string("any")
                                 : std::to_string(packing.species_names.size() - 1)));
        }
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            fail(fmt::format("particle id {} has a non-finite position ({}, {}, {})", p.id, p.x,
                             p.y, p.z));
        }
        if (!(p.radius > 0) || !std::isfinite(p.radius)) {
            fail(fmt::format("particle id {} has radius {}, expected a finite value > 0", p.id,
                             p.radius));
        }
        if (!std::isfinite(p.density) || p.density < 0) {
            fail(fmt::format("particle id {} has density {}, expected a finite value >= 0", p.id,
                             p.density));
        }
        if (!seen.emplace(p.id, k).second) {
            fail(fmt::format("particle id {} appears twice; ids must be unique", p.id));
        }
        max_species = std::max(max_species, p.species);
    }
    if (!packing.species_names.empty()) return static_cast<int>(packing.species_names.size());
    return std::max(max_species + 1, 1);
}

std::string species_name(const Packing& packing, int s) {
    if (!packing.species_names.empty()) return packing.species_names[static_cast<std::size_t>(s)];
    return std::to_string(s + 1);
}

std::string format_native(const Packing& packing, int species_count) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    fmt::format_to(it, "{}\n", native_magic);
    fmt::format_to(it, "box_edge {}\n", packing.box_edge);
    fmt::format_to(it, "species {}", species_count);
    for (int s = 0; s < species_count; ++s) fmt::format_to(it, " {}", species_name(packing, s));
    fmt::format_to(it, "\nparticles {}\n# id species x y z r\n", packing.particles.size());
    for (const auto& p : packing.particles) {
        fmt::format_to(it, "{} {} {} {} {} {}\n", p.id, p.species, p.x, p.y, p.z, p.radius);
    }
    return fmt::to_string(out);
}

std::string format_lammps(const Packing& packing, int species_count) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    fmt::format_to(it, "LAMMPS data file written by packlab\n\n");
    fmt::format_to(it, "{} atoms\n{} atom types\n\n", packing.particles.size(), species_count);
    const double L = packing.box_edge;
    fmt::format_to(it, "0 {} xlo xhi\n0 {} ylo yhi\n0 {} zlo zhi\n", L, L, L);
    if (!packing.particles.empty()) {
        fmt::format_to(it, "\nAtoms # sphere\n\n");
        for (const auto& p : packing.particles) {
            const double density = p.density > 0 ? p.density : 1.0;
            fmt::format_to(it, "{} {} {} {} {} {} {}\n", p.id, p.species + 1, 2 * p.radius, density,
                           p.x, p.y, p.z);
        }
    }
    return fmt::to_string(out);
}

std::string format_xyz(const Packing& packing) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    const double L = packing.box_edge;
    fmt::format_to(it, "{}\n", packing.particles.size());
    fmt::format_to(it,
                   "Lattice=\"{} 0.0 0.0 0.0 {} 0.0 0.0 0.0 {}\" "
                   "Properties=species:S:1:pos:R:3:radius:R:1:id:I:1 pbc=\"T T T\"\n",
                   L, L, L);
    for (const auto& p : packing.particles) {
        fmt::format_to(it, "{} {} {} {} {} {}\n", species_name(packing, p.species), p.x, p.y, p.z,
                       p.radius, p.id);
    }
    return fmt::to_string(out);
}

std::string format_xyzr(const Packing& packing) {
    fmt::memory_buffer out;
    auto it = std::back_inserter(out);
    fmt::format_to(it, "# x y z r\n");
    for (const auto& p : packing.particles) {
        fmt::format_to(it, "{} {} {} {}\n", p.x, p.y, p.z, p.radius);
    }
    return fmt::to_string(out);
}

long process_id() {
#if defined(_WIN32)
    return static_cast<long>(_getpid());
#else
    return static_cast<long>(getpid());
#endif
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Public API

std::string printable_excerpt(std::string_view text, std::size_t max_bytes) {
    // Binary input must not reach the terminal raw: control bytes garble it and a NUL would end
    // the message early (what() is a C string). Bytes outside printable ASCII become \xNN, so
    // the excerpt is also valid UTF-8 whatever the file holds.
    const bool cut = text.size() > max_bytes;
    if (cut) text = text.substr(0, max_bytes);
    std::string out;
    out.reserve(text.size() + (cut ? 3 : 0));
    for (const char c : text) {
        const auto b = static_cast<unsigned char>(c);
        if (b >= 0x20 && b < 0x7f) out += c;
        else out += fmt::format("\\x{:02X}", b);
    }
    if (cut) out += "...";
    return out;
}

std::string lowercase_extension(const std::string& path) { return lower(fs::path(path).extension().string()); }

PackingFormat packing_format_from_path(const std::string& path) {
    const std::string ext = lowercase_extension(path);
    if (ext == ".packing") return PackingFormat::native;
    if (ext == ".data" || ext == ".lammps") return PackingFormat::lammps_data;
    if (ext == ".xyz" || ext == ".extxyz") return PackingFormat::extended_xyz;
    if (ext == ".xyzr" || ext == ".txt") return PackingFormat::xyzr_columns;
    throw UserError(fmt::format("{}: unknown packing file extension {}; accepted extensions: {}",
                                path, ext.empty() ? std::string("(none)") : quote(ext),
                                accepted_extensions));
}

std::string to_string(PackingFormat format) {
    switch (format) {
        case PackingFormat::native: return "native";
        case PackingFormat::lammps_data: return "lammps";
        case PackingFormat::extended_xyz: return "xyz";
        case PackingFormat::xyzr_columns: return "xyzr";
    }
    return "unknown";
}

PackingFormat packing_format_from_name(const std::string& name) {
    if (name == "native") return PackingFormat::native;
    if (name == "lammps") return PackingFormat::lammps_data;
    if (name == "xyz") return PackingFormat::extended_xyz;
    if (name == "xyzr") return PackingFormat::xyzr_columns;
    throw UserError(fmt::format("unknown packing format {}; expected one of: native, lammps, xyz, "
                                "xyzr",
                                quote(name)));
}

Packing read_packing(const std::string& path, PackingFormat format, double box_edge) {
    const Source src = load(path);
    if (format == PackingFormat::xyzr_columns && (!(box_edge > 0) || !std::isfinite(box_edge))) {
        throw UserError(fmt::format("{}: the plain-column format (x y z r) carries no box; give "
                                    "the box edge (> 0): --box on the command line, or [start] box_edge "
                                    "in a scene",
                                    path));
    }
    Packing packing;
    switch (format) {
        case PackingFormat::native: packing = read_native(src); break;
        case PackingFormat::lammps_data: packing = read_lammps(src); break;
        case PackingFormat::extended_xyz: packing = read_xyz(src); break;
        case PackingFormat::xyzr_columns: return read_xyzr(src, box_edge);
    }
    // A box edge is only for the plain columns. Ignoring one that disagrees with the file's own
    // box would measure another packing than the user asked for; the file's box is the one its
    // positions belong to.
    if (box_edge != 0.0 && !(std::fabs(box_edge - packing.box_edge) <= cube_tolerance * packing.box_edge)) {
        throw UserError(fmt::format("{}: a box edge ({}) was given, but this {} file carries its own box "
                                    "(edge {}); the box edge (--box, [start] box_edge) is only for plain "
                                    "x y z r files: omit it",
                                    path, box_edge, to_string(format), packing.box_edge));
    }
    return packing;
}

Packing read_packing(const std::string& path, double box_edge) {
    return read_packing(path, packing_format_from_path(path), box_edge);
}

void write_packing(const std::string& path, const Packing& packing, PackingFormat format) {
    const int species_count = validate_for_writing(path, packing);
    std::string text;
    switch (format) {
        case PackingFormat::native: text = format_native(packing, species_count); break;
        case PackingFormat::lammps_data: text = format_lammps(packing, species_count); break;
        case PackingFormat::extended_xyz: text = format_xyz(packing); break;
        case PackingFormat::xyzr_columns: text = format_xyzr(packing); break;
    }
    write_file_atomically(path, text);
}

void write_packing(const std::string& path, const Packing& packing) {
    write_packing(path, packing, packing_format_from_path(path));
}

std::string read_text_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: cannot be read", path));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_file_atomically(const std::string& path, const std::string& text) {
    if (path.empty()) throw UserError("cannot write a file with an empty name");
    const fs::path target(path);
    std::error_code ec;
    const fs::path dir = target.parent_path();
    // A missing folder or a folder in the file's place is the caller's path: bad input.
    if (!dir.empty() && !fs::is_directory(dir, ec)) {
        throw UserError(fmt::format("{}: cannot write: directory '{}' does not exist", path,
                                    dir.string()));
    }
    if (fs::is_directory(target, ec)) {
        throw UserError(fmt::format("{}: cannot write: it is a directory", path));
    }
    // Everything after this is the system's (disk full, permissions, quota): an IoError with
    // the system's reason. POSIX calls, because a stream's failure does not keep errno.
    const std::string tmp = fmt::format("{}.tmp.{}", path, process_id());
    auto fail = [&](const std::string& what, int err) {
        std::error_code ignored;
        fs::remove(tmp, ignored);
        throw IoError(fmt::format("{}: cannot write: {}: {}", path, what, std::strerror(err)));
    };
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) fail(fmt::format("cannot create the temporary file {}", tmp), errno);
    for (std::size_t done = 0; done < text.size();) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : EIO;
            ::close(fd);
            fail(fmt::format("write error on the temporary file {}", tmp), err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::close(fd) != 0) fail(fmt::format("write error on the temporary file {}", tmp), errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail(fmt::format("cannot rename {} into place", tmp), errno);
}

std::string packing_extension(PackingFormat format) {
    switch (format) {
        case PackingFormat::native: return ".packing";
        case PackingFormat::lammps_data: return ".data";
        case PackingFormat::extended_xyz: return ".xyz";
        case PackingFormat::xyzr_columns: return ".xyzr";
    }
    return ".packing";
}

}  // namespace packlab
