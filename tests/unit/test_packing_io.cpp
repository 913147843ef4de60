// Packing file reading and writing: round trips, the peer benchmark data, corrupt input, and
// atomic writes.
#include "packlab/error.hpp"
#include "packlab/packing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using packlab::Packing;
using packlab::PackingFormat;
using packlab::PackedParticle;
using packlab::UserError;

namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    ASSERT_TRUE(out.good()) << path;
}

// The UserError message thrown by `f`; records a failure if it throws nothing or something else.
std::string user_error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const UserError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected UserError, got another exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected UserError, nothing was thrown";
    return {};
}

bool contains(const std::string& haystack, const std::string& needle) {
    return haystack.find(needle) != std::string::npos;
}

// A packing with awkward doubles (not short decimals, subnormal, negative zero, outside the box).
Packing awkward_packing() {
    Packing p;
    p.box_edge = 1.0 / 3.0 * 1e-4;
    p.species_names = {"structural", "void"};
    const double L = p.box_edge;
    auto add = [&](std::int64_t id, int species, double x, double y, double z, double r,
                   double density) {
        PackedParticle q;
        q.id = id;
        q.species = species;
        q.x = x;
        q.y = y;
        q.z = z;
        q.radius = r;
        q.density = density;
        p.particles.push_back(q);
    };
    add(1, 0, 0.1 * L, std::nextafter(L, 0.0), -0.0, L / 7.0, 2500.0);
    add(7, 1, 0.3 * L, 0.2 * L, 0.7 * L, std::nextafter(L / 11.0, 1.0), 1.0 / 3.0);
    add(3, 0, -0.25 * L, 1.5 * L, std::numeric_limits<double>::denorm_min(), 1e-300,
        std::nextafter(1.0, 2.0));
    add(1000000000001, 1, 2.0 / 3.0 * L, 1e-17, 0.999999999999999 * L, 0.123456789012345678 * L,
        8.0);
    return p;
}

void expect_same_geometry(const Packing& a, const Packing& b) {
    EXPECT_EQ(bits(a.box_edge), bits(b.box_edge));
    ASSERT_EQ(a.particles.size(), b.particles.size());
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
        SCOPED_TRACE("particle index " + std::to_string(i));
        const auto& p = a.particles[i];
        const auto& q = b.particles[i];
        EXPECT_EQ(bits(p.x), bits(q.x)) << p.x << " vs " << q.x;
        EXPECT_EQ(bits(p.y), bits(q.y)) << p.y << " vs " << q.y;
        EXPECT_EQ(bits(p.z), bits(q.z)) << p.z << " vs " << q.z;
        EXPECT_EQ(bits(p.radius), bits(q.radius)) << p.radius << " vs " << q.radius;
    }
}

