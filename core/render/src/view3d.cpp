// 3D view: imposter spheres of the whole packing and the box outline.
#include "packlab/render/view3d.hpp"

#include <cmath>
#include <fmt/format.h>

#include <vtkActor.h>
#include <vtkActorCollection.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkOutlineSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkProperty2D.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include "detail.hpp"
#include "packlab/error.hpp"

namespace packlab::render {

namespace {
// The imposter spheres of particles 0, stride, 2 stride, ... in their colours.
vtkSmartPointer<vtkActor> spheres(const Frame& frame, const View3DOptions& o, double lo, double hi, std::size_t stride) {
    const std::size_t n = (frame.size() + stride - 1) / stride;
    vtkNew<vtkPoints> pts;
    pts->SetNumberOfPoints(static_cast<vtkIdType>(n));
    vtkNew<vtkFloatArray> radius;
    radius->SetName("radius");
    radius->SetNumberOfTuples(static_cast<vtkIdType>(n));
    vtkNew<vtkUnsignedCharArray> colors;
    colors->SetNumberOfComponents(3);
    colors->SetName("colors");
    colors->SetNumberOfTuples(static_cast<vtkIdType>(n));
    vtkNew<vtkCellArray> verts;
    for (std::size_t k = 0; k < n; ++k) {
        const std::size_t i = k * stride;
        const vtkIdType id = static_cast<vtkIdType>(k);
        pts->SetPoint(id, frame.x[i], frame.y[i], frame.z[i]);
        radius->SetValue(id, static_cast<float>(frame.radius[i]));
        const Rgb c = detail::particle_color(frame, i, o.color_by, o.values, o.colormap, lo, hi);
        colors->SetTuple3(id, std::round(255 * c[0]), std::round(255 * c[1]), std::round(255 * c[2]));
        verts->InsertNextCell(1, &id);
    }
    auto actor = detail::sphere_actor(pts, radius, colors, verts);
    actor->GetProperty()->SetAmbient(0.1);
    actor->GetProperty()->SetDiffuse(0.9);
    actor->GetProperty()->SetSpecular(0.2);
    actor->GetProperty()->SetSpecularPower(30.0);
    return actor;
}

std::pair<double, double> color_range(const View3DOptions& o) {
    return o.color_by == "species" ? std::pair{0.0, 1.0} : detail::value_range(o.values);
}
}  // namespace

vtkActor* view3d_spheres(vtkRenderer* renderer) {
    if (!renderer || renderer->GetActors()->GetNumberOfItems() == 0) return nullptr;
    return vtkActor::SafeDownCast(renderer->GetActors()->GetItemAsObject(0));
}

vtkSmartPointer<vtkActor> view3d_coarse_spheres(const Frame& frame, const View3DOptions& o, std::size_t max_spheres) {
    if (max_spheres == 0 || frame.size() <= max_spheres) return nullptr;
    detail::check_coloring("view3d", frame, o.color_by, o.values, o.colormap);
    const auto [lo, hi] = color_range(o);
    return spheres(frame, o, lo, hi, (frame.size() + max_spheres - 1) / max_spheres);
}

std::size_t add_view3d(vtkRenderer* renderer, const Frame& frame, const View3DOptions& o) {
    if (!renderer) throw UserError("view3d: no renderer");
    if (frame.size() == 0) throw UserError("view3d: the packing has no particles");
    if (!(frame.box_edge > 0.0) || !std::isfinite(frame.box_edge))
        throw UserError(fmt::format("view3d: the box edge {} is not a positive number", frame.box_edge));
    detail::check_coloring("view3d", frame, o.color_by, o.values, o.colormap);
    const bool by_species = o.color_by == "species";
    const auto [lo, hi] = color_range(o);
    const double L = frame.box_edge;
    const std::size_t n = frame.size();

    renderer->AddActor(spheres(frame, o, lo, hi, 1));

    vtkNew<vtkOutlineSource> box;
    box->SetBounds(0.0, L, 0.0, L, 0.0, L);
    vtkNew<vtkPolyDataMapper> box_mapper;
    box_mapper->SetInputConnection(box->GetOutputPort());
    vtkNew<vtkActor> box_actor;
    box_actor->SetMapper(box_mapper);
    const Rgb fg = foreground_color(), bg = background_color();
    box_actor->GetProperty()->SetColor(fg[0], fg[1], fg[2]);
    box_actor->GetProperty()->LightingOff();
    box_actor->GetProperty()->SetLineWidth(1.5f);
    renderer->AddActor(box_actor);
    renderer->SetBackground(bg[0], bg[1], bg[2]);

    const auto [px_w, px_h] = detail::viewport_pixels(renderer);
    (void)px_w;
    const int font = detail::overlay_font_px(px_h);
    if (!o.title.empty()) {
        vtkNew<vtkTextActor> t;
        t->SetInput(o.title.c_str());
        detail::style_text(t->GetTextProperty(), font + font / 4, true);
        t->GetTextProperty()->SetJustificationToCentered();
        t->GetTextProperty()->SetVerticalJustificationToTop();
        t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
        t->GetPositionCoordinate()->SetValue(0.5, 0.97);
        renderer->AddActor2D(t);
    }
    // Text over the spheres sits on the background colour (nearly opaque), so that it reads over
    // particles of any colour.
    const auto on_background = [&](vtkTextProperty* p) {
        p->SetBackgroundColor(bg[0], bg[1], bg[2]);
        p->SetBackgroundOpacity(0.85);
    };
    if (by_species) {
        // The legend: each species' name in its own colour, top left; one species too (a
        // finished VEM packing has only "structural"), so the colour is always named.
        double y = 0.95;
        for (int sp : detail::species_present(frame)) {
            vtkNew<vtkTextActor> t;
            t->SetInput(detail::species_name(frame, sp).c_str());
            detail::style_text(t->GetTextProperty(), font, true);
            on_background(t->GetTextProperty());
            const Rgb c = palette_color(sp);
            t->GetTextProperty()->SetColor(c[0], c[1], c[2]);
            t->GetTextProperty()->SetVerticalJustificationToTop();
            t->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
            t->GetPositionCoordinate()->SetValue(0.02, y);
            renderer->AddActor2D(t);
            y -= 0.06;
        }
    }
    if (!by_species && o.color_bar) {
        vtkNew<vtkScalarBarActor> bar;
        detail::set_color_bar_scale(bar, o.colormap, o.values, lo, hi);
        bar->SetTitle(o.color_by.c_str());
        bar->UnconstrainedFontSizeOn();
        detail::style_text(bar->GetTitleTextProperty(), font);
        detail::style_text(bar->GetLabelTextProperty(), font * 4 / 5);
        // The title and labels on a panel of the background colour, not over the spheres.
        bar->DrawBackgroundOn();
        bar->GetBackgroundProperty()->SetColor(bg[0], bg[1], bg[2]);
        bar->GetBackgroundProperty()->SetOpacity(0.85);
        bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
        bar->GetPositionCoordinate()->SetValue(0.84, 0.1);
        bar->SetPosition2(0.14, 0.8);
        renderer->AddActor2D(bar);
    }

    vtkCamera* cam = renderer->GetActiveCamera();
    const double c = 0.5 * L;
    cam->SetFocalPoint(c, c, c);
    cam->SetPosition(c, c - 3.0 * L, c);  // looking along +y, z up
    cam->SetViewUp(0.0, 0.0, 1.0);
    cam->Azimuth(o.azimuth);
    cam->Elevation(o.elevation);
    cam->OrthogonalizeViewUp();
    cam->SetParallelProjection(o.parallel);
    renderer->ResetCamera();
    if (!o.parallel) cam->Zoom(1.15);
    return n;
}

}  // namespace packlab::render

