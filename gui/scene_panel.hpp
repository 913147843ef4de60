// The scene editor and runner: forms generated from the components' schemas (the scene's sections
// and its protocol's table), every edit validated by the scene loader itself (the same checks as
// `packlab run --set`) and refused with the reason; Run on a worker thread with a progress bar and
// Cancel; the live packing after each stage and the VEM history (CN, overlap) as a chart.
#pragma once
#include <QWidget>
#include <QThread>
#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "packing_document.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene_run.hpp"

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QVBoxLayout;

namespace packlab::gui {

class ChartWidget;
class ParamForm;

class ScenePanel : public QWidget {
    Q_OBJECT
public:
    ScenePanel(const Registry& registry, QWidget* parent = nullptr);
    ~ScenePanel() override;

    // Loads and validates a scene file and builds its forms. UserError (the loader's message) when it
    // is invalid; the panel then keeps the scene it had.
    void load_scene(const std::string& path);
    const std::string& scene_path() const { return m_scene_path; }
    // Edits one value as a user would; returns the loader's message when refused ("" = accepted).
    QString edit(const std::string& section, const std::string& key, const QString& text);
    std::vector<std::string> overrides() const;  // "section.key=literal" for the accepted edits
    ParamForm* form(const std::string& section) const;

    void set_output_dir(const QString& dir);
    QString output_dir() const;
    bool running() const { return m_thread != nullptr; }
    ChartWidget* history_chart() const { return m_history; }
    QProgressBar* progress_bar() const { return m_progress; }

public slots:
    // Starts the run (false with a message in the status line when it cannot start).
    bool start_run();
    // Requests a stop: the protocol discards the stage in progress and stops within a second.
    void cancel_run();

signals:
    // The packing after a finished stage (voids included), while running.
    void live_document(std::shared_ptr<packlab::gui::PackingDocument> doc);
    // The final packing with the scene's metric results and the history.
    void run_finished(std::shared_ptr<packlab::gui::PackingDocument> doc);
    // Ended without a final packing: cancelled (true) or failed (false, with the message).
    void run_stopped(bool cancelled, QString message);
    void running_changed(bool running);

private:
    void on_edited(const std::string& section, const std::string& key, const std::string& literal);
    void refresh_history();
    void set_running(bool on);
    std::vector<std::string> overrides_with(const std::string& dotted, const std::string& literal) const;

    const Registry& m_registry;
    std::string m_scene_path, m_scene_name;
    std::map<std::string, std::string> m_overrides;  // "section.key" -> literal
    std::map<std::string, ParamForm*> m_forms;
    QLabel* m_title;
    QLineEdit* m_out_dir;
    QVBoxLayout* m_forms_layout;
    QWidget* m_forms_box;
    QPushButton* m_run;
    QPushButton* m_cancel;
    QProgressBar* m_progress;
    QLabel* m_status;
    QPlainTextEdit* m_log;
    ChartWidget* m_history;
    QThread* m_thread = nullptr;
    std::atomic<bool> m_stop{false};
    std::string m_run_dir;
    QString m_last_stage;
};

}  // namespace packlab::gui
