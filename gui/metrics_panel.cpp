#include "metrics_panel.hpp"

#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QScrollBar>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>
#include <fmt/format.h>

#include <algorithm>
#include <toml++/toml.h>

#include "chart_widget.hpp"
#include "packlab/analysis.hpp"
#include "packlab/metric.hpp"
#include "packlab/render/chart.hpp"
#include "param_form.hpp"

namespace packlab::gui {

namespace {
// The widest the results table makes its pane (px): at 1024 px the chart keeps the rest.
constexpr int max_table_width = 560;
}  // namespace

MetricsPanel::MetricsPanel(const Registry& registry, QWidget* parent) : QWidget(parent), m_registry(registry) {
    auto* outer = new QHBoxLayout(this);
    auto* splitter = new QSplitter(Qt::Horizontal, this);
    outer->addWidget(splitter);
    auto* left = new QWidget(splitter);
    auto* layout = new QVBoxLayout(left);
    auto* row = new QHBoxLayout;
    m_metric = new QComboBox(left);
    m_metric->setObjectName("metric_choice");
    for (const ComponentInfo* c : registry.components())
        if (c->kind == ComponentKind::metric) {
            m_metric->addItem(QString::fromStdString(c->name));
            m_metric->setItemData(m_metric->count() - 1,
                                  QString::fromStdString(c->schema.doc() + "\nplugin " + c->plugin_id + " " + c->plugin_version),
                                  Qt::ToolTipRole);
        }
    m_compute = new QPushButton(tr("Compute"), left);
    m_compute->setObjectName("compute_button");
    row->addWidget(new QLabel(tr("metric"), left));
    row->addWidget(m_metric, 1);
    row->addWidget(m_compute);
    layout->addLayout(row);
    m_form_layout = new QVBoxLayout;
    layout->addLayout(m_form_layout);
    m_status = new QLabel(left);
    m_status->setObjectName("metric_status");
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_status);
    m_table = new QTableWidget(0, 5, left);
    m_table->setObjectName("results_table");
    m_table->setHorizontalHeaderLabels({tr("metric"), tr("quantity"), tr("value"), tr("± error"), tr("unit")});
    // Columns as wide as their content (fit_table); a stretched last column would keep a width
    // from an earlier layout and run past the pane.
    m_table->horizontalHeader()->setStretchLastSection(false);
    m_table->verticalHeader()->hide();  // row numbers say nothing here; the columns need the room
    m_table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    layout->addWidget(m_table, 1);

    auto* right = new QWidget(splitter);
    auto* right_layout = new QVBoxLayout(right);
    m_series = new QComboBox(right);
    m_series->setObjectName("series_choice");
    right_layout->addWidget(m_series);
    m_chart = new ChartWidget(right);
    m_chart->setObjectName("metric_chart");
    right_layout->addWidget(m_chart, 1);
    splitter->addWidget(left);
    splitter->addWidget(right);
    splitter->setStretchFactor(1, 1);
    splitter->setChildrenCollapsible(false);

    connect(m_metric, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { rebuild_form(); });
    connect(m_compute, &QPushButton::clicked, this, [this] { compute(); });
    connect(m_series, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { show_series(); });
    rebuild_form();
    if (m_metric->count() == 0) {
        m_compute->setEnabled(false);
        m_status->setText(tr("No metric plugins are loaded (see PACKLAB_PLUGIN_PATH)."));
    }
}

MetricsPanel::~MetricsPanel() {
    if (m_worker.joinable()) m_worker.join();
}

void MetricsPanel::rebuild_form() {
    if (m_form) m_form->deleteLater();
    m_form = nullptr;
    if (m_metric->currentIndex() < 0) return;
    const ComponentInfo& info = m_registry.require(ComponentKind::metric, m_metric->currentText().toStdString());
    m_form = new ParamForm(info.schema, tr("parameters"), nullptr, this);
    connect(m_form, &ParamForm::edited, this, [this](const QString& key, const QString& literal) {
        // Each value on its own against the schema: a one-key table.
        toml::table single;
        try {
            single = toml::parse(key.toStdString() + " = " + literal.toStdString());
            m_form->schema().validate(single, "form", m_metric->currentText().toStdString());
            m_form->mark(key.toStdString(), {});
        } catch (const std::exception& e) {
            m_form->mark(key.toStdString(), QString::fromStdString(e.what()));
        }
        m_compute->setEnabled(!m_form->has_problems() && !m_busy);
    });
    m_form_layout->addWidget(m_form);
}

bool MetricsPanel::choose_metric(const QString& name) {
    const int index = m_metric->findText(name);
    if (index < 0) return false;
    m_metric->setCurrentIndex(index);
    return true;
}

bool MetricsPanel::choose_series(const QString& name) {
    const int index = m_series->findText(name);
    if (index < 0) return false;
    m_series->setCurrentIndex(index);
    show_series();
    return true;
}

void MetricsPanel::set_document(std::shared_ptr<PackingDocument> doc) {
    m_doc = std::move(doc);
    show_results();
}