class PackingIo : public ::testing::Test {
protected:
    void SetUp() override {
        std::random_device rd;
        std::ostringstream name;
        name << "packlab_test_packing_io_"
             << ::testing::UnitTest::GetInstance()->current_test_info()->name() << "_" << rd()
             << rd();
        dir_ = fs::temp_directory_path() / name.str();
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    std::string path(const std::string& file) const { return (dir_ / file).string(); }

    // Write `text` to `file`, read it in `format`, and return the UserError message (which must
    // name the file and, where line > 0, the line as "path:line:").
    std::string corrupt(const std::string& file, const std::string& text, PackingFormat format,
                        int line, double box = 0.0) {
        const std::string p = path(file);
        write_text(p, text);
        const std::string msg = user_error_of([&] { packlab::read_packing(p, format, box); });
        if (line > 0) {
            EXPECT_TRUE(contains(msg, p + ":" + std::to_string(line) + ":"))
                << "expected '" << p << ":" << line << ":' in: " << msg;
        } else {
            EXPECT_TRUE(contains(msg, p)) << msg;
        }
        return msg;
    }

    std::vector<std::string> directory_entries() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// Format selection

TEST(PackingFormatSelection, FromPathKnownExtensions) {
    using packlab::packing_format_from_path;
    EXPECT_EQ(packing_format_from_path("a/b.packing"), PackingFormat::native);
    EXPECT_EQ(packing_format_from_path("b.data"), PackingFormat::lammps_data);
    EXPECT_EQ(packing_format_from_path("b.lammps"), PackingFormat::lammps_data);
    EXPECT_EQ(packing_format_from_path("b.xyz"), PackingFormat::extended_xyz);
    EXPECT_EQ(packing_format_from_path("b.extxyz"), PackingFormat::extended_xyz);
    EXPECT_EQ(packing_format_from_path("b.xyzr"), PackingFormat::xyzr_columns);
    EXPECT_EQ(packing_format_from_path("b.txt"), PackingFormat::xyzr_columns);
    EXPECT_EQ(packing_format_from_path("dir.v2/B.XYZ"), PackingFormat::extended_xyz);
}

TEST(PackingFormatSelection, UnknownExtensionNamesPathAndListsAccepted) {
    for (const std::string p : {"out/result.csv", "noextension", "x.packing.bak"}) {
        const std::string msg = user_error_of([&] { packlab::packing_format_from_path(p); });
        EXPECT_TRUE(contains(msg, p)) << msg;
        for (const char* ext : {".packing", ".data", ".lammps", ".xyz", ".extxyz", ".xyzr", ".txt"})
            EXPECT_TRUE(contains(msg, ext)) << msg;
    }
}

TEST(PackingFormatSelection, UnknownExtensionIsRejectedByReadAndWrite) {
    Packing p;
    p.box_edge = 1;
    EXPECT_THROW(packlab::read_packing("/nonexistent/x.csv"), UserError);
    EXPECT_THROW(packlab::write_packing("/nonexistent/x.csv", p), UserError);
}

TEST(PackingFormatSelection, NamesRoundTrip) {
    for (auto f : {PackingFormat::native, PackingFormat::lammps_data, PackingFormat::extended_xyz,
                   PackingFormat::xyzr_columns}) {
        EXPECT_EQ(packlab::packing_format_from_name(packlab::to_string(f)), f);
    }
    EXPECT_EQ(packlab::to_string(PackingFormat::native), "native");
    EXPECT_EQ(packlab::to_string(PackingFormat::lammps_data), "lammps");
    EXPECT_EQ(packlab::to_string(PackingFormat::extended_xyz), "xyz");
    EXPECT_EQ(packlab::to_string(PackingFormat::xyzr_columns), "xyzr");
    const std::string msg = user_error_of([] { packlab::packing_format_from_name("vtk"); });
    EXPECT_TRUE(contains(msg, "vtk")) << msg;
    for (const char* n : {"native", "lammps", "xyz", "xyzr"}) EXPECT_TRUE(contains(msg, n)) << msg;
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(PackingIo, NativeRoundTripIsBitExact) {
    const Packing a = awkward_packing();
    const std::string p = path("a.packing");
    packlab::write_packing(p, a);
    EXPECT_EQ(read_text(p).rfind("# packlab packing 1\n", 0), 0u);
    const Packing b = packlab::read_packing(p);
    expect_same_geometry(a, b);
    EXPECT_EQ(b.species_names, a.species_names);
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
        EXPECT_EQ(b.particles[i].id, a.particles[i].id);
        EXPECT_EQ(b.particles[i].species, a.particles[i].species);
        EXPECT_EQ(b.particles[i].density, 0.0);  // native carries no density
    }
    EXPECT_TRUE(std::signbit(b.particles[0].z));
}

TEST_F(PackingIo, NativeWithoutSpeciesNamesGetsNumberedNames) {
    Packing a = awkward_packing();
    a.species_names.clear();
    a.particles[1].species = 2;  // species 0..2 used -> 3 species "1" "2" "3"
    const std::string p = path("a.packing");
    packlab::write_packing(p, a);
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.species_names, (std::vector<std::string>{"1", "2", "3"}));
    EXPECT_EQ(b.particles[1].species, 2);
}

TEST_F(PackingIo, NativeAcceptsCommentsBlankLinesAndCrlf) {
    const std::string p = path("c.packing");
    write_text(p,
               "# packlab packing 1\r\n# made by hand\r\n\r\nbox_edge 10\r\n  # indented comment\r\n"
               "species 2 a b\r\nparticles 2\r\n# id species x y z r\r\n1 0 1 2 3 0.5\r\n\r\n"
               "# between\r\n2 1 4 5 6 0.25\r\n# trailing comment\r\n\r\n");
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.box_edge, 10.0);
    EXPECT_EQ(b.species_names, (std::vector<std::string>{"a", "b"}));
    ASSERT_EQ(b.particles.size(), 2u);
    EXPECT_EQ(b.particles[1].id, 2);
    EXPECT_EQ(b.particles[1].species, 1);
    EXPECT_EQ(b.particles[1].z, 6.0);
    EXPECT_EQ(b.particles[1].radius, 0.25);
}

TEST_F(PackingIo, NativeZeroParticles) {
    Packing a;
    a.box_edge = 2.5;
    a.species_names = {"only"};
    const std::string p = path("empty.packing");
    packlab::write_packing(p, a);
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.box_edge, 2.5);
    EXPECT_TRUE(b.particles.empty());
    EXPECT_EQ(b.species_names, a.species_names);
}

TEST_F(PackingIo, LammpsRoundTripIsBitExact) {
    const Packing a = awkward_packing();
    for (const std::string file : {"a.data", "a.lammps"}) {
        const std::string p = path(file);
        packlab::write_packing(p, a);
        const std::string text = read_text(p);
        EXPECT_EQ(text.rfind("LAMMPS data file written by packlab\n", 0), 0u);
        EXPECT_TRUE(contains(text, "\n4 atoms\n2 atom types\n")) << text;
        EXPECT_TRUE(contains(text, "\nAtoms # sphere\n\n")) << text;
        const Packing b = packlab::read_packing(p);
        expect_same_geometry(a, b);
        EXPECT_EQ(b.species_names, (std::vector<std::string>{"1", "2"}));
        for (std::size_t i = 0; i < a.particles.size(); ++i) {
            EXPECT_EQ(b.particles[i].id, a.particles[i].id);
            EXPECT_EQ(b.particles[i].species, a.particles[i].species);
            EXPECT_EQ(bits(b.particles[i].density), bits(a.particles[i].density));
        }
    }
}

