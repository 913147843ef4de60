// Runs the real `packlab study` as a child process for the GUI: start (STUDY.toml -o DIR) or
// resume (--resume DIR), its output line by line, its progress line parsed, and a stop request
// (SIGINT: the study stops its runs at their next safe point and exits 130, and --resume
// continues). The study gets SIGTERM when the GUI dies (PR_SET_PDEATHSIG) and its own process
// group (a terminal's Ctrl-C reaches the GUI alone), so it is never left running on its own.
#pragma once
#include <QObject>
#include <QProcess>
#include <QString>
#include <QStringList>

namespace packlab::gui {

class StudyRunner : public QObject {
    Q_OBJECT
public:
    explicit StudyRunner(QObject* parent = nullptr);
    // A study still running is stopped as by stop() and waited for (see stop_and_wait).
    ~StudyRunner() override;

    // The packlab binary: beside this executable (an install: bin/packlab-gui and bin/packlab),
    // then the build tree's headless/packlab when this executable is the build's, then PATH.
    // Empty when none is found.
    static QString packlab_binary();

    // `packlab study STUDY -o DIR [--no-report]`; false (and failed_to_start) when one is running
    // or no packlab binary is found. The study itself refuses a bad file or folder (exit 2, its
    // message in output()).
    bool start(const QString& study_file, const QString& out_dir, bool no_report);
    // `packlab study --resume DIR [--no-report]`.
    bool resume(const QString& dir, bool no_report);
    // Asks the study to stop (SIGINT once): its runs stop at their next safe point and keep
    // their checkpoints; it writes study.json over what finished and exits 130.
    void stop();
    // stop(), then waits up to `ms` for the exit; a study that has not exited by then is ended
    // (SIGTERM: its runs still get their stop request from PR_SET_PDEATHSIG). Returns whether it
    // exited by itself.
    bool stop_and_wait(int ms);

    bool running() const { return m_process->state() != QProcess::NotRunning; }
    bool stop_requested() const { return m_stop_sent; }
    QString folder() const { return m_folder; }
    qint64 pid() const { return m_process->processId(); }
    QString last_progress() const { return m_last_progress; }

signals:
    void output(const QString& line);  // every line the study prints (stdout and stderr)
    // The study's progress line ("study NAME: D done, R running, L left[, F failed][; ETA ~T]").
    void progress(int done, int running, int left, int failed, const QString& line);
    void started(const QString& folder);
    // The study ended: exit 0 finished, 130 stopped (resume continues), other codes failed.
    void finished(int exit_code);
    void failed_to_start(const QString& message);

private:
    bool launch(const QStringList& args, const QString& folder);
    void read_output();
    void handle_line(const QString& line);

    QProcess* m_process;
    QString m_folder;
    QByteArray m_pending;  // output not yet ending in a newline
    QString m_last_progress;
    bool m_stop_sent = false;
};

}  // namespace packlab::gui
