// A flat figure of circles, rectangles, lines and text, written as SVG or PDF by packlab itself.
// Why not VTK's vtkGL2PSExporter: with Debian's VTK 9.1 (OpenGL2 backend) it rasterises every 3D
// prop into a background image, and Debian's gl2ps is built without PNG, so an SVG gets the text
// and nothing else (docs/gui.md, "Vector export"). The slice's shapes are simple enough to write
// directly. No VTK here.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "packlab/render/style.hpp"

namespace packlab::render {

enum class VectorFormat { svg, pdf };

// The vector format a file name asks for by its extension (.svg, .pdf, any case); nullopt for others.
std::optional<VectorFormat> vector_format_of(const std::string& path);

// One drawn element, in figure pixels: origin at the bottom-left corner, y up (as VTK's display).
struct FigureElement {
    enum class Kind { circle, rect, polyline, text, begin_group, end_group } kind = Kind::rect;
    // circle: x, y, r; rect: x0, y0, x1, y1; polyline: x0, y0, x1, y1, ...; text: x, y (the
    // baseline's vertical middle); begin_group: the clip rectangle x0, y0, x1, y1, or none.
    std::vector<double> xy;
    std::optional<Rgb> fill, stroke;
    double stroke_width = 1.0;
    // text
    std::string text;
    double font_size = 12.0;
    int anchor = 0;  // 0 left, 1 centre, 2 right
    bool bold = false;
    // begin_group: the group's id (SVG id); circle: the particle's frame index (SVG data-index), or -1.
    std::string id;
    long index = -1;
};

struct Figure {
    double width = 0.0, height = 0.0;  // pixels
    // > 0: the page is width / dpi inches wide (SVG in mm, PDF in points); 0: 96 pixels per inch.
    double dpi = 0.0;
    std::optional<Rgb> background;
    std::vector<FigureElement> elements;  // drawn in order, the later on top

    void circle(double x, double y, double r, std::optional<Rgb> fill, std::optional<Rgb> stroke, double stroke_width,
                long index = -1);
    void rect(double x0, double y0, double x1, double y1, std::optional<Rgb> fill, std::optional<Rgb> stroke = {},
              double stroke_width = 1.0);
    void line(const std::vector<double>& xy, const Rgb& color, double width);
    void text(const std::string& text, double x, double y, double size, int anchor, const Rgb& color, bool bold = false);
    // Everything until end_group() is clipped to x0..x1 x y0..y1 when `clip` is set.
    void begin_group(const std::string& id, std::optional<std::vector<double>> clip = {});
    void end_group();
};

// The file's bytes. svg_bytes: a standalone SVG 1.1 document (viewBox in figure pixels, y down).
// pdf_bytes: a one-page PDF 1.4 with the standard Helvetica fonts (not embedded); text outside
// printable ASCII is written as '?' there, and `warnings` (when given) gets one line saying so.
std::string svg_bytes(const Figure& figure);
std::string pdf_bytes(const Figure& figure, std::vector<std::string>* warnings = nullptr);
std::string vector_bytes(const Figure& figure, VectorFormat format, std::vector<std::string>* warnings = nullptr);

}  // namespace packlab::render
