#include "study_view.hpp"

#include <QCheckBox>
#include <QDateTime>
#include <QDialog>
#include <QFileDialog>
#include <QFileInfo>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>

#include <algorithm>
#include <set>

#include "study_runner.hpp"

namespace packlab::gui {

namespace {

// Marks for runs that are not finished: the colour says which way.
QColor state_colour(const QString& state) {
    if (state == "finished") return {};
    if (state == "running") return {210, 228, 255};
    if (state == "stopped" || state == "not started") return {255, 236, 179};
    return {255, 205, 205};  // failed, died, unreadable
}

QTableWidgetItem* cell(const QString& text, const QString& tooltip = {}) {
    auto* item = new QTableWidgetItem(text);
    item->setFlags(item->flags() & ~Qt::ItemIsEditable);
    if (!tooltip.isEmpty()) item->setToolTip(tooltip);
    return item;
}

QTableWidget* new_table(const QString& name, QWidget* parent) {
    auto* t = new QTableWidget(parent);
    t->setObjectName(name);
    t->setSelectionBehavior(QAbstractItemView::SelectRows);
    t->setSelectionMode(QAbstractItemView::SingleSelection);
    t->verticalHeader()->setVisible(false);
    t->horizontalHeader()->setStretchLastSection(true);
    return t;
}

void paint_row(QTableWidget* t, int row, const QColor& colour, const QString& tooltip) {
    for (int c = 0; c < t->columnCount(); ++c)
        if (auto* item = t->item(row, c)) {
            if (colour.isValid()) item->setBackground(colour);
            if (!tooltip.isEmpty()) item->setToolTip(tooltip);
        }
}

QString number(double v) { return QString::number(v, 'g', 5); }

// When DIR/study.json was last written (null when it is not there).
QDateTime summary_time(const QString& dir) { return QFileInfo(dir + "/study.json").lastModified(); }

}  // namespace

StudyView::StudyView(QWidget* parent)
    : QWidget(parent), m_runner(new StudyRunner(this)), m_watch(new QTimer(this)) {
    auto* layout = new QVBoxLayout(this);
    auto* controls = new QGridLayout;
    controls->addWidget(new QLabel(tr("study file"), this), 0, 0);
    m_study_file = new QLineEdit(this);
    m_study_file->setObjectName("study_file");
    m_study_file->setToolTip(tr("A study file (TOML, docs/studies.md), e.g. studies/quick.toml"));
    controls->addWidget(m_study_file, 0, 1);
    auto* browse_file = new QPushButton(tr("Browse..."), this);
    controls->addWidget(browse_file, 0, 2);
    controls->addWidget(new QLabel(tr("output folder"), this), 1, 0);
    m_out_dir = new QLineEdit(this);
    m_out_dir->setObjectName("study_output_dir");
    m_out_dir->setToolTip(tr("Where the study writes study.toml, runs/, logs/, study.json and its tables "
                             "(a new folder, or one without a study)"));
    controls->addWidget(m_out_dir, 1, 1);
    auto* browse_dir = new QPushButton(tr("Browse..."), this);
    controls->addWidget(browse_dir, 1, 2);
    controls->setColumnStretch(1, 1);
    layout->addLayout(controls);

    auto* buttons = new QHBoxLayout;
    m_start = new QPushButton(tr("Start Study"), this);
    m_start->setObjectName("start_study");
    m_start->setToolTip(tr("Runs packlab study STUDY -o FOLDER"));
    m_stop = new QPushButton(tr("Stop"), this);
    m_stop->setObjectName("stop_study");
    m_stop->setToolTip(tr("The runs stop at their next safe point and keep their checkpoints; Resume continues"));
    m_resume = new QPushButton(tr("Resume"), this);
    m_resume->setObjectName("resume_study");
    m_resume->setToolTip(tr("Runs packlab study --resume FOLDER: finished runs are not run again"));
    m_no_report = new QCheckBox(tr("data only (no report per run)"), this);
    m_no_report->setObjectName("study_no_report");
    m_no_report->setToolTip(tr("--no-report: the runs write their data but no HTML report"));
    buttons->addWidget(m_start);
    buttons->addWidget(m_stop);
    buttons->addWidget(m_resume);
    buttons->addWidget(m_no_report);
    m_progress = new QProgressBar(this);
    m_progress->setObjectName("study_progress");
    m_progress->setFormat(tr("%v of %m runs finished"));
    m_progress->setRange(0, 1);
    m_progress->setValue(0);
    buttons->addWidget(m_progress, 1);
    layout->addLayout(buttons);
    m_status = new QLabel(tr("Open a study folder (File > Open Run or Study Folder), or start a study."), this);
    m_status->setObjectName("study_status");
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_status);
    m_title = new QLabel(this);
    m_title->setObjectName("study_title");
    m_title->setWordWrap(true);
    layout->addWidget(m_title);

