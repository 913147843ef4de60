#include "scene_panel.hpp"

#include <QDir>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSplitter>
#include <QVBoxLayout>
#include <algorithm>
#include <fmt/format.h>
#include <toml++/toml.h>

#include <filesystem>

#include "chart_widget.hpp"
#include "packlab/error.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/scene.hpp"
#include "param_form.hpp"

namespace fs = std::filesystem;

namespace packlab::gui {

ScenePanel::ScenePanel(const Registry& registry, QWidget* parent) : QWidget(parent), m_registry(registry) {
    auto* outer = new QHBoxLayout(this);
    auto* splitter = new QSplitter(Qt::Horizontal, this);
    outer->addWidget(splitter);

    auto* left = new QWidget(splitter);
    auto* layout = new QVBoxLayout(left);
    m_title = new QLabel(tr("No scene open (File > Open Scene)."), left);
    m_title->setWordWrap(true);
    layout->addWidget(m_title);
    auto* out_row = new QHBoxLayout;
    out_row->addWidget(new QLabel(tr("output folder"), left));
    m_out_dir = new QLineEdit(left);
    m_out_dir->setObjectName("output_dir");
    m_out_dir->setToolTip(tr("Where the run writes its packings, history.csv, run.json and results.json"));
    out_row->addWidget(m_out_dir, 1);
    layout->addLayout(out_row);
    // The state of an unfinished run folder that was opened (stopped, died, failed, busy).
    m_folder_state = new QLabel(left);
    m_folder_state->setObjectName("folder_state");
    m_folder_state->setWordWrap(true);
    m_folder_state->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_folder_state->setStyleSheet("QLabel { background: #fff3cd; color: #664d03; padding: 4px; }");
    m_folder_state->hide();
    layout->addWidget(m_folder_state);
    auto* scroll = new QScrollArea(left);
    m_forms_scroll = scroll;
    scroll->setWidgetResizable(true);
    // The forms scroll up and down only: their pane is kept as wide as their fields need (below).
    scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    m_forms_box = new QWidget(scroll);
    m_forms_layout = new QVBoxLayout(m_forms_box);
    m_forms_layout->addStretch(1);
    scroll->setWidget(m_forms_box);
    layout->addWidget(scroll, 1);
    auto* buttons = new QHBoxLayout;
    m_run = new QPushButton(tr("Run"), left);
    m_run->setObjectName("run_button");
    m_cancel = new QPushButton(tr("Cancel"), left);
    m_cancel->setObjectName("cancel_button");
    m_cancel->setEnabled(false);
    m_run->setEnabled(false);
    m_resume = new QPushButton(tr("Resume"), left);
    m_resume->setObjectName("resume_button");
    m_resume->hide();  // offered only for a run that stopped before its end
    buttons->addWidget(m_run);
    buttons->addWidget(m_resume);
    buttons->addWidget(m_cancel);
    layout->addLayout(buttons);
    m_progress = new QProgressBar(left);
    m_progress->setRange(0, 1000);
    m_progress->setValue(0);
    layout->addWidget(m_progress);
    m_status = new QLabel(left);
    m_status->setObjectName("run_status");
    m_status->setWordWrap(true);
    m_status->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_status);

    auto* right = new QSplitter(Qt::Vertical, splitter);
    m_history = new ChartWidget(right);
    m_history->clear(tr("The VEM history (CN and maximum overlap per stage) appears here while a scene runs."));
    m_log = new QPlainTextEdit(right);
    m_log->setObjectName("run_log");
    m_log->setReadOnly(true);
    m_log->setMaximumBlockCount(5000);
    right->addWidget(m_history);
    right->addWidget(m_log);
    splitter->addWidget(left);
    splitter->addWidget(right);
    splitter->setStretchFactor(1, 1);
    splitter->setChildrenCollapsible(false);

    connect(m_run, &QPushButton::clicked, this, [this] { start_run(); });
    connect(m_cancel, &QPushButton::clicked, this, &ScenePanel::cancel_run);
    connect(m_resume, &QPushButton::clicked, this, [this] { resume_run(); });
}

ScenePanel::~ScenePanel() {
    if (m_thread) {
        m_stop = true;
        m_thread->quit();
        m_thread->wait();
    }
}

