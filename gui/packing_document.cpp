#include "packing_document.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/particle_values.hpp"
#include "packlab/render/results_reader.hpp"

namespace fs = std::filesystem;

namespace packlab::gui {

std::vector<std::string> PackingDocument::color_choices() const {
    std::vector<std::string> out;
    for (const auto& q : render::particle_quantities(frame, results)) out.push_back(q.name);
    return out;
}

std::string PackingDocument::quantity_label(const std::string& quantity) const {
    return render::particle_quantity_label(quantity, frame, results);
}

const std::vector<double>& PackingDocument::values_of(const std::string& quantity) {
    auto it = values.find(quantity);
    if (it != values.end()) return it->second;
    return values.emplace(quantity, render::particle_values(frame, quantity, results)).first->second;
}

void PackingDocument::set_result(Result result) {
    for (auto it = values.begin(); it != values.end();)
        it = it->first == result.metric || it->first.rfind(result.metric + "/", 0) == 0 ? values.erase(it) : std::next(it);
    for (auto& r : results)
        if (r.metric == result.metric) {
            r = std::move(result);
            return;
        }
    results.push_back(std::move(result));
}

const Result* PackingDocument::result(const std::string& metric) const {
    for (const auto& r : results)
        if (r.metric == metric) return &r;
    return nullptr;
}

namespace {

// The packing file of a run folder: the first *.packing by name, else the first file in another
// packing format (LAMMPS data, extended XYZ).
std::string packing_in_folder(const fs::path& folder) {
    std::vector<fs::path> native, other;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        if (!it->is_regular_file()) continue;
        const std::string ext = it->path().extension().string();
        if (ext == ".packing") native.push_back(it->path());
        else if (ext == ".data" || ext == ".lammps" || ext == ".xyz" || ext == ".extxyz") other.push_back(it->path());
    }
    std::sort(native.begin(), native.end());
    std::sort(other.begin(), other.end());
    if (!native.empty()) return native.front().string();
    if (!other.empty()) return other.front().string();
    throw UserError(fmt::format("{}: the folder holds no packing file (*.packing, *.data, *.xyz): not a finished run "
                                "folder", folder.string()));
}

}  // namespace

bool needs_box_edge(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) return false;
    return packing_format_from_path(path) == PackingFormat::xyzr_columns;
}

std::shared_ptr<PackingDocument> open_document(const std::string& path, double box_edge) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw UserError(fmt::format("{}: no such file or folder", path));
    auto doc = std::make_shared<PackingDocument>();
    doc->source = path;
    const fs::path p(path);
    if (fs::is_directory(p, ec)) {
        doc->packing_file = packing_in_folder(p);
        doc->label = fs::absolute(p).lexically_normal().filename().string();
        if (doc->label.empty()) doc->label = fs::absolute(p).lexically_normal().parent_path().filename().string();
    } else {
        doc->packing_file = path;
        doc->label = p.filename().string();
    }
    doc->frame = frame_from_packing(read_packing(doc->packing_file, box_edge));
    if (fs::is_directory(p, ec)) {
        if (fs::is_regular_file(p / "results.json", ec)) doc->results = render::read_results((p / "results.json").string());
        if (fs::is_regular_file(p / "history.csv", ec)) doc->history = render::read_vem_history((p / "history.csv").string());
    }
    return doc;
}

std::shared_ptr<PackingDocument> document_from_packing(const Packing& packing, std::string label, std::string source) {
    auto doc = std::make_shared<PackingDocument>();
    doc->frame = frame_from_packing(packing);
    doc->label = std::move(label);
    doc->source = std::move(source);
    return doc;
}

}  // namespace packlab::gui
