// The "vtk" value of [output] formats: a run writes NAME.vtp beside its packing files, with VTK's
// own XML writer (read back here with VTK's reader), holding every particle with its radius,
// species and id and the per-particle series of the run's metrics. Through the real binary and
// plugins. (A missing rendering module: test_render_module.)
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

// scenes/relax.toml at 300 particles of two species, 50 steps, "vtk" among the formats, under
// the name "pack", with the voronoi metric (its `volumes` series is per particle) and coordination
// (its `contacts` series is per particle of species 0, its `distribution` not per particle).
std::string scene_text(const std::string& formats) {
    return R"([scene]
name = "vtk"
seed = 3

[box]
volume_fraction = 0.5

[[species]]
name = "big"
radius = 2.5e-7
density = 3690.0
normal_stiffness = 1e3
shear_stiffness = 1e-2
count = 200

[[species]]
name = "small"
radius = 1.5e-7
density = 3690.0
normal_stiffness = 1e3
shear_stiffness = 1e-2
count = 100

[[contact]]
between = ["big", "big"]

[[contact]]
between = ["big", "small"]

[[contact]]
between = ["small", "small"]

[damping]
local = 0.7

[start]
radius_scale = 0.5

[relax]
steps = 50

[output]
formats = )" + formats + R"(
name = "pack"

[[metric]]
name = "voronoi"

[[metric]]
name = "coordination"
)";
}

fs::path write_scene(const fs::path& dir, const std::string& formats) {
    const fs::path scene = dir / "scene.toml";
    std::ofstream(scene) << scene_text(formats);
    return scene;
}

