// A chart of Result series (core/render chart): data points, fitted curves and their parameters in
// the legend; several packings' curves overlaid in one chart.
#pragma once
#include <QWidget>
#include <vtkSmartPointer.h>

#include "packlab/render/chart.hpp"

class QLabel;
class vtkChartXY;
class vtkContextView;

namespace packlab::gui {

class VtkCanvas;

class ChartWidget : public QWidget {
    Q_OBJECT
public:
    explicit ChartWidget(QWidget* parent = nullptr);
    // Replaces the chart; a UserError (no points) clears it and shows the message instead. Every
    // chart of the window gets one style: the text size of the window's font (not of the pane's
    // height), and the legend as a wrapped list under the plot (legend()), never over the data
    // nor cut at the pane's edge.
    void show_curves(const std::vector<render::Curve>& curves, const render::ChartOptions& options);
    void clear(const QString& message = {});
    VtkCanvas* canvas() const { return m_canvas; }
    QLabel* legend() const { return m_legend; }
    // The chart drawn (nullptr when none is).
    vtkChartXY* chart() const;
    // The text size in pixels charts here are drawn with.
    int font_pixels() const;

private:
    VtkCanvas* m_canvas;
    QLabel* m_legend;
    QLabel* m_message;
    vtkSmartPointer<vtkContextView> m_view;
};

}  // namespace packlab::gui
