// `packlab render ...` and the run report, end to end through the executable (OSMesa, no DISPLAY):
// the pixels of a hand-made packing, chart images, determinism and the refusals.
#include <gtest/gtest.h>

#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkSmartPointer.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUtilities.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <fmt/format.h>

#include "../common/cli_harness.hpp"
#include "fake_display.hpp"
#include "packlab/metric.hpp"
#include "packlab/packing.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"
#include "packlab/result_io.hpp"

namespace fs = std::filesystem;

namespace {
using packlab::testing::slurp;

fs::path fresh(const std::string& name) { return packlab::testing::fresh_dir("render_cli", name); }
// Runs `packlab ARGS` with no DISPLAY, stdout/stderr into DIR; returns the exit code.
int run(const std::string& args, const fs::path& dir) { return packlab::testing::run_packlab(args, dir); }

struct Image {
    int width = 0, height = 0;
    std::vector<unsigned char> rgb;  // row 0 at the BOTTOM (VTK's order)
    std::array<int, 3> at(int x, int y) const {
        const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3;
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

Image read_png(const fs::path& p) {
    auto reader = vtkSmartPointer<vtkPNGReader>::New();
    reader->SetFileName(p.string().c_str());
    reader->Update();
    vtkImageData* img = reader->GetOutput();
    Image out;
    int dims[3];
    img->GetDimensions(dims);
    out.width = dims[0];
    out.height = dims[1];
    const int nc = img->GetNumberOfScalarComponents();
    out.rgb.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height) * 3);
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            const auto* px = static_cast<unsigned char*>(img->GetScalarPointer(x, y, 0));
            for (int c = 0; c < 3; ++c)
                out.rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + static_cast<std::size_t>(x)) * 3 + static_cast<std::size_t>(c)] =
                    px[nc >= 3 ? c : 0];
        }
    return out;
}

std::array<int, 3> to255(const packlab::render::Rgb& c) {
    return {static_cast<int>(std::lround(255 * c[0])), static_cast<int>(std::lround(255 * c[1])),
            static_cast<int>(std::lround(255 * c[2]))};
}

int distance(const std::array<int, 3>& a, const std::array<int, 3>& b) {
    return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

// A 10 x 10 x 10 box (unit: m in the file), radius 0.5 (d_S = 1): the default slab at z = 5 is
// 3 thick, so a sphere belongs when |z - 5| < 1.5 + 0.5 = 2. Five belong (two species), all far
// from the in-plane edges (no periodic images); two lie just outside (|z - 5| = 2.05 and 3).
struct Known {
    double x, y, z;
    int species;
    bool in_slab;
};
const std::vector<Known> known = {
    {2.5, 2.5, 5.0, 0, true},  {7.5, 2.5, 5.5, 1, true}, {2.5, 7.5, 4.5, 1, true}, {7.5, 7.5, 5.0, 0, true},
    {5.0, 5.0, 6.8, 0, true},  // |w| = 1.8: cuts the slab
    {5.0, 2.5, 7.05, 1, false},  // |w| = 2.05: just outside
    {5.0, 7.5, 1.0, 0, false},
};

packlab::Packing known_packing() {
    packlab::Packing p;
    p.box_edge = 10.0;
    p.species_names = {"alpha", "beta"};
    std::int64_t id = 1;
    for (const auto& k : known) p.particles.push_back({id++, k.species, k.x, k.y, k.z, 0.5, 0.0});
    return p;
}

// Pixel of world point (u, v) in a W x H slice image (row 0 at the bottom), per slice_rect.
std::pair<int, int> pixel_of(const packlab::render::SliceRect& r, int w, int h, double u, double v) {
    const double px = (u - r.u_min) / (r.u_max - r.u_min) * w - 0.5;
    const double py = (v - r.v_min) / (r.v_max - r.v_min) * h - 0.5;
    return {static_cast<int>(std::lround(px)), static_cast<int>(std::lround(py))};
}

// Connected regions (4-neighbour) of non-background pixels inside [x0, x1) x [y0, y1).
int count_blobs(const Image& img, int x0, int y0, int x1, int y1, const std::array<int, 3>& background) {
    std::vector<char> seen(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height), 0);
    auto idx = [&](int x, int y) { return static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x); };
    auto fg = [&](int x, int y) { return distance(img.at(x, y), background) > 30; };
    int blobs = 0;
    std::vector<std::pair<int, int>> stack;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            if (seen[idx(x, y)] || !fg(x, y)) continue;
            ++blobs;
            stack.push_back({x, y});
            seen[idx(x, y)] = 1;
            while (!stack.empty()) {
                auto [cx, cy] = stack.back();
                stack.pop_back();
                const int nx[4] = {cx + 1, cx - 1, cx, cx}, ny[4] = {cy, cy, cy + 1, cy - 1};
                for (int k = 0; k < 4; ++k) {
                    if (nx[k] < x0 || nx[k] >= x1 || ny[k] < y0 || ny[k] >= y1) continue;
                    if (seen[idx(nx[k], ny[k])] || !fg(nx[k], ny[k])) continue;
                    seen[idx(nx[k], ny[k])] = 1;
                    stack.push_back({nx[k], ny[k]});
                }
            }
        }
    return blobs;
}