void ScenePanel::load_scene(const std::string& path) {
    if (running()) throw UserError("a scene is running: cancel it before opening another");
    const Scene scene = packlab::load_scene(path, {}, &m_registry);  // throws the loader's message
    toml::table root = toml::parse_file(path);
    offer_resume("");
    m_folder_state->hide();

    for (auto& [name, form] : m_forms) form->deleteLater();
    m_forms.clear();
    m_overrides.clear();
    m_scene_path = path;
    m_scene_name = scene.name.empty() ? fs::path(path).stem().string() : scene.name;

    auto add_form = [&](const Schema& schema, const std::string& section) {
        const toml::table* given = root[section].as_table();
        auto* form = new ParamForm(schema, QString("[%1]").arg(QString::fromStdString(section)), given, m_forms_box);
        connect(form, &ParamForm::edited, this, [this, section](const QString& key, const QString& literal) {
            on_edited(section, key.toStdString(), literal.toStdString());
        });
        m_forms_layout->insertWidget(m_forms_layout->count() - 1, form);
        m_forms[section] = form;
    };
    // The sections that apply: a protocol builds its own particles and box, the plain job uses them.
    const std::vector<std::string> sections =
        scene.protocol_name.empty()
            ? std::vector<std::string>{"scene", "box", "damping", "integrator", "start", "relax", "output"}
            : std::vector<std::string>{"scene", "protocol", "damping", "integrator", "output"};
    for (const auto& section : sections) {
        if (section == "protocol") {
            add_form(m_registry.require(ComponentKind::protocol, scene.protocol_name).schema, "protocol");
            continue;
        }
        for (const auto& schema : scene_schemas())
            if (schema.component() == section) add_form(schema, section);
    }
    QString title = QString("<b>%1</b><br>%2").arg(QString::fromStdString(m_scene_name), QString::fromStdString(path));
    if (scene.protocol_name.empty())
        title += tr("<br>%1 species; [[species]], [[contact]] and [[metric]] tables are edited in the file.")
                     .arg(scene.species.size());
    else
        title += tr("<br>protocol %1; %2 metrics after the run ([[metric]] tables are edited in the file).")
                     .arg(QString::fromStdString(scene.protocol_name))
                     .arg(scene.metrics.size());
    m_title->setText(title);
    // Every field visible without dragging the splitter: the pane is at least as wide as the
    // widest form (labels, editors, the vertical scroll bar), and the splitter cannot shrink it.
    m_forms_box->adjustSize();
    m_forms_scroll->setMinimumWidth(m_forms_box->sizeHint().width() + m_forms_scroll->verticalScrollBar()->sizeHint().width() +
                                    2 * m_forms_scroll->frameWidth());
    if (m_out_dir->text().isEmpty())
        m_out_dir->setText(QDir::current().filePath(QString("out/%1-gui").arg(QString::fromStdString(m_scene_name))));
    m_run->setEnabled(true);
    m_status->setText(tr("Scene valid. Edit values (hover a name for its unit, range and doc), then Run."));
}

std::vector<std::string> ScenePanel::overrides_with(const std::string& dotted, const std::string& literal) const {
    std::vector<std::string> out;
    for (const auto& [k, v] : m_overrides)
        if (k != dotted) out.push_back(k + "=" + v);
    if (!dotted.empty()) out.push_back(dotted + "=" + literal);
    return out;
}

std::vector<std::string> ScenePanel::overrides() const { return overrides_with("", ""); }

void ScenePanel::on_edited(const std::string& section, const std::string& key, const std::string& literal) {
    ParamForm* form = m_forms.at(section);
    const std::string dotted = section + "." + key;
    try {
        packlab::load_scene(m_scene_path, overrides_with(dotted, literal), &m_registry);
        m_overrides[dotted] = literal;
        form->mark(key, {});
    } catch (const std::exception& e) {
        // Refused: the previous value stays in force; the editor shows why.
        form->mark(key, QString::fromStdString(e.what()));
    }
    bool problems = false;
    for (const auto& [name, f] : m_forms) problems = problems || f->has_problems();
    m_run->setEnabled(!problems && !running());
    m_status->setText(problems ? tr("Fix the values marked in red to run.") : tr("Scene valid."));
}

QString ScenePanel::edit(const std::string& section, const std::string& key, const QString& text) {
    ParamForm* f = form(section);
    if (!f || !f->set_text(key, text))
        return tr("no editor for %1.%2").arg(QString::fromStdString(section), QString::fromStdString(key));
    return f->problem(key);  // set_text ran on_edited synchronously
}

ParamForm* ScenePanel::form(const std::string& section) const {
    const auto it = m_forms.find(section);
    return it == m_forms.end() ? nullptr : it->second;
}

void ScenePanel::set_output_dir(const QString& dir) { m_out_dir->setText(dir); }
QString ScenePanel::output_dir() const { return m_out_dir->text(); }

void ScenePanel::offer_resume(const std::string& dir) {
    m_resumable_dir = dir;
    m_resume->setVisible(!dir.empty());
    m_resume->setEnabled(!dir.empty() && !running());
    m_resume->setToolTip(dir.empty() ? QString()
                                     : tr("Continue %1 from its checkpoint, as packlab run --resume %1 does")
                                           .arg(QString::fromStdString(dir)));
}