TEST_F(PackingIo, LammpsWritesDensityOneWhenUnknown) {
    Packing a = awkward_packing();
    a.particles[2].density = 0.0;
    const std::string p = path("d.data");
    packlab::write_packing(p, a);
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.particles[2].density, 1.0);
    EXPECT_EQ(b.particles[1].density, a.particles[1].density);
}

TEST_F(PackingIo, LammpsShiftsBoxToOriginAndSkipsOtherSections) {
    const std::string p = path("shifted.data");
    write_text(p,
               "some title line 1 2 3\n\n3 atoms\n0 bonds\n2 atom types\n0 bond types\n"
               "-5 5 xlo xhi\n-5 5 ylo yhi\n-5 5 zlo zhi\n0 0 0 xy xz yz\n\n"
               "Masses\n\n1 1.0\n2 1.0\n\n"
               "Atoms # sphere\n\n"
               "10 1 2 3 -4.5 0 4.5 0 0 0\n"
               "20 2 0.5 1 1 2 3 # trailing comment\n"
               "30 1 1 1 6 -6 0 1 -1 0\n\n"
               "Velocities\n\n10 0 0 0 0 0 0\n20 0 0 0 0 0 0\n30 0 0 0 0 0 0\n");
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.box_edge, 10.0);
    ASSERT_EQ(b.particles.size(), 3u);
    EXPECT_EQ(b.particles[0].id, 10);
    EXPECT_EQ(b.particles[0].x, 0.5);
    EXPECT_EQ(b.particles[0].y, 5.0);
    EXPECT_EQ(b.particles[0].z, 9.5);
    EXPECT_EQ(b.particles[0].radius, 1.0);
    EXPECT_EQ(b.particles[0].density, 3.0);
    EXPECT_EQ(b.particles[1].species, 1);
    EXPECT_EQ(b.particles[1].radius, 0.25);
    EXPECT_EQ(b.particles[2].x, 11.0);  // outside the box: kept, the engine wraps
    EXPECT_EQ(b.particles[2].y, -1.0);
}

TEST_F(PackingIo, XyzRoundTripIsBitExact) {
    const Packing a = awkward_packing();
    for (const std::string file : {"a.xyz", "a.extxyz"}) {
        const std::string p = path(file);
        packlab::write_packing(p, a);
        const std::string text = read_text(p);
        EXPECT_TRUE(contains(text, "Properties=species:S:1:pos:R:3:radius:R:1:id:I:1")) << text;
        EXPECT_TRUE(contains(text, "pbc=\"T T T\"")) << text;
        const Packing b = packlab::read_packing(p);
        expect_same_geometry(a, b);
        // Species are named in the file; first appearance here is structural, void.
        EXPECT_EQ(b.species_names, a.species_names);
        for (std::size_t i = 0; i < a.particles.size(); ++i) {
            EXPECT_EQ(b.particles[i].id, a.particles[i].id);
            EXPECT_EQ(b.particles[i].species, a.particles[i].species);
        }
    }
}

TEST_F(PackingIo, XyzSpeciesIndexedByFirstAppearance) {
    Packing a = awkward_packing();
    std::swap(a.particles[0], a.particles[1]);  // "void" appears first now
    const std::string p = path("order.xyz");
    packlab::write_packing(p, a);
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.species_names, (std::vector<std::string>{"void", "structural"}));
    for (std::size_t i = 0; i < a.particles.size(); ++i) {
        EXPECT_EQ(b.species_names[b.particles[i].species],
                  a.species_names[a.particles[i].species]);
    }
}

TEST_F(PackingIo, XyzAcceptsPropertyOrderAndCaseVariation) {
    const std::string p = path("v.xyz");
    write_text(p,
               "2\n"
               "pbc=\"T T T\" properties=RADIUS:r:1:Species:s:1:velo:R:3:POS:R:3 "
               "LATTICE=\"4 0 0 0 4 0 0 0 4\" note=hello\n"
               "0.5 Si 9 9 9 1 2 3\n"
               "0.25 O 0 0 0 -1 -2 -3\n");
    const Packing b = packlab::read_packing(p);
    EXPECT_EQ(b.box_edge, 4.0);
    ASSERT_EQ(b.particles.size(), 2u);
    EXPECT_EQ(b.species_names, (std::vector<std::string>{"Si", "O"}));
    EXPECT_EQ(b.particles[0].id, 1);  // no id column: ids 1..N
    EXPECT_EQ(b.particles[1].id, 2);
    EXPECT_EQ(b.particles[0].radius, 0.5);
    EXPECT_EQ(b.particles[0].x, 1.0);
    EXPECT_EQ(b.particles[1].z, -3.0);
    EXPECT_EQ(b.particles[1].species, 1);
}

