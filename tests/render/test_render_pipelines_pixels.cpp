// core/render pipelines drawn through the headless OSMesa canvas (no DISPLAY): colours at the
// projected centres, background in the gaps, periodic images, determinism, charts, speed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <vtkContextView.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include "offscreen.hpp"
#include "packlab/error.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"
#include "packlab/render/view3d.hpp"

using namespace packlab;
using namespace packlab::render;

namespace {

constexpr double um = 1e-6;
constexpr int W = 200, H = 200;

Frame hand_made() {
    Frame f;
    f.box_edge = 10 * um;
    f.reference_radius = 0.5 * um;
    auto add = [&](double x, double y, double z, int s, double r = 0.5) {
        f.x.push_back(x * um), f.y.push_back(y * um), f.z.push_back(z * um);
        f.radius.push_back(r * um);
        f.species.push_back(s);
        f.id.push_back(static_cast<std::int64_t>(f.id.size()));
    };
    add(3, 3, 5, 0, 1.0);    // 0
    add(7, 3, 5.5, 1, 1.0);  // 1
    add(3, 7, 4.5, 0, 1.0);  // 2
    add(7, 7, 7.6, 1, 1.0);  // 3: just outside the slab (|w| = 2.6 > 1.5 + 1)
    add(0.3, 5, 5, 1, 1.0);  // 4: near the left edge: its image at 10.3 shows at the right edge
    f.species_names = {"S", "T"};
    return f;
}

struct Image {
    std::vector<unsigned char> rgb;
    int w, h;
    std::array<int, 3> at(int px, int py_from_bottom) const {
        const std::size_t i = (static_cast<std::size_t>(h - 1 - py_from_bottom) * w + px) * 3;
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

std::array<int, 3> bytes(const Rgb& c) {
    return {int(std::lround(255 * c[0])), int(std::lround(255 * c[1])), int(std::lround(255 * c[2]))};
}

::testing::AssertionResult near(const std::array<int, 3>& a, const std::array<int, 3>& b, int tol = 6) {
    for (int i = 0; i < 3; ++i)
        if (std::abs(a[i] - b[i]) > tol)
            return ::testing::AssertionFailure() << "(" << a[0] << "," << a[1] << "," << a[2] << ") vs (" << b[0]
                                                 << "," << b[1] << "," << b[2] << ")";
    return ::testing::AssertionSuccess();
}

// Pixel (from the bottom) that sees world (u, v) in a W x H slice.
std::pair<int, int> pixel(const SliceRect& r, double u, double v) {
    return {int(std::floor((u - r.u_min) / (r.u_max - r.u_min) * W)),
            int(std::floor((v - r.v_min) / (r.v_max - r.v_min) * H))};
}

Image render_slice(const Frame& f, const SliceOptions& o, std::size_t* drawn = nullptr) {
    headless::OffscreenCanvas canvas(W, H);
    vtkNew<vtkRenderer> renderer;
    canvas.window()->AddRenderer(renderer);
    const std::size_t n = add_slice(renderer, f, o);
    if (drawn) *drawn = n;
    return {canvas.pixels(), W, H};
}

void check_slice(SliceOptions::Style style) {
    const Frame f = hand_made();
    SliceOptions o;
    o.style = style;
    std::size_t drawn = 0;
    const Image img = render_slice(f, o, &drawn);
    EXPECT_EQ(drawn, 5u);  // 0, 1, 2, 4 and 4's image
    const SliceRect r = slice_rect(f, o, 1.0);
    const auto bg = bytes(background_color());
    auto at = [&](double u, double v) {
        const auto [px, py] = pixel(r, u * um, v * um);
        return img.at(px, py);
    };
    EXPECT_TRUE(near(at(3, 3), bytes(palette_color(0))));
    EXPECT_TRUE(near(at(7, 3), bytes(palette_color(1))));
    EXPECT_TRUE(near(at(3, 7), bytes(palette_color(0))));
    EXPECT_TRUE(near(at(7, 7), bg)) << "the particle just outside the slab does not appear";
    EXPECT_TRUE(near(at(5, 5), bg)) << "background in the gaps";
    EXPECT_TRUE(near(at(5, 1.5), bg));
    EXPECT_TRUE(near(at(0.3, 5), bytes(palette_color(1))));
    // The image centred at u = 10.3 covers u = 9.8 (0.5 r off its centre: a sphere there is shaded by
    // cos = sqrt(1 - 0.25) under the headlight; a disk is flat).
    const double shade = style == SliceOptions::Style::spheres ? std::sqrt(0.75) : 1.0;
    const Rgb c1 = palette_color(1);
    EXPECT_TRUE(near(at(9.8, 5), bytes({c1[0] * shade, c1[1] * shade, c1[2] * shade})))
        << "the periodic image fills the right edge";
    EXPECT_TRUE(near(at(10.4, 5), bg)) << "nothing is drawn outside the box face";
    if (style == SliceOptions::Style::disks) {  // 1 at |w| = 0.5 <= t/2: full radius; flat colour across
        EXPECT_TRUE(near(at(7.7, 3), bytes(palette_color(1))));
    }
}

}  // namespace

TEST(SlicePixels, SpheresColoursAtCentresBackgroundInGaps) { check_slice(SliceOptions::Style::spheres); }
TEST(SlicePixels, DisksColoursAtCentresBackgroundInGaps) { check_slice(SliceOptions::Style::disks); }

TEST(SlicePixels, ColourByValuesAndDeterministicBytes) {
    const Frame f = hand_made();
    SliceOptions o;
    o.color_by = "coordination";
    o.values = {0, 1, 2, 3, 4};
    o.colormap = "viridis";
    o.title = "values";
    const Image a = render_slice(f, o);
    const SliceRect r = slice_rect(f, o, 1.0);
    const auto [px, py] = pixel(r, 3 * um, 3 * um);
    EXPECT_TRUE(near(a.at(px, py), bytes(colormap_color("viridis", 0.0))));
    const auto [qx, qy] = pixel(r, 3 * um, 7 * um);
    EXPECT_TRUE(near(a.at(qx, qy), bytes(colormap_color("viridis", 0.5))));
    const Image b = render_slice(f, o);
    EXPECT_EQ(a.rgb, b.rgb) << "the same input renders to the same pixels";
}

TEST(SlicePixels, EmptySlabIsAUserError) {
    Frame f = hand_made();
    SliceOptions o;
    o.at = 0.0;
    o.thickness = 0.5;  // z in (-0.25 - 1, 0.25 + 1) um: no particle
    headless::OffscreenCanvas canvas(W, H);
    vtkNew<vtkRenderer> renderer;
    canvas.window()->AddRenderer(renderer);
    EXPECT_THROW(add_slice(renderer, f, o), UserError);
}

TEST(SlicePixels, PanelAndView3DDraw) {
    const Frame f = hand_made();
    headless::OffscreenCanvas canvas(2 * W, H);
    const auto drawn = add_panel(canvas.window(), {{f, {}, "left"}, {f, {}, "right"}});
    EXPECT_EQ(drawn, (std::vector<std::size_t>{5, 5}));
    const auto px = canvas.pixels();
    EXPECT_EQ(px.size(), std::size_t(2 * W * H * 3));
    headless::OffscreenCanvas c3(W, H);
    vtkNew<vtkRenderer> renderer;
    c3.window()->AddRenderer(renderer);
    EXPECT_EQ(add_view3d(renderer, f), 5u);
    const auto p3 = c3.pixels();
    std::size_t coloured = 0;
    for (std::size_t i = 0; i + 2 < p3.size(); i += 3)
        if (!(p3[i] > 240 && p3[i + 1] > 240 && p3[i + 2] > 240)) ++coloured;
    EXPECT_GT(coloured, 500u);
}

TEST(ChartPixels, ChartImageIsNonTrivialAndOfTheAskedSize) {
    const int w = 320, h = 240;
    headless::OffscreenCanvas canvas(w, h);
    vtkNew<vtkContextView> view;
    view->SetRenderWindow(canvas.window());
    Curve c;
    c.label = "data";
    for (int k = 0; k < 30; ++k) c.x.push_back(0.1 * k), c.y.push_back(std::exp(-0.1 * k));
    Curve l = c;
    l.label = "fit";
    l.points = false;
    l.line = true;
    l.color = 1;
    ChartOptions o;
    o.title = "test";
    o.x_label = "x";
    o.y_label = "y";
    add_chart(view, {c, l}, o);
    const auto px = canvas.pixels();
    ASSERT_EQ(px.size(), std::size_t(w * h * 3));
    const auto c0 = bytes(palette_color(0)), c1 = bytes(palette_color(1));
    std::size_t n0 = 0, n1 = 0;
    for (std::size_t i = 0; i + 2 < px.size(); i += 3) {
        const std::array<int, 3> p{px[i], px[i + 1], px[i + 2]};
        if (near(p, c0, 20)) ++n0;
        if (near(p, c1, 20)) ++n1;
    }
    EXPECT_GT(n0, 100u) << "data markers";
    EXPECT_GT(n1, 100u) << "fit line";
    vtkNew<vtkContextView> empty_view;
    EXPECT_THROW(add_chart(empty_view, {Curve{}}, o), UserError);
}

// Curve::y_error: a vertical bar through the point in the curve's colour, 2 y_error long in data
// units. Three points at y = 0, 0.5, 1 with a bar of -+0.4 on the middle one: the y axis spans
// [0, 1] plus 4 % each side (padded_range), so the bar covers 0.8 / 1.08 of the plot's height; the
// longest vertical run of the curve's colour in any column is the bar's. Without y_error the
// longest run is a marker's few pixels.
TEST(ChartPixels, ErrorBarsAreDrawnInTheCurvesColourOverTheirLength) {
    const int w = 320, h = 240;
    auto longest_run = [&](const Curve& c, int* at_column, bool log_y = false) {
        headless::OffscreenCanvas canvas(w, h);
        vtkNew<vtkContextView> view;
        view->SetRenderWindow(canvas.window());
        ChartOptions o;
        o.legend = false;
        o.log_y = log_y;
        add_chart(view, {c}, o);
        const auto px = canvas.pixels();
        const auto colour = bytes(palette_color(c.color));
        int best = 0;
        for (int x = 0; x < w; ++x) {
            int run = 0;
            for (int y = 0; y < h; ++y) {
                const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
                run = near({px[i], px[i + 1], px[i + 2]}, colour, 40) ? run + 1 : 0;
                if (run > best) best = run, *at_column = x;
            }
        }
        return best;
    };
    Curve c;
    c.x = {0, 0.5, 1};
    c.y = {0, 0.5, 1};
    c.y_error = {0, 0.4, 0};
    c.color = 1;
    int column = 0;
    const int with_bars = longest_run(c, &column);
    // The plot area is most of the image's height; 0.8 / 1.08 of it is well over a third of h.
    EXPECT_GT(with_bars, h / 3) << "the bar of the middle point";
    EXPECT_NEAR(column, w / 2, w / 8) << "the bar stands at the middle point's x";
    c.y_error.clear();
    const int without = longest_run(c, &column);
    EXPECT_LT(without, h / 12) << "only markers";
    // On a log axis, y = 1, 10, 100 (0 to 2 decades) with 10 -+ 15: the lower end is not positive,
    // so the bar reaches down to the axis, from log10(25) = 1.4 to the padded floor -0.08, about
    // 0.68 of the plot's height; cut at the point it would be 0.4 decade, about 0.18 of it.
    c.y = {1, 10, 100};
    c.y_error = {0, 15, 0};
    EXPECT_GT(longest_run(c, &column, true), h / 3) << "the bar reaches the log axis";
    EXPECT_NEAR(column, w / 2, w / 8);
    c.y_error = {0, 0.4};
    vtkNew<vtkContextView> view;
    EXPECT_THROW(add_chart(view, {c}, ChartOptions{}), UserError) << "y_error of another length";
}
