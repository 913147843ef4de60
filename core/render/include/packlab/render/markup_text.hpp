// Text inside XML and HTML markup: the SVG figures (vector_figure.cpp) and the HTML reports
// (headless/report.cpp, study_report.cpp) escape it with this one function.
#pragma once
#include <string>

namespace packlab::render {

// `text` with & < > " replaced by their entities: safe as element text and as a "quoted"
// attribute value.
inline std::string markup_escape(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

}  // namespace packlab::render