    m_tabs = new QTabWidget(this);
    m_tabs->setObjectName("study_tabs");
    m_points = new_table("points_table", m_tabs);
    m_points->setToolTip(tr("Double-click a point to open its first run"));
    m_runs = new_table("runs_table", m_tabs);
    m_runs->setToolTip(tr("Double-click a run to open its folder"));
    m_fits = new_table("fits_table", m_tabs);
    m_figures = new QListWidget(m_tabs);
    m_figures->setObjectName("figure_list");
    m_figures->setViewMode(QListView::IconMode);
    m_figures->setIconSize(QSize(360, 270));
    m_figures->setResizeMode(QListView::Adjust);
    m_figures->setWordWrap(true);
    m_log = new QPlainTextEdit(m_tabs);
    m_log->setObjectName("study_log");
    m_log->setReadOnly(true);
    m_log->setMaximumBlockCount(5000);
    m_tabs->addTab(m_points, tr("Points"));
    m_tabs->addTab(m_runs, tr("Runs"));
    m_tabs->addTab(m_fits, tr("Fits"));
    m_tabs->addTab(m_figures, tr("Figures"));
    m_tabs->addTab(m_log, tr("Log"));
    layout->addWidget(m_tabs, 1);

    connect(browse_file, &QPushButton::clicked, this, [this] {
        const QString f = QFileDialog::getOpenFileName(this, tr("Choose a study file"), m_study_file->text(),
                                                       tr("Study files (*.toml);;All files (*)"));
        if (!f.isEmpty()) m_study_file->setText(f);
    });
    connect(browse_dir, &QPushButton::clicked, this, [this] {
        const QString d = QFileDialog::getExistingDirectory(this, tr("Choose the study's output folder"), m_out_dir->text());
        if (!d.isEmpty()) m_out_dir->setText(d);
    });
    connect(m_start, &QPushButton::clicked, this, [this] { start_study(); });
    connect(m_stop, &QPushButton::clicked, this, [this] { stop_study(); });
    connect(m_resume, &QPushButton::clicked, this, [this] { resume_study(); });
    auto open_row = [this](QTableWidget* t, int row) {
        if (const QTableWidgetItem* item = t->item(row, 0)) {
            const QString path = item->data(Qt::UserRole).toString();
            if (!path.isEmpty()) emit open_run(path);
        }
    };
    connect(m_points, &QTableWidget::cellDoubleClicked, this, [this, open_row](int row, int) { open_row(m_points, row); });
    connect(m_runs, &QTableWidget::cellDoubleClicked, this, [this, open_row](int row, int) { open_row(m_runs, row); });
    connect(m_figures, &QListWidget::itemDoubleClicked, this, [this](QListWidgetItem* item) {
        // The figure at full size in a window of its own.
        auto* dialog = new QDialog(this);
        dialog->setAttribute(Qt::WA_DeleteOnClose);
        dialog->setWindowTitle(item->text());
        auto* scroll = new QScrollArea(dialog);
        auto* label = new QLabel(scroll);
        label->setPixmap(QPixmap(item->data(Qt::UserRole).toString()));
        scroll->setWidget(label);
        auto* l = new QVBoxLayout(dialog);
        l->addWidget(scroll);
        dialog->resize(900, 700);
        dialog->show();
    });