TEST_F(PackingIo, XyzrRoundTrip) {
    const Packing a = awkward_packing();
    const std::string p = path("a.xyzr");
    packlab::write_packing(p, a);
    EXPECT_EQ(read_text(p).rfind("# x y z r\n", 0), 0u);
    const Packing b = packlab::read_packing(p, a.box_edge);
    expect_same_geometry(a, b);
    for (std::size_t i = 0; i < b.particles.size(); ++i) {
        EXPECT_EQ(b.particles[i].id, static_cast<std::int64_t>(i) + 1);
        EXPECT_EQ(b.particles[i].species, 0);
    }
    const std::string t = path("b.txt");
    write_text(t, "# comment\n1 2 3 0.5\n\n  4 5 6 0.25  \n");
    const Packing c = packlab::read_packing(t, 10.0);
    ASSERT_EQ(c.particles.size(), 2u);
    EXPECT_EQ(c.box_edge, 10.0);
    EXPECT_EQ(c.particles[1].x, 4.0);
    EXPECT_EQ(c.particles[1].radius, 0.25);
}

TEST_F(PackingIo, XyzrNeedsBox) {
    const std::string p = path("a.xyzr");
    write_text(p, "1 2 3 0.5\n");
    for (double box : {0.0, -1.0, std::nan("")}) {
        const std::string msg = user_error_of([&] { packlab::read_packing(p, box); });
        EXPECT_TRUE(contains(msg, p)) << msg;
        EXPECT_TRUE(contains(msg, "--box")) << msg;
    }
}

TEST_F(PackingIo, ExplicitFormatOverridesExtension) {
    const Packing a = awkward_packing();
    const std::string p = path("lammps_but.packing");
    packlab::write_packing(p, a, PackingFormat::lammps_data);
    const Packing b = packlab::read_packing(p, PackingFormat::lammps_data);
    expect_same_geometry(a, b);
    EXPECT_THROW(packlab::read_packing(p), UserError);  // as native: no magic line
}

// ---------------------------------------------------------------------------------------------
// The peer benchmark data

// The peer data is ../shared/bench/peers beside the clone (CI has it). Missing, it is a failure,
// not a silent pass, unless PACKLAB_NO_PEER_DATA=1 asks to skip (ctest then lists it as skipped).
#define PACKLAB_REQUIRE_PEER_DATA(path)                                                                     \
    do {                                                                                                    \
        if (!fs::exists(path)) {                                                                            \
            const char* no_peer_data = std::getenv("PACKLAB_NO_PEER_DATA");                                 \
            if (no_peer_data && std::string(no_peer_data) == "1")                                           \
                GTEST_SKIP() << (path) << " not present (skipped: PACKLAB_NO_PEER_DATA=1)";                 \
            FAIL() << (path) << " not present: put the peer data (shared/bench/peers) beside the clone, " \
                   << "or set PACKLAB_NO_PEER_DATA=1 to skip this test";                                  \
        }                                                                                                   \
    } while (0)

TEST(PeerData, DenseReads) {
    const std::string p = PACKLAB_SOURCE_DIR "/../shared/bench/peers/dense.data";
    PACKLAB_REQUIRE_PEER_DATA(p);
    const Packing b = packlab::read_packing(p);
    EXPECT_NEAR(b.box_edge, 40.9819870596022, 1e-12);
    ASSERT_EQ(b.particles.size(), 16000u);
    EXPECT_EQ(b.species_names.size(), 2u);
    std::map<int, std::set<double>> radii;
    std::map<int, int> counts;
    std::set<std::int64_t> ids;
    for (const auto& q : b.particles) {
        radii[q.species].insert(q.radius);
        ++counts[q.species];
        ids.insert(q.id);
        EXPECT_NEAR(q.density, 1.0, 1e-12);
        EXPECT_GT(q.x, -1.0);
        EXPECT_LT(q.x, b.box_edge + 1.0);
    }
    EXPECT_EQ(ids.size(), 16000u);
    ASSERT_EQ(radii.size(), 2u);
    EXPECT_EQ(radii[0], (std::set<double>{1.0}));
    EXPECT_EQ(radii[1], (std::set<double>{0.732421875}));
    EXPECT_EQ(counts[0], 8000);
    EXPECT_EQ(counts[1], 8000);
    // First atom line: 11556 2 1.46484375 0.999999999999983 1.473077826145238 ...
    EXPECT_EQ(b.particles[0].id, 11556);
    EXPECT_EQ(b.particles[0].species, 1);
    EXPECT_EQ(b.particles[0].x, 1.473077826145238);
    EXPECT_EQ(b.particles[0].density, 0.999999999999983);
}

TEST(PeerData, LooseReads) {
    const std::string p = PACKLAB_SOURCE_DIR "/../shared/bench/peers/loose.data";
    PACKLAB_REQUIRE_PEER_DATA(p);
    const Packing b = packlab::read_packing(p);
    ASSERT_EQ(b.particles.size(), 16000u);
    std::set<double> radii;
    for (const auto& q : b.particles) radii.insert(q.radius);
    EXPECT_EQ(radii, (std::set<double>{0.3, 1.0}));
}

TEST_F(PackingIo, PeerDataRoundTripsThroughEveryFormat) {
    const std::string src = PACKLAB_SOURCE_DIR "/../shared/bench/peers/dense.data";
    PACKLAB_REQUIRE_PEER_DATA(src);
    const Packing a = packlab::read_packing(src);
    for (const std::string file : {"d.packing", "d.data", "d.xyz", "d.xyzr"}) {
        SCOPED_TRACE(file);
        packlab::write_packing(path(file), a);
        const Packing b = packlab::read_packing(path(file), a.box_edge);
        expect_same_geometry(a, b);
    }
}

