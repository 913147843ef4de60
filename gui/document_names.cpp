// The names packings go by (document_names.hpp).
#include "document_names.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

namespace packlab::gui {

namespace fs = std::filesystem;

std::string document_path(const PackingDocument& doc) {
    return fs::absolute(fs::path(doc.source)).lexically_normal().string();
}

std::vector<std::string> document_names(const std::vector<std::shared_ptr<PackingDocument>>& docs) {
    // Each document's path, innermost part last: the folder for a run folder, else the file.
    std::vector<std::vector<std::string>> parts(docs.size());
    std::vector<std::string> suffix(docs.size());
    for (std::size_t i = 0; i < docs.size(); ++i) {
        const fs::path p = document_path(*docs[i]);
        for (const auto& part : p)
            if (!part.empty() && part != "/") parts[i].push_back(part.string());
        std::error_code ec;
        const auto open = docs[i]->label.find(" (");
        if (fs::is_directory(p, ec) && open != std::string::npos) suffix[i] = docs[i]->label.substr(open);
        if (parts[i].empty()) parts[i].push_back(docs[i]->label);
    }
    std::vector<std::size_t> depth(docs.size(), 1);
    std::vector<std::string> names(docs.size());
    for (bool changed = true; changed;) {
        changed = false;
        std::map<std::string, std::vector<std::size_t>> by_name;
        for (std::size_t i = 0; i < docs.size(); ++i) {
            std::string n;
            const std::size_t d = std::min(depth[i], parts[i].size());
            for (std::size_t k = parts[i].size() - d; k < parts[i].size(); ++k) n += (n.empty() ? "" : "/") + parts[i][k];
            names[i] = n + suffix[i];
            by_name[names[i]].push_back(i);
        }
        for (const auto& [name, same] : by_name)
            if (same.size() > 1)
                for (std::size_t i : same)
                    if (depth[i] < parts[i].size()) ++depth[i], changed = true;
    }
    return names;
}

}  // namespace packlab::gui