namespace packlab::render {

long pick_particle(const Frame& frame, const double origin[3], const double direction[3]) {
    const double dd = direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2];
    if (!(dd > 0.0) || !std::isfinite(dd)) return -1;
    long best = -1;
    double best_t = 0.0;
    for (std::size_t i = 0; i < frame.size(); ++i) {
        // |o + t d - c|^2 = r^2  ->  dd t^2 + 2 b t + (|o - c|^2 - r^2) = 0 with b = d.(o - c).
        const double ox = origin[0] - frame.x[i], oy = origin[1] - frame.y[i], oz = origin[2] - frame.z[i];
        const double b = direction[0] * ox + direction[1] * oy + direction[2] * oz;
        const double c = ox * ox + oy * oy + oz * oz - frame.radius[i] * frame.radius[i];
        const double disc = b * b - dd * c;
        if (disc < 0.0) continue;
        const double root = std::sqrt(disc);
        double t = (-b - root) / dd;     // entry point
        if (t < 0.0) t = (-b + root) / dd;  // the origin is inside this sphere: its exit
        if (t < 0.0) continue;          // behind the origin
        if (best < 0 || t < best_t) {
            best = static_cast<long>(i);
            best_t = t;
        }
    }
    return best;
}

}  // namespace packlab::render
