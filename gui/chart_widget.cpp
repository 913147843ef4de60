#include "chart_widget.hpp"

#include <QLabel>
#include <QVBoxLayout>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>

#include "packlab/error.hpp"
#include "packlab/render/style.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

ChartWidget::ChartWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_canvas = new VtkCanvas(this);
    m_view = vtkSmartPointer<vtkContextView>::New();
    m_view->SetRenderWindow(m_canvas->render_window());
    const render::Rgb bg = render::background_color();
    m_view->GetRenderer()->SetBackground(bg[0], bg[1], bg[2]);
    layout->addWidget(m_canvas, 1);
    m_message = new QLabel(this);
    m_message->setWordWrap(true);
    layout->addWidget(m_message);
}

void ChartWidget::show_curves(const std::vector<render::Curve>& curves, const render::ChartOptions& options) {
    m_view->GetScene()->ClearItems();
    try {
        render::add_chart(m_view, curves, options);
        m_message->clear();
    } catch (const UserError& e) {
        m_view->GetScene()->ClearItems();
        m_message->setText(QString::fromStdString(e.what()));
    }
    m_canvas->redraw();
}

void ChartWidget::clear(const QString& message) {
    m_view->GetScene()->ClearItems();
    m_message->setText(message);
    m_canvas->redraw();
}

}  // namespace packlab::gui