// ---------------------------------------------------------------------------------------------
// Reading errors

TEST_F(PackingIo, MissingFileAndDirectory) {
    const std::string p = path("absent.packing");
    std::string msg = user_error_of([&] { packlab::read_packing(p); });
    EXPECT_TRUE(contains(msg, p)) << msg;
    EXPECT_TRUE(contains(msg, "not found")) << msg;
    fs::create_directory(path("dir.data"));
    msg = user_error_of([&] { packlab::read_packing(path("dir.data")); });
    EXPECT_TRUE(contains(msg, path("dir.data"))) << msg;
}

const std::string native_head =
    "# packlab packing 1\nbox_edge 10\nspecies 2 a b\nparticles 3\n# id species x y z r\n";

TEST_F(PackingIo, NativeCorrupt) {
    const auto N = PackingFormat::native;
    std::string msg;
    msg = corrupt("m.packing", "# packlab packing 2\nbox_edge 1\n", N, 1);
    EXPECT_TRUE(contains(msg, "not a packlab packing")) << msg;
    msg = corrupt("m.packing", "", N, 1);
    EXPECT_TRUE(contains(msg, "not a packlab packing")) << msg;
    msg = corrupt("m.packing", "1 2 3 4\n", N, 1);
    EXPECT_TRUE(contains(msg, "not a packlab packing")) << msg;

    // Lines: 1 magic, 2 box, 3 species, 4 particles, 5 comment, 6.. particles
    msg = corrupt("t.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 0.5\n", N, 7);
    EXPECT_TRUE(contains(msg, "truncated: expected 3 particles, found 2")) << msg;
    msg = corrupt("t.packing", native_head, N, 5);
    EXPECT_TRUE(contains(msg, "truncated: expected 3 particles, found 0")) << msg;
    msg = corrupt("t.packing", "# packlab packing 1\nbox_edge 10\n", N, 2);
    EXPECT_TRUE(contains(msg, "truncated")) << msg;

    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 x 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "'x'")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "expected 6 fields")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 0.5\n3 0 3 3 3 .5\n4 0 1 1 1 1\n",
                  N, 9);
    EXPECT_TRUE(contains(msg, "unexpected content")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 2 2 2 2 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "species")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 -1 2 2 2 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "species")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 0\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "radius")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 -0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "radius")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 nan 2 2 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "finite")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 inf\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "finite")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 1e999 2 2 0.5\n3 0 3 3 3 .5\n", N, 7);
    EXPECT_TRUE(contains(msg, "finite")) << msg;
    msg = corrupt("x.packing", native_head + "1 0 1 1 1 0.5\n2 1 2 2 2 0.5\n1 0 3 3 3 .5\n", N, 8);
    EXPECT_TRUE(contains(msg, "duplicate particle id 1")) << msg;
    msg = corrupt("x.packing", native_head + "1.5 0 1 1 1 0.5\n2 1 2 2 2 0.5\n3 0 3 3 3 .5\n", N, 6);
    EXPECT_TRUE(contains(msg, "integer")) << msg;

    msg = corrupt("h.packing", "# packlab packing 1\nbox_edge 0\nspecies 1 a\nparticles 0\n", N, 2);
    EXPECT_TRUE(contains(msg, "box edge")) << msg;
    msg = corrupt("h.packing", "# packlab packing 1\nbox_edge -3\nspecies 1 a\nparticles 0\n", N, 2);
    EXPECT_TRUE(contains(msg, "box edge")) << msg;
    msg = corrupt("h.packing", "# packlab packing 1\nspecies 1 a\nbox_edge 1\nparticles 0\n", N, 2);
    EXPECT_TRUE(contains(msg, "box_edge")) << msg;
    msg = corrupt("h.packing", "# packlab packing 1\nbox_edge 1\nspecies 2 a\nparticles 0\n", N, 3);
    EXPECT_TRUE(contains(msg, "species")) << msg;
    msg = corrupt("h.packing", "# packlab packing 1\nbox_edge 1\nspecies 1 a\nparticles -2\n", N, 4);
    EXPECT_TRUE(contains(msg, "count")) << msg;
}

// Lines: 1 title, 2 blank, 3 atoms, 4 types, 5 blank, 6-8 box, 9 blank, 10 Atoms, 11 blank, 12..
std::string lammps_file(const std::string& box_lines, const std::string& atoms_header,
                        const std::string& atom_lines, int n = 3) {
    return "LAMMPS data file\n\n" + std::to_string(n) + " atoms\n2 atom types\n\n" + box_lines +
           "\n" + atoms_header + "\n\n" + atom_lines;
}
const std::string cube = "0 10 xlo xhi\n0 10 ylo yhi\n0 10 zlo zhi\n";
const std::string good_atoms = "1 1 2 1 1 1 1 0 0 0\n2 2 1 1 2 2 2 0 0 0\n3 1 2 1 3 3 3 0 0 0\n";

