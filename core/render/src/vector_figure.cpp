// SVG and PDF writers of a Figure (vector_figure.hpp): plain text formats, written by hand.
#include "packlab/render/vector_figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "packlab/packing.hpp"
#include "packlab/render/markup_text.hpp"

namespace packlab::render {

std::optional<VectorFormat> vector_format_of(const std::string& path) {
    const std::string ext = lowercase_extension(path);
    if (ext == ".svg") return VectorFormat::svg;
    if (ext == ".pdf") return VectorFormat::pdf;
    return std::nullopt;
}

void Figure::circle(double x, double y, double r, std::optional<Rgb> fill, std::optional<Rgb> stroke,
                    double stroke_width, long index) {
    FigureElement e;
    e.kind = FigureElement::Kind::circle;
    e.xy = {x, y, r};
    e.fill = fill, e.stroke = stroke, e.stroke_width = stroke_width, e.index = index;
    elements.push_back(std::move(e));
}

void Figure::rect(double x0, double y0, double x1, double y1, std::optional<Rgb> fill, std::optional<Rgb> stroke,
                  double stroke_width) {
    FigureElement e;
    e.kind = FigureElement::Kind::rect;
    e.xy = {std::min(x0, x1), std::min(y0, y1), std::max(x0, x1), std::max(y0, y1)};
    e.fill = fill, e.stroke = stroke, e.stroke_width = stroke_width;
    elements.push_back(std::move(e));
}

void Figure::line(const std::vector<double>& xy, const Rgb& color, double width) {
    FigureElement e;
    e.kind = FigureElement::Kind::polyline;
    e.xy = xy;
    e.stroke = color, e.stroke_width = width;
    elements.push_back(std::move(e));
}

void Figure::text(const std::string& t, double x, double y, double size, int anchor, const Rgb& color, bool bold) {
    FigureElement e;
    e.kind = FigureElement::Kind::text;
    e.xy = {x, y};
    e.text = t, e.font_size = size, e.anchor = anchor, e.fill = color, e.bold = bold;
    elements.push_back(std::move(e));
}

void Figure::begin_group(const std::string& id, std::optional<std::vector<double>> clip) {
    FigureElement e;
    e.kind = FigureElement::Kind::begin_group;
    e.id = id;
    if (clip) e.xy = *clip;
    elements.push_back(std::move(e));
}

void Figure::end_group() {
    FigureElement e;
    e.kind = FigureElement::Kind::end_group;
    elements.push_back(std::move(e));
}

namespace {

// Text is placed by the middle of its line: the baseline sits this many font sizes below, about
// half of Helvetica's cap height, so SVG and PDF put it in the same place.
constexpr double baseline_drop = 0.35;

std::string num(double v) {
    if (!std::isfinite(v)) v = 0.0;
    std::string s = fmt::format("{:.3f}", v);
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s == "-0" ? "0" : s;
}

std::string svg_color(const Rgb& c) {
    auto b = [](double v) { return static_cast<int>(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); };
    return fmt::format("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]));
}


std::string svg_paint(const FigureElement& e) {
    std::string s = fmt::format(" fill=\"{}\"", e.fill ? svg_color(*e.fill) : "none");
    if (e.stroke) s += fmt::format(" stroke=\"{}\" stroke-width=\"{}\"", svg_color(*e.stroke), num(e.stroke_width));
    return s;
}

// The page size: width / dpi inches, or 96 pixels per inch.
double points_per_pixel(const Figure& f) { return 72.0 / (f.dpi > 0.0 ? f.dpi : 96.0); }

// Helvetica's advance widths (1/1000 em) of ASCII 32..126, from its AFM file; the bold face is
// a few percent wider, which only shifts centred or right-aligned bold text by as much.
constexpr short helvetica_widths[95] = {
    278, 278, 355, 556, 556, 889, 667, 222, 333, 333, 389, 584, 278, 333, 278, 278, 556, 556, 556, 556,
    556, 556, 556, 556, 556, 556, 278, 278, 584, 584, 584, 556, 1015, 667, 667, 722, 722, 667, 611, 778,
    722, 278, 500, 667, 556, 833, 722, 778, 667, 778, 722, 667, 611, 722, 667, 944, 667, 667, 611, 278,
    278, 278, 469, 556, 222, 556, 556, 500, 556, 556, 278, 556, 556, 222, 222, 500, 222, 833, 556, 556,
    556, 556, 333, 500, 278, 556, 500, 722, 500, 500, 500, 334, 260, 334, 584};

// The text as PDF's WinAnsi single bytes can hold it here: printable ASCII; anything else '?'.
std::string pdf_ascii(const std::string& s, bool& replaced) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 32 && c < 127) {
            out += static_cast<char>(c);
        } else {
            replaced = true;
            out += '?';
            while (i + 1 < s.size() && (static_cast<unsigned char>(s[i + 1]) & 0xC0) == 0x80) ++i;  // one UTF-8 character
        }
    }
    return out;
}

