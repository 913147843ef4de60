// The names open packings go by wherever they are listed (the toolbar's packing chooser, Compare's
// list, panel titles and legend), so that three packings all called "quick" can be told apart.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "packing_document.hpp"

namespace packlab::gui {

// A run folder's name (for a running scene's snapshots too, with the label's "(cycle 3)"), else
// the file's name; where names coincide, the parent folders are put in front until they differ
// ("a/quick", "b/quick").
std::vector<std::string> document_names(const std::vector<std::shared_ptr<PackingDocument>>& docs);

// The document's file or folder as an absolute path (the tooltip beside its name).
std::string document_path(const PackingDocument& doc);

}  // namespace packlab::gui
