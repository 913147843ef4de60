// Slice view, panels: geometry of the slab and its VTK pipeline.
#include "packlab/render/slice_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <set>

#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "detail.hpp"
#include "packlab/error.hpp"

namespace packlab::render {

namespace detail {

void check_coloring(const std::string& what, const Frame& frame, const std::string& color_by,
                    const std::vector<double>& values, const std::string& colormap) {
    if (color_by == "species") return;
    if (color_by.empty())
        throw UserError(fmt::format("{}: color_by is empty: allowed 'species' or the name of a per-particle value", what));
    if (values.size() != frame.size())
        throw UserError(fmt::format("{}: colouring by '{}' needs one value per particle: got {} values for {} particles",
                                    what, color_by, values.size(), frame.size()));
    (void)colormap_color(colormap, 0.0);  // UserError for an unknown map
}

std::pair<double, double> value_range(const std::vector<double>& values) {
    double lo = INFINITY, hi = -INFINITY;
    for (double v : values)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!(lo <= hi)) return {0.0, 1.0};
    if (hi - lo <= 1e-12 * std::max(std::abs(lo), std::abs(hi))) {
        const double pad = lo == 0.0 ? 0.5 : 0.5 * std::abs(lo) * 1e-3 + 1e-300;
        return {lo - pad, hi + pad};
    }
    return {lo, hi};
}

Rgb particle_color(const Frame& frame, std::size_t i, const std::string& color_by, const std::vector<double>& values,
                   const std::string& colormap, double lo, double hi) {
    if (color_by == "species") return palette_color(i < frame.species.size() ? frame.species[i] : 0);
    const double v = values[i];
    if (!std::isfinite(v)) return {0.6, 0.6, 0.6};
    return colormap_color(colormap, (v - lo) / (hi - lo));
}

vtkSmartPointer<vtkLookupTable> make_lut(const std::string& colormap, double lo, double hi) {
    auto lut = vtkSmartPointer<vtkLookupTable>::New();
    const int n = 256;
    lut->SetNumberOfTableValues(n);
    lut->SetTableRange(lo, hi);
    for (int k = 0; k < n; ++k) {
        const Rgb c = colormap_color(colormap, k / double(n - 1));
        lut->SetTableValue(k, c[0], c[1], c[2], 1.0);
    }
    return lut;
}

ColorBarScale color_bar_scale(const std::string& colormap, const std::vector<double>& values, double lo, double hi) {
    bool integers = true, single = true;
    double first = NAN;
    for (double v : values) {
        if (!std::isfinite(v)) continue;
        integers = integers && v == std::round(v);
        if (std::isnan(first)) first = v;
        single = single && v == first;
    }
    ColorBarScale s;
    if (!std::isnan(first) && single) {
        // One value: one colour (the map's middle, where particle_color puts it) and its label,
        // not five labels that differ in the last digit of value_range's padding.
        s.table = {colormap_color(colormap, 0.5)};
        s.table_lo = lo, s.table_hi = hi;
        s.labels = {first};
        s.label_format = "%-#6.3g";
    } else if (!std::isnan(first) && integers && hi - lo >= 1.0 && hi - lo <= 20.0) {
        // One colour per integer, centred on it: particle_color's (v - lo) / (hi - lo) at v = lo + k
        // is the table's k / (n - 1), so the bar and the particles agree.
        const int n = static_cast<int>(std::lround(hi - lo)) + 1;
        for (int k = 0; k < n; ++k) s.table.push_back(colormap_color(colormap, k / double(n - 1)));
        s.table_lo = lo - 0.5, s.table_hi = hi + 0.5;
        const int every = n > 11 ? 2 : 1;
        for (int k = 0; k < n; k += every) s.labels.push_back(lo + k);
        s.label_format = "%.0f";
    } else {
        const int n = 256;
        for (int k = 0; k < n; ++k) s.table.push_back(colormap_color(colormap, k / double(n - 1)));
        s.table_lo = lo, s.table_hi = hi;
        s.label_format = "%-#6.3g";
    }
    return s;
}

void set_color_bar_scale(vtkScalarBarActor* bar, const std::string& colormap, const std::vector<double>& values,
                         double lo, double hi) {
    const ColorBarScale s = color_bar_scale(colormap, values, lo, hi);
    auto lut = vtkSmartPointer<vtkLookupTable>::New();
    lut->SetNumberOfTableValues(static_cast<vtkIdType>(s.table.size()));
    lut->SetTableRange(s.table_lo, s.table_hi);
    for (std::size_t k = 0; k < s.table.size(); ++k)
        lut->SetTableValue(static_cast<vtkIdType>(k), s.table[k][0], s.table[k][1], s.table[k][2], 1.0);
    bar->SetLookupTable(lut);
    bar->SetLabelFormat(s.label_format.c_str());
    if (s.labels.empty()) {
        bar->SetNumberOfLabels(5);
        return;
    }
    vtkNew<vtkDoubleArray> labels;
    for (double v : s.labels) labels->InsertNextValue(v);
    bar->SetUseCustomLabels(true);
    bar->SetCustomLabels(labels);
}

std::string format_color_bar_label(const std::string& format, double value) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format.c_str(), value);
    std::string s = buf;
    const auto b = s.find_first_not_of(' '), e = s.find_last_not_of(' ');
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::vector<int> species_present(const Frame& frame) {
    std::set<int> s(frame.species.begin(), frame.species.end());
    if (s.empty() && frame.size() > 0) s.insert(0);
    return {s.begin(), s.end()};
}

