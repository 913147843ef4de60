// The Study tab: a study folder (`packlab study` output) as tables — its points with the swept
// values and the mean ± sd of every scalar study.json carries, its runs with their states, each
// [[table]] CSV, the fits with their errors and R^2, the figures — and the controls to start,
// watch, stop and resume a study through the real `packlab study` (StudyRunner). Double-clicking
// a point or a run asks the window to open that run folder (open_run).
#pragma once
#include <QDateTime>
#include <QWidget>
#include <memory>

#include "study_folder.hpp"

class QCheckBox;
class QLabel;
class QLineEdit;
class QListWidget;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QTabWidget;
class QTableWidget;
class QTimer;

namespace packlab::gui {

class StudyRunner;

class StudyView : public QWidget {
    Q_OBJECT
public:
    explicit StudyView(QWidget* parent = nullptr);
    ~StudyView() override;

    // Reads and shows a study folder. UserError (naming the file) when it cannot be read; the
    // view then keeps what it showed.
    void open_folder(const QString& dir);
    // The folder shown; empty dir when none.
    const StudyFolder& study() const { return m_study; }

    void set_study_file(const QString& path);
    void set_output_dir(const QString& dir);
    // Start: `packlab study FILE -o DIR`, from the fields. Resume: `--resume` the open folder.
    bool start_study();
    bool resume_study();
    void stop_study();
    bool running() const;
    StudyRunner* runner() const { return m_runner; }
    // For closing the window: true when no study runs, or the user agreed to stop it (then it
    // has been stopped and waited for); false keeps the window open.
    bool confirm_close();

    QTableWidget* points_table() const { return m_points; }
    QTableWidget* runs_table() const { return m_runs; }
    QTableWidget* fits_table() const { return m_fits; }
    QTableWidget* table_view(const QString& name) const;  // a [[table]]'s CSV, nullptr when none
    QListWidget* figure_list() const { return m_figures; }
    QTabWidget* tabs() const { return m_tabs; }

signals:
    void open_run(const QString& run_folder);  // absolute path of the run folder to open
    void message(const QString& text);         // for the status bar

private:
    void load(const QString& dir);
    void show_study();
    void show_points();
    QStringList varying_keys() const;  // the swept keys whose value differs between points
    void show_runs();
    void show_fits();
    void show_tables();
    void show_figures();
    void update_title();
    void update_buttons();
    // Every second while a study is shown or started: the run folders' states, and everything
    // again once study.json is rewritten (the study ended or stopped, wherever it ran).
    void watch();
    void on_finished(int exit_code);
    void append_log(const QString& line);

    StudyFolder m_study;
    StudyRunner* m_runner;
    QTimer* m_watch;
    QLineEdit* m_study_file;
    QLineEdit* m_out_dir;
    QCheckBox* m_no_report;
    QPushButton* m_start;
    QPushButton* m_stop;
    QPushButton* m_resume;
    QProgressBar* m_progress;
    QLabel* m_status;
    QLabel* m_title;
    QTabWidget* m_tabs;
    QTableWidget* m_points;
    QTableWidget* m_runs;
    QTableWidget* m_fits;
    QListWidget* m_figures;
    QPlainTextEdit* m_log;
    std::vector<QTableWidget*> m_table_views;
    QString m_last_output;
    QDateTime m_summary_time;  // study.json's time when the shown study was read
    bool m_follow = false;  // the view shows (or waits for) the folder of the study running here  // the study's last line, for the status when it ends with an error
};

}  // namespace packlab::gui