// METRIC_SERIES.csv's column `column` by id (the series files of results.json, docs/results.md).
std::map<long long, double> csv_column_by_id(const fs::path& csv, std::size_t column) {
    std::map<long long, double> by_id;
    std::istringstream rows(slurp(csv));
    std::string line;
    std::getline(rows, line);  // header
    while (std::getline(rows, line)) {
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

TEST(VtkOutput, ARunWritesNameVtpWithEveryParticleAndTheRunsPerParticleSeries) {
    const fs::path dir = fresh_dir("vtk_output", "run");
    const fs::path scene = write_scene(dir, R"(["native", "vtk"])");
    const fs::path out = dir / "out";
    ASSERT_EQ(run_packlab("run " + shell_quote(scene.string()) + " --no-report -o " + shell_quote(out.string()), dir), 0)
        << slurp(dir / "stderr.txt");
    ASSERT_TRUE(fs::exists(out / "pack.vtp")) << slurp(dir / "stdout.txt");
    EXPECT_NE(slurp(dir / "stdout.txt").find("wrote " + (out / "pack.vtp").string()), std::string::npos);
    const packlab::Packing packing = packlab::read_packing((out / "pack.packing").string());
    ASSERT_EQ(packing.particles.size(), 300u);

    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    reader->SetFileName((out / "pack.vtp").c_str());
    reader->Update();
    vtkPolyData* poly = reader->GetOutput();
    ASSERT_NE(poly, nullptr);
    ASSERT_EQ(poly->GetNumberOfPoints(), 300);
    EXPECT_EQ(poly->GetNumberOfVerts(), 300);
    vtkPointData* data = poly->GetPointData();
    // radius, species, id, the two columns of voronoi's per-particle series, and coordination's
    // contacts, which covers species 0 only (its README): NaN, no value, for the species-1 points.
    // Nothing of the series that are not per particle (coordination's distribution).
    std::vector<std::string> names;
    for (int k = 0; k < data->GetNumberOfArrays(); ++k) names.emplace_back(data->GetArrayName(k));
    for (const char* want : {"radius", "species", "id", "voronoi/volumes:volume_m3", "voronoi/volumes:nu",
                             "coordination/contacts:contacts"})
        EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
    for (const auto& n : names) EXPECT_EQ(n.find("distribution"), std::string::npos) << n;
    vtkDataArray* radius = data->GetArray("radius");
    vtkDataArray* species = data->GetArray("species");
    vtkDataArray* id = data->GetArray("id");
    vtkDataArray* volume = data->GetArray("voronoi/volumes:volume_m3");
    vtkDataArray* contacts = data->GetArray("coordination/contacts:contacts");
    ASSERT_TRUE(radius && species && id && volume && contacts);

    // Each point against the packing's particle of its id, and the run's own voronoi CSV.
    std::map<long long, const packlab::PackedParticle*> by_id;
    for (const auto& p : packing.particles) by_id[p.id] = &p;
    const auto volumes = csv_column_by_id(out / "voronoi_volumes.csv", 1);
    ASSERT_EQ(volumes.size(), 300u);
    const auto contact_numbers = csv_column_by_id(out / "coordination_contacts.csv", 1);
    ASSERT_EQ(contact_numbers.size(), 200u);  // species 0 only
    int smalls = 0;
    for (vtkIdType i = 0; i < poly->GetNumberOfPoints(); ++i) {
        const auto pid = static_cast<long long>(id->GetTuple1(i));
        ASSERT_EQ(by_id.count(pid), 1u) << pid;
        const packlab::PackedParticle& p = *by_id[pid];
        EXPECT_DOUBLE_EQ(radius->GetTuple1(i), p.radius) << pid;
        EXPECT_EQ(static_cast<int>(species->GetTuple1(i)), p.species) << pid;
        smalls += p.species == 1;
        double x[3];
        poly->GetPoint(i, x);
        for (int d = 0; d < 3; ++d) {
            const double want = d == 0 ? p.x : d == 1 ? p.y : p.z;
            EXPECT_NEAR(std::remainder(x[d] - want, packing.box_edge), 0.0, 1e-12 * packing.box_edge) << pid;
        }
        EXPECT_NEAR(volume->GetTuple1(i), volumes.at(pid), 1e-15 * std::abs(volumes.at(pid))) << pid;
        if (p.species == 0) {
            ASSERT_EQ(contact_numbers.count(pid), 1u) << pid;
            EXPECT_EQ(contacts->GetTuple1(i), contact_numbers.at(pid)) << pid;
        } else {
            EXPECT_EQ(contact_numbers.count(pid), 0u) << pid;
            EXPECT_TRUE(std::isnan(contacts->GetTuple1(i))) << "species-1 particle " << pid << " has a contact number";
        }
    }
    EXPECT_EQ(smalls, 100);
}

TEST(VtkOutput, AVtkOnlySceneIsRefusedBeforeAnythingIsWritten) {
    const fs::path dir = fresh_dir("vtk_output", "only");
    const fs::path scene = write_scene(dir, R"(["vtk"])");
    const fs::path out = dir / "out";
    EXPECT_EQ(run_packlab("run " + shell_quote(scene.string()) + " --no-report -o " + shell_quote(out.string()), dir), 2);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_EQ(lines(err), 1u) << err;
    EXPECT_NE(err.find(scene.string() + ": [output] formats = [\"vtk\"]"), std::string::npos) << err;
    EXPECT_NE(err.find("add one of \"native\""), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out));
}

TEST(VtkOutput, ForceReplacesTheOldRunsVtp) {
    // The .vtp counts among a run's files: --force removes it with the rest, so a run without
    // "vtk" does not leave the earlier run's spheres behind.
    const fs::path dir = fresh_dir("vtk_output", "force");
    const fs::path out = dir / "out";
    ASSERT_EQ(run_packlab("run " + shell_quote(write_scene(dir, R"(["vtk", "xyz"])").string()) + " --no-report -o " +
                              shell_quote(out.string()),
                          dir),
              0)
        << slurp(dir / "stderr.txt");
    ASSERT_TRUE(fs::exists(out / "pack.vtp"));
    ASSERT_TRUE(fs::exists(out / "pack.xyz"));
    ASSERT_EQ(run_packlab("run " + shell_quote(write_scene(dir, R"(["native"])").string()) + " --no-report --force -o " +
                              shell_quote(out.string()),
                          dir),
              0)
        << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(out / "pack.vtp"));
    EXPECT_TRUE(fs::exists(out / "pack.packing"));
}
