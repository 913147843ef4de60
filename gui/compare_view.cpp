#include "compare_view.hpp"

#include <QApplication>
#include <QComboBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QSplitter>
#include <QVBoxLayout>
#include <fmt/format.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkRenderer.h>

#include <QShowEvent>
#include <filesystem>
#include <map>
#include <set>

#include "chart_widget.hpp"
#include "document_names.hpp"
#include "packlab/analysis.hpp"
#include "packlab/error.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/style.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace fs = std::filesystem;

CompareView::CompareView(const Registry& registry, QWidget* parent) : QWidget(parent), m_registry(registry) {
    auto* outer = new QHBoxLayout(this);
    auto* side = new QVBoxLayout;
    side->addWidget(new QLabel(tr("Packings to compare:"), this));
    m_list = new QListWidget(this);
    m_list->setObjectName("compare_list");
    side->addWidget(m_list, 1);
    side->addWidget(new QLabel(tr("Series:"), this));
    m_series = new QComboBox(this);
    m_series->setObjectName("compare_series");
    m_series->setEditable(false);
    // Before any result exists a metric's series are not known: a bare metric name compares its
    // headline series (render::headline_series), computed on demand.
    for (const ComponentInfo* c : registry.components())
        if (c->kind == ComponentKind::metric) m_series->addItem(QString::fromStdString(c->name));
    side->addWidget(m_series);
    auto* go = new QPushButton(tr("Compare"), this);
    go->setObjectName("compare_button");
    side->addWidget(go);
    m_message = new QLabel(this);
    m_message->setWordWrap(true);
    side->addWidget(m_message);
    outer->addLayout(side);
    auto* views = new QSplitter(Qt::Vertical, this);
    m_panels = new VtkCanvas(views);
    m_chart = new ChartWidget(views);
    views->addWidget(m_panels);
    views->addWidget(m_chart);
    outer->addWidget(views, 1);
    connect(go, &QPushButton::clicked, this, [this] { compare(m_series->currentText()); });
    connect(m_list, &QListWidget::itemChanged, this, [this] {
        m_panels_stale = true;
        refresh_panels();
    });
}

std::string CompareView::name_of(const PackingDocument* doc) const {
    for (std::size_t i = 0; i < m_docs.size() && i < m_names.size(); ++i)
        if (m_docs[i].get() == doc) return m_names[i];
    return doc->label;
}

void CompareView::showEvent(QShowEvent* event) {
    QWidget::showEvent(event);
    refresh_panels();
}

void CompareView::refresh_panels() {
    if (!m_panels_stale || !isVisible()) return;
    m_panels_stale = false;
    std::vector<render::PanelItem> items;
    for (const auto& d : checked()) {
        render::PanelItem item;
        item.frame = d->frame;
        item.options = m_slice;
        item.options.color_by = "species";  // per-packing values have per-packing ranges
        item.options.values.clear();
        item.title = name_of(d.get());
        items.push_back(std::move(item));
    }
    try {
        if (items.empty()) {
            const render::Rgb bg = render::background_color();
            m_panels->fresh_renderer()->SetBackground(bg[0], bg[1], bg[2]);
        } else {
            m_panels->remove_renderers();
            render::add_panel(m_panels->render_window(), items);
        }
    } catch (const std::exception& e) {
        m_message->setText(QString::fromStdString(e.what()));
    }
    m_panels->redraw();
}

void CompareView::set_documents(const std::vector<std::shared_ptr<PackingDocument>>& docs) {
    std::set<const PackingDocument*> was_checked;
    for (const auto& d : checked()) was_checked.insert(d.get());
    std::set<const PackingDocument*> was_listed;
    for (const auto& d : m_docs) was_listed.insert(d.get());
    m_docs = docs;
    m_names = document_names(m_docs);
    m_list->blockSignals(true);
    m_list->clear();
    std::set<std::string> series;
    for (std::size_t i = 0; i < m_docs.size(); ++i) {
        const auto& d = m_docs[i];
        auto* item = new QListWidgetItem(QString::fromStdString(m_names[i]), m_list);
        item->setToolTip(QString::fromStdString(document_path(*d)));
        item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
        const bool is_new = !was_listed.count(d.get());
        item->setCheckState(is_new || was_checked.count(d.get()) ? Qt::Checked : Qt::Unchecked);
        for (const auto& r : d->results)
            for (const auto& s : r.series) series.insert(r.metric + "/" + s.name);
        if (d->history) series.insert("vem/history");  // run folders: CN and overlap per stage
    }
    m_list->blockSignals(false);
    for (const auto& s : series)
        if (m_series->findText(QString::fromStdString(s)) < 0) m_series->addItem(QString::fromStdString(s));
    m_panels_stale = true;
    refresh_panels();
}

