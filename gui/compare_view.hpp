// Two or more packings side by side (Fig. 1 to 4 of the paper): their slices in one row of panels
// with the same slab, drawn as soon as packings are open and ticked, and one metric series of each
// overlaid in one chart, a colour per packing. Packings are named by their folders (document_names).
#pragma once
#include <QWidget>
#include <memory>
#include <vector>

#include "packing_document.hpp"
#include "packlab/registry.hpp"
#include "packlab/render/slice_view.hpp"

class QComboBox;
class QLabel;
class QListWidget;

namespace packlab::gui {

class ChartWidget;
class VtkCanvas;

class CompareView : public QWidget {
    Q_OBJECT
public:
    CompareView(const Registry& registry, QWidget* parent = nullptr);
    // The documents that can be compared (every open one); keeps the checks of those still there
    // and ticks the new ones, whose slices the panels then show.
    void set_documents(const std::vector<std::shared_ptr<PackingDocument>>& docs);
    void set_checked(const std::vector<int>& indices);
    // Slab geometry and colouring for the panels (taken from the slice view).
    void set_slice_options(const render::SliceOptions& options);
    // Draws the panels and the overlaid curves of "metric/series" (or "metric": its headline
    // series, render::headline_series); a packing without that metric's
    // result gets it computed with default parameters first. Message under the views on failure.
    bool compare(const QString& metric_series);
    VtkCanvas* panels() const { return m_panels; }
    ChartWidget* chart() const { return m_chart; }
    QComboBox* series_box() const { return m_series; }
    QListWidget* list() const { return m_list; }

protected:
    void showEvent(QShowEvent* event) override;

private:
    std::vector<std::shared_ptr<PackingDocument>> checked() const;
    // The slices of the ticked packings, one panel each (white while none is ticked); drawn when
    // the tab shows, as a hidden canvas need not be kept up to date.
    void refresh_panels();
    std::string name_of(const PackingDocument* doc) const;

    const Registry& m_registry;
    std::vector<std::shared_ptr<PackingDocument>> m_docs;
    std::vector<std::string> m_names;  // document_names(m_docs)
    bool m_panels_stale = true;
    render::SliceOptions m_slice;
    QListWidget* m_list;
    QComboBox* m_series;
    QLabel* m_message;
    VtkCanvas* m_panels;
    ChartWidget* m_chart;
};

}  // namespace packlab::gui