    connect(m_runner, &StudyRunner::output, this, &StudyView::append_log);
    connect(m_runner, &StudyRunner::progress, this, [this](int, int, int, int, const QString& line) {
        m_status->setText(line);
        watch();
    });
    connect(m_runner, &StudyRunner::started, this, [this](const QString& folder) {
        m_status->setText(tr("study running in %1").arg(folder));
        m_watch->start();  // until the view shows another folder, or none
        update_buttons();
    });
    connect(m_runner, &StudyRunner::failed_to_start, this, [this](const QString& why) {
        m_status->setText(why);
        append_log(why);
        update_buttons();
    });
    connect(m_runner, &StudyRunner::finished, this, &StudyView::on_finished);
    m_watch->setInterval(1000);
    connect(m_watch, &QTimer::timeout, this, &StudyView::watch);
    update_buttons();
}

StudyView::~StudyView() {
    // A running study is stopped and waited for here, while this view's members still exist:
    // the runner's output during the wait must reach nothing of a half-destroyed view.
    m_watch->stop();
    m_runner->disconnect(this);
    if (m_runner->running()) m_runner->stop_and_wait(60000);
}

bool StudyView::running() const { return m_runner->running(); }

void StudyView::set_study_file(const QString& path) { m_study_file->setText(path); }
void StudyView::set_output_dir(const QString& dir) { m_out_dir->setText(dir); }

void StudyView::open_folder(const QString& dir) {
    load(dir);
    // Another folder opened while a study runs: the view stops following the running one.
    m_follow = running() && m_study.dir == m_runner->folder();
}

void StudyView::load(const QString& dir) {
    const QDateTime time = summary_time(dir);  // before reading: a newer file is read next time
    m_study = read_study_folder(dir);  // throws before anything shown changes
    m_summary_time = time;
    m_watch->start();
    if (!running()) {
        m_out_dir->setText(m_study.dir);
        m_status->setText(tr("Double-click a point or a run to open its run folder."));
    }
    show_study();
}

QTableWidget* StudyView::table_view(const QString& name) const {
    for (QTableWidget* t : m_table_views)
        if (t->objectName() == "table:" + name) return t;
    return nullptr;
}

void StudyView::show_study() {
    show_points();
    show_runs();
    show_tables();
    show_fits();
    show_figures();
    update_title();
    update_buttons();
}

void StudyView::update_title() {
    const std::size_t done = m_study.finished_runs(), total = m_study.runs.size();
    QString text = tr("Study <b>%1</b> in %2: %3 points, %4 of %5 runs finished")
                       .arg(m_study.name.toHtmlEscaped(), m_study.dir.toHtmlEscaped())
                       .arg(m_study.points.size())
                       .arg(done)
                       .arg(total);
    if (!m_study.has_summary) text += tr(" (no study.json yet: it is written when the study ends or stops)");
    // The swept keys with one value over all points: said once here instead of a column each.
    const QStringList varying = varying_keys();
    QStringList fixed;
    for (const QString& k : m_study.keys)
        if (!varying.contains(k) && !m_study.points.empty() && m_study.points.front().set.count(k))
            fixed << QString("%1 = %2").arg(k, m_study.points.front().set.at(k)).toHtmlEscaped();
    if (!fixed.isEmpty()) text += tr("<br>the same at every point: %1").arg(fixed.join(", "));
    m_title->setText(text);
    m_progress->setRange(0, std::max<int>(1, static_cast<int>(total)));
    m_progress->setValue(static_cast<int>(done));
}

QStringList StudyView::varying_keys() const {
    QStringList out;
    for (const QString& k : m_study.keys) {
        std::set<QString> seen;
        for (const auto& p : m_study.points) seen.insert(p.set.count(k) ? p.set.at(k) : QString("(base)"));
        if (seen.size() > 1 || m_study.points.size() < 2) out << k;
    }
    return out;
}