std::string species_name(const Frame& frame, int s) {
    if (s >= 0 && static_cast<std::size_t>(s) < frame.species_names.size() && !frame.species_names[s].empty())
        return frame.species_names[s];
    return fmt::format("species {}", s);
}

void style_text(vtkTextProperty* p, int font_size, bool bold) {
    const Rgb fg = foreground_color();
    p->SetFontFamilyToArial();
    p->SetFontSize(font_size);
    p->SetColor(fg[0], fg[1], fg[2]);
    p->SetBold(bold);
    p->SetItalic(false);
    p->SetShadow(false);
}

std::pair<int, int> viewport_pixels(vtkRenderer* renderer) {
    vtkRenderWindow* w = renderer->GetRenderWindow();
    if (!w) return {0, 0};
    const int* size = w->GetSize();
    double vp[4];
    renderer->GetViewport(vp);
    return {static_cast<int>(std::lround((vp[2] - vp[0]) * size[0])),
            static_cast<int>(std::lround((vp[3] - vp[1]) * size[1]))};
}

// Coloured by species, every species present is named, one too (a finished VEM packing has only
// "structural"), as in the 3D view (view3d.cpp): a colour is never left unexplained.
bool slice_has_legend(const Frame& frame, const SliceOptions& o) {
    return o.color_by == "species" && !species_present(frame).empty();
}

Margins slice_margins(const Frame& frame, const SliceOptions& o) {
    Margins m{0.05, 0.05, 0.05, 0.05};
    if (!o.title.empty()) m.top = 0.12;
    if (o.scale_bar) m.bottom = 0.12;
    if ((o.color_by != "species" && o.color_bar) || slice_has_legend(frame, o)) m.right = 0.34;
    return m;
}

vtkSmartPointer<vtkActor> sphere_actor(vtkPoints* points, vtkFloatArray* radius, vtkUnsignedCharArray* colors,
                                       vtkCellArray* verts) {
    vtkNew<vtkPolyData> data;
    data->SetPoints(points);
    data->SetVerts(verts);
    data->GetPointData()->AddArray(radius);
    data->GetPointData()->SetScalars(colors);
    vtkNew<vtkOpenGLSphereMapper> mapper;
    mapper->SetInputData(data);
    mapper->SetScaleArray(radius->GetName());
    mapper->SetColorModeToDirectScalars();
    mapper->ScalarVisibilityOn();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    return actor;
}

}  // namespace detail