double text_width(const std::string& ascii, double size) {
    double w = 0.0;
    for (char c : ascii) w += helvetica_widths[static_cast<unsigned char>(c) - 32];
    return w * size / 1000.0;
}

std::string pdf_string(const std::string& ascii) {
    std::string out = "(";
    for (char c : ascii) {
        if (c == '(' || c == ')' || c == '\\') out += '\\';
        out += c;
    }
    return out + ")";
}

std::string pdf_color(const Rgb& c, const char* op) {
    return fmt::format("{} {} {} {}\n", num(c[0]), num(c[1]), num(c[2]), op);
}

// A circle as four cubic Bezier quarters (the control distance 0.5523 r is the standard one).
std::string pdf_circle(double x, double y, double r) {
    const double k = 0.5522847498 * r;
    return fmt::format("{} {} m\n{} {} {} {} {} {} c\n{} {} {} {} {} {} c\n{} {} {} {} {} {} c\n{} {} {} {} {} {} c\nh\n",
                       num(x + r), num(y),                                                              //
                       num(x + r), num(y + k), num(x + k), num(y + r), num(x), num(y + r),              //
                       num(x - k), num(y + r), num(x - r), num(y + k), num(x - r), num(y),              //
                       num(x - r), num(y - k), num(x - k), num(y - r), num(x), num(y - r),              //
                       num(x + k), num(y - r), num(x + r), num(y - k), num(x + r), num(y));
}

std::string pdf_paint_op(const FigureElement& e) {
    std::string s;
    if (e.fill) s += pdf_color(*e.fill, "rg");
    if (e.stroke) s += pdf_color(*e.stroke, "RG") + fmt::format("{} w\n", num(e.stroke_width));
    return s;
}

const char* pdf_fill_stroke(const FigureElement& e) { return e.fill && e.stroke ? "B\n" : e.fill ? "f\n" : e.stroke ? "S\n" : "n\n"; }

}  // namespace

std::string svg_bytes(const Figure& f) {
    const double inches_w = f.width * points_per_pixel(f) / 72.0, inches_h = f.height * points_per_pixel(f) / 72.0;
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n";
    // With a dpi the page has its print size in mm; otherwise CSS pixels, one per figure pixel.
    const std::string w = f.dpi > 0.0 ? num(inches_w * 25.4) + "mm" : num(f.width);
    const std::string h = f.dpi > 0.0 ? num(inches_h * 25.4) + "mm" : num(f.height);
    out += fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{}\" height=\"{}\" "
                       "viewBox=\"0 0 {} {}\">\n",
                       w, h, num(f.width), num(f.height));
    const double H = f.height;
    if (f.background)
        out += fmt::format("<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n", num(f.width), num(H),
                           svg_color(*f.background));
    int clips = 0;
    for (const FigureElement& e : f.elements) {
        switch (e.kind) {
        case FigureElement::Kind::circle:
            out += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{}", num(e.xy[0]), num(H - e.xy[1]), num(e.xy[2]),
                               svg_paint(e));
            if (e.index >= 0) out += fmt::format(" data-index=\"{}\"", e.index);
            out += "/>\n";
            break;
        case FigureElement::Kind::rect:
            out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{}/>\n", num(e.xy[0]), num(H - e.xy[3]),
                               num(e.xy[2] - e.xy[0]), num(e.xy[3] - e.xy[1]), svg_paint(e));
            break;
        case FigureElement::Kind::polyline: {
            std::string pts;
            for (std::size_t k = 0; k + 1 < e.xy.size(); k += 2)
                pts += (k ? " " : "") + num(e.xy[k]) + "," + num(H - e.xy[k + 1]);
            out += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"/>\n", pts,
                               svg_color(*e.stroke), num(e.stroke_width));
            break;
        }
        case FigureElement::Kind::text: {
            static const char* anchors[] = {"start", "middle", "end"};
            out += fmt::format("<text x=\"{}\" y=\"{}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"{}\"{} "
                               "text-anchor=\"{}\" fill=\"{}\">{}</text>\n",
                               num(e.xy[0]), num(H - e.xy[1] + baseline_drop * e.font_size), num(e.font_size),
                               e.bold ? " font-weight=\"bold\"" : "", anchors[std::clamp(e.anchor, 0, 2)],
                               svg_color(e.fill.value_or(Rgb{0, 0, 0})), markup_escape(e.text));
            break;
        }
        case FigureElement::Kind::begin_group:
            if (e.xy.size() == 4) {
                const std::string clip = fmt::format("clip{}", ++clips);
                out += fmt::format("<clipPath id=\"{}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n",
                                   clip, num(e.xy[0]), num(H - e.xy[3]), num(e.xy[2] - e.xy[0]), num(e.xy[3] - e.xy[1]));
                out += fmt::format("<g id=\"{}\" clip-path=\"url(#{})\">\n", markup_escape(e.id), clip);
            } else {
                out += fmt::format("<g id=\"{}\">\n", markup_escape(e.id));
            }
            break;
        case FigureElement::Kind::end_group: out += "</g>\n"; break;
        }
    }
    out += "</svg>\n";
    return out;
}