bool MetricsPanel::compute() {
    if (m_busy || !m_doc || !m_form || m_form->has_problems()) return false;
    const std::string name = m_metric->currentText().toStdString();
    std::string text;
    for (const auto& [key, literal] : m_form->changed()) text += key + " = " + literal + "\n";
    ParamSet params;
    try {
        params = m_form->schema().validate(toml::parse(text), "form", name);
    } catch (const std::exception& e) {
        m_status->setText(QString::fromStdString(e.what()));
        return false;
    }
    m_busy = true;
    m_compute->setEnabled(false);
    m_status->setText(tr("Computing %1 on %2 ...").arg(QString::fromStdString(name), QString::fromStdString(m_doc->label)));
    if (m_worker.joinable()) m_worker.join();
    auto doc = m_doc;
    m_worker = std::thread([this, doc, name, params] {
        std::shared_ptr<Result> result;
        std::string error;
        // compute_metric is the metric boundary: whatever the plugin throws arrives here as one
        // of packlab's errors naming the metric and its plugin, so the window stays up.
        try {
            result = std::make_shared<Result>(compute_metric(m_registry, name, params, doc->frame));
        } catch (const std::exception& e) {
            error = e.what();
        }
        QMetaObject::invokeMethod(
            this,
            [this, doc, name, result, error] {
                m_busy = false;
                m_compute->setEnabled(m_form && !m_form->has_problems());
                if (!result) {
                    m_status->setText(QString::fromStdString(error));
                    emit failed(QString::fromStdString(error));
                    return;
                }
                doc->set_result(*result);
                m_status->setText(tr("%1 computed on %2").arg(QString::fromStdString(name), QString::fromStdString(doc->label)));
                if (doc == m_doc) show_results();
                choose_series(QString::fromStdString(name + "/" + (result->series.empty() ? "" : result->series.front().name)));
                emit computed(doc, QString::fromStdString(name));
            },
            Qt::QueuedConnection);
    });
    return true;
}

void MetricsPanel::show_results() {
    m_table->setRowCount(0);
    const QString chosen = m_series->currentText();
    m_series->blockSignals(true);
    m_series->clear();
    if (!m_doc) {
        m_series->blockSignals(false);
        m_chart->clear();
        return;
    }
    QStringList warnings;
    for (const Result& r : m_doc->results) {
        for (const ResultScalar& s : r.scalars) {
            const int row = m_table->rowCount();
            m_table->insertRow(row);
            m_table->setItem(row, 0, new QTableWidgetItem(QString::fromStdString(r.metric)));
            auto* name = new QTableWidgetItem(QString::fromStdString(s.name));
            name->setToolTip(QString::fromStdString(s.doc));
            m_table->setItem(row, 1, name);
            m_table->setItem(row, 2, new QTableWidgetItem(QString::number(s.value, 'g', 6)));
            m_table->setItem(row, 3, new QTableWidgetItem(s.error > 0 ? QString::number(s.error, 'g', 3) : QString("-")));
            m_table->setItem(row, 4, new QTableWidgetItem(QString::fromStdString(s.unit == "1" ? "" : s.unit)));
        }
        for (const ResultSeries& series : r.series)
            m_series->addItem(QString::fromStdString(r.metric + "/" + series.name));
        for (const auto& w : r.warnings) warnings << QString::fromStdString(r.metric + ": " + w);
    }
    if (!warnings.isEmpty()) m_status->setText(tr("warnings:\n") + warnings.join("\n"));
    fit_table();
    const int keep = m_series->findText(chosen);
    m_series->setCurrentIndex(keep >= 0 ? keep : 0);
    m_series->blockSignals(false);
    show_series();
}

void MetricsPanel::fit_table() {
    // Whole names, values, errors and units: each column as wide as its content, and the table as
    // wide as its columns (up to a limit that leaves the chart room), so nothing hides to the right.
    m_table->resizeColumnsToContents();
    int need = 2 * m_table->frameWidth() + m_table->verticalScrollBar()->sizeHint().width();
    for (int c = 0; c < m_table->columnCount(); ++c) need += m_table->horizontalHeader()->sectionSize(c);
    m_table->setMinimumWidth(std::min(need, max_table_width));
}

void MetricsPanel::show_series() {
    if (!m_doc || m_series->currentIndex() < 0) {
        m_chart->clear(tr("Compute a metric to see its series and fits."));
        return;
    }
    const QStringList parts = m_series->currentText().split('/');
    if (parts.size() != 2) return;
    const Result* r = m_doc->result(parts[0].toStdString());
    if (!r) return;
    try {
        m_chart->show_curves(render::curves_for_series(*r, parts[1].toStdString(), m_doc->label),
                             render::chart_options_for_series(*r, parts[1].toStdString()));
    } catch (const std::exception& e) {
        m_chart->clear(QString::fromStdString(e.what()));
    }
}

}  // namespace packlab::gui