namespace {

void check_options(const Frame& frame, const SliceOptions& o) {
    if (!(frame.box_edge > 0.0) || !std::isfinite(frame.box_edge))
        throw UserError(fmt::format("slice: the box edge {} is not a positive number", frame.box_edge));
    if (!(frame.reference_radius > 0.0) || !std::isfinite(frame.reference_radius))
        throw UserError(fmt::format("slice: the reference radius r_S = {} is not a positive number", frame.reference_radius));
    if (o.axis < 0 || o.axis > 2)
        throw UserError(fmt::format("slice: axis = {} is out of range: allowed 0 (x), 1 (y), 2 (z)", o.axis));
    if (!(o.at >= 0.0 && o.at <= 1.0))
        throw UserError(fmt::format("slice: at = {} is out of range: allowed 0 <= at <= 1 (fraction of the box edge)", o.at));
    if (!(o.thickness > 0.0) || !std::isfinite(o.thickness))
        throw UserError(fmt::format("slice: thickness = {} is out of range: allowed thickness > 0 (particle diameters)",
                                    o.thickness));
    detail::check_coloring("slice", frame, o.color_by, o.values, o.colormap);
}

// Depths along the normal (the camera looks down -w from +w): particles |w| < L, the outline of a
// picked particle 1.1 L, the mask over the periodic images outside the face 1.2 L, overlays 1.3 L.
constexpr double outline_depth = 1.1, mask_depth = 1.2, overlay_depth = 1.3;

using detail::Margins;
bool has_legend(const Frame& frame, const SliceOptions& o) { return detail::slice_has_legend(frame, o); }
Margins margins(const Frame& frame, const SliceOptions& o) { return detail::slice_margins(frame, o); }

double coord(const Frame& f, int axis, std::size_t i) { return axis == 0 ? f.x[i] : axis == 1 ? f.y[i] : f.z[i]; }

// Largest of {1, 2, 5} x 10^k not above x (> 0).
double nice_below(double x) {
    const double e = std::pow(10.0, std::floor(std::log10(x)));
    const double m = x / e;
    return (m >= 5.0 ? 5.0 : m >= 2.0 ? 2.0 : 1.0) * e;
}

std::string format_number(double v) {
    std::string s = fmt::format("{:.3g}", v);
    return s;
}

vtkSmartPointer<vtkActor> flat_actor(vtkPolyData* data, const Rgb& color, double line_width = 1.0) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(data);
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->LightingOff();
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetLineWidth(static_cast<float>(line_width));
    return actor;
}

// Axis-aligned rectangle [u0, u1] x [v0, v1] at depth w as a polygon.
void add_rect(vtkPoints* pts, vtkCellArray* polys, double u0, double u1, double v0, double v1, double w) {
    const vtkIdType b = pts->GetNumberOfPoints();
    pts->InsertNextPoint(u0, v0, w);
    pts->InsertNextPoint(u1, v0, w);
    pts->InsertNextPoint(u1, v1, w);
    pts->InsertNextPoint(u0, v1, w);
    const vtkIdType ids[4] = {b, b + 1, b + 2, b + 3};
    polys->InsertNextCell(4, ids);
}

void add_circle(vtkPoints* pts, vtkCellArray* polys, vtkCellArray* lines, double u, double v, double r, double w,
                int segments) {
    const vtkIdType b = pts->GetNumberOfPoints();
    for (int k = 0; k < segments; ++k) {
        const double t = 2.0 * M_PI * k / segments;
        pts->InsertNextPoint(u + r * std::cos(t), v + r * std::sin(t), w);
    }
    std::vector<vtkIdType> ids(segments + 1);
    for (int k = 0; k < segments; ++k) ids[k] = b + k;
    ids[segments] = b;
    if (polys) polys->InsertNextCell(segments, ids.data());
    if (lines) lines->InsertNextCell(segments + 1, ids.data());
}

}  // namespace