void StudyView::show_points() {
    m_points->clear();
    QStringList header = {tr("point")};
    const QStringList keys = varying_keys();  // the others are in the title
    for (const QString& k : keys) header << k;
    header << tr("n") << tr("runs finished");
    for (const QString& s : m_study.scalars) header << s;
    m_points->setColumnCount(header.size());
    m_points->setHorizontalHeaderLabels(header);
    m_points->setRowCount(static_cast<int>(m_study.points.size()));
    for (int row = 0; row < static_cast<int>(m_study.points.size()); ++row) {
        const StudyPointEntry& p = m_study.points[static_cast<std::size_t>(row)];
        // The run a double-click opens: the point's first finished run, else its first run.
        QString run;
        int total = 0;
        for (const auto& r : m_study.runs)
            if (r.point == p.label) {
                ++total;
                if (run.isEmpty() && r.finished()) run = r.path;
            }
        if (run.isEmpty())
            for (const auto& r : m_study.runs)
                if (r.point == p.label && run.isEmpty()) run = r.path;
        int col = 0;
        auto* label = cell(p.label);
        label->setData(Qt::UserRole, run);
        m_points->setItem(row, col++, label);
        for (const QString& k : keys) m_points->setItem(row, col++, cell(p.set.count(k) ? p.set.at(k) : QString()));
        m_points->setItem(row, col++, cell(QString::number(p.n)));
        int finished = 0;
        for (const auto& r : m_study.runs) finished += r.point == p.label && r.finished();
        m_points->setItem(row, col++, cell(tr("%1 of %2").arg(finished).arg(total)));
        for (const QString& s : m_study.scalars) {
            QString text;
            if (p.mean.count(s)) {
                text = number(p.mean.at(s));
                // One seed has no spread (study.json's sd is 0 then): show the mean alone.
                if (p.n > 1 && p.sd.count(s)) text += QString::fromUtf8(" ± ") + QString::number(p.sd.at(s), 'g', 2);
            }
            m_points->setItem(row, col++, cell(text, tr("mean ± sample sd over the point's %1 finished runs").arg(p.n)));
        }
        if (finished < total)
            paint_row(m_points, row, state_colour("stopped"),
                      tr("%1 of %2 runs finished; the means are over the finished ones").arg(finished).arg(total));
    }
    m_points->resizeColumnsToContents();
}

void StudyView::show_runs() {
    const int keep = m_runs->currentRow();
    m_runs->clear();
    m_runs->setColumnCount(4);
    m_runs->setHorizontalHeaderLabels({tr("run"), tr("point"), tr("seed"), tr("state")});
    m_runs->setRowCount(static_cast<int>(m_study.runs.size()));
    for (int row = 0; row < static_cast<int>(m_study.runs.size()); ++row) {
        const StudyRunEntry& r = m_study.runs[static_cast<std::size_t>(row)];
        auto* name = cell(r.folder, r.path);
        name->setData(Qt::UserRole, r.path);
        m_runs->setItem(row, 0, name);
        m_runs->setItem(row, 1, cell(r.point));
        m_runs->setItem(row, 2, cell(QString::number(r.seed)));
        m_runs->setItem(row, 3, cell(r.state));
        if (!r.finished())
            paint_row(m_runs, row, state_colour(r.state),
                      r.state == "died" ? tr("run.json says running, but no process holds the folder: Resume continues it")
                                        : QString());
    }
    m_runs->resizeColumnsToContents();
    if (keep >= 0 && keep < m_runs->rowCount()) m_runs->setCurrentCell(keep, 0);
}