void CompareView::set_checked(const std::vector<int>& indices) {
    m_list->blockSignals(true);
    for (int i = 0; i < m_list->count(); ++i) m_list->item(i)->setCheckState(Qt::Unchecked);
    for (int i : indices)
        if (i >= 0 && i < m_list->count()) m_list->item(i)->setCheckState(Qt::Checked);
    m_list->blockSignals(false);
    m_panels_stale = true;
    refresh_panels();
}

void CompareView::set_slice_options(const render::SliceOptions& options) {
    m_slice = options;
    m_panels_stale = true;
    refresh_panels();
}

std::vector<std::shared_ptr<PackingDocument>> CompareView::checked() const {
    std::vector<std::shared_ptr<PackingDocument>> out;
    for (int i = 0; i < m_list->count() && i < static_cast<int>(m_docs.size()); ++i)
        if (m_list->item(i)->checkState() == Qt::Checked) out.push_back(m_docs[static_cast<std::size_t>(i)]);
    return out;
}

bool CompareView::compare(const QString& metric_series) {
    const auto docs = checked();
    if (docs.size() < 2) {
        m_message->setText(tr("Tick two or more packings."));
        return false;
    }
    const QStringList parts = metric_series.split('/');
    if (parts.size() > 2 || parts[0].isEmpty()) {
        m_message->setText(tr("Choose a series (metric/series, or a metric for its headline series)."));
        return false;
    }
    const std::string metric = parts[0].toStdString();
    std::string series = parts.size() == 2 ? parts[1].toStdString() : "";
    QApplication::setOverrideCursor(Qt::WaitCursor);
    try {
        // Slices with one slab for all, one panel each (as shown since the packings were ticked).
        m_panels_stale = true;
        refresh_panels();

        std::vector<render::Curve> curves;
        render::ChartOptions options;
        int color = 0;
        std::vector<std::pair<const Result*, int>> histories;  // each run's own stage marks
        for (const auto& d : docs) {
            if (metric == "vem") {
                // The VEM history of run folders (read from history.csv), not a metric.
                if (!d->history)
                    throw UserError(fmt::format("{} has no VEM history (open a VEM run folder)", name_of(d.get())));
                if (series.empty()) series = render::headline_series(*d->history);
                if (curves.empty()) options = render::chart_options_for_series(*d->history, series);
                for (auto& c : render::curves_for_series(*d->history, series, name_of(d.get()), color)) curves.push_back(std::move(c));
                histories.emplace_back(&*d->history, color);
                ++color;
                continue;
            }
            if (!d->result(metric))
                d->set_result(compute_metric(m_registry, metric,
                                             default_metric_requests(m_registry, {metric}).front().params, d->frame));
            const Result& r = *d->result(metric);
            if (series.empty()) series = render::headline_series(r);
            if (curves.empty()) options = render::chart_options_for_series(r, series);
            for (auto& c : render::curves_for_series(r, series, name_of(d.get()), color)) curves.push_back(std::move(c));
            ++color;
        }
        render::add_vem_stage_marks(histories, curves, options);
        options.title = fmt::format("{}/{} of {} packings", metric, series, docs.size());
        m_chart->show_curves(curves, options);
        m_message->setText(tr("%1 packings compared.").arg(docs.size()));
    } catch (const std::exception& e) {
        m_message->setText(QString::fromStdString(e.what()));
        QApplication::restoreOverrideCursor();
        return false;
    }
    QApplication::restoreOverrideCursor();
    return true;
}

}  // namespace packlab::gui
