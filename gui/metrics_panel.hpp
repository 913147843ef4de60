// Any metric plugin on the open packing: its parameters as a generated form, computed on a worker
// thread; its scalars with errors and units, its warnings, and a chart of each series with fits.
#pragma once
#include <QWidget>
#include <memory>
#include <thread>

#include "packing_document.hpp"
#include "packlab/registry.hpp"

class QComboBox;
class QLabel;
class QPushButton;
class QTableWidget;
class QVBoxLayout;

namespace packlab::gui {

class ChartWidget;
class ParamForm;

class MetricsPanel : public QWidget {
    Q_OBJECT
public:
    MetricsPanel(const Registry& registry, QWidget* parent = nullptr);
    ~MetricsPanel() override;
    void set_document(std::shared_ptr<PackingDocument> doc);
    // Computes the chosen metric (choose_metric) on the document on a worker thread; emits computed.
    bool compute();
    bool choose_metric(const QString& name);
    bool choose_series(const QString& name);
    bool busy() const { return m_busy; }
    ChartWidget* chart() const { return m_chart; }
    QTableWidget* table() const { return m_table; }
    ParamForm* form() const { return m_form; }

signals:
    void computed(std::shared_ptr<packlab::gui::PackingDocument> doc, QString metric);
    void failed(QString message);

private:
    void rebuild_form();
    void show_results();
    void show_series();
    void fit_table();

    const Registry& m_registry;
    std::shared_ptr<PackingDocument> m_doc;
    QComboBox* m_metric;
    QVBoxLayout* m_form_layout;
    ParamForm* m_form = nullptr;
    QPushButton* m_compute;
    QLabel* m_status;
    QTableWidget* m_table;
    QComboBox* m_series;
    ChartWidget* m_chart;
    bool m_busy = false;
    std::thread m_worker;
};

}  // namespace packlab::gui