void StudyView::show_fits() {
    m_fits->clear();
    m_fits->setColumnCount(6);
    m_fits->setHorizontalHeaderLabels({tr("fit"), tr("for"), tr("parameter"), tr("value"), tr("± error"), tr("R²")});
    m_fits->setRowCount(static_cast<int>(m_study.fits.size()));
    for (int row = 0; row < static_cast<int>(m_study.fits.size()); ++row) {
        const StudyFitEntry& f = m_study.fits[static_cast<std::size_t>(row)];
        m_fits->setItem(row, 0, cell(f.fit));
        m_fits->setItem(row, 1, cell(f.part, f.part));
        if (!f.problem.isEmpty()) {
            m_fits->setItem(row, 2, cell(QString()));
            m_fits->setItem(row, 3, cell(tr("not fitted: %1").arg(f.problem), f.problem));
            m_fits->setItem(row, 4, cell(QString()));
            m_fits->setItem(row, 5, cell(QString()));
            paint_row(m_fits, row, state_colour("failed"), {});
            continue;
        }
        m_fits->setItem(row, 2, cell(f.parameter));
        m_fits->setItem(row, 3, cell(number(f.value)));
        m_fits->setItem(row, 4, f.error_known ? cell(QString::number(f.error, 'g', 3))
                                              : cell(tr("unknown"), tr("study.json gives no error (null): these points cannot "
                                                                       "tell it, e.g. a line through two points with one "
                                                                       "seed each")));
        m_fits->setItem(row, 5, cell(f.r2 ? number(*f.r2) : QString()));
    }
    m_fits->resizeColumnsToContents();
}

void StudyView::show_tables() {
    for (QTableWidget* t : m_table_views) {
        m_tabs->removeTab(m_tabs->indexOf(t));
        t->deleteLater();
    }
    m_table_views.clear();
    int at = m_tabs->indexOf(m_runs) + 1;
    for (const StudyTableEntry& e : m_study.tables) {
        auto* t = new_table("table:" + e.name, m_tabs);
        if (!e.problem.isEmpty()) {
            t->setColumnCount(1);
            t->setHorizontalHeaderLabels({tr("not available")});
            t->setRowCount(1);
            t->setItem(0, 0, cell(e.problem, e.problem));
        } else {
            t->setColumnCount(static_cast<int>(e.csv.header.size()));
            QStringList header;
            for (const auto& h : e.csv.header) header << QString::fromStdString(h);
            t->setHorizontalHeaderLabels(header);
            t->setRowCount(static_cast<int>(e.csv.rows.size()));
            for (int r = 0; r < static_cast<int>(e.csv.rows.size()); ++r) {
                const auto& fields = e.csv.rows[static_cast<std::size_t>(r)].fields;
                for (int c = 0; c < static_cast<int>(fields.size()); ++c)
                    t->setItem(r, c, cell(QString::fromStdString(fields[static_cast<std::size_t>(c)])));
            }
            t->resizeColumnsToContents();
        }
        t->setToolTip(e.file);
        m_tabs->insertTab(at++, t, e.name);
        m_table_views.push_back(t);
    }
}

void StudyView::show_figures() {
    m_figures->clear();
    for (const QString& png : m_study.figures) {
        const QPixmap pixmap(png);
        auto* item = new QListWidgetItem(QIcon(pixmap.scaled(m_figures->iconSize(), Qt::KeepAspectRatio, Qt::SmoothTransformation)),
                                         QFileInfo(png).fileName(), m_figures);
        item->setData(Qt::UserRole, png);
        item->setToolTip(tr("%1 (double-click for full size)").arg(png));
    }
    m_tabs->setTabText(m_tabs->indexOf(m_figures), m_study.figures.isEmpty() ? tr("Figures (none)") : tr("Figures"));
}

void StudyView::update_buttons() {
    const bool busy = running();
    m_start->setEnabled(!busy);
    m_stop->setEnabled(busy && !m_runner->stop_requested());
    // A stopped, failed or unfinished study resumes; a finished one has nothing left to run.
    m_resume->setEnabled(!busy && !m_study.dir.isEmpty() && m_study.finished_runs() < m_study.runs.size());
    m_study_file->setEnabled(!busy);
    m_out_dir->setEnabled(!busy);
}

bool StudyView::start_study() {
    const QString file = m_study_file->text().trimmed(), dir = m_out_dir->text().trimmed();
    if (file.isEmpty() || dir.isEmpty()) {
        m_status->setText(tr("choose a study file and an output folder first"));
        return false;
    }
    m_tabs->setCurrentWidget(m_log);
    m_last_output.clear();
    const bool ok = m_runner->start(file, dir, m_no_report->isChecked());
    m_follow = ok;
    update_buttons();
    return ok;
}

