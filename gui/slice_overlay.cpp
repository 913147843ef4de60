#include "slice_overlay.hpp"

#include <vtkActor2D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>

#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"

namespace packlab::gui {

namespace {
constexpr int margin = 14;      // px from the view's bottom-left corner
constexpr int axis_length = 36; // px, each in-plane axis arrow
constexpr int font_size = 13;

vtkSmartPointer<vtkActor2D> actor_of(vtkPolyData* data, const render::Rgb& color, float width) {
    vtkNew<vtkPolyDataMapper2D> mapper;  // no transform coordinate: points are viewport pixels
    mapper->SetInputData(data);
    auto actor = vtkSmartPointer<vtkActor2D>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(color[0], color[1], color[2]);
    actor->GetProperty()->SetLineWidth(width);
    return actor;
}

vtkSmartPointer<vtkTextActor> label_of(const render::Rgb& color, double scale) {
    auto t = vtkSmartPointer<vtkTextActor>::New();
    t->GetTextProperty()->SetFontSize(static_cast<int>(std::lround(font_size * scale)));
    t->GetTextProperty()->SetColor(color[0], color[1], color[2]);
    t->GetTextProperty()->SetVerticalJustificationToCentered();
    t->GetPositionCoordinate()->SetCoordinateSystemToViewport();
    return t;
}
}  // namespace

SliceOverlay::~SliceOverlay() {
    if (m_renderer && m_callback) m_renderer->RemoveObserver(m_tag);
}

void SliceOverlay::attach(vtkRenderer* renderer, double reference_radius, int axis, double scale) {
    if (m_renderer && m_callback) m_renderer->RemoveObserver(m_tag);
    m_renderer = renderer;
    m_reference_radius = reference_radius;
    m_scale = scale > 0.0 ? scale : 1.0;
    const render::Rgb fg = render::foreground_color();
    m_backing = vtkSmartPointer<vtkPolyData>::New();
    m_lines = vtkSmartPointer<vtkPolyData>::New();
    renderer->AddActor2D(actor_of(m_backing, {1.0, 1.0, 1.0}, 1.0f));
    renderer->AddActor2D(actor_of(m_lines, fg, static_cast<float>(3.0 * m_scale)));
    m_bar_label = label_of(fg, m_scale);
    m_u_label = label_of(fg, m_scale);
    m_v_label = label_of(fg, m_scale);
    static const char* names[3] = {"x", "y", "z"};
    m_axes = QStringList{names[(axis + 1) % 3], names[(axis + 2) % 3]};  // as render::SlabParticle's u, v
    m_u_label->SetInput(names[(axis + 1) % 3]);
    m_v_label->SetInput(names[(axis + 2) % 3]);
    for (vtkTextActor* t : {m_bar_label.Get(), m_u_label.Get(), m_v_label.Get()}) renderer->AddActor2D(t);
    m_callback = vtkSmartPointer<vtkCallbackCommand>::New();
    m_callback->SetCallback(&SliceOverlay::before_render);
    m_callback->SetClientData(this);
    m_tag = renderer->AddObserver(vtkCommand::StartEvent, m_callback);
    update();
}

void SliceOverlay::before_render(vtkObject*, unsigned long, void* self, void*) { static_cast<SliceOverlay*>(self)->update(); }

void SliceOverlay::update() {
    if (!m_renderer) return;
    const int* size = m_renderer->GetSize();
    const double scale = m_renderer->GetActiveCamera()->GetParallelScale();
    if (size[0] <= 0 || size[1] <= 0 || !(scale > 0.0)) return;
    // A parallel camera shows 2 x ParallelScale metres over the viewport's height.
    const double px_per_m = size[1] / (2.0 * scale);
    const render::ScaleBar bar = render::scale_bar_for(m_reference_radius, size[0] / px_per_m);
    m_text = QString::fromStdString(bar.text);
    auto px = [this](double v) { return static_cast<int>(std::lround(v * m_scale)); };
    const int axis_len = px(axis_length);
    m_x0 = px(margin + 6);
    m_x1 = m_x0 + std::max(1, static_cast<int>(std::lround(bar.length * px_per_m)));
    m_y = px(margin + 8);
    m_bar_label->SetInput(bar.text.c_str());
    m_bar_label->SetPosition(m_x1 + px(8), m_y);
    double box[4];
    m_bar_label->GetBoundingBox(m_renderer, box);
    const int text_width = static_cast<int>(box[1] - box[0]);
    // The axes: u to the right, v up, from one corner above the bar.
    const int ax = m_x0, ay = m_y + px(20);
    m_u_label->SetPosition(ax + axis_len + px(5), ay);
    m_v_label->SetPosition(ax - px(3), ay + axis_len + px(9));

    vtkNew<vtkPoints> pts;
    vtkNew<vtkCellArray> lines;
    auto line = [&](double x0, double y0, double x1, double y1) {
        const vtkIdType a = pts->InsertNextPoint(x0, y0, 0.0), b = pts->InsertNextPoint(x1, y1, 0.0);
        const vtkIdType ids[2] = {a, b};
        lines->InsertNextCell(2, ids);
    };
    const int head = px(6), wing = px(4);
    line(m_x0, m_y, m_x1, m_y);
    line(ax, ay, ax + axis_len, ay);
    line(ax + axis_len - head, ay - wing, ax + axis_len, ay);
    line(ax + axis_len - head, ay + wing, ax + axis_len, ay);
    line(ax, ay, ax, ay + axis_len);
    line(ax - wing, ay + axis_len - head, ax, ay + axis_len);
    line(ax + wing, ay + axis_len - head, ax, ay + axis_len);
    m_lines->SetPoints(pts);
    m_lines->SetLines(lines);

    vtkNew<vtkPoints> bpts;
    vtkNew<vtkCellArray> polys;
    const double x0 = px(margin - 6), y0 = px(margin - 6),
                 x1 = std::max(m_x1 + px(8) + text_width, ax + axis_len + px(16)) + px(6), y1 = ay + axis_len + px(20);
    const vtkIdType ids[4] = {bpts->InsertNextPoint(x0, y0, 0), bpts->InsertNextPoint(x1, y0, 0),
                              bpts->InsertNextPoint(x1, y1, 0), bpts->InsertNextPoint(x0, y1, 0)};
    polys->InsertNextCell(4, ids);
    m_backing->SetPoints(bpts);
    m_backing->SetPolys(polys);
}

void SliceOverlay::append_to(render::Figure& figure) const {
    if (!m_renderer || !m_backing || !m_lines) return;
    const render::Rgb fg = render::foreground_color();
    figure.begin_group("overlay");
    if (vtkPoints* b = m_backing->GetPoints(); b && b->GetNumberOfPoints() == 4) {
        double p0[3], p2[3];
        b->GetPoint(0, p0);
        b->GetPoint(2, p2);
        figure.rect(p0[0], p0[1], p2[0], p2[1], render::Rgb{1.0, 1.0, 1.0});
    }
    vtkPoints* pts = m_lines->GetPoints();
    vtkCellArray* lines = m_lines->GetLines();
    if (pts && lines) {
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        for (lines->InitTraversal(); lines->GetNextCell(n, ids);) {
            std::vector<double> xy;
            for (vtkIdType k = 0; k < n; ++k) {
                double p[3];
                pts->GetPoint(ids[k], p);
                xy.push_back(p[0]);
                xy.push_back(p[1]);
            }
            figure.line(xy, fg, 3.0 * m_scale);
        }
    }
    for (vtkTextActor* t : {m_bar_label.Get(), m_u_label.Get(), m_v_label.Get()}) {
        const double* at = t->GetPosition();
        figure.text(t->GetInput() ? t->GetInput() : "", at[0], at[1], t->GetTextProperty()->GetFontSize(), 0, fg);
    }
    figure.end_group();
}

}  // namespace packlab::gui