void ScenePanel::show_unfinished_run(const std::string& dir, const FolderContents& found) {
    if (running()) throw UserError("a scene is running: cancel it before opening another run");
    const RecordedRun recorded = recorded_run(dir);  // the same record `packlab run --resume` reads
    load_scene(recorded.scene_path);
    m_out_dir->setText(QString::fromStdString(dir));
    const QString where = found.stage.empty() ? QString() : tr(" (in its %1 stage)").arg(QString::fromStdString(found.stage));
    QString state;
    bool resumable = false;
    if (found.state == "stopped" || found.stale) {
        state = found.stale ? tr("<b>Stopped</b>: this run ended before its end without saying so (run.json says "
                                 "running, but no process holds the folder).")
                            : tr("<b>Stopped</b>%1: this run was stopped before its end.").arg(where);
        state += (found.kept.empty() ? tr(" Its checkpoint holds the last finished stage")
                                     : tr(" Its checkpoint holds %1").arg(QString::fromStdString(found.kept).toHtmlEscaped())) +
                 tr("; <b>Resume</b> continues it from there, as <tt>packlab run --resume %1</tt> does.")
                     .arg(QString::fromStdString(dir).toHtmlEscaped());
        resumable = true;
    } else if (found.state == "running") {
        state = tr("<b>Running</b>: another packlab process is writing this run now; open it again when it ends.");
    } else {
        state = tr("<b>%1</b>%2: %3").arg(QString::fromStdString(found.state), where,
                                        tr("the run did not finish; its run.json says why."));
    }
    m_folder_state->setText(state);
    m_folder_state->show();
    offer_resume(resumable ? dir : std::string());
    QStringList sets;
    for (const auto& o : recorded.overrides) sets << QString::fromStdString(o);
    m_status->setText(sets.isEmpty() ? tr("The run's recorded scene is shown.")
                                     : tr("The run's recorded scene is shown; it ran with %1.").arg(sets.join(", ")));
}

void ScenePanel::set_running(bool on) {
    m_run->setEnabled(!on && !m_scene_path.empty());
    m_resume->setEnabled(!on && !m_resumable_dir.empty());
    m_cancel->setEnabled(on);
    m_out_dir->setEnabled(!on);
    m_forms_box->setEnabled(!on);
    emit running_changed(on);
}

bool ScenePanel::start_run() {
    if (running() || m_scene_path.empty()) return false;
    const std::string out = m_out_dir->text().trimmed().toStdString();
    if (out.empty()) {
        m_status->setText(tr("Give an output folder."));
        return false;
    }
    // One run per folder (the same policy as `packlab run`): a folder holding another run is
    // replaced only when the user says so, and only packlab's files go.
    FolderMode mode = FolderMode::fresh;
    const FolderContents found = inspect_folder(out);
    if (found.holds_run()) {
        QMessageBox box(QMessageBox::Question, tr("Output folder holds a run"),
                        tr("%1 holds %2.\nReplace it? Only packlab's files are removed; your other files stay.")
                            .arg(QString::fromStdString(out), QString::fromStdString(found.describe())),
                        QMessageBox::Yes | QMessageBox::No, this);
        box.setObjectName("replace_run_question");
        box.setDefaultButton(QMessageBox::No);
        if (box.exec() != QMessageBox::Yes) return false;
        mode = FolderMode::replace;
        // The new run clears the folder as it opens it (packlab run --force): what was opened
        // from it goes, so no old packing is shown as if it were the folder's.
        emit folder_replaced(QString::fromStdString(out));
    }
    return launch(RunRequest{m_scene_path, overrides(), out, mode});
}

bool ScenePanel::resume_run() {
    if (running() || m_resumable_dir.empty()) return false;
    RecordedRun recorded;
    try {
        recorded = recorded_run(m_resumable_dir);
    } catch (const std::exception& e) {
        m_status->setText(QString::fromStdString(e.what()));
        return false;
    }
    return launch(RunRequest{recorded.scene_path, recorded.overrides, m_resumable_dir, FolderMode::resume});
}

