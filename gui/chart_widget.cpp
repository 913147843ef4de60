#include "chart_widget.hpp"

#include <QFontInfo>
#include <QLabel>
#include <QVBoxLayout>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>

#include "packlab/error.hpp"
#include "packlab/render/style.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {

QString html_color(const render::Rgb& c) {
    const auto channel = [](double v) { return std::clamp(static_cast<int>(std::lround(255.0 * v)), 0, 255); };
    return QString("#%1%2%3")
        .arg(channel(c[0]), 2, 16, QChar('0'))
        .arg(channel(c[1]), 2, 16, QChar('0'))
        .arg(channel(c[2]), 2, 16, QChar('0'));
}

// One entry per labelled curve: a symbol as the chart draws it (marker, line, dashed line on the
// right axis) in the curve's colour, then its label.
QString legend_html(const std::vector<render::Curve>& curves) {
    QStringList entries;
    for (const auto& c : curves) {
        if (c.label.empty()) continue;
        const QString symbol = c.points && c.line ? QString::fromUtf8("\u25CF\u2014")
                               : c.points         ? QString::fromUtf8("\u25CF")
                               : c.right_axis     ? QString::fromUtf8("- -")
                                                  : QString::fromUtf8("\u2014\u2014");
        entries << QString("<span style=\"color:%1\"><b>%2</b></span>&nbsp;%3")
                       .arg(html_color(render::palette_color(c.color)), symbol,
                            QString::fromStdString(c.label).toHtmlEscaped());
    }
    // Entries flow and wrap as words do, so a narrow pane stacks them instead of cutting them.
    return entries.join(QString::fromUtf8(" &nbsp;&nbsp; "));
}

}  // namespace

ChartWidget::ChartWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_canvas = new VtkCanvas(this);
    m_view = vtkSmartPointer<vtkContextView>::New();
    m_view->SetRenderWindow(m_canvas->render_window());
    const render::Rgb bg = render::background_color();
    m_view->GetRenderer()->SetBackground(bg[0], bg[1], bg[2]);
    layout->addWidget(m_canvas, 1);
    m_legend = new QLabel(this);
    m_legend->setObjectName("chart_legend");
    m_legend->setWordWrap(true);
    m_legend->setTextFormat(Qt::RichText);
    m_legend->hide();
    layout->addWidget(m_legend);
    m_message = new QLabel(this);
    m_message->setWordWrap(true);
    layout->addWidget(m_message);
}

int ChartWidget::font_pixels() const {
    // The window's own text size (Qt's default font, 12-13 px at 96 dpi), in device pixels.
    return static_cast<int>(std::lround(std::max(12, QFontInfo(font()).pixelSize()) * devicePixelRatioF()));
}

vtkChartXY* ChartWidget::chart() const {
    vtkContextScene* scene = m_view->GetScene();
    return scene->GetNumberOfItems() > 0 ? vtkChartXY::SafeDownCast(scene->GetItem(0)) : nullptr;
}

void ChartWidget::show_curves(const std::vector<render::Curve>& curves, const render::ChartOptions& options) {
    m_view->GetScene()->ClearItems();
    render::ChartOptions o = options;
    o.font_size = (font_pixels() * 6 + 4) / 5;  // axis numbers (5/6 of it) as large as the window's text
    const bool legend = o.legend;
    o.legend = false;  // drawn by Qt under the plot (legend_html)
    try {
        render::add_chart(m_view, curves, o);
        m_message->clear();
        const QString entries = legend ? legend_html(curves) : QString();
        m_legend->setText(entries);
        m_legend->setVisible(!entries.isEmpty());
    } catch (const UserError& e) {
        m_view->GetScene()->ClearItems();
        m_legend->hide();
        m_message->setText(QString::fromStdString(e.what()));
    }
    m_canvas->redraw();
}

void ChartWidget::clear(const QString& message) {
    m_view->GetScene()->ClearItems();
    m_legend->hide();
    m_message->setText(message);
    m_canvas->redraw();
}

}  // namespace packlab::gui