std::string format_length(double metres) {
    struct Unit {
        double scale;
        const char* name;
    };
    static const Unit units[] = {{1.0, "m"}, {1e-3, "mm"}, {1e-6, "um"}, {1e-9, "nm"}};
    const double a = std::abs(metres);
    for (const auto& u : units)
        if (a >= u.scale * (1.0 - 1e-9)) return fmt::format("{} {}", format_number(metres / u.scale), u.name);
    return fmt::format("{:.3g} m", metres);
}

std::vector<SlabParticle> particles_in_slab(const Frame& frame, const SliceOptions& o) {
    check_options(frame, o);
    const double L = frame.box_edge;
    const double half = 0.5 * o.thickness * 2.0 * frame.reference_radius;
    const double centre = o.at * L;
    const int ua = (o.axis + 1) % 3, va = (o.axis + 2) % 3;
    std::vector<SlabParticle> out;
    for (std::size_t i = 0; i < frame.size(); ++i) {
        const double r = frame.radius[i];
        double w = coord(frame, o.axis, i) - centre;
        w -= L * std::round(w / L);
        const double aw = std::abs(w);
        if (!(aw < half + r)) continue;
        const double drawn =
            o.style == SliceOptions::Style::spheres || aw <= half ? r : std::sqrt(r * r - (aw - half) * (aw - half));
        const double u0 = coord(frame, ua, i), v0 = coord(frame, va, i);
        for (double du : {-L, 0.0, L}) {
            const double u = u0 + du;
            if (!(u + drawn > 0.0 && u - drawn < L)) continue;
            for (double dv : {-L, 0.0, L}) {
                const double v = v0 + dv;
                if (!(v + drawn > 0.0 && v - drawn < L)) continue;
                out.push_back({i, u, v, w, drawn});
            }
        }
    }
    return out;
}

SliceRect slice_rect(const Frame& frame, const SliceOptions& o, double aspect) {
    const double L = frame.box_edge;
    const Margins m = margins(frame, o);
    double u0 = -m.left * L, u1 = (1.0 + m.right) * L, v0 = -m.bottom * L, v1 = (1.0 + m.top) * L;
    if (!(aspect > 0.0) || !std::isfinite(aspect)) aspect = 1.0;
    const double w = u1 - u0, h = v1 - v0;
    if (w / h < aspect) {
        const double extra = 0.5 * (h * aspect - w);
        u0 -= extra, u1 += extra;
    } else {
        const double extra = 0.5 * (w / aspect - h);
        v0 -= extra, v1 += extra;
    }
    return {u0, u1, v0, v1};
}

std::vector<SlabParticle> particles_in_drawn_slab(const Frame& frame, const SliceOptions& o) {
    std::vector<SlabParticle> slab = particles_in_slab(frame, o);
    const char* axis_name[] = {"x", "y", "z"};
    if (slab.empty())
        throw UserError(fmt::format("slice: the slab {} = {} L, {} d_S thick, holds no particle (of {})",
                                    axis_name[o.axis], o.at, o.thickness, frame.size()));
    return slab;
}

