// The .vtp writer (vtp_file.hpp), with VTK's own XML writer.
#include "packlab/render/vtp_file.hpp"

#include <fmt/format.h>
#include <unistd.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt64Array.h>
#include <vtkXMLPolyDataWriter.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/render/particle_values.hpp"
#include "packlab/render/results_reader.hpp"

namespace fs = std::filesystem;

namespace packlab::render {

namespace {

vtkSmartPointer<vtkDoubleArray> double_array(const std::string& name, const std::vector<double>& values) {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(name.c_str());
    a->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
    for (std::size_t i = 0; i < values.size(); ++i) a->SetValue(static_cast<vtkIdType>(i), values[i]);
    return a;
}

}  // namespace

void write_vtp(const Packing& packing, const std::string& results_json, const std::string& vtp_path) {
    const Frame frame = frame_from_packing(packing);
    const auto n = static_cast<vtkIdType>(frame.size());
    auto points = vtkSmartPointer<vtkPoints>::New();
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (vtkIdType i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(i);
        points->SetPoint(i, frame.x[k], frame.y[k], frame.z[k]);
        verts->InsertNextCell(1, &i);
    }
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    poly->SetPoints(points);
    poly->SetVerts(verts);

    vtkPointData* data = poly->GetPointData();
    data->AddArray(double_array("radius", frame.radius));
    data->SetActiveScalars("radius");  // what a Glyph filter scales by when asked for "scalars"
    auto species = vtkSmartPointer<vtkIntArray>::New();
    species->SetName("species");
    auto id = vtkSmartPointer<vtkTypeInt64Array>::New();
    id->SetName("id");
    species->SetNumberOfValues(n);
    id->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) {
        species->SetValue(i, frame.species[static_cast<std::size_t>(i)]);
        id->SetValue(i, frame.id[static_cast<std::size_t>(i)]);
    }
    data->AddArray(species);
    data->AddArray(id);
    if (!results_json.empty()) {
        for (const Result& result : read_results(results_json))
            for (const ResultSeries& series : result.series) {
                if (!is_per_particle(series, frame)) continue;
                for (std::size_t c = 1; c < series.columns.size(); ++c) {
                    const std::string name = result.metric + "/" + series.name + ":" + series.columns[c];
                    try {
                        data->AddArray(double_array(name, per_particle_column(frame, series, c, name)));
                    } catch (const NumericalError& e) {
                        throw UserError(fmt::format("{}: {} (the packing and the results do not match)", results_json,
                                                    e.what()));
                    }
                }
            }
    }
    // The box, for readers that want it (ParaView shows it under the field data).
    auto box = vtkSmartPointer<vtkDoubleArray>::New();
    box->SetName("box_edge");
    box->InsertNextValue(frame.box_edge);
    poly->GetFieldData()->AddArray(box);

    const fs::path target(vtp_path);
    // <target>.tmp.<pid> beside the target, renamed over it, as the packing writers do.
    const fs::path tmp = fs::path(vtp_path + ".tmp." + std::to_string(getpid()));
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    writer->SetFileName(tmp.c_str());
    writer->SetInputData(poly);
    writer->SetDataModeToAppended();
    // VTK would print its own multi-line error too; the one line below says it.
    const int warnings = vtkObject::GetGlobalWarningDisplay();
    vtkObject::GlobalWarningDisplayOff();
    const int ok = writer->Write();
    vtkObject::SetGlobalWarningDisplay(warnings);
    std::error_code ec;
    if (ok != 1) {
        fs::remove(tmp, ec);
        throw UserError(fmt::format("{}: cannot be written (the VTK XML writer failed: {})", vtp_path,
                                    std::strerror(errno)));
    }
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw UserError(fmt::format("{}: cannot be written: {}", vtp_path, ec.message()));
    }
}

std::string write_run_vtp(const Scene& scene, const Packing& packing, const std::string& out_dir) {
    const std::string vtp = vtk_output_path(scene, out_dir);
    if (vtp.empty()) return vtp;
    const fs::path results = fs::path(out_dir) / "results.json";
    std::error_code ec;
    write_vtp(packing, !scene.metrics.empty() && fs::is_regular_file(results, ec) ? results.string() : "", vtp);
    return vtp;
}

}  // namespace packlab::render