std::string pdf_bytes(const Figure& f, std::vector<std::string>* warnings) {
    const double s = points_per_pixel(f);
    std::string c = fmt::format("{} 0 0 {} 0 0 cm\n", num(s), num(s));
    if (f.background) c += pdf_color(*f.background, "rg") + fmt::format("0 0 {} {} re\nf\n", num(f.width), num(f.height));
    bool replaced = false;
    for (const FigureElement& e : f.elements) {
        switch (e.kind) {
        case FigureElement::Kind::circle:
            c += pdf_paint_op(e) + pdf_circle(e.xy[0], e.xy[1], e.xy[2]) + pdf_fill_stroke(e);
            break;
        case FigureElement::Kind::rect:
            c += pdf_paint_op(e) + fmt::format("{} {} {} {} re\n", num(e.xy[0]), num(e.xy[1]), num(e.xy[2] - e.xy[0]),
                                               num(e.xy[3] - e.xy[1])) +
                 pdf_fill_stroke(e);
            break;
        case FigureElement::Kind::polyline:
            c += pdf_color(*e.stroke, "RG") + fmt::format("{} w\n", num(e.stroke_width));
            for (std::size_t k = 0; k + 1 < e.xy.size(); k += 2)
                c += fmt::format("{} {} {}\n", num(e.xy[k]), num(e.xy[k + 1]), k ? "l" : "m");
            c += "S\n";
            break;
        case FigureElement::Kind::text: {
            const std::string ascii = pdf_ascii(e.text, replaced);
            const double w = text_width(ascii, e.font_size);
            const double x = e.xy[0] - (e.anchor == 1 ? 0.5 * w : e.anchor == 2 ? w : 0.0);
            c += pdf_color(e.fill.value_or(Rgb{0, 0, 0}), "rg");
            c += fmt::format("BT\n/{} {} Tf\n{} {} Td\n{} Tj\nET\n", e.bold ? "F2" : "F1", num(e.font_size), num(x),
                             num(e.xy[1] - baseline_drop * e.font_size), pdf_string(ascii));
            break;
        }
        case FigureElement::Kind::begin_group:
            c += "q\n";
            if (e.xy.size() == 4)
                c += fmt::format("{} {} {} {} re\nW\nn\n", num(e.xy[0]), num(e.xy[1]), num(e.xy[2] - e.xy[0]),
                                 num(e.xy[3] - e.xy[1]));
            break;
        case FigureElement::Kind::end_group: c += "Q\n"; break;
        }
    }
    if (replaced && warnings)
        warnings->push_back("PDF text is written in the standard Helvetica font without embedding: characters "
                            "outside printable ASCII are shown as '?' (the SVG keeps them)");

    // Objects 1..6: catalog, pages, page, contents, the two fonts; then the cross-reference table
    // of their byte offsets, which PDF readers use to find them.
    const std::vector<std::string> objects = {
        "<< /Type /Catalog /Pages 2 0 R >>",
        "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
        fmt::format("<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {} {}] /Resources << /Font << /F1 5 0 R /F2 6 0 R >> "
                    ">> /Contents 4 0 R >>",
                    num(f.width * s), num(f.height * s)),
        fmt::format("<< /Length {} >>\nstream\n{}endstream", c.size(), c),
        "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica /Encoding /WinAnsiEncoding >>",
        "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica-Bold /Encoding /WinAnsiEncoding >>"};
    std::string out = "%PDF-1.4\n%\xe2\xe3\xcf\xd3\n";
    std::vector<std::size_t> offsets;
    for (std::size_t k = 0; k < objects.size(); ++k) {
        offsets.push_back(out.size());
        out += fmt::format("{} 0 obj\n{}\nendobj\n", k + 1, objects[k]);
    }
    const std::size_t xref = out.size();
    out += fmt::format("xref\n0 {}\n0000000000 65535 f \n", objects.size() + 1);
    for (std::size_t o : offsets) out += fmt::format("{:010d} 00000 n \n", o);
    out += fmt::format("trailer\n<< /Size {} /Root 1 0 R >>\nstartxref\n{}\n%%EOF\n", objects.size() + 1, xref);
    return out;
}

std::string vector_bytes(const Figure& figure, VectorFormat format, std::vector<std::string>* warnings) {
    return format == VectorFormat::svg ? svg_bytes(figure) : pdf_bytes(figure, warnings);
}

}  // namespace packlab::render