void check_slice_pixels(const std::string& style) {
    SCOPED_TRACE(style);
    const fs::path dir = fresh("slice_" + style);
    packlab::write_packing((dir / "known.packing").string(), known_packing());
    const int W = 640, H = 480;
    ASSERT_EQ(run(fmt::format("render slice {} --style {} --width {} --height {} -o {}", (dir / "known.packing").string(),
                              style, W, H, (dir / "slice.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "slice.png");
    ASSERT_EQ(img.width, W);
    ASSERT_EQ(img.height, H);

    const packlab::Frame frame = packlab::frame_from_packing(known_packing());
    packlab::render::SliceOptions o;
    o.style = style == "disks" ? packlab::render::SliceOptions::Style::disks : packlab::render::SliceOptions::Style::spheres;
    const auto members = packlab::render::particles_in_slab(frame, o);
    ASSERT_EQ(members.size(), 5u);  // no periodic images in this layout
    const auto rect = packlab::render::slice_rect(frame, o, static_cast<double>(W) / H);
    const auto bg = to255(packlab::render::background_color());

    for (const auto& k : known) {
        const auto [px, py] = pixel_of(rect, W, H, k.x, k.y);
        const auto c = img.at(px, py);
        if (k.in_slab) {
            EXPECT_LE(distance(c, to255(packlab::render::palette_color(k.species))), 12)
                << "particle at " << k.x << "," << k.y << " species " << k.species << ": " << c[0] << " " << c[1] << " " << c[2];
        } else {
            EXPECT_EQ(c, bg) << "particle outside the slab drawn at " << k.x << "," << k.y;
        }
    }
    // Gaps: between the particles the background shows.
    for (const auto& [u, v] : std::vector<std::pair<double, double>>{{1.0, 5.0}, {3.75, 5.0}, {9.0, 9.0}, {6.25, 2.5}}) {
        const auto [px, py] = pixel_of(rect, W, H, u, v);
        EXPECT_EQ(img.at(px, py), bg) << "gap at " << u << "," << v;
    }
    // As many separate disks inside the box face as particles in the slab (the outline excluded).
    const auto [x0, y0] = pixel_of(rect, W, H, 0.2, 0.2);
    const auto [x1, y1] = pixel_of(rect, W, H, 9.8, 9.8);
    EXPECT_EQ(count_blobs(img, x0, y0, x1, y1, bg), static_cast<int>(members.size()));

    // Twice: the same bytes.
    ASSERT_EQ(run(fmt::format("render slice {} --style {} --width {} --height {} -o {}", (dir / "known.packing").string(),
                              style, W, H, (dir / "again.png").string()),
                  dir),
              0);
    EXPECT_EQ(slurp(dir / "slice.png"), slurp(dir / "again.png"));
}

// A results.json with one pore_size-like series P(r) and its erfc fit.
void write_known_results(const fs::path& dir, double b) {
    packlab::Result r;
    r.metric = "pore_size";
    r.scalars.push_back({"a", 0.3, 0.01, "r_S", "width"});
    r.scalars.push_back({"b", b, 0.01, "r_S", "centre"});
    packlab::ResultSeries s;
    s.name = "exclusion_probability";
    s.columns = {"r_over_rS", "P", "P_error"};
    packlab::ResultFit f;
    f.name = "erfc";
    f.series = s.name;
    f.x_column = "r_over_rS";
    f.y_column = "P";
    f.model = "1 - erf((x - b) / (a sqrt 2))";
    f.parameter_names = {"a", "b"};
    f.parameters = {0.3, b};
    f.errors = {0.01, 0.01};
    f.r2 = 0.999;
    for (int i = 0; i <= 20; ++i) {
        const double x = 0.1 * i;
        const double p = std::erfc((x - b) / (0.3 * std::sqrt(2.0)));
        s.rows.push_back({x, p, 0.01});
        f.curve.push_back(p);
    }
    r.series.push_back(s);
    r.fits.push_back(f);
    packlab::write_results(dir.string(), {r});
}

std::size_t pixels_near(const Image& img, const std::array<int, 3>& colour, int tolerance) {
    std::size_t n = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (distance(img.at(x, y), colour) <= tolerance) ++n;
    return n;
}

}  // namespace

TEST(RenderCli, SliceDisksShowSpeciesColoursAtCentresAndOnlyTheSlab) { check_slice_pixels("disks"); }
TEST(RenderCli, SliceSpheresShowSpeciesColoursAtCentresAndOnlyTheSlab) { check_slice_pixels("spheres"); }

TEST(RenderCli, SliceOfPlainColumnsNeedsTheBox) {
    const fs::path dir = fresh("xyzr");
    packlab::write_packing((dir / "known.xyzr").string(), known_packing());
    ASSERT_EQ(run(fmt::format("render slice {} --box 10 --width 200 --height 100 -o {}", (dir / "known.xyzr").string(),
                              (dir / "s.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "s.png");
    EXPECT_EQ(img.width, 200);
    EXPECT_EQ(img.height, 100);
}

TEST(RenderCli, PlotOfAKnownSeriesHasCurvePixelsAndTheAskedSize) {
    const fs::path dir = fresh("plot");
    fs::create_directories(dir / "runA");
    fs::create_directories(dir / "runB");
    write_known_results(dir / "runA", 0.8);
    write_known_results(dir / "runB", 1.2);
    ASSERT_EQ(run(fmt::format("render plot {} --series pore_size/exclusion_probability --width 700 --height 500 -o {}",
                              (dir / "runA" / "results.json").string(), (dir / "one.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    const Image one = read_png(dir / "one.png");
    EXPECT_EQ(one.width, 700);
    EXPECT_EQ(one.height, 500);
    const auto c0 = to255(packlab::render::palette_color(0)), c1 = to255(packlab::render::palette_color(1));
    EXPECT_GT(pixels_near(one, c0, 30), 200u) << "no pixels of the first run's colour";
    EXPECT_LT(pixels_near(one, c1, 30), 20u);

    ASSERT_EQ(run(fmt::format("render plot {} --series exclusion_probability --with {} -o {}",
                              (dir / "runA" / "results.json").string(), (dir / "runB" / "results.json").string(),
                              (dir / "two.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    const Image two = read_png(dir / "two.png");
    EXPECT_EQ(two.width, 800);  // the default size
    EXPECT_EQ(two.height, 600);
    EXPECT_GT(pixels_near(two, c0, 30), 200u);
    EXPECT_GT(pixels_near(two, c1, 30), 200u) << "the second run is not on the chart";

    ASSERT_EQ(run(fmt::format("render plot {} --series exclusion_probability --with {} -o {}",
                              (dir / "runA" / "results.json").string(), (dir / "runB" / "results.json").string(),
                              (dir / "two_again.png").string()),
                  dir),
              0);
    EXPECT_EQ(slurp(dir / "two.png"), slurp(dir / "two_again.png"));
}

// Plot hints (ResultSeries::plot) through results.json and `packlab render plot`. A third-party
// metric "probe" with two series, written twice: by packlab's own writer with hints, and as a
// results.json from before the hints (no "series" key) over the same CSVs.
//   decades: y = 10^-(x-1) for x = 1..6, hint log_y. On a log axis the six markers are evenly
//     spaced, 1 decade (~1/6 of the plot height) apart: six separate bands of rows in the
//     curve's colour. On a linear axis y = 0.01 .. 1e-5 all lie within 1 % of the height of 0,
//     under one marker: the points at 1, 0.1 and the pile, three bands.
//   spread: y = 0, 0.5, 1 with a column "spread" (not named like an error column), hint
//     error = "spread": a bar of -+0.4 on the middle point spans 0.8 / 1.08 of the plot height
//     (padded_range), the longest vertical run of the colour. Without the hint "spread" is just
//     another column of points: no run longer than a marker.
// The legend's sample marker may add one band to either count.
namespace {

void write_probe_results(const fs::path& dir, bool hints) {
    packlab::Result r;
    r.metric = "probe";
    r.scalars.push_back({"n", 6.0, 0.0, "1", "rows"});
    packlab::ResultSeries decades;
    decades.name = "decades";
    decades.columns = {"x", "y"};
    for (int k = 0; k < 6; ++k) decades.rows.push_back({1.0 + k, std::pow(10.0, -k)});
    decades.plot.log_y = true;
    decades.plot.title = "decades";
    packlab::ResultSeries spread;
    spread.name = "spread";
    spread.columns = {"x", "y", "spread"};
    spread.rows = {{0, 0, 0}, {0.5, 0.5, 0.4}, {1, 1, 0}};
    spread.plot.y = {{"y", "", true, false, false, "spread"}};
    r.series = {decades, spread};
    packlab::write_results(dir.string(), {r});
    if (!hints)  // the format before plot hints: scalars, fits and warnings only
        std::ofstream(dir / "results.json", std::ios::trunc)
            << "{\n  \"probe\": {\n    \"n\": {\"value\": 6, \"error\": 0, \"unit\": \"1\"},\n    \"fits\": {},\n"
               "    \"warnings\": []\n  }\n}\n";
}

// Separate bands of image rows holding pixels of `colour`.
int row_bands(const Image& img, const std::array<int, 3>& colour) {
    int bands = 0;
    bool in_band = false;
    for (int y = 0; y < img.height; ++y) {
        bool has = false;
        for (int x = 0; x < img.width && !has; ++x) has = distance(img.at(x, y), colour) <= 30;
        if (has && !in_band) ++bands;
        in_band = has;
    }
    return bands;
}

// The longest vertical run of pixels of `colour` in any column.
int longest_vertical_run(const Image& img, const std::array<int, 3>& colour) {
    int best = 0;
    for (int x = 0; x < img.width; ++x)
        for (int y = 0, run = 0; y < img.height; ++y) {
            run = distance(img.at(x, y), colour) <= 40 ? run + 1 : 0;
            best = std::max(best, run);
        }
    return best;
}

}  // namespace

TEST(RenderCli, PlotHintsOfASeriesChangeTheDrawingAndOldResultsDrawGenerically) {
    const fs::path dir = fresh("plot_hints");
    const auto c0 = to255(packlab::render::palette_color(0));
    const auto plot = [&](const std::string& which, const std::string& series) {
        const fs::path png = dir / (which + "_" + series + ".png");
        EXPECT_EQ(run(fmt::format("render plot {} --series probe/{} -o {}", (dir / which / "results.json").string(),
                                  series, png.string()),
                      dir),
                  0)
            << slurp(dir / "stderr.txt");
        return read_png(png);
    };
    for (const char* which : {"hinted", "plain"}) {
        fs::create_directories(dir / which);
        write_probe_results(dir / which, std::string(which) == "hinted");
    }
    EXPECT_TRUE(slurp(dir / "hinted" / "results.json").find("\"log_y\": true") != std::string::npos);

    const int log_bands = row_bands(plot("hinted", "decades"), c0);
    const int linear_bands = row_bands(plot("plain", "decades"), c0);
    EXPECT_GE(log_bands, 6) << "the log_y hint: six markers a decade apart";
    EXPECT_LE(linear_bands, 4) << "no hint: a linear axis piles the small values up";

    const Image hinted = plot("hinted", "spread"), plain = plot("plain", "spread");
    EXPECT_GT(longest_vertical_run(hinted, c0), hinted.height / 3) << "the error hint's bar on the middle point";
    EXPECT_LT(longest_vertical_run(plain, c0), plain.height / 12) << "no hint: markers only";
}

TEST(RenderCli, HistoryChart) {
    const fs::path dir = fresh("history");
    std::ofstream(dir / "history.csv")
        << "stage,index,void_radius_rS,void_radius_m,cn,mean_overlap,max_overlap,strain_energy_J,kinetic_energy_J,"
           "steps,time_step_s,wall_s\n"
           "blowup,1,0.1,2.5e-08,0.5,0.001,0.002,1e-15,1e-14,5000,3e-12,1.0\n"
           "blowup,2,0.2,5e-08,1.5,0.002,0.004,1e-15,1e-14,10000,3e-12,2.0\n"
           "cycle,1,0.5,1.25e-07,3.0,0.005,0.01,1e-15,1e-14,15000,3e-12,3.0\n"
           "cycle,2,0.8,2e-07,4.2,0.008,0.02,1e-15,1e-14,20000,3e-12,4.0\n";
    ASSERT_EQ(run(fmt::format("render history {} -o {}", (dir / "history.csv").string(), (dir / "h.png").string()), dir), 0)
        << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "h.png");
    EXPECT_EQ(img.width, 800);
    EXPECT_EQ(img.height, 600);
    // Both curves are drawn in the run's palette colour (chart.cpp: CN solid with markers on the
    // left axis, the maximum overlap dashed on the right). Between the first and the last cycle,
    // away from the legend (top left) and the axes, a column crosses two separate runs of that
    // colour where both curves are drawn and apart: CN rises linearly over 0.5 - 4.2 while the
    // overlap rises convexly, so the curves meet only at the ends. Dashes leave gaps, so not every
    // column has two: 226 of the 400 here; with the overlap column removed from the CSV (one curve)
    // only 16 do, at the outlines of the markers.
    const auto c0 = to255(packlab::render::palette_color(0));
    EXPECT_GT(pixels_near(img, c0, 30), 600u) << "no curves";
    int two_curve_columns = 0, columns = 0;
    for (int x = img.width * 25 / 100; x < img.width * 75 / 100; ++x, ++columns) {
        int runs = 0;
        bool inside = false;
        for (int y = img.height * 10 / 100; y < img.height * 85 / 100; ++y) {
            const bool on = distance(img.at(x, y), c0) <= 30;
            runs += on && !inside;
            inside = on;
        }
        two_curve_columns += runs >= 2;
    }
    EXPECT_GT(two_curve_columns, columns / 4) << "of " << columns << " columns: one of the two curves is missing";
    // And the chart is mostly background, with a plausible amount drawn on it (axes, text, curves).
    const std::size_t bg = pixels_near(img, to255(packlab::render::background_color()), 0);
    EXPECT_GT(bg, 800u * 600u * 70 / 100);
    EXPECT_LT(bg, 800u * 600u * 99 / 100);
}

TEST(RenderCli, PanelOfTwo) {
    const fs::path dir = fresh("panel");
    packlab::write_packing((dir / "a.packing").string(), known_packing());
    packlab::write_packing((dir / "b.packing").string(), known_packing());
    ASSERT_EQ(run(fmt::format("render panel {} {} --titles A B --width 600 --height 300 -o {}", (dir / "a.packing").string(),
                              (dir / "b.packing").string(), (dir / "p.png").string()),
                  dir),
              0)
        << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "p.png");
    EXPECT_EQ(img.width, 600);
    EXPECT_EQ(img.height, 300);
    // Each half holds one panel of the known slab: its 3 particles of species 0 and 2 of species 1
    // in their colours, the same pixels in both halves (the same packing, the same layout).
    auto count_in = [&](int x0, int x1, const std::array<int, 3>& colour) {
        std::size_t n = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = x0; x < x1; ++x) n += distance(img.at(x, y), colour) <= 12;
        return n;
    };
    const auto c0 = to255(packlab::render::palette_color(0)), c1 = to255(packlab::render::palette_color(1));
    const std::size_t left0 = count_in(0, 300, c0), left1 = count_in(0, 300, c1);
    const std::size_t right0 = count_in(300, 600, c0), right1 = count_in(300, 600, c1);
    EXPECT_GT(left0, 100u) << "species 0 missing in the first panel";
    EXPECT_GT(left1, 100u) << "species 1 missing in the first panel";
    EXPECT_GT(right0, 100u) << "species 0 missing in the second panel";
    EXPECT_GT(right1, 100u) << "species 1 missing in the second panel";
    EXPECT_EQ(left0, right0);
    EXPECT_EQ(left1, right1);
    // Three disks against two of the same size (one of the three is cut by the slab's face, so
    // drawn smaller or equal): between 1 and 1.5 times as many species-0 pixels.
    EXPECT_GT(static_cast<double>(left0), 1.0 * static_cast<double>(left1));
    EXPECT_LE(static_cast<double>(left0), 1.5 * static_cast<double>(left1) + 1.0);
}

// One line on stderr naming the problem, exit 2, and no file at -o.
void expect_refusal(const std::string& args, const fs::path& dir, const fs::path& out, const std::string& needle) {
    SCOPED_TRACE(args);
    fs::remove(out);
    EXPECT_EQ(run(args, dir), 2);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_EQ(err.rfind("packlab: error: ", 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(needle), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().extension().string().find("tmp"), std::string::npos) << "left behind: " << e.path();
}

TEST(RenderCli, BadInputIsOneLineExitTwoAndNoFile) {
    const fs::path dir = fresh("refusals");
    const std::string packing = (dir / "known.packing").string();
    packlab::write_packing(packing, known_packing());
    write_known_results(dir, 1.0);
    const fs::path out = dir / "out.png";
    const std::string o = " -o " + out.string();
    expect_refusal("render slice " + packing + " --width 100000 --height 100000" + o, dir, out,
                   "--width 100000: an image edge must be 16 to 8192 pixels");
    expect_refusal("render slice " + packing + " --width 9000" + o, dir, out, "--width 9000: an image edge must be 16 to 8192");
    expect_refusal("render slice " + packing + " --width 0" + o, dir, out, "--width 0: an image edge must be 16 to 8192");
    expect_refusal("render slice " + packing + " --at 0.3 --thickness 0.5" + o, dir, out, "holds no particle");
    expect_refusal("render slice " + (dir / "missing.packing").string() + o, dir, out, "missing.packing");
    expect_refusal("render slice " + packing + " --axis w" + o, dir, out, "--axis");
    expect_refusal("render slice " + packing + " --style cubes" + o, dir, out, "--style");
    expect_refusal("render slice " + packing + " -o " + (dir / "nofolder" / "x.png").string(), dir,
                   dir / "nofolder" / "x.png", "does not exist");
    expect_refusal("render plot " + (dir / "missing" / "results.json").string() + " --series pore_size/exclusion_probability" + o,
                   dir, out, "results.json");
    expect_refusal("render plot " + (dir / "results.json").string() + " --series pore_size/nonsense" + o, dir, out,
                   "nonsense");
    expect_refusal("render plot " + (dir / "results.json").string() + " --series voronoi/histogram" + o, dir, out,
                   "voronoi");
    expect_refusal("render plot " + (dir / "results.json").string() + " --series exclusion_probability --width 20000" + o,
                   dir, out, "--width 20000: an image edge must be 16 to 8192");
    expect_refusal("render history " + (dir / "history.csv").string() + o, dir, out, "history.csv");
    expect_refusal("render panel " + packing + " " + packing + " --titles onlyone" + o, dir, out, "--titles");
}

// The pHYs chunk's 9 data bytes of a PNG file, or "" without one (PNG 1.2, 4.2.4.2), read here
// byte by byte, with its CRC checked by zlib, not by the writer's own code.
std::string phys_chunk(const fs::path& png) {
    const std::string s = slurp(png);
    const std::size_t at = s.find("pHYs");
    if (at == std::string::npos || at < 4 || at + 4 + 9 + 4 > s.size()) return "";
    const std::string data = s.substr(at + 4, 9);
    const auto crc = crc32(0L, reinterpret_cast<const Bytef*>(s.data() + at), 4 + 9);
    std::uint32_t stored = 0;
    for (int k = 0; k < 4; ++k) stored = stored << 8 | static_cast<unsigned char>(s[at + 13 + static_cast<std::size_t>(k)]);
    return stored == static_cast<std::uint32_t>(crc) ? data : "bad crc";
}

TEST(RenderCli, SliceAtAChosenWidthAndDpi) {
    const fs::path dir = fresh("dpi");
    const std::string packing = (dir / "known.packing").string();
    packlab::write_packing(packing, known_packing());
    // 1200 px at 300 dpi (4 in): the image has the asked size, square without --height, and records
    // 300 / 0.0254 m = 11811.02 -> 11811 pixels per metre in x and y, unit 1 (the metre).
    ASSERT_EQ(run("render slice " + packing + " --width 1200 --dpi 300 -o " + (dir / "print.png").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "print.png");
    EXPECT_EQ(img.width, 1200);
    EXPECT_EQ(img.height, 1200);
    const std::string expected_phys("\x00\x00\x2e\x23\x00\x00\x2e\x23\x01", 9);
    EXPECT_EQ(phys_chunk(dir / "print.png"), expected_phys);
    // Without --dpi there is no resolution in the file; --height still sets the height.
    ASSERT_EQ(run("render slice " + packing + " --width 300 --height 200 -o " + (dir / "screen.png").string(), dir), 0);
    EXPECT_EQ(read_png(dir / "screen.png").height, 200);
    EXPECT_EQ(phys_chunk(dir / "screen.png"), "");
    // A bad dpi: one line, exit 2, and the image already there is left as it was.
    const std::string before = slurp(dir / "print.png");
    for (const char* bad : {"0", "-300", "20000"}) {
        SCOPED_TRACE(bad);
        EXPECT_EQ(run("render slice " + packing + " --width 1200 --dpi " + bad + " -o " + (dir / "print.png").string(), dir), 2);
        const std::string err = slurp(dir / "stderr.txt");
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_NE(err.find("--dpi"), std::string::npos) << err;
        EXPECT_EQ(slurp(dir / "print.png"), before);
    }
    EXPECT_NE(slurp(dir / "stderr.txt").find("packlab: error: "), std::string::npos);
}

TEST(RenderCli, EveryRenderCommandWorksWithADisplaySetAndNeverConnects) {
    // DISPLAY points at a socket that counts X clients and hangs up on them (fake_display.hpp): an
    // executable that opened an X connection (an X render window, Qt's xcb) would be counted and
    // fail. Each render command must still exit 0, write its image, and never connect.
    const fs::path dir = fresh("display_set");
    packlab::write_packing((dir / "known.packing").string(), known_packing());
    write_known_results(dir, 1.0);
    std::ofstream(dir / "history.csv") << "stage,index,cn,max_overlap\nblowup,1,0.5,0.002\ncycle,1,3.0,0.01\n";
    packlab::testing::FakeDisplay x;
    const std::string packing = (dir / "known.packing").string();
    for (const std::string& args :
         {"render slice " + packing + " --width 200 --height 150 -o " + (dir / "s.png").string(),
          "render panel " + packing + " " + packing + " --width 300 --height 150 -o " + (dir / "p.png").string(),
          "render plot " + (dir / "results.json").string() + " --series pore_size/exclusion_probability -o " +
              (dir / "c.png").string(),
          "render history " + (dir / "history.csv").string() + " -o " + (dir / "h.png").string()}) {
        SCOPED_TRACE(args);
        const std::string cmd = "env DISPLAY=" + x.display() + " " + packlab::testing::packlab_executable() + " " + args +
                                " > " + packlab::testing::shell_quote((dir / "stdout.txt").string()) + " 2> " +
                                packlab::testing::shell_quote((dir / "stderr.txt").string());
        const int status = std::system(cmd.c_str());
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << slurp(dir / "stderr.txt");
    }
    EXPECT_EQ(x.connections(), 0) << "packlab connected to the X display " << x.display();
    for (const char* png : {"s.png", "p.png", "c.png", "h.png"}) {
        SCOPED_TRACE(png);
        ASSERT_TRUE(fs::exists(dir / png));
        const Image img = read_png(dir / png);
        EXPECT_GT(pixels_near(img, to255(packlab::render::palette_color(0)), 30), 50u) << "nothing drawn";
    }
}

const char* const tiny_scene = R"([scene]
name = "tiny"
seed = 3

[box]
volume_fraction = 0.3

[[species]]
name = "structural"
radius = 2.5e-7
density = 3690.0
normal_stiffness = 1e3
shear_stiffness = 1e-2
count = 300

[[contact]]
between = ["structural", "structural"]
friction = 0.0

[damping]
local = 0.7

[start]
radius_scale = 0.9

[relax]
steps = 300

[output]
formats = ["native"]

[[metric]]
name = "coordination"

[[metric]]
name = "pore_size"
samples = 20000
)";

TEST(RenderCli, RunLeavesAReportWithSliceChartsAndIndex) {
    const fs::path dir = fresh("report");
    std::ofstream(dir / "tiny.toml") << tiny_scene;
    const fs::path out = dir / "out";
    ASSERT_EQ(run("run " + (dir / "tiny.toml").string() + " -o " + out.string(), dir), 0) << slurp(dir / "stderr.txt");
    for (const char* f : {"results.json", "slice.png", "pore_size_exclusion_probability.png",
                          "coordination_distribution.png", "index.html"})
        EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << slurp(dir / "stdout.txt");
    const Image slice = read_png(out / "slice.png");
    EXPECT_EQ(slice.width, 1024);
    EXPECT_EQ(slice.height, 1024);
    const std::string html = slurp(out / "index.html");
    EXPECT_NE(html.find("<img src=\"slice.png\""), std::string::npos);
    EXPECT_NE(html.find("<img src=\"pore_size_exclusion_probability.png\""), std::string::npos);
    EXPECT_NE(html.find("tiny"), std::string::npos);
    EXPECT_NE(html.find("&plusmn;"), std::string::npos) << "numbers with uncertainties";
    EXPECT_NE(html.find("0.1.0"), std::string::npos) << "the version in the provenance";
    EXPECT_EQ(html.find("could not be drawn"), std::string::npos);
}

// Regression (bench/peers.sh failed on its 200-particle warm-up): when the slab at L/2 holds no
// particle, the report's slice moves to the median particle's height instead of failing the run.
TEST(RenderCli, ReportSliceOfASparsePackingIsCentredOnItsParticles) {
    const fs::path dir = fresh("report_sparse");
    // Two spheres near the bottom of a 20 um box, far from the slab at z = 10 um (1.5 um half-thickness).
    std::ofstream(dir / "start.packing") << "# packlab packing 1\nbox_edge 2e-5\nspecies 1 S\nparticles 2\n"
                                            "# id species x y z r\n"
                                            "1 0 5e-6 5e-6 2e-6 5e-7\n2 0 1.2e-5 1.2e-5 2.5e-6 5e-7\n";
    std::ofstream(dir / "s.toml") << "[[species]]\nname = \"S\"\nradius = 5e-7\ndensity = 2500.0\n"
                                     "normal_stiffness = 1e3\nshear_stiffness = 0.0\n"
                                     "[[contact]]\nbetween = [\"S\", \"S\"]\n[start]\npacking = \"start.packing\"\n"
                                     "[relax]\nsteps = 10\n[output]\nformats = [\"native\"]\n";
    const fs::path out = dir / "out";
    ASSERT_EQ(run("run " + (dir / "s.toml").string() + " -o " + out.string(), dir), 0) << slurp(dir / "stderr.txt");
    EXPECT_TRUE(fs::exists(out / "slice.png"));
    const std::string html = slurp(out / "index.html");
    EXPECT_NE(html.find("the median particle"), std::string::npos);
    EXPECT_EQ(html.find("could not be drawn"), std::string::npos);
}

TEST(RenderCli, NoReportWritesTheDataOnly) {
    const fs::path dir = fresh("no_report");
    std::ofstream(dir / "tiny.toml") << tiny_scene;
    const fs::path out = dir / "out";
    ASSERT_EQ(run("run " + (dir / "tiny.toml").string() + " -o " + out.string() + " --no-report", dir), 0)
        << slurp(dir / "stderr.txt");
    EXPECT_TRUE(fs::exists(out / "results.json"));
    EXPECT_TRUE(fs::exists(out / "packing.packing"));
    for (const char* f : {"slice.png", "index.html", "pore_size_exclusion_probability.png"})
        EXPECT_FALSE(fs::exists(out / f)) << f;
}

TEST(RenderCli, AReportThatCannotBeDrawnIsExitThreeAfterTheData) {
    const fs::path dir = fresh("report_fails");
    std::ofstream(dir / "tiny.toml") << tiny_scene;
    const fs::path out = dir / "out";
    fs::create_directories(out / "slice.png");  // a folder where the image should go
    EXPECT_EQ(run("run " + (dir / "tiny.toml").string() + " -o " + out.string(), dir), 3);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_NE(err.find("the run report could not be written"), std::string::npos) << err;
    EXPECT_NE(err.find("data outputs"), std::string::npos) << err;
    // The data are complete, the other images drawn, and the page says what is missing.
    EXPECT_TRUE(fs::exists(out / "results.json"));
    EXPECT_TRUE(fs::exists(out / "packing.packing"));
    EXPECT_TRUE(fs::exists(out / "pore_size_exclusion_probability.png"));
    EXPECT_NE(slurp(out / "index.html").find("could not be drawn"), std::string::npos);
}

// Regression: the known slice at 128 x 128 against a golden image committed in
// tests/render/golden/ (made by this renderer and checked by eye: four spheres of two colours, one
// cut by the slab, white gaps, scale bar). Small differences (antialiasing, a Mesa update) are
// tolerated: 99.8 % of the pixels within 24 of the golden colour (sum over RGB); the spheres cover
// ~3 % of the image, so moving or recolouring one fails.
TEST(RenderCli, KnownSliceMatchesTheGoldenImageWithinATolerance) {
    const fs::path dir = fresh("golden");
    packlab::write_packing((dir / "known.packing").string(), known_packing());
    ASSERT_EQ(run("render slice " + (dir / "known.packing").string() + " --width 128 --height 128 -o " +
                      (dir / "g.png").string(), dir), 0) << slurp(dir / "stderr.txt");
    const fs::path golden = fs::path(PACKLAB_SOURCE_DIR) / "tests" / "render" / "golden" / "known_slice_128.png";
    if (std::getenv("PACKLAB_UPDATE_GOLDEN")) fs::copy_file(dir / "g.png", golden, fs::copy_options::overwrite_existing);
    ASSERT_TRUE(fs::exists(golden)) << golden;
    const Image got = read_png(dir / "g.png"), want = read_png(golden);
    ASSERT_EQ(got.width, want.width);
    ASSERT_EQ(got.height, want.height);
    std::size_t close = 0;
    for (int y = 0; y < got.height; ++y)
        for (int x = 0; x < got.width; ++x)
            if (distance(got.at(x, y), want.at(x, y)) <= 24) ++close;
    EXPECT_GE(static_cast<double>(close), 0.998 * got.width * got.height);
}

// Writes `p` into dir and draws `render slice --color-by COLOR_BY --style disks` of it, 300 x 300;
// the image and where the box face lies in it (ASSERTs the run, so call it inside ASSERT_NO_FATAL_FAILURE).
struct ColouredSlice {
    Image img;
    packlab::render::SliceRect rect;
    std::array<int, 3> at(double u, double v) const {
        const auto [x, y] = pixel_of(rect, img.width, img.height, u, v);
        return img.at(x, y);
    }
};
void colour_slice(const fs::path& dir, const packlab::Packing& p, const std::string& color_by, ColouredSlice& out) {
    packlab::write_packing((dir / "p.packing").string(), p);
    ASSERT_EQ(run("render slice " + (dir / "p.packing").string() + " --color-by " + color_by + " --style disks "
                  "--width 300 --height 300 -o " + (dir / "c.png").string(), dir), 0) << slurp(dir / "stderr.txt");
    out.img = read_png(dir / "c.png");
    packlab::render::SliceOptions o;
    o.style = packlab::render::SliceOptions::Style::disks;
    out.rect = packlab::render::slice_rect(packlab::frame_from_packing(p), o, 1.0);
}

// Colour by a per-particle value: a touching pair (one contact each) among isolated spheres (none)
// sit at the two ends of the colour map, so they must be drawn in clearly different colours: the
// values really reach the picture.
TEST(RenderCli, ColourByCoordinationSeparatesTouchingFromIsolatedSpheres) {
    const fs::path dir = fresh("colour_by");
    packlab::Packing p;
    p.box_edge = 10.0;
    p.species_names = {"a"};
    p.particles = {{1, 0, 2.5, 2.5, 5.0, 0.5, 0.0}, {2, 0, 3.45, 2.5, 5.0, 0.5, 0.0},   // overlapping pair
                   {3, 0, 7.5, 7.5, 5.0, 0.5, 0.0}, {4, 0, 7.5, 2.5, 5.0, 0.5, 0.0}};  // isolated
    ColouredSlice c;
    ASSERT_NO_FATAL_FAILURE(colour_slice(dir, p, "coordination", c));
    EXPECT_GT(distance(c.at(2.3, 2.5), c.at(7.5, 7.5)), 60) << "touching and isolated drawn alike";
    EXPECT_EQ(run("render slice " + (dir / "p.packing").string() + " --color-by mood -o " + (dir / "m.png").string(), dir), 2);
    const std::string err = slurp(dir / "stderr.txt");
    EXPECT_NE(err.find("--color-by mood: colour by species, radius, or a metric's per-particle series"), std::string::npos)
        << err;
    EXPECT_NE(err.find("no metric 'mood' is loaded (loaded: "), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir / "m.png"));
}

// Colour by a series that covers part of the packing: coordination counts the contacts of one
// species (its README), so in a packing of two species its `contacts` series has rows for species
// 0 only. The slice still colours by it: species 0's touching pair and isolated sphere take the
// colour map's two ends, and the species-1 sphere, which has no value, is drawn grey (0.6, 0.6,
// 0.6: slice_view's colour for a non-finite value), not refused and not painted as 0 contacts.
TEST(RenderCli, ColourByASeriesOfOneSpeciesLeavesTheOthersWithoutAValue) {
    const fs::path dir = fresh("colour_by_one_species");
    packlab::Packing p;
    p.box_edge = 10.0;
    p.species_names = {"structural", "void"};
    p.particles = {{1, 0, 2.5, 2.5, 5.0, 0.5, 0.0}, {2, 0, 3.45, 2.5, 5.0, 0.5, 0.0},   // overlapping pair
                   {3, 0, 7.5, 7.5, 5.0, 0.5, 0.0},                                      // isolated
                   {4, 1, 7.5, 2.5, 5.0, 0.5, 0.0}};                                     // the other species
    ColouredSlice c;
    ASSERT_NO_FATAL_FAILURE(colour_slice(dir, p, "coordination", c));
    const std::array<int, 3> grey = {153, 153, 153};
    EXPECT_LE(distance(c.at(7.5, 2.5), grey), 6) << "the species-1 sphere is not drawn as 'no value'";
    EXPECT_LE(distance(c.at(2.3, 2.5), to255(packlab::render::colormap_color("viridis", 1.0))), 12) << "one contact";
    EXPECT_LE(distance(c.at(7.5, 7.5), to255(packlab::render::colormap_color("viridis", 0.0))), 12) << "no contact";
}

// Colour by whatever a metric publishes per particle, by the metric's name alone: the test plugin's
// test_count (tests/plugins/fixtures/metrics.cpp, nothing packlab knows by name) reports each
// particle's r / r_S as the series radii (id, r_over_rS). Two big and two small isolated spheres
// must then take the two ends of the colour map, as the full name METRIC/SERIES:COLUMN does; a
// column the series lacks and a metric with no per-particle series are refused, naming them.
TEST(RenderCli, ColourByAPluginsPerParticleSeries) {
    const fs::path dir = fresh("colour_by_plugin");
    packlab::Packing p;
    p.box_edge = 10.0;
    p.species_names = {"a"};
    p.particles = {{1, 0, 2.5, 2.5, 5.0, 0.5, 0.0}, {2, 0, 7.5, 7.5, 5.0, 0.5, 0.0},   // big
                   {3, 0, 7.5, 2.5, 5.0, 0.3, 0.0}, {4, 0, 2.5, 7.5, 5.0, 0.3, 0.0}};  // small
    packlab::write_packing((dir / "p.packing").string(), p);
    const std::string env = std::string("PACKLAB_PLUGIN_PATH=") + PACKLAB_TEST_PLUGIN_ROOT + "/metrics";
    auto slice = [&](const std::string& color_by, const std::string& png) {
        return packlab::testing::run_packlab("render slice " + (dir / "p.packing").string() + " --color-by " + color_by +
                                                 " --style disks --width 300 --height 300 -o " + (dir / png).string(),
                                             dir, env);
    };
    ASSERT_EQ(slice("test_count", "short.png"), 0) << slurp(dir / "stderr.txt");
    const Image img = read_png(dir / "short.png");
    // r / r_S is 1.25 (big) and 0.75 (small), the two ends of the default map (viridis): left of
    // the colour bar (the right quarter of the image) both end colours cover the disks, in
    // hundreds of pixels each (a disk of the small spheres is ~150 pixels at this size).
    auto pixels_like = [&](const packlab::render::Rgb& c) {
        const std::array<int, 3> want = {static_cast<int>(std::lround(255 * c[0])), static_cast<int>(std::lround(255 * c[1])),
                                         static_cast<int>(std::lround(255 * c[2]))};
        int count = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width * 3 / 4; ++x) count += distance(img.at(x, y), want) < 30;
        return count;
    };
    EXPECT_GT(pixels_like(packlab::render::colormap_color("viridis", 0.0)), 200) << "the small spheres' colour";
    EXPECT_GT(pixels_like(packlab::render::colormap_color("viridis", 1.0)), 200) << "the big spheres' colour";
    ASSERT_EQ(slice("test_count/radii:r_over_rS", "full.png"), 0) << slurp(dir / "stderr.txt");
    EXPECT_EQ(read_png(dir / "full.png").rgb, img.rgb);
    EXPECT_EQ(slice("test_count/radii:volume", "bad.png"), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("the series test_count/radii has no column 'volume'"), std::string::npos)
        << slurp(dir / "stderr.txt");
    EXPECT_EQ(slice("density_fluctuation", "bad.png"), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("the metric density_fluctuation has no per-particle series"),
              std::string::npos) << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "bad.png"));
}

// The same plugin named by packlab's --plugin instead of PACKLAB_PLUGIN_PATH (the run, analyze and
// the GUI take it so too): render's --color-by loads it before discovery.
TEST(RenderCli, ColourByAMetricOfAPluginGivenWithPlugin) {
    const fs::path dir = fresh("colour_by_plugin_flag");
    packlab::Packing p;
    p.box_edge = 10.0;
    p.species_names = {"a"};
    p.particles = {{1, 0, 2.5, 2.5, 5.0, 0.5, 0.0}, {2, 0, 7.5, 2.5, 5.0, 0.3, 0.0}};
    packlab::write_packing((dir / "p.packing").string(), p);
    const std::string plugin = std::string(PACKLAB_TEST_PLUGIN_ROOT) + "/metrics/metrics.packlab.so";
    const std::string args = "render slice " + (dir / "p.packing").string() +
                             " --color-by test_count --style disks --width 200 --height 200 -o ";
    ASSERT_EQ(packlab::testing::run_packlab("--plugin " + plugin + " " + args + (dir / "flag.png").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    EXPECT_TRUE(fs::exists(dir / "flag.png"));
    // Without it the metric is not loaded: refused in one line naming it.
    EXPECT_EQ(packlab::testing::run_packlab(args + (dir / "none.png").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("no metric 'test_count' is loaded"), std::string::npos)
        << slurp(dir / "stderr.txt");
    EXPECT_FALSE(fs::exists(dir / "none.png"));
}

// ---- The slice as SVG and PDF (issue 15): vector circles, written by packlab (slice_figure.hpp).

namespace {

// known_packing plus particles whose drawn disks reach past the in-plane edges, so that the slab
// has periodic images (one at an edge: 2 entries; one at a corner: 4).
packlab::Packing packing_with_images() {
    packlab::Packing p = known_packing();
    std::int64_t id = static_cast<std::int64_t>(p.particles.size()) + 1;
    p.particles.push_back({id++, 0, 0.2, 5.0, 5.2, 0.5, 0.0});
    p.particles.push_back({id++, 1, 9.9, 9.8, 4.9, 0.5, 0.0});
    return p;
}

struct SvgCircle {
    long index;
    double cx, cy, r;
    std::string fill;
};

// The <circle>s of the SVG's particles group (vtkXMLUtilities: expat, a real XML parser; a file
// that is not well-formed XML gives null and fails the test).
std::vector<SvgCircle> svg_particles(const fs::path& svg, double* width = nullptr, double* height = nullptr) {
    vtkSmartPointer<vtkXMLDataElement> root;
    root.TakeReference(vtkXMLUtilities::ReadElementFromFile(svg.string().c_str()));
    EXPECT_TRUE(root) << svg << " is not well-formed XML";
    if (!root) return {};
    EXPECT_STREQ(root->GetName(), "svg");
    double box[4] = {0, 0, 0, 0};
    EXPECT_EQ(root->GetVectorAttribute("viewBox", 4, box), 4);
    if (width) *width = box[2];
    if (height) *height = box[3];
    std::vector<SvgCircle> out;
    vtkXMLDataElement* group = root->FindNestedElementWithNameAndAttribute("g", "id", "particles");
    EXPECT_TRUE(group) << "no <g id=\"particles\">";
    if (!group) return out;
    for (int k = 0; k < group->GetNumberOfNestedElements(); ++k) {
        vtkXMLDataElement* c = group->GetNestedElement(k);
        EXPECT_STREQ(c->GetName(), "circle");
        SvgCircle s{};
        c->GetScalarAttribute("data-index", s.index);
        c->GetScalarAttribute("cx", s.cx);
        c->GetScalarAttribute("cy", s.cy);
        c->GetScalarAttribute("r", s.r);
        s.fill = c->GetAttribute("fill") ? c->GetAttribute("fill") : "";
        out.push_back(s);
    }
    return out;
}

std::string hex_of(const packlab::render::Rgb& c) {
    const auto b = to255(c);
    return fmt::format("#{:02x}{:02x}{:02x}", b[0], b[1], b[2]);
}

// The number in "wrote FILE (WxH, N particles drawn)".
long drawn_of(const std::string& out) {
    const auto at = out.find(" particles drawn");
    if (at == std::string::npos) return -1;
    const auto comma = out.rfind(", ", at);
    return std::stol(out.substr(comma + 2, at - comma - 2));
}

}  // namespace

TEST(RenderCli, SliceAsSvgHoldsOneCirclePerSlabEntryWhereTheSliceGeometryPutsIt) {
    const fs::path dir = fresh("svg");
    const std::string packing = (dir / "images.packing").string();
    packlab::write_packing(packing, packing_with_images());
    const packlab::Frame frame = packlab::frame_from_packing(packlab::read_packing(packing));
    for (const std::string style : {"disks", "spheres"}) {
        SCOPED_TRACE(style);
        // 900 x 600: not square, so slice_rect widens the u range and a swapped axis would show.
        const fs::path svg = dir / ("slice-" + style + ".svg");
        ASSERT_EQ(run("render slice " + packing + " --style " + style + " --width 900 --height 600 -o " + svg.string(), dir), 0)
            << slurp(dir / "stderr.txt");
        const long drawn_svg = drawn_of(slurp(dir / "stdout.txt"));
        const std::string err = slurp(dir / "stderr.txt");
        // Spheres lose their shading in a vector file: said in one warning line, never silently.
        EXPECT_EQ(err.find("warning: ") != std::string::npos && err.find("flat circles") != std::string::npos,
                  style == "spheres")
            << err;
        ASSERT_EQ(run("render slice " + packing + " --style " + style + " --width 900 --height 600 -o " +
                          (dir / "same.png").string(),
                      dir),
                  0);
        // The PNG path draws the same number of entries.
        EXPECT_EQ(drawn_svg, drawn_of(slurp(dir / "stdout.txt")));

        // Expected: every entry of particles_in_slab (the slice geometry, periodic images included),
        // mapped by slice_rect as slice_figure.hpp states: x = (u - u_min) / du * W, y from the top.
        packlab::render::SliceOptions o;
        o.style = style == "disks" ? packlab::render::SliceOptions::Style::disks : packlab::render::SliceOptions::Style::spheres;
        const auto slab = packlab::render::particles_in_slab(frame, o);
        const auto rect = packlab::render::slice_rect(frame, o, 900.0 / 600.0);
        double W = 0, H = 0;
        std::vector<SvgCircle> circles = svg_particles(svg, &W, &H);
        EXPECT_EQ(W, 900.0);
        EXPECT_EQ(H, 600.0);
        ASSERT_EQ(circles.size(), slab.size());
        EXPECT_EQ(static_cast<long>(circles.size()), drawn_svg);
        // 5 members of the slab (known) + 2 at the edge + 4 at the corner.
        EXPECT_EQ(slab.size(), 5u + 2u + 4u);
        const double k = H / (rect.v_max - rect.v_min);
        std::vector<bool> matched(slab.size(), false);
        for (const SvgCircle& c : circles) {
            bool found = false;
            for (std::size_t j = 0; j < slab.size() && !found; ++j) {
                const auto& p = slab[j];
                const double x = (p.u - rect.u_min) / (rect.u_max - rect.u_min) * W;
                const double y = H - (p.v - rect.v_min) / (rect.v_max - rect.v_min) * H;
                if (matched[j] || static_cast<long>(p.index) != c.index) continue;
                // The file has 3 decimals.
                if (std::abs(c.cx - x) < 2e-3 && std::abs(c.cy - y) < 2e-3 && std::abs(c.r - p.radius * k) < 2e-3) {
                    matched[j] = found = true;
                    EXPECT_EQ(c.fill, hex_of(packlab::render::palette_color(frame.species[p.index])));
                }
            }
            EXPECT_TRUE(found) << "circle of particle " << c.index << " at " << c.cx << ", " << c.cy << " r " << c.r
                               << " is not an entry of the slab";
        }
        // Painter's order: farthest first (disks by w, spheres by their nearest point w + r).
        std::vector<double> depth;
        for (const SvgCircle& c : circles)
            for (const auto& p : slab)
                if (static_cast<long>(p.index) == c.index) {
                    depth.push_back(style == "disks" ? p.w : p.w + p.radius);
                    break;
                }
        EXPECT_TRUE(std::is_sorted(depth.begin(), depth.end()));
    }
    // The disks' radii are the slab's cross-sections: particle 5 (|w| = 1.8, half-thickness 1.5)
    // is drawn with sqrt(0.5^2 - 0.3^2) = 0.4, not 0.5 (METHOD.md section 5).
    const std::vector<SvgCircle> disks = svg_particles(dir / "slice-disks.svg");
    const std::vector<SvgCircle> spheres = svg_particles(dir / "slice-spheres.svg");
    auto radius_of = [](const std::vector<SvgCircle>& cs, long index) {
        for (const auto& c : cs)
            if (c.index == index) return c.r;
        return -1.0;
    };
    EXPECT_NEAR(radius_of(disks, 4) / radius_of(spheres, 4), 0.4 / 0.5, 1e-4);
    EXPECT_NEAR(radius_of(disks, 0) / radius_of(spheres, 0), 1.0, 1e-9);
}

TEST(RenderCli, SliceAsSvgHasItsPrintSizeAndTheColourBarOfAValue) {
    const fs::path dir = fresh("svg_size");
    const std::string packing = (dir / "known.packing").string();
    packlab::Packing p = known_packing();
    for (std::size_t i = 0; i < p.particles.size(); ++i) p.particles[i].radius = 0.4 + 0.02 * static_cast<double>(i);
    packlab::write_packing(packing, p);
    // 1200 px at 300 dpi is 4 in = 101.6 mm on the page.
    ASSERT_EQ(run("render slice " + packing + " --color-by radius --width 1200 --dpi 300 -o " + (dir / "r.svg").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    vtkSmartPointer<vtkXMLDataElement> root;
    root.TakeReference(vtkXMLUtilities::ReadElementFromFile((dir / "r.svg").string().c_str()));
    ASSERT_TRUE(root);
    EXPECT_STREQ(root->GetAttribute("width"), "101.6mm");
    EXPECT_STREQ(root->GetAttribute("height"), "101.6mm");
    // Coloured by radius: a colour bar (bands and labels), no species legend; each circle has the
    // colour map's colour at its radius over [min, max] (viridis: its ends at the extremes).
    EXPECT_TRUE(root->FindNestedElementWithNameAndAttribute("g", "id", "color_bar"));
    EXPECT_FALSE(root->FindNestedElementWithNameAndAttribute("g", "id", "legend"));
    const packlab::Frame frame = packlab::frame_from_packing(packlab::read_packing(packing));
    double lo = 1e9, hi = -1e9;
    for (double r : frame.radius) lo = std::min(lo, r), hi = std::max(hi, r);
    for (const SvgCircle& c : svg_particles(dir / "r.svg"))
        EXPECT_EQ(c.fill, hex_of(packlab::render::colormap_color("viridis", (frame.radius[c.index] - lo) / (hi - lo))))
            << c.index;
}

TEST(RenderCli, SliceAsPdfIsAPdfWithOneCirclePathPerSlabEntry) {
    const fs::path dir = fresh("pdf");
    const std::string packing = (dir / "images.packing").string();
    packlab::write_packing(packing, packing_with_images());
    ASSERT_EQ(run("render slice " + packing + " --style disks --width 1004 --dpi 300 -o " + (dir / "s.pdf").string(), dir), 0)
        << slurp(dir / "stderr.txt");
    const long drawn = drawn_of(slurp(dir / "stdout.txt"));
    const std::string pdf = slurp(dir / "s.pdf");
    ASSERT_EQ(pdf.rfind("%PDF-1.", 0), 0u);
    EXPECT_EQ(pdf.substr(pdf.size() - 6), "%%EOF\n");
    // The cross-reference table points at each object ("N 0 obj"), as a reader needs it to.
    const auto startxref = pdf.rfind("startxref\n");
    ASSERT_NE(startxref, std::string::npos);
    const std::size_t xref = std::stoul(pdf.substr(startxref + 10));
    ASSERT_EQ(pdf.compare(xref, 5, "xref\n"), 0);
    std::istringstream table(pdf.substr(xref + 5));
    int first = 0, count = 0;
    table >> first >> count;
    ASSERT_GE(count, 5);
    for (int n = 0; n < count; ++n) {
        std::string offset, gen, kind;
        table >> offset >> gen >> kind;
        if (n == 0) continue;
        EXPECT_EQ(pdf.compare(std::stoul(offset), std::to_string(n).size() + 6, std::to_string(n) + " 0 obj"), 0) << n;
    }
    // The page: 1004 px at 300 dpi = 240.96 pt wide (a 72 pt inch).
    EXPECT_NE(pdf.find("/MediaBox [0 0 240.96 240.96]"), std::string::npos);
    // One closed four-Bezier path per slab entry, plus the two species of the legend.
    std::size_t closes = 0;
    for (std::size_t at = pdf.find(" c\nh\n"); at != std::string::npos; at = pdf.find(" c\nh\n", at + 1)) ++closes;
    EXPECT_EQ(static_cast<long>(closes), drawn + 2);
    EXPECT_EQ(drawn, 11);
    EXPECT_GT(pdf.size(), 2000u);
}

TEST(RenderCli, SliceToAnUnknownExtensionIsOneLineExitTwoAndTheFileUntouched) {
    const fs::path dir = fresh("bad_ext");
    const std::string packing = (dir / "known.packing").string();
    packlab::write_packing(packing, known_packing());
    for (const char* name : {"slice.jpg", "slice.eps", "slice"}) {
        SCOPED_TRACE(name);
        const fs::path out = dir / name;
        { std::ofstream(out) << "keep me"; }
        EXPECT_EQ(run("render slice " + packing + " -o " + out.string(), dir), 2);
        const std::string err = slurp(dir / "stderr.txt");
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_NE(err.find(out.string()), std::string::npos) << err;
        EXPECT_NE(err.find("*.png, *.svg or *.pdf"), std::string::npos) << err;
        EXPECT_EQ(slurp(out), "keep me");
    }
    // A vector file that exists is left as it was when the slice cannot be drawn (empty slab).
    const fs::path svg = dir / "kept.svg";
    { std::ofstream(svg) << "old"; }
    EXPECT_EQ(run("render slice " + packing + " --at 0.0 --thickness 0.1 -o " + svg.string(), dir), 2);
    EXPECT_EQ(slurp(svg), "old");
    // render panel stays PNG and says so.
    EXPECT_EQ(run("render panel " + packing + " " + packing + " -o " + (dir / "p.svg").string(), dir), 2);
    EXPECT_NE(slurp(dir / "stderr.txt").find("name it *.png"), std::string::npos);
}