bool StudyView::resume_study() {
    const QString dir = !m_study.dir.isEmpty() ? m_study.dir : m_out_dir->text().trimmed();
    if (dir.isEmpty()) {
        m_status->setText(tr("open the study folder to resume first"));
        return false;
    }
    m_last_output.clear();
    const bool ok = m_runner->resume(dir, m_no_report->isChecked());
    m_follow = ok;
    update_buttons();
    return ok;
}

void StudyView::stop_study() {
    m_runner->stop();
    m_status->setText(tr("stopping: the runs stop at their next safe point..."));
    update_buttons();
}

void StudyView::watch() {
    const QString folder = m_runner->folder();
    if (m_follow && !folder.isEmpty() && m_study.dir != folder) {
        // A new study: its folder becomes readable once packlab has validated the study and
        // written study.toml and runs/.
        if (!is_study_folder(folder)) return;
        try {
            load(folder);
        } catch (const std::exception&) {
            return;  // half-written: the next tick
        }
        return;
    }
    if (m_study.dir.isEmpty()) return;
    // Whoever runs the study (this tab, or `packlab study` at a terminal): a new study.json means
    // it ended or stopped, so everything is read again; else the runs' states are.
    const bool ours = running() && m_study.dir == folder;  // on_finished reads it again
    if (!ours && summary_time(m_study.dir) != m_summary_time) {
        try {
            load(m_study.dir);
        } catch (const std::exception&) {
        }
        return;
    }
    std::vector<QString> before;
    for (const auto& r : m_study.runs) before.push_back(r.state);
    refresh_run_states(m_study);
    bool changed = false;
    for (std::size_t k = 0; k < before.size(); ++k) changed |= before[k] != m_study.runs[k].state;
    if (!changed) return;  // the table (and where the user scrolled it) stays
    show_runs();
    update_title();
    update_buttons();
}

void StudyView::on_finished(int exit_code) {
    const QString folder = m_runner->folder();
    if (m_follow && is_study_folder(folder)) {
        try {
            load(folder);  // study.json, the tables and the figures are new
        } catch (const std::exception& e) {
            append_log(QString::fromStdString(e.what()));
        }
    }
    // The counts are the folder's when the view shows it (else the user opened another one).
    const bool shown = m_study.dir == folder;
    const QString runs = shown ? tr("%1 of %2 runs finished").arg(m_study.finished_runs()).arg(m_study.runs.size())
                               : tr("see %1").arg(folder);
    QString text;
    if (exit_code == 0) text = tr("study finished: %1").arg(runs);
    else if (exit_code == 130)
        text = tr("study stopped: %1; Resume continues it (packlab study --resume %2)").arg(runs, folder);
    else
        text = tr("study ended with exit code %1: %2%3")
                   .arg(exit_code)
                   .arg(m_last_output)
                   .arg(shown ? tr("; Resume tries the unfinished runs again") : QString());
    m_status->setText(text);
    append_log(text);
    emit message(text);
    update_buttons();
}

void StudyView::append_log(const QString& line) {
    m_log->appendPlainText(line);
    if (!line.trimmed().isEmpty() && !line.startsWith("$ ")) m_last_output = line;
}

bool StudyView::confirm_close() {
    if (!running()) return true;
    QMessageBox box(QMessageBox::Question, tr("A study is running"),
                    tr("A study is running in %1.\nStop it and close? Its runs stop at their next safe point and keep "
                       "their checkpoints; Resume (or packlab study --resume) continues it later.")
                        .arg(m_runner->folder()),
                    QMessageBox::Yes | QMessageBox::No, this);
    box.setObjectName("close_study_question");
    box.setDefaultButton(QMessageBox::No);
    if (box.exec() != QMessageBox::Yes) return false;
    m_status->setText(tr("stopping the study before closing..."));
    m_runner->stop_and_wait(60000);
    return true;
}

}  // namespace packlab::gui
