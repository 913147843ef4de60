#include "study_runner.hpp"

#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QRegularExpression>
#include <QStandardPaths>
#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

namespace packlab::gui {

namespace {

// QProcess with the child's set-up done between fork and exec.
class StudyProcess : public QProcess {
public:
    explicit StudyProcess(QObject* parent) : QProcess(parent), m_parent(::getpid()) {}

protected:
    void setupChildProcess() override {
        // SIGTERM (a stop request) when the GUI dies, even by SIGKILL: the study then stops its
        // runs at a safe point instead of running on with nobody watching.
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (::getppid() != m_parent) ::_exit(130);  // the GUI died before the line above
        // Its own process group: a Ctrl-C at the GUI's terminal goes to the GUI alone, whose
        // death is then the study's one stop request (reached by both, the study would take
        // the second signal as "kill now").
        ::setpgid(0, 0);
    }

private:
    pid_t m_parent;
};

QString executable(const QString& path) {
    const QFileInfo f(path);
    return f.isFile() && f.isExecutable() ? f.absoluteFilePath() : QString();
}

}  // namespace

StudyRunner::StudyRunner(QObject* parent) : QObject(parent), m_process(new StudyProcess(this)) {
    m_process->setProcessChannelMode(QProcess::MergedChannels);
    m_process->setStandardInputFile(QProcess::nullDevice());
    connect(m_process, &QProcess::readyRead, this, &StudyRunner::read_output);
    connect(m_process, qOverload<int, QProcess::ExitStatus>(&QProcess::finished), this,
            [this](int code, QProcess::ExitStatus status) {
                read_output();
                if (!m_pending.isEmpty()) handle_line(QString::fromUtf8(m_pending));
                m_pending.clear();
                emit finished(status == QProcess::CrashExit ? 128 + code : code);  // Qt gives the signal as the code
            });
    connect(m_process, &QProcess::errorOccurred, this, [this](QProcess::ProcessError e) {
        if (e == QProcess::FailedToStart)
            emit failed_to_start(tr("cannot start %1: %2").arg(m_process->program(), m_process->errorString()));
    });
}

StudyRunner::~StudyRunner() {
    if (running()) stop_and_wait(60000);
}

QString StudyRunner::packlab_binary() {
    const QString app_dir = QCoreApplication::applicationDirPath();
    if (const QString beside = executable(app_dir + "/packlab"); !beside.isEmpty()) return beside;
    const QString build = QFileInfo(PACKLAB_BUILD_DIR).canonicalFilePath();
    const QString here = QFileInfo(app_dir).canonicalFilePath();
    if (!build.isEmpty() && (here == build || here.startsWith(build + "/")))
        if (const QString built = executable(build + "/headless/packlab"); !built.isEmpty()) return built;
    return QStandardPaths::findExecutable("packlab");
}

bool StudyRunner::start(const QString& study_file, const QString& out_dir, bool no_report) {
    QStringList args = {"study", study_file, "-o", out_dir};
    if (no_report) args << "--no-report";
    return launch(args, QFileInfo(out_dir).absoluteFilePath());
}

bool StudyRunner::resume(const QString& dir, bool no_report) {
    QStringList args = {"study", "--resume", dir};
    if (no_report) args << "--no-report";
    return launch(args, QFileInfo(dir).absoluteFilePath());
}

bool StudyRunner::launch(const QStringList& args, const QString& folder) {
    if (running()) {
        emit failed_to_start(tr("a study is running already (%1): stop it first").arg(m_folder));
        return false;
    }
    const QString binary = packlab_binary();
    if (binary.isEmpty()) {
        emit failed_to_start(tr("no packlab binary beside %1, in the build tree or on PATH: install packlab with "
                                "packlab-gui, or put packlab on PATH")
                                 .arg(QCoreApplication::applicationFilePath()));
        return false;
    }
    m_folder = folder;
    m_pending.clear();
    m_last_progress.clear();
    m_stop_sent = false;
    emit output(QString("$ %1 %2").arg(binary, args.join(' ')));
    m_process->start(binary, args);
    if (!m_process->waitForStarted(10000)) return false;  // errorOccurred said why
    emit started(m_folder);
    return true;
}

void StudyRunner::stop() {
    if (!running() || m_stop_sent) return;
    m_stop_sent = true;
    ::kill(static_cast<pid_t>(m_process->processId()), SIGINT);
    emit output(tr("stop requested: the runs stop at their next safe point and keep their checkpoints"));
}

bool StudyRunner::stop_and_wait(int ms) {
    if (!running()) return true;
    stop();
    if (m_process->waitForFinished(ms)) return true;
    // The study's second stop signal ends it at once; its runs get SIGTERM from their own
    // PR_SET_PDEATHSIG and stop cleanly.
    ::kill(static_cast<pid_t>(m_process->processId()), SIGTERM);
    if (!m_process->waitForFinished(5000)) {
        m_process->kill();
        m_process->waitForFinished(5000);
    }
    return false;
}

void StudyRunner::read_output() {
    m_pending += m_process->readAll();
    for (int nl = m_pending.indexOf('\n'); nl >= 0; nl = m_pending.indexOf('\n')) {
        QByteArray line = m_pending.left(nl);
        m_pending.remove(0, nl + 1);
        // A terminal's progress line rewrites itself with \r; keep the last version.
        if (const int cr = line.lastIndexOf('\r'); cr >= 0) line = line.mid(cr + 1);
        handle_line(QString::fromUtf8(line));
    }
}

void StudyRunner::handle_line(const QString& line) {
    emit output(line);
    // headless/study_command.cpp's progress line.
    static const QRegularExpression re(R"(^study .*: (\d+) done, (\d+) running, (\d+) left(?:, (\d+) failed)?)");
    const auto m = re.match(line);
    if (!m.hasMatch()) return;
    m_last_progress = line;
    emit progress(m.captured(1).toInt(), m.captured(2).toInt(), m.captured(3).toInt(),
                  m.captured(4).isEmpty() ? 0 : m.captured(4).toInt(), line);
}

}  // namespace packlab::gui