std::size_t add_slice(vtkRenderer* renderer, const Frame& frame, const SliceOptions& o) {
    if (!renderer) throw UserError("slice: no renderer");
    const std::vector<SlabParticle> slab = particles_in_drawn_slab(frame, o);
    const double L = frame.box_edge;
    const bool by_species = o.color_by == "species";
    const auto [lo, hi] = by_species ? std::pair{0.0, 1.0} : detail::value_range(o.values);

    const auto [px_w, px_h] = detail::viewport_pixels(renderer);
    const double aspect = px_w > 0 && px_h > 0 ? double(px_w) / px_h : 1.0;
    const SliceRect rect = slice_rect(frame, o, aspect);
    const double px_per_m = px_h > 0 ? px_h / (rect.v_max - rect.v_min) : 0.0;
    const int font = detail::overlay_font_px(px_h);

    const Rgb bg = background_color(), fg = foreground_color();
    renderer->SetBackground(bg[0], bg[1], bg[2]);

    const double w_mask = mask_depth * L, w_over = overlay_depth * L;

    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetNumberOfComponents(3);
    colors->SetName("colors");
    colors->SetNumberOfTuples(static_cast<vtkIdType>(slab.size()));
    for (std::size_t k = 0; k < slab.size(); ++k) {
        const Rgb c = detail::particle_color(frame, slab[k].index, o.color_by, o.values, o.colormap, lo, hi);
        const unsigned char rgb[3] = {static_cast<unsigned char>(std::lround(255.0 * c[0])),
                                      static_cast<unsigned char>(std::lround(255.0 * c[1])),
                                      static_cast<unsigned char>(std::lround(255.0 * c[2]))};
        colors->SetTypedTuple(static_cast<vtkIdType>(k), rgb);
    }

    if (o.style == SliceOptions::Style::spheres) {
        vtkNew<vtkPoints> pts;
        pts->SetNumberOfPoints(static_cast<vtkIdType>(slab.size()));
        vtkNew<vtkFloatArray> radius;  // float: a double array gives garbage radii (RENDERING.md)
        radius->SetName("radius");
        radius->SetNumberOfTuples(static_cast<vtkIdType>(slab.size()));
        vtkNew<vtkCellArray> verts;
        for (std::size_t k = 0; k < slab.size(); ++k) {
            pts->SetPoint(static_cast<vtkIdType>(k), slab[k].u, slab[k].v, slab[k].w);
            radius->SetValue(static_cast<vtkIdType>(k), static_cast<float>(slab[k].radius));
            const vtkIdType id = static_cast<vtkIdType>(k);
            verts->InsertNextCell(1, &id);
        }
        const auto actor = detail::sphere_actor(pts, radius, colors, verts);
        actor->GetProperty()->SetAmbient(0.0);
        actor->GetProperty()->SetDiffuse(1.0);
        actor->GetProperty()->SetSpecular(0.0);
        renderer->AddActor(actor);
    } else {
        // Flat disks with a thin dark rim, at their depth so the nearer one covers the farther.
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> polys;
        vtkNew<vtkPoints> rim_pts;
        vtkNew<vtkCellArray> rims;
        for (std::size_t k = 0; k < slab.size(); ++k) {
            const double rpx = slab[k].radius * px_per_m;
            const int segments = px_per_m > 0 ? std::clamp(static_cast<int>(rpx * 1.5), 12, 64) : 40;
            add_circle(pts, polys, nullptr, slab[k].u, slab[k].v, slab[k].radius, slab[k].w, segments);
            add_circle(rim_pts, nullptr, rims, slab[k].u, slab[k].v, slab[k].radius, slab[k].w + 1e-4 * L, segments);
        }
        vtkNew<vtkPolyData> data;
        data->SetPoints(pts);
        data->SetPolys(polys);
        data->GetCellData()->SetScalars(colors);
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputData(data);
        mapper->SetColorModeToDirectScalars();
        mapper->SetScalarModeToUseCellData();
        mapper->ScalarVisibilityOn();
        vtkNew<vtkActor> actor;
        actor->SetMapper(mapper);
        actor->GetProperty()->LightingOff();
        renderer->AddActor(actor);
        vtkNew<vtkPolyData> rim_data;
        rim_data->SetPoints(rim_pts);
        rim_data->SetLines(rims);
        renderer->AddActor(flat_actor(rim_data, {0.25, 0.25, 0.25}));
    }

    // Mask: covers everything outside the box face (images reaching beyond the edges).
    {
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> polys;
        const double big = 20.0 * L;
        add_rect(pts, polys, -big, 0.0, -big, L + big, w_mask);
        add_rect(pts, polys, L, L + big, -big, L + big, w_mask);
        add_rect(pts, polys, 0.0, L, -big, 0.0, w_mask);
        add_rect(pts, polys, 0.0, L, L, L + big, w_mask);
        vtkNew<vtkPolyData> data;
        data->SetPoints(pts);
        data->SetPolys(polys);
        renderer->AddActor(flat_actor(data, bg));
    }
    // Box face outline.
    {
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> lines;
        pts->InsertNextPoint(0.0, 0.0, w_over);
        pts->InsertNextPoint(L, 0.0, w_over);
        pts->InsertNextPoint(L, L, w_over);
        pts->InsertNextPoint(0.0, L, w_over);
        const vtkIdType ids[5] = {0, 1, 2, 3, 0};
        lines->InsertNextCell(5, ids);
        vtkNew<vtkPolyData> data;
        data->SetPoints(pts);
        data->SetLines(lines);
        renderer->AddActor(flat_actor(data, {0.45, 0.45, 0.45}));
    }
    auto world_text = [&](const std::string& text, double u, double v, int size, int hjust, bool bold = false) {
        vtkNew<vtkTextActor> t;
        t->SetInput(text.c_str());
        detail::style_text(t->GetTextProperty(), size, bold);
        t->GetTextProperty()->SetVerticalJustificationToCentered();
        if (hjust == 0) t->GetTextProperty()->SetJustificationToLeft();
        if (hjust == 1) t->GetTextProperty()->SetJustificationToCentered();
        if (hjust == 2) t->GetTextProperty()->SetJustificationToRight();
        t->GetPositionCoordinate()->SetCoordinateSystemToWorld();
        t->GetPositionCoordinate()->SetValue(u, v, w_over);
        renderer->AddActor2D(t);
    };
    const Margins m = margins(frame, o);
    if (!o.title.empty()) world_text(o.title, 0.5 * L, L + 0.5 * m.top * L, font + font / 4, 1, true);
    if (o.scale_bar) {
        const ScaleBar sb = scale_bar_for(frame.reference_radius, L);
        const double len = sb.length, vbar = -0.5 * m.bottom * L;
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> polys;
        add_rect(pts, polys, 0.0, len, vbar - 0.006 * L, vbar + 0.006 * L, w_over);
        vtkNew<vtkPolyData> data;
        data->SetPoints(pts);
        data->SetPolys(polys);
        renderer->AddActor(flat_actor(data, fg));
        world_text(sb.text, len + 0.03 * L, vbar, font, 0);
    }
    if (!by_species && o.color_bar) {
        vtkNew<vtkScalarBarActor> bar;
        detail::set_color_bar_scale(bar, o.colormap, o.values, lo, hi);
        bar->SetTitle(o.color_by.c_str());
        bar->SetOrientationToVertical();
        bar->UnconstrainedFontSizeOn();
        detail::style_text(bar->GetTitleTextProperty(), font);
        detail::style_text(bar->GetLabelTextProperty(), font * 4 / 5);
        const double du = rect.u_max - rect.u_min, dv = rect.v_max - rect.v_min;
        bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
        bar->GetPositionCoordinate()->SetValue((L * detail::SliceSide::color_bar_u - rect.u_min) / du, (0.0 - rect.v_min) / dv);
        bar->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
        bar->SetPosition2(detail::SliceSide::color_bar_box * L / du, L / dv);
        bar->SetBarRatio(detail::SliceSide::color_bar_ratio);
        renderer->AddActor2D(bar);
    } else if (has_legend(frame, o)) {
        vtkNew<vtkPoints> pts;
        vtkNew<vtkCellArray> polys;
        vtkNew<vtkUnsignedCharArray> cols;
        cols->SetNumberOfComponents(3);
        const auto present = detail::species_present(frame);
        double v = L - detail::SliceSide::legend_top_gap * L;
        for (int s : present) {
            add_circle(pts, polys, nullptr, L * detail::SliceSide::legend_marker_u, v,
                       detail::SliceSide::legend_marker_r * L, w_over, 32);
            const Rgb c = palette_color(s);
            cols->InsertNextTuple3(std::round(255 * c[0]), std::round(255 * c[1]), std::round(255 * c[2]));
            world_text(detail::species_name(frame, s), L * detail::SliceSide::legend_text_u, v, font, 0);
            v -= detail::SliceSide::legend_step * L;
        }
        vtkNew<vtkPolyData> data;
        data->SetPoints(pts);
        data->SetPolys(polys);
        data->GetCellData()->SetScalars(cols);
        vtkNew<vtkPolyDataMapper> mapper;
        mapper->SetInputData(data);
        mapper->SetColorModeToDirectScalars();
        mapper->SetScalarModeToUseCellData();
        vtkNew<vtkActor> actor;
        actor->SetMapper(mapper);
        actor->GetProperty()->LightingOff();
        renderer->AddActor(actor);
    }

    // Camera along -w, parallel projection framing the rectangle.
    vtkCamera* cam = renderer->GetActiveCamera();
    const double uc = 0.5 * (rect.u_min + rect.u_max), vc = 0.5 * (rect.v_min + rect.v_max);
    const double dist = 10.0 * L;
    cam->ParallelProjectionOn();
    cam->SetFocalPoint(uc, vc, 0.0);
    cam->SetPosition(uc, vc, dist);
    cam->SetViewUp(0.0, 1.0, 0.0);
    cam->SetParallelScale(0.5 * (rect.v_max - rect.v_min));
    cam->SetClippingRange(dist - 2.0 * L, dist + 2.0 * L);
    return slab.size();
}

