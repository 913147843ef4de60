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
#include "run_worker.hpp"

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QScrollArea;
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
    // Shows the unfinished run in `dir` (found by inspect_folder: stopped, died, failed or being
    // written elsewhere): its recorded scene in the forms, its state above them, and Resume when
    // it can be continued. UserError when the folder records no scene (not a resumable run).
    void show_unfinished_run(const std::string& dir, const FolderContents& found);
    // The folder Resume would continue ("" when Resume is not offered).
    QString resumable_dir() const { return QString::fromStdString(m_resumable_dir); }
    ChartWidget* history_chart() const { return m_history; }
    QProgressBar* progress_bar() const { return m_progress; }

public slots:
    // Starts the run (false with a message in the status line when it cannot start).
    bool start_run();
    // Continues resumable_dir() from its checkpoint, as `packlab run --resume DIR` does (the scene
    // and overrides recorded in the folder; the forms' edits do not apply).
    bool resume_run();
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
    // A new run is replacing the run in `dir` (the user agreed): its previous outputs are gone, so
    // packings opened from that folder are no longer what it holds.
    void folder_replaced(QString dir);

private:
    void on_edited(const std::string& section, const std::string& key, const std::string& literal);
    void refresh_history();
    // The bar at `fraction` of 1000; negative (the protocol cannot tell): a busy bar.
    void show_progress(double fraction);
    void set_running(bool on);
    bool launch(const RunRequest& request);
    void offer_resume(const std::string& dir);  // "" withdraws the offer
    std::vector<std::string> overrides_with(const std::string& dotted, const std::string& literal) const;

    const Registry& m_registry;
    std::string m_scene_path, m_scene_name;
    std::map<std::string, std::string> m_overrides;  // "section.key" -> literal
    std::map<std::string, ParamForm*> m_forms;
    QLabel* m_title;
    QLineEdit* m_out_dir;
    QVBoxLayout* m_forms_layout;
    QWidget* m_forms_box;
    QScrollArea* m_forms_scroll;
    QPushButton* m_run;
    QPushButton* m_cancel;
    QPushButton* m_resume;
    QLabel* m_folder_state;
    QProgressBar* m_progress;
    QLabel* m_status;
    QPlainTextEdit* m_log;
    ChartWidget* m_history;
    QThread* m_thread = nullptr;
    std::atomic<bool> m_stop{false};
    std::string m_run_dir;
    std::string m_resumable_dir;
    QString m_last_stage;
    QString m_output_problem;  // an output the finished run could not write (RunWorker::output_problem)
};

}  // namespace packlab::gui