TEST_F(PackingIo, LammpsCorrupt) {
    const auto L = PackingFormat::lammps_data;
    std::string msg;
    // Sanity: the template itself reads.
    write_text(path("ok.data"), lammps_file(cube, "Atoms # sphere", good_atoms));
    EXPECT_EQ(packlab::read_packing(path("ok.data")).particles.size(), 3u);

    msg = corrupt("c.data", lammps_file("0 10 xlo xhi\n0 10 ylo yhi\n0 11 zlo zhi\n", "Atoms",
                                        good_atoms),
                  L, 8);
    EXPECT_TRUE(contains(msg, "not a cube")) << msg;
    msg = corrupt("c.data", lammps_file("0 10 xlo xhi\n1 11 ylo yhi\n0 10 zlo zhi\n", "Atoms",
                                        good_atoms),
                  L, 7);
    EXPECT_TRUE(contains(msg, "not a cube")) << msg;
    msg = corrupt("c.data", lammps_file(cube + "0.5 0 0 xy xz yz\n", "Atoms", good_atoms), L, 9);
    EXPECT_TRUE(contains(msg, "not a cube")) << msg;
    msg = corrupt("c.data", lammps_file("0 0 xlo xhi\n0 0 ylo yhi\n0 0 zlo zhi\n", "Atoms",
                                        good_atoms),
                  L, 6);
    EXPECT_TRUE(contains(msg, "> 0")) << msg;
    msg = corrupt("c.data", lammps_file("0 10 xlo xhi\n0 10 ylo yhi\n", "Atoms", good_atoms), L, 0);
    EXPECT_TRUE(contains(msg, "zlo zhi")) << msg;

    msg = corrupt("h.data", lammps_file(cube, "Atoms # atomic", "1 1 1 1 1\n"), L, 10);
    EXPECT_TRUE(contains(msg, "'atomic'")) << msg;
    EXPECT_TRUE(contains(msg, "sphere")) << msg;

    msg = corrupt("t.data", lammps_file(cube, "Atoms # sphere", "1 1 2 1 1 1 1\n2 2 1 1 2 2 2\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "truncated: expected 3 atoms, found 2")) << msg;
    msg = corrupt("t.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1\n2 2 1 1 2 2 2\n\nVelocities\n\n1 0 0 0 0 0 0\n"),
                  L, 15);
    EXPECT_TRUE(contains(msg, "truncated")) << msg;
    msg = corrupt("t.data", "LAMMPS data file\n\n3 atoms\n" + cube, L, 6);
    EXPECT_TRUE(contains(msg, "no 'Atoms' section")) << msg;

    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 2 1 1 2 two 2 0 0 0\n3 1 2 1 3 3 3 0 0 0\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "'two'")) << msg;
    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 2 1 1 2 2 2 0 0\n3 1 2 1 3 3 3 0 0 0\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "expected 7 fields")) << msg;
    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 2 1 0 2 2 2 0 0 0\n3 1 2 1 3 3 3 0 0 0\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "density")) << msg;
    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 2 0 1 2 2 2 0 0 0\n3 1 2 1 3 3 3 0 0 0\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "diameter")) << msg;
    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 3 1 1 2 2 2 0 0 0\n3 1 2 1 3 3 3 0 0 0\n"),
                  L, 13);
    EXPECT_TRUE(contains(msg, "atom type")) << msg;
    msg = corrupt("x.data",
                  lammps_file(cube, "Atoms # sphere",
                              "1 1 2 1 1 1 1 0 0 0\n2 2 1 1 2 2 2 0 0 0\n2 1 2 1 3 3 3 0 0 0\n"),
                  L, 14);
    EXPECT_TRUE(contains(msg, "duplicate particle id 2")) << msg;
    msg = corrupt("x.data", lammps_file(cube, "Atoms # sphere", good_atoms + "4 1 2 1 4 4 4\n"), L,
                  15);
    EXPECT_TRUE(contains(msg, "more lines")) << msg;
    msg = corrupt("x.data",
                  "LAMMPS data file\n\n3 atoms\nthree atom types\n" + cube + "\nAtoms\n\n" +
                      good_atoms,
                  L, 4);
    EXPECT_TRUE(contains(msg, "unknown LAMMPS data section")) << msg;
    msg = corrupt("x.data", "LAMMPS data file\n\nmany atoms\n" + cube, L, 3);
    EXPECT_TRUE(contains(msg, "'many atoms'")) << msg;
    msg = corrupt("x.data", "LAMMPS data file\n\n3 atoms\n3 xlo xhi\n", L, 4);
    EXPECT_TRUE(contains(msg, "unrecognised header line")) << msg;
}

// Lines: 1 count, 2 comment, 3.. atoms
const std::string xyz_comment =
    "Lattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3:radius:R:1:id:I:1\n";

