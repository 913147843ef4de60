// The slice as a vector figure: the geometry of slice_view.cpp (particles_in_slab, slice_rect, the
// margins, scale_bar_for, the colours and colour-bar scale) laid out as add_slice lays it out.
#include "packlab/render/slice_figure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "detail.hpp"
#include "packlab/error.hpp"
#include "packlab/render/image_file.hpp"

namespace packlab::render {

SliceFigure slice_figure(const Frame& frame, const SliceOptions& o, int width, int height, double dpi,
                         const std::optional<SliceRect>& view) {
    check_image_size(width, height);
    const std::vector<SlabParticle> slab = particles_in_drawn_slab(frame, o);
    const double L = frame.box_edge;
    const double W = width, H = height;
    const SliceRect rect = view ? *view : slice_rect(frame, o, W / H);
    const double du = rect.u_max - rect.u_min, dv = rect.v_max - rect.v_min;
    auto px = [&](double u) { return (u - rect.u_min) / du * W; };
    auto py = [&](double v) { return (v - rect.v_min) / dv * H; };
    const double k = H / dv;  // pixels per metre (the rectangle has the page's aspect)
    const double font = detail::overlay_font_px(height);  // as add_slice
    const double hairline = std::max(0.5, H / 1024.0);
    const bool by_species = o.color_by == "species";
    const auto [lo, hi] = by_species ? std::pair{0.0, 1.0} : detail::value_range(o.values);
    const Rgb fg = foreground_color();

    SliceFigure out;
    Figure& f = out.figure;
    f.width = W, f.height = H, f.dpi = dpi;
    f.background = background_color();

    // Farthest first, so the nearer covers the farther where the PNG's depth buffer would.
    std::vector<std::size_t> order(slab.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    const bool spheres = o.style == SliceOptions::Style::spheres;
    auto depth = [&](const SlabParticle& p) { return spheres ? p.w + p.radius : p.w; };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth(slab[a]) < depth(slab[b]); });
    // The box face clips the periodic images reaching past its edges (the PNG's mask).
    f.begin_group("particles", std::vector<double>{px(0.0), py(0.0), px(L), py(L)});
    for (std::size_t j : order) {
        const SlabParticle& p = slab[j];
        f.circle(px(p.u), py(p.v), p.radius * k,
                 detail::particle_color(frame, p.index, o.color_by, o.values, o.colormap, lo, hi), Rgb{0.25, 0.25, 0.25},
                 hairline, static_cast<long>(p.index));
    }
    f.end_group();
    out.drawn = slab.size();
    if (spheres)
        out.warnings.push_back("spheres are drawn as flat circles of their radius with a thin rim: the PNG's shading "
                               "is not in the vector file, and overlapping spheres are ordered by their nearest point");

    f.rect(px(0.0), py(0.0), px(L), py(L), std::nullopt, Rgb{0.45, 0.45, 0.45}, hairline);
    const detail::Margins m = detail::slice_margins(frame, o);
    if (!o.title.empty()) f.text(o.title, px(0.5 * L), py(L + 0.5 * m.top * L), font + std::floor(font / 4), 1, fg, true);
    if (o.scale_bar) {
        const ScaleBar sb = scale_bar_for(frame.reference_radius, L);
        const double vbar = -0.5 * m.bottom * L;
        f.rect(px(0.0), py(vbar - 0.006 * L), px(sb.length), py(vbar + 0.006 * L), fg);
        f.text(sb.text, px(sb.length + 0.03 * L), py(vbar), font, 0, fg);
    }
    if (!by_species && o.color_bar) {
        // The bar where add_slice puts VTK's (from 1.05 L, the box face's height), its colours and
        // labels from the same scale; the title on top, the labels to the right.
        const detail::ColorBarScale cb = detail::color_bar_scale(o.colormap, o.values, lo, hi);
        using Side = detail::SliceSide;
        const double x0 = px(Side::color_bar_u * L), x1 = px(Side::color_bar_u * L + Side::color_bar_box * Side::color_bar_ratio * L);
        const double y0 = py(0.0), y1 = py(0.86 * L);
        const std::size_t n = cb.table.size();
        f.begin_group("color_bar");
        for (std::size_t c = 0; c < n; ++c) {
            // Each band overlaps the next by half a pixel: no seams between them in a viewer.
            const double a = y0 + (y1 - y0) * c / n, b = y0 + (y1 - y0) * (c + 1) / n + (c + 1 < n ? 0.5 : 0.0);
            f.rect(x0, a, x1, b, cb.table[c]);
        }
        f.rect(x0, y0, x1, y1, std::nullopt, fg, hairline);
        std::vector<double> labels = cb.labels;
        if (labels.empty())
            for (int j = 0; j < 5; ++j) labels.push_back(cb.table_lo + (cb.table_hi - cb.table_lo) * j / 4.0);
        for (double v : labels) {
            const double y = y0 + (y1 - y0) * (v - cb.table_lo) / (cb.table_hi - cb.table_lo);
            f.line({x1, y, x1 + 0.3 * font, y}, fg, hairline);
            f.text(detail::format_color_bar_label(cb.label_format, v), x1 + 0.5 * font, y, std::floor(font * 4 / 5), 0, fg);
        }
        f.text(o.color_by, x0, py(0.93 * L), font, 0, fg);
        f.end_group();
    } else if (detail::slice_has_legend(frame, o)) {
        f.begin_group("legend");
        double v = L - detail::SliceSide::legend_top_gap * L;
        for (int s : detail::species_present(frame)) {
            f.circle(px(detail::SliceSide::legend_marker_u * L), py(v), detail::SliceSide::legend_marker_r * L * k, palette_color(s),
                     std::nullopt, 0.0);
            f.text(detail::species_name(frame, s), px(detail::SliceSide::legend_text_u * L), py(v), font, 0, fg);
            v -= detail::SliceSide::legend_step * L;
        }
        f.end_group();
    }
    return out;
}

}  // namespace packlab::render