long pick_in_slice(const Frame& frame, const SliceOptions& o, double u, double v) {
    const double L = frame.box_edge;
    if (!(u >= 0.0 && u <= L && v >= 0.0 && v <= L)) return -1;
    long best = -1;
    double best_top = -INFINITY;
    for (const SlabParticle& m : particles_in_slab(frame, o)) {
        const double d2 = (u - m.u) * (u - m.u) + (v - m.v) * (v - m.v);
        if (!(d2 <= m.radius * m.radius)) continue;
        const double top = o.style == SliceOptions::Style::spheres ? m.w + std::sqrt(m.radius * m.radius - d2) : m.w;
        if (top > best_top) best_top = top, best = static_cast<long>(m.index);
    }
    return best;
}

vtkSmartPointer<vtkActor> slice_outline(const Frame& frame, const SliceOptions& o, long index, const Rgb& color) {
    if (index < 0 || static_cast<std::size_t>(index) >= frame.size()) return nullptr;
    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> lines;
    for (const SlabParticle& m : particles_in_slab(frame, o))
        if (m.index == static_cast<std::size_t>(index))
            add_circle(pts, nullptr, lines, m.u, m.v, 1.15 * m.radius, outline_depth * frame.box_edge, 48);
    if (lines->GetNumberOfCells() == 0) return nullptr;
    vtkNew<vtkPolyData> data;
    data->SetPoints(pts);
    data->SetLines(lines);
    return flat_actor(data, color, 3.0);
}

ScaleBar scale_bar_for(double reference_radius, double span) {
    const double d_s = 2.0 * reference_radius;
    const double n = nice_below(0.25 * span / d_s);
    return {n, n * d_s, fmt::format("{} d_S = {}", format_number(n), format_length(n * d_s))};
}

std::vector<std::size_t> add_panel(vtkRenderWindow* window, const std::vector<PanelItem>& items) {
    if (!window) throw UserError("panel: no render window");
    if (items.empty()) throw UserError("panel: no slices to draw");
    std::vector<std::size_t> counts;
    const double n = static_cast<double>(items.size());
    for (std::size_t k = 0; k < items.size(); ++k) {
        vtkNew<vtkRenderer> r;
        r->SetViewport(static_cast<double>(k) / n, 0.0, static_cast<double>(k + 1) / n, 1.0);
        window->AddRenderer(r);
        SliceOptions o = items[k].options;
        if (!items[k].title.empty()) o.title = items[k].title;
        try {
            counts.push_back(add_slice(r, items[k].frame, o));
        } catch (const UserError& e) {
            throw UserError(fmt::format("panel {} of {}: {}", k + 1, items.size(), e.what()));
        }
    }
    return counts;
}

}  // namespace packlab::render