bool ScenePanel::launch(const RunRequest& request) {
    const std::string out = request.out_dir;
    const bool resuming = request.mode == FolderMode::resume;
    offer_resume("");
    m_folder_state->hide();
    m_run_dir = out;
    m_stop = false;
    m_log->clear();
    show_progress(0.0);
    m_history->clear(tr("waiting for the first stage..."));
    m_last_stage.clear();
    m_status->setText((resuming ? tr("Resuming %1 ...") : tr("Running into %1 ...")).arg(QString::fromStdString(out)));

    m_thread = new QThread(this);
    auto* worker = new RunWorker(m_registry, request, &m_stop);
    worker->moveToThread(m_thread);
    connect(m_thread, &QThread::started, worker, &RunWorker::run);
    connect(worker, &RunWorker::log_text, this, [this](const QString& text) {
        m_log->moveCursor(QTextCursor::End);
        m_log->insertPlainText(text);
    });
    connect(worker, &RunWorker::progress, this, [this](double fraction, const QString& what) {
        show_progress(fraction);
        m_status->setText(tr("Running: %1").arg(what));
    });
    connect(worker, &RunWorker::snapshot, this, [this](const std::shared_ptr<const StageSnapshot>& shot) {
        m_last_stage = QString::fromStdString(shot->what);
        try {
            auto doc = document_from_packing(shot->state, m_scene_name + " (" + shot->what + ")", m_run_dir);
            emit live_document(doc);
        } catch (const std::exception& e) {
            m_status->setText(QString::fromStdString(e.what()));
        }
        refresh_history();
    });
    auto done = [this, worker] {
        worker->deleteLater();
        m_thread->quit();
        m_thread->wait();
        m_thread->deleteLater();
        m_thread = nullptr;
        set_running(false);
    };
    m_output_problem.clear();
    connect(worker, &RunWorker::output_problem, this, [this](const QString& message) { m_output_problem = message; });
    connect(worker, &RunWorker::finished, this, [this, done](const std::shared_ptr<const SceneRunOutcome>& outcome) {
        done();
        refresh_history();
        if (outcome->already_finished) {
            const QString msg = tr("%1 is finished; nothing to resume (File > Open shows it).").arg(QString::fromStdString(m_run_dir));
            m_status->setText(msg);
            emit run_stopped(false, msg);
            return;
        }
        if (outcome->interrupted) {
            // What is kept is what the checkpoint holds, as the protocol that wrote it says
            // (outcome->kept, also run.json's "kept"), not the last stage shown: the VEM shows its
            // refinement trials but checkpoints none of them.
            const QString kept = QString::fromStdString(outcome->kept);
            QString msg = kept.isEmpty() ? tr("Cancelled. Kept: the checkpoint (the protocol does not say of which stage).")
                                         : tr("Cancelled. Kept: %1 (the checkpoint).").arg(kept);
            if (!kept.isEmpty() && !m_last_stage.isEmpty() && m_last_stage != kept)
                msg += tr(" The view shows %1, which is not kept.").arg(m_last_stage);
            msg += tr(" Resume continues after it (as packlab run --resume %1).").arg(QString::fromStdString(m_run_dir));
            m_status->setText(msg);
            offer_resume(m_run_dir);
            emit run_stopped(true, msg);
            return;
        }
        show_progress(1.0);
        try {
            auto doc = document_from_packing(outcome->packing, m_scene_name, m_run_dir);
            doc->results = outcome->results;
            if (fs::is_regular_file(fs::path(m_run_dir) / "history.csv"))
                doc->history = render::read_vem_history((fs::path(m_run_dir) / "history.csv").string());
            m_status->setText(m_output_problem.isEmpty()
                                  ? tr("Finished: outputs in %1").arg(QString::fromStdString(m_run_dir))
                                  : tr("Finished, but %1").arg(m_output_problem));
            emit run_finished(doc);
        } catch (const std::exception& e) {
            m_status->setText(QString::fromStdString(e.what()));
            emit run_stopped(false, QString::fromStdString(e.what()));
        }
    });
    connect(worker, &RunWorker::failed, this, [this, done](const QString& message) {
        done();
        m_status->setText(tr("Failed: %1").arg(message));
        emit run_stopped(false, message);
    });
    set_running(true);
    m_thread->start();
    return true;
}

void ScenePanel::show_progress(double fraction) {
    if (fraction < 0.0) {
        m_progress->setRange(0, 0);  // busy: the protocol cannot say how much is left
        return;
    }
    m_progress->setRange(0, 1000);
    m_progress->setValue(static_cast<int>(1000 * std::min(fraction, 1.0)));
}

void ScenePanel::cancel_run() {
    if (!running()) return;
    m_stop = true;
    m_status->setText(tr("Cancelling: the stage in progress is discarded ..."));
}

void ScenePanel::refresh_history() {
    const fs::path csv = fs::path(m_run_dir) / "history.csv";
    std::error_code ec;
    if (!fs::is_regular_file(csv, ec)) return;
    try {
        const Result history = render::read_vem_history(csv.string());
        if (history.series.empty() || history.series.front().rows.empty()) return;
        m_history->show_curves(render::curves_for_series(history, "history", m_scene_name),
                               render::chart_options_for_series(history, "history"));
    } catch (const std::exception& e) {
        m_history->clear(QString::fromStdString(e.what()));
    }
}

}  // namespace packlab::gui
