// `packlab convert IN -o OUT`: into VTK XML PolyData (.vtp, read back here with VTK's own reader)
// and between the packing formats, and its refusals. Through the real binary and plugins.
#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkXMLPolyDataReader.h>

#include <cmath>
#include <map>
#include <sstream>

#include "../common/cli_harness.hpp"
#include "packlab/packing.hpp"

namespace fs = std::filesystem;
using packlab::testing::fresh_dir;
using packlab::testing::run_packlab;
using packlab::testing::shell_quote;
using packlab::testing::slurp;

namespace {

const std::string relax_scene = std::string(PACKLAB_SOURCE_DIR) + "/scenes/relax.toml";

// A 2000-particle packing (scenes/relax.toml, 50 steps) and the voronoi metric of it, made once.
struct Made {
    fs::path packing, results;
};
const Made& made() {
    static const Made m = [] {
        const fs::path dir = fresh_dir("convert", "made");
        EXPECT_EQ(run_packlab("run " + shell_quote(relax_scene) + " --set relax.steps=50 --no-report -o " +
                                  shell_quote((dir / "run").string()),
                              dir),
                  0)
            << slurp(dir / "stderr.txt");
        EXPECT_EQ(run_packlab("analyze " + shell_quote((dir / "run" / "packing.packing").string()) +
                                  " --metric voronoi -o " + shell_quote((dir / "metrics").string()),
                              dir),
                  0)
            << slurp(dir / "stderr.txt");
        return Made{dir / "run" / "packing.packing", dir / "metrics" / "results.json"};
    }();
    return m;
}

// METRIC_SERIES.csv's column `column` by id (the series files of results.json, docs/results.md).
std::map<long long, double> csv_column_by_id(const fs::path& csv, std::size_t column) {
    std::map<long long, double> by_id;
    std::istringstream lines(slurp(csv));
    std::string line;
    std::getline(lines, line);  // header
    while (std::getline(lines, line)) {
        if (line.empty()) continue;
        std::vector<std::string> fields;
        std::stringstream row(line);
        for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
        by_id[std::stoll(fields.at(0))] = std::stod(fields.at(column));
    }
    return by_id;
}

std::size_t lines(const std::string& text) {
    std::size_t n = 0;
    for (char c : text) n += c == '\n';
    return n;
}

}  // namespace

TEST(ConvertCli, VtpHoldsEveryParticleWithItsRadiusSpeciesIdAndPerParticleSeries) {
    const Made& m = made();
    const fs::path dir = fresh_dir("convert", "vtp");
    const fs::path vtp = dir / "packing.vtp";
    ASSERT_EQ(run_packlab("convert " + shell_quote(m.packing.string()) + " --results " + shell_quote(m.results.string()) +
                              " -o " + shell_quote(vtp.string()),
                          dir),
              0)
        << slurp(dir / "stderr.txt");
    const packlab::Packing packing = packlab::read_packing(m.packing.string());
    ASSERT_EQ(packing.particles.size(), 2000u);

    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    reader->SetFileName(vtp.c_str());
    reader->Update();
    vtkPolyData* poly = reader->GetOutput();
    ASSERT_NE(poly, nullptr);
    ASSERT_EQ(poly->GetNumberOfPoints(), 2000);
    EXPECT_EQ(poly->GetNumberOfVerts(), 2000);  // vertex cells: what ParaView's Glyph and point views draw
    vtkPointData* data = poly->GetPointData();
    vtkDataArray* radius = data->GetArray("radius");
    vtkDataArray* species = data->GetArray("species");
    vtkDataArray* id = data->GetArray("id");
    vtkDataArray* volume = data->GetArray("voronoi/volumes:volume_m3");
    vtkDataArray* nu = data->GetArray("voronoi/volumes:nu");
    ASSERT_TRUE(radius && species && id && volume && nu) << "arrays: " << data->GetNumberOfArrays();

    // Each point against the packing particle of its id: the same radius, species and centre
    // (wrapped into the box, as the file's centres are inside it already up to round-off).
    std::map<long long, const packlab::PackedParticle*> by_id;
    for (const auto& p : packing.particles) by_id[p.id] = &p;
    const auto volumes = csv_column_by_id(m.results.parent_path() / "voronoi_volumes.csv", 1);
    for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
        const auto pid = static_cast<long long>(id->GetTuple1(i));
        ASSERT_EQ(by_id.count(pid), 1u) << pid;
        const packlab::PackedParticle& p = *by_id[pid];
        EXPECT_DOUBLE_EQ(radius->GetTuple1(i), p.radius) << pid;
        EXPECT_EQ(static_cast<int>(species->GetTuple1(i)), p.species) << pid;
        double x[3];
        poly->GetPoint(i, x);
        const double box = packing.box_edge;
        for (int d = 0; d < 3; ++d) {
            const double want = d == 0 ? p.x : d == 1 ? p.y : p.z;
            const double diff = std::remainder(x[d] - want, box);  // equal up to a whole box
            EXPECT_NEAR(diff, 0.0, 1e-12 * box) << pid;
        }
        // The series' value of this particle, as results.json's CSV gives it (to its 17 digits).
        EXPECT_NEAR(volume->GetTuple1(i), volumes.at(pid), 1e-15 * std::abs(volumes.at(pid))) << pid;
    }
}

TEST(ConvertCli, BetweenPackingFormatsKeepsTheParticles) {
    const Made& m = made();
    const fs::path dir = fresh_dir("convert", "formats");
    const fs::path data = dir / "p.data";
    ASSERT_EQ(run_packlab("convert " + shell_quote(m.packing.string()) + " -o " + shell_quote(data.string()), dir), 0)
        << slurp(dir / "stderr.txt");
    const packlab::Packing a = packlab::read_packing(m.packing.string()), b = packlab::read_packing(data.string());
    ASSERT_EQ(a.particles.size(), b.particles.size());
    EXPECT_NEAR(a.box_edge, b.box_edge, 1e-12 * a.box_edge);
    for (std::size_t k = 0; k < a.particles.size(); ++k) {
        EXPECT_EQ(a.particles[k].id, b.particles[k].id);
        EXPECT_NEAR(a.particles[k].radius, b.particles[k].radius, 1e-12 * a.particles[k].radius);
    }
}

TEST(ConvertCli, RefusalsAreOneLineExitTwoAndLeaveTheOutputAsItWas) {
    const Made& m = made();
    const fs::path dir = fresh_dir("convert", "refusals");
    const fs::path out = dir / "keep.vtp";
    std::ofstream(out) << "an earlier file\n";
    struct Case {
        std::string args, says;
    };
    const std::vector<Case> cases = {
        {shell_quote(m.packing.string()) + " -o " + shell_quote((dir / "p.vtk").string()), "unknown packing file extension"},
        {shell_quote((dir / "missing.packing").string()) + " -o " + shell_quote(out.string()), "no such packing file"},
        {shell_quote(m.results.string()) + " -o " + shell_quote(out.string()), "results.json"},  // not a packing
        {shell_quote(m.packing.string()) + " --results " + shell_quote((dir / "none.json").string()) + " -o " +
             shell_quote(out.string()),
         "no such results file"},
    };
    for (const auto& c : cases) {
        EXPECT_EQ(run_packlab("convert " + c.args, dir), 2) << c.args;
        const std::string err = slurp(dir / "stderr.txt");
        EXPECT_EQ(lines(err), 1u) << err;
        EXPECT_NE(err.find(c.says), std::string::npos) << err;
        EXPECT_EQ(slurp(out), "an earlier file\n") << c.args;
        EXPECT_FALSE(fs::exists(dir / "p.vtk"));
    }
}
