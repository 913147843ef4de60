// A chart of Result series (core/render chart): data points, fitted curves and their parameters in
// the legend; several packings' curves overlaid in one chart.
#pragma once
#include <QWidget>
#include <vtkSmartPointer.h>

#include "packlab/render/chart.hpp"

class QLabel;
class vtkContextView;

namespace packlab::gui {

class VtkCanvas;

class ChartWidget : public QWidget {
    Q_OBJECT
public:
    explicit ChartWidget(QWidget* parent = nullptr);
    // Replaces the chart; a UserError (no points) clears it and shows the message instead.
    void show_curves(const std::vector<render::Curve>& curves, const render::ChartOptions& options);
    void clear(const QString& message = {});
    VtkCanvas* canvas() const { return m_canvas; }

private:
    VtkCanvas* m_canvas;
    QLabel* m_message;
    vtkSmartPointer<vtkContextView> m_view;
};

}  // namespace packlab::gui