TEST_F(PackingIo, XyzCorrupt) {
    const auto X = PackingFormat::extended_xyz;
    std::string msg;
    msg = corrupt("t.xyz", "3\n" + xyz_comment + "a 1 1 1 0.5 1\na 2 2 2 0.5 2\n", X, 4);
    EXPECT_TRUE(contains(msg, "truncated: expected 3 atoms")) << msg;
    EXPECT_TRUE(contains(msg, "found 2")) << msg;
    msg = corrupt("t.xyz", "3\n", X, 1);
    EXPECT_TRUE(contains(msg, "truncated")) << msg;
    msg = corrupt("t.xyz", "", X, 1);
    EXPECT_TRUE(contains(msg, "truncated")) << msg;
    msg = corrupt("t.xyz", "three\n" + xyz_comment, X, 1);
    EXPECT_TRUE(contains(msg, "'three'")) << msg;
    msg = corrupt("t.xyz", "1\nProperties=species:S:1:pos:R:3:radius:R:1\na 1 1 1 0.5\n", X, 2);
    EXPECT_TRUE(contains(msg, "Lattice")) << msg;
    msg = corrupt("t.xyz",
                  "1\nLattice=\"10 0 0 0 10 0 0 0 11\" Properties=species:S:1:pos:R:3:radius:R:1\n"
                  "a 1 1 1 0.5\n",
                  X, 2);
    EXPECT_TRUE(contains(msg, "not a cube")) << msg;
    msg = corrupt("t.xyz",
                  "1\nLattice=\"10 1 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3:radius:R:1\n"
                  "a 1 1 1 0.5\n",
                  X, 2);
    EXPECT_TRUE(contains(msg, "not a cube")) << msg;
    msg = corrupt("t.xyz", "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3\na 1 1 1\n",
                  X, 2);
    EXPECT_TRUE(contains(msg, "radius")) << msg;
    msg = corrupt("t.xyz", "1\nLattice=\"10 0 0 0 10 0 0 0 10\"\na 1 1 1\n", X, 2);
    EXPECT_TRUE(contains(msg, "Properties")) << msg;
    msg = corrupt("t.xyz",
                  "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:2:radius:R:1\n"
                  "a 1 1 0.5\n",
                  X, 2);
    EXPECT_TRUE(contains(msg, "pos")) << msg;
    msg = corrupt("t.xyz", "2\n" + xyz_comment + "a 1 1 1 0.5 1\na 2 2 zz 0.5 2\n", X, 4);
    EXPECT_TRUE(contains(msg, "'zz'")) << msg;
    msg = corrupt("t.xyz", "2\n" + xyz_comment + "a 1 1 1 0.5 1\na 2 2 0.5 2\n", X, 4);
    EXPECT_TRUE(contains(msg, "expected 6 fields")) << msg;
    msg = corrupt("t.xyz", "2\n" + xyz_comment + "a 1 1 1 0.5 1\na 2 2 2 -0.5 2\n", X, 4);
    EXPECT_TRUE(contains(msg, "radius")) << msg;
    msg = corrupt("t.xyz", "2\n" + xyz_comment + "a 1 1 1 0.5 1\na 2 2 2 0.5 1\n", X, 4);
    EXPECT_TRUE(contains(msg, "duplicate particle id 1")) << msg;
    msg = corrupt("t.xyz", "1\n" + xyz_comment + "a 1 1 1 0.5 1\n1\n" + xyz_comment, X, 4);
    EXPECT_TRUE(contains(msg, "unexpected content")) << msg;
}

TEST_F(PackingIo, XyzrCorrupt) {
    const auto C = PackingFormat::xyzr_columns;
    std::string msg;
    msg = corrupt("a.xyzr", "# x y z r\n1 1 1 0.5\n1 1 0.5\n", C, 3, 10.0);
    EXPECT_TRUE(contains(msg, "expected 4 fields")) << msg;
    msg = corrupt("a.xyzr", "# x y z r\n1 1 1 0.5\n\n1 1 one 0.5\n", C, 4, 10.0);
    EXPECT_TRUE(contains(msg, "'one'")) << msg;
    msg = corrupt("a.xyzr", "1 1 1 0\n", C, 1, 10.0);
    EXPECT_TRUE(contains(msg, "radius")) << msg;
    msg = corrupt("a.xyzr", "1 1 1 0.5\n1 -inf 1 0.5\n", C, 2, 10.0);
    EXPECT_TRUE(contains(msg, "finite")) << msg;
}

// ---------------------------------------------------------------------------------------------
// Writing

TEST_F(PackingIo, WriteIntoMissingDirectoryFailsAndCreatesNothing) {
    const std::string p = path("no/such/dir/out.packing");
    const std::string msg = user_error_of([&] { packlab::write_packing(p, awkward_packing()); });
    EXPECT_TRUE(contains(msg, p)) << msg;
    EXPECT_FALSE(fs::exists(path("no")));
    EXPECT_TRUE(directory_entries().empty());
}

TEST_F(PackingIo, OverwriteReplacesExistingFileFully) {
    const std::string p = path("over.packing");
    write_text(p, std::string(1 << 16, 'Q'));  // long, unrelated content
    Packing small;
    small.box_edge = 1.0;
    small.species_names = {"a"};
    small.particles.push_back(PackedParticle{5, 0, 0.5, 0.5, 0.5, 0.25, 0.0});
    packlab::write_packing(p, small);
    const std::string text = read_text(p);
    EXPECT_LT(text.size(), 200u);
    EXPECT_EQ(text.find('Q'), std::string::npos) << text;
    const Packing b = packlab::read_packing(p);
    ASSERT_EQ(b.particles.size(), 1u);
    EXPECT_EQ(b.particles[0].id, 5);
    EXPECT_EQ(directory_entries(), (std::vector<std::string>{"over.packing"}));
}

TEST_F(PackingIo, FailedWriteLeavesExistingFileIntact) {
    const std::string p = path("keep.data");
    packlab::write_packing(p, awkward_packing());
    const std::string before = read_text(p);
    Packing bad = awkward_packing();
    bad.particles[2].radius = -1.0;
    std::string msg = user_error_of([&] { packlab::write_packing(p, bad); });
    EXPECT_TRUE(contains(msg, p)) << msg;
    EXPECT_EQ(read_text(p), before);
    bad = awkward_packing();
    bad.particles[1].id = bad.particles[0].id;
    msg = user_error_of([&] { packlab::write_packing(p, bad); });
    EXPECT_TRUE(contains(msg, "id")) << msg;
    EXPECT_EQ(read_text(p), before);
    EXPECT_EQ(directory_entries(), (std::vector<std::string>{"keep.data"}));
}

TEST_F(PackingIo, WritingOverADirectoryFailsAndLeavesItAlone) {
    // The target is a non-empty directory: nothing may replace it, and no temporary may remain.
    const std::string p = path("target.xyz");
    fs::create_directory(p);
    write_text(fs::path(p) / "inside", "kept");
    const std::string msg = user_error_of([&] { packlab::write_packing(p, awkward_packing()); });
    EXPECT_TRUE(contains(msg, p)) << msg;
    EXPECT_TRUE(fs::is_directory(p));
    EXPECT_EQ(read_text(fs::path(p) / "inside"), "kept");
    EXPECT_EQ(directory_entries(), (std::vector<std::string>{"target.xyz"}));
}

TEST_F(PackingIo, WriteFileAtomicallyWritesExactBytes) {
    const std::string p = path("raw.bin");
    std::string text = "line one\n";
    text.push_back('\0');
    text += "\r\nend";
    packlab::write_file_atomically(p, text);
    EXPECT_EQ(read_text(p), text);
    packlab::write_file_atomically(p, "short");
    EXPECT_EQ(read_text(p), "short");
    EXPECT_EQ(directory_entries(), (std::vector<std::string>{"raw.bin"}));
}

TEST_F(PackingIo, WriterRejectsUnwritableSpeciesNames) {
    Packing a = awkward_packing();
    a.species_names[1] = "two words";
    const std::string msg = user_error_of([&] { packlab::write_packing(path("n.packing"), a); });
    EXPECT_TRUE(contains(msg, "two words")) << msg;
    EXPECT_FALSE(fs::exists(path("n.packing")));
}

// ---------------------------------------------------------------------------------------------
// Bounds on what a file declares, and clean excerpts of binary input (issue 11)

TEST(PrintableExcerpt, EscapesEveryByteOutsidePrintableAsciiAndCapsTheLength) {
    EXPECT_EQ(packlab::printable_excerpt("plain text 1.5e-3"), "plain text 1.5e-3");
    EXPECT_EQ(packlab::printable_excerpt(std::string("a\0b\x01\x7f\xff\t\n", 8)), "a\\x00b\\x01\\x7F\\xFF\\x09\\x0A");
    EXPECT_EQ(packlab::printable_excerpt(std::string(100, 'x'), 10), std::string(10, 'x') + "...");
    EXPECT_EQ(packlab::printable_excerpt(std::string(10, 'x'), 10), std::string(10, 'x'));
}

TEST_F(PackingIo, NativeSpeciesCountBeyondIntRangeIsRefused) {
    const std::string msg = corrupt("s.packing", "# packlab packing 1\nbox_edge 1\nspecies 4294967297 a\nparticles 0\n",
                                    PackingFormat::native, 3);
    EXPECT_TRUE(contains(msg, "more than packlab can index")) << msg;
}

TEST_F(PackingIo, XyzColumnCountBeyondIntRangeIsRefused) {
    // Three widths of 9e18 would wrap the running column total to a small number.
    const std::string msg = corrupt("w.xyz",
                                    "1\nLattice=\"1 0 0 0 1 0 0 0 1\" Properties=a:R:9000000000000000000:"
                                    "b:R:9000000000000000000:c:R:9000000000000000000:species:S:1:pos:R:3:radius:R:1\n"
                                    "a 0 0 0 0.1\n",
                                    PackingFormat::extended_xyz, 2);
    EXPECT_TRUE(contains(msg, "column count")) << msg;
}

TEST_F(PackingIo, BoxEdgeThatDisagreesIsRefusedForFormatsThatCarryTheirOwn) {
    const Packing a = awkward_packing();
    for (const PackingFormat f : {PackingFormat::native, PackingFormat::lammps_data, PackingFormat::extended_xyz}) {
        const std::string p = path("own_box" + packlab::packing_extension(f));
        packlab::write_packing(p, a, f);
        const std::string msg = user_error_of([&] { packlab::read_packing(p, 5.0); });
        EXPECT_TRUE(contains(msg, p + ": a box edge (5) was given")) << msg;
        EXPECT_NO_THROW(packlab::read_packing(p));
        EXPECT_NO_THROW(packlab::read_packing(p, a.box_edge));  // agreeing with the file is harmless
    }
}

}  // namespace
