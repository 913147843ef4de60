// The GUI's Study tab driven with QTest under Xvfb (label gui), on study folders made by the real
// `packlab study` with the real plugins: opening one shows its points, runs, tables, fits and
// figures; a row opens its run's packing; Start, Stop and Resume (the tab's own buttons) run the
// study to the end; closing the window while a study runs asks, and leaves no process behind.
#include <QApplication>
#include <QCheckBox>
#include <QDir>
#include <QFile>
#include <QHeaderView>
#include <QImage>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QStandardPaths>
#include <QTabWidget>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <signal.h>

#include <cerrno>
#include <fstream>

#include "main_window.hpp"
#include "packlab/run_folder.hpp"
#include "run_worker.hpp"
#include "study_folder.hpp"
#include "study_runner.hpp"
#include "study_view.hpp"
#include "vtk_canvas.hpp"

using namespace packlab;
using packlab::gui::MainWindow;
using packlab::gui::StudyView;

namespace {

const QString quick_scene = QString(PACKLAB_SOURCE_DIR) + "/scenes/quick.toml";

// The quick scene at 150 structural particles and 150 or 300 voids, short cycles: about 2 s a
// run (as tests/cli/test_study_cli.cpp). One table and one fit, declared as a user would.
QString tiny_study_text(const QString& seeds, const QString& n_void = "150, 300", const QString& n_structural = "150",
                        const QString& relax = "400") {
    return QString("[study]\nname = \"tiny\"\nscene = \"%1\"\nseeds = [%2]\n[sweep]\n"
                   "\"protocol.n_void\" = [%3]\n\"protocol.n_structural\" = [%4]\n"
                   "\"protocol.steps_per_cycle\" = [800]\n\"protocol.blowup_relax_steps\" = [%5]\n"
                   "[[fit]]\nname = \"cn_line\"\nmodel = \"line\"\nx = \"protocol.n_void\"\ny = \"vem.cn\"\n"
                   "[[table]]\nname = \"cn_table\"\nrows = \"protocol.n_void\"\ncolumns = [\"vem.cn\", \"pore_size.a\"]\n")
        .arg(quick_scene, seeds, n_void, n_structural, relax);
}

QString write_text(const QString& path, const QString& text) {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly)) return {};
    f.write(text.toUtf8());
    return path;
}

QString cell_text(const QTableWidget* t, int row, int col) {
    const QTableWidgetItem* item = t->item(row, col);
    return item ? item->text() : QString();
}

int column_of(const QTableWidget* t, const QString& header) {
    for (int c = 0; c < t->columnCount(); ++c)
        if (t->horizontalHeaderItem(c) && t->horizontalHeaderItem(c)->text() == header) return c;
    return -1;
}

QJsonObject read_json(const QString& path) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) return {};
    return QJsonDocument::fromJson(f.readAll()).object();
}

// Answers the next "a study is running" question with `button` once it is up.
void answer_close_question(QMessageBox::StandardButton button) {
    auto* timer = new QTimer;
    QObject::connect(timer, &QTimer::timeout, [timer, button] {
        auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
        if (!box || box->objectName() != "close_study_question") return;
        timer->stop();
        timer->deleteLater();
        QTest::mouseClick(box->button(button), Qt::LeftButton);
    });
    timer->start(50);
}

// A user's double-click: press and release, then the second press (Qt's double-click event) and
// release. QTest::mouseDClick alone lacks the first press, which item views need.
void double_click(QAbstractItemView* view, const QModelIndex& index) {
    const QPoint at = view->visualRect(index).center();
    QTest::mouseClick(view->viewport(), Qt::LeftButton, {}, at);
    QTest::mouseDClick(view->viewport(), Qt::LeftButton, {}, at);
}

}  // namespace

class GuiStudyTest : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;

    std::unique_ptr<MainWindow> window() {
        auto w = std::make_unique<MainWindow>();
        w->resize(1280, 860);
        w->show();
        [&] { QVERIFY(QTest::qWaitForWindowExposed(w.get())); }();
        return w;
    }

    // A finished tiny study (2 points x 1 seed) made by the real `packlab study`, as a user
    // would on the command line, with one PNG in figures/ standing in for the study's figures.
    QString finished_study() {
        const QString out = m_dir.filePath("finished");
        if (QFile::exists(out + "/study.json")) return out;
        const QString file = write_text(m_dir.filePath("tiny1.toml"), tiny_study_text("1"));
        QProcess p;
        p.setProcessChannelMode(QProcess::MergedChannels);
        p.start(QString(PACKLAB_BINARY_DIR) + "/headless/packlab", {"study", file, "-o", out, "--no-report"});
        [&] {
            QVERIFY(p.waitForFinished(300000));
            QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0, p.readAll().constData());
        }();
        QDir(out).mkpath("figures");
        QImage figure(64, 48, QImage::Format_RGB32);
        figure.fill(Qt::darkCyan);
        figure.save(out + "/figures/fig_a.png");
        return out;
    }

    QPushButton* button(MainWindow* w, const char* name) { return w->study_view()->findChild<QPushButton*>(name); }

private slots:
    void initTestCase() { QVERIFY(m_dir.isValid()); }

    // A study folder opens (as from the command line) into the Study tab: its points with the
    // swept values and study.json's means, its runs' states, its [[table]], its fit with the
    // errors a two-point line cannot have shown as unknown, and its figures.
    void opens_a_study_folder() {
        const QString dir = finished_study();
        auto w = window();
        QVERIFY2(w->open_path(dir), qPrintable(w->last_error()));
        StudyView* view = w->study_view();
        QCOMPARE(qobject_cast<QTabWidget*>(w->centralWidget())->currentWidget(), static_cast<QWidget*>(view));
        const QJsonObject summary = read_json(dir + "/study.json");
        const QJsonArray points = summary.value("points").toArray();
        QCOMPARE(points.size(), 2);

        QTableWidget* t = view->points_table();
        QCOMPARE(t->rowCount(), 2);
        const int key = column_of(t, "protocol.n_void");
        QVERIFY(key > 0);
        // Every scalar study.json carries is a column, none other (the view names no metric).
        QStringList scalars = points.at(0).toObject().value("mean").toObject().keys();
        for (const QString& s : scalars) QVERIFY2(column_of(t, s) > 0, qPrintable(s));
        // point, the one swept key that varies (n_void), n, runs finished, the scalars; the keys
        // with one value at every point are named once, in the title.
        QCOMPARE(summary.value("keys").toArray().size(), 4);
        QCOMPARE(t->columnCount(), 1 + 1 + 2 + scalars.size());
        const QString title = view->findChild<QLabel*>("study_title")->text();
        QVERIFY2(title.contains("protocol.n_structural = 150") && title.contains("protocol.steps_per_cycle = 800"),
                 qPrintable(title));
        for (int row = 0; row < 2; ++row) {
            const QJsonObject p = points.at(row).toObject();
            QCOMPARE(cell_text(t, row, 0), p.value("label").toString());
            QCOMPARE(cell_text(t, row, key), QString::number(p.value("set").toObject().value("protocol.n_void").toInt()));
            // One seed: the mean alone, as study.json has it (its sd is 0 by definition).
            for (const QString s : {"vem.cn", "pore_size.a"})
                QCOMPARE(cell_text(t, row, column_of(t, s)),
                         QString::number(p.value("mean").toObject().value(s).toDouble(), 'g', 5));
        }
        QCOMPARE(cell_text(t, 0, 0), QString("n_void=150"));

        QTableWidget* runs = view->runs_table();
        QCOMPARE(runs->rowCount(), 2);
        QCOMPARE(cell_text(runs, 0, 0), QString("runs/n_void=150-s1"));
        QCOMPARE(cell_text(runs, 1, 3), QString("finished"));

        // The [[table]]: DIR/cn_table.csv's rows, sorted by n_void.
        QTableWidget* table = view->table_view("cn_table");
        QVERIFY(table);
        QCOMPARE(table->rowCount(), 2);
        QCOMPARE(table->horizontalHeaderItem(0)->text(), QString("protocol.n_void"));
        QCOMPARE(cell_text(table, 0, 0), QString("150"));
        QCOMPARE(cell_text(table, 1, 0), QString("300"));
        QVERIFY(column_of(table, "vem.cn") > 0);
        QVERIFY(!cell_text(table, 1, column_of(table, "vem.cn")).isEmpty());

        // The fit: a line through two one-seed points has exact parameters, R^2 = 1 and errors
        // that cannot be known (study.json's null).
        QTableWidget* fits = view->fits_table();
        int slope = -1;
        for (int row = 0; row < fits->rowCount(); ++row)
            if (cell_text(fits, row, 0) == "cn_line" && cell_text(fits, row, 2) == "slope") slope = row;
        QVERIFY2(slope >= 0, "no slope row for the cn_line fit");
        QCOMPARE(cell_text(fits, slope, 4), QString("unknown"));
        QCOMPARE(cell_text(fits, slope, 5), QString("1"));
        const QJsonObject line = summary.value("fits").toObject().value("cn_line").toArray().at(0).toObject();
        QCOMPARE(cell_text(fits, slope, 3), QString::number(line.value("slope").toDouble(), 'g', 5));

        QCOMPARE(view->figure_list()->count(), 1);
        QCOMPARE(view->figure_list()->item(0)->text(), QString("fig_a.png"));
        // A finished study has nothing to resume.
        QVERIFY(!button(w.get(), "resume_study")->isEnabled());
    }

    // Double-clicking a point's row, or a run's, opens that run folder's packing in the views.
    void opens_a_run_from_a_study_row() {
        const QString dir = finished_study();
        auto w = window();
        QVERIFY(w->open_path(dir));
        QTableWidget* t = w->study_view()->points_table();
        QTest::qWait(50);
        double_click(t, t->model()->index(1, 0));
        QTRY_VERIFY(w->current_document());
        QCOMPARE(QDir(QString::fromStdString(w->current_document()->source)).absolutePath(),
                 QDir(dir + "/runs/n_void=300-s1").absolutePath());
        QCOMPARE(w->current_document()->frame.size(), std::size_t(150));  // the structural particles, voids gone
        QVERIFY(w->current_document()->result("pore_size"));               // with the run's results.json
        auto* tabs = qobject_cast<QTabWidget*>(w->centralWidget());
        QCOMPARE(tabs->tabText(tabs->currentIndex()), QString("3D"));
        w->show_tab("Study");
        QTableWidget* runs = w->study_view()->runs_table();
        QTest::qWait(50);
        double_click(runs, runs->model()->index(0, 0));
        QTRY_COMPARE(w->documents().size(), std::size_t(2));
        QCOMPARE(QDir(QString::fromStdString(w->current_document()->source)).absolutePath(),
                 QDir(dir + "/runs/n_void=150-s1").absolutePath());
    }

    // A study run at a terminal (`packlab study`, not this tab) is watched too once its folder is
    // open: the Runs tab follows the run folders' states, and the points' aggregates appear when
    // the study writes study.json at its end.
    void watches_a_study_run_from_the_command_line() {
        // Blow-up relaxations 10x the other tests' (4000 steps): on a lightly loaded machine the
        // 400-step study ended before the window had opened its folder, and the test failed
        // with nothing to watch (seen at load 2.5, 22 Dec 2026).
        const QString file = write_text(m_dir.filePath("cli.toml"), tiny_study_text("1", "150, 300", "150", "4000"));
        const QString out = m_dir.filePath("from_cli");
        QProcess p;
        p.setProcessChannelMode(QProcess::MergedChannels);
        p.start(QString(PACKLAB_BINARY_DIR) + "/headless/packlab", {"study", file, "-o", out, "--no-report"});
        QVERIFY(p.waitForStarted());
        QTRY_VERIFY_WITH_TIMEOUT(gui::is_study_folder(out), 60000);
        auto w = window();
        QVERIFY(w->open_path(out));
        StudyView* view = w->study_view();
        auto finished_rows = [&] {
            int n = 0;
            for (int row = 0; row < view->runs_table()->rowCount(); ++row) n += cell_text(view->runs_table(), row, 3) == "finished";
            return n;
        };
        QCOMPARE(view->runs_table()->rowCount(), 2);
        QVERIFY2(finished_rows() < 2, "the study ended before its folder was opened: nothing to watch");
        QVERIFY(!view->study().has_summary);
        QVERIFY(p.waitForFinished(300000));
        QCOMPARE(p.exitCode(), 0);
        QTRY_COMPARE_WITH_TIMEOUT(finished_rows(), 2, 5000);
        QTRY_VERIFY_WITH_TIMEOUT(view->study().has_summary, 5000);
        QTableWidget* t = view->points_table();
        for (int row = 0; row < 2; ++row) QCOMPARE(cell_text(t, row, column_of(t, "n")), QString("1"));
        QVERIFY(column_of(t, "vem.cn") > 0);
    }

    // Start, Stop and Resume with the tab's own buttons: the study runs through the real packlab
    // study, stops after its first finished run with the others marked (exit 130), and resumes to
    // the end without running the finished runs again (the study's own count says so).
    void starts_stops_and_resumes_a_study() {
        const QString file = write_text(m_dir.filePath("tiny2.toml"), tiny_study_text("1, 2"));
        const QString out = m_dir.filePath("started");
        auto w = window();
        w->show_tab("Study");
        StudyView* view = w->study_view();
        view->set_study_file(file);
        view->set_output_dir(out);
        view->findChild<QCheckBox*>("study_no_report")->setChecked(true);
        QSignalSpy ended(view->runner(), &gui::StudyRunner::finished);
        QTest::mouseClick(button(w.get(), "start_study"), Qt::LeftButton);
        QVERIFY(view->running());
        QVERIFY(button(w.get(), "stop_study")->isEnabled());
        // Watched: the Runs tab follows the run folders' states.
        auto finished_rows = [&] {
            int n = 0;
            for (int row = 0; row < view->runs_table()->rowCount(); ++row) n += cell_text(view->runs_table(), row, 3) == "finished";
            return n;
        };
        QTRY_VERIFY_WITH_TIMEOUT(finished_rows() >= 1, 120000);
        QCOMPARE(view->runs_table()->rowCount(), 4);
        QTest::mouseClick(button(w.get(), "stop_study"), Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(!view->running(), 60000);
        QCOMPARE(ended.count(), 1);
        QCOMPARE(ended.at(0).at(0).toInt(), 130);
        const int finished_before = finished_rows();
        QVERIFY2(finished_before >= 1 && finished_before < 4, qPrintable(QString::number(finished_before)));
        for (int row = 0; row < 4; ++row) QVERIFY(cell_text(view->runs_table(), row, 3) != "running");
        const QString status = view->findChild<QLabel*>("study_status")->text();
        QVERIFY2(status.contains("stopped") && status.contains("Resume"), qPrintable(status));
        // The points with unfinished runs are marked (they say how many of their runs finished).
        bool marked = false;
        for (int row = 0; row < 2; ++row) marked |= cell_text(view->points_table(), row, column_of(view->points_table(), "runs finished")) != "2 of 2";
        QVERIFY(marked);
        QVERIFY(button(w.get(), "resume_study")->isEnabled());

        QTest::mouseClick(button(w.get(), "resume_study"), Qt::LeftButton);
        QVERIFY(view->running());
        QTRY_VERIFY_WITH_TIMEOUT(!view->running(), 180000);
        QCOMPARE(ended.count(), 2);
        QCOMPARE(ended.at(1).at(0).toInt(), 0);
        QCOMPARE(finished_rows(), 4);
        const QString log = view->findChild<QPlainTextEdit*>("study_log")->toPlainText();
        QVERIFY2(log.contains(QString("%1 finished before, %2 to run").arg(finished_before).arg(4 - finished_before)),
                 qPrintable(log));
        QTableWidget* t = view->points_table();
        for (int row = 0; row < 2; ++row) QCOMPARE(cell_text(t, row, column_of(t, "n")), QString("2"));
        QVERIFY(cell_text(t, 0, column_of(t, "vem.cn")).contains(QString::fromUtf8(" ± ")));  // two seeds: a spread
        QVERIFY(!button(w.get(), "resume_study")->isEnabled());
        QVERIFY(view->table_view("cn_table") && view->table_view("cn_table")->rowCount() == 2);
    }

    // A window destroyed while its study runs (the application quitting, as opposed to a user's
    // close) stops the study, waits for it and crashes nothing: the study's output during the
    // wait must not reach a half-destroyed view (it did, SIGSEGV in refresh_run_states).
    void destroying_the_window_stops_its_study() {
        const QString file = write_text(m_dir.filePath("big.toml"), tiny_study_text("1", "3000", "3000", "2000"));
        const QString out = m_dir.filePath("destroyed");
        auto w = window();
        StudyView* view = w->study_view();
        view->set_study_file(file);
        view->set_output_dir(out);
        view->findChild<QCheckBox*>("study_no_report")->setChecked(true);
        QVERIFY(view->start_study());
        const qint64 pid = view->runner()->pid();
        QTRY_VERIFY_WITH_TIMEOUT(inspect_folder((out + "/runs/base-s1").toStdString()).state == "running", 120000);
        w.reset();
        QVERIFY2(::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH, "the study process is still there");
        QCOMPARE(QString::fromStdString(inspect_folder((out + "/runs/base-s1").toStdString()).state), QString("stopped"));
    }

    // Closing the window while a study runs asks first: No keeps both, Yes stops the study (its
    // runs at a safe point, resumable) and waits for it, so no process is left running.
    void closing_during_a_study_asks_and_stops_it() {
        // Big enough (3000 + 3000 particles) to be still running when the window closes.
        const QString file = write_text(m_dir.filePath("big.toml"), tiny_study_text("1", "3000", "3000", "2000"));
        const QString out = m_dir.filePath("closing");
        auto w = window();
        StudyView* view = w->study_view();
        view->set_study_file(file);
        view->set_output_dir(out);
        view->findChild<QCheckBox*>("study_no_report")->setChecked(true);
        QVERIFY(view->start_study());
        const qint64 pid = view->runner()->pid();
        QVERIFY(pid > 0);
        // Once a run is under way: its run.json says running.
        QTRY_VERIFY_WITH_TIMEOUT(inspect_folder((out + "/runs/base-s1").toStdString()).state == "running", 120000);

        answer_close_question(QMessageBox::No);
        QVERIFY(!w->close());
        QVERIFY(w->isVisible());
        QVERIFY(view->running());

        answer_close_question(QMessageBox::Yes);
        QVERIFY(w->close());
        QVERIFY(!view->running());
        QVERIFY2(::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH, "the study process is still there");
        // The run stopped at a safe point (not killed while "running"), and holds no lock.
        const FolderContents run = inspect_folder((out + "/runs/base-s1").toStdString());
        QCOMPARE(QString::fromStdString(run.state), QString("stopped"));
        QVERIFY(!run.stale);
    }

    // The screenshots in docs/gui.md, made here at 1024x768 (the smallest size issue 15 asks
    // for) on a tiny study with one real figure: the Points tab and the Figures tab. Checks that
    // the controls and the points' first columns lie within the window (widget geometry).
    void screenshots_of_the_study_tab() {
        const QString file = write_text(m_dir.filePath("shot.toml"),
                                        tiny_study_text("1, 2") + "[[figure]]\nname = \"cn_vs_n_void\"\n"
                                                                  "x = \"protocol.n_void\"\ny = \"vem.cn\"\nfit = \"cn_line\"\n");
        const QString out = m_dir.filePath("shot");
        QProcess p;
        p.setProcessChannelMode(QProcess::MergedChannels);
        p.start(QString(PACKLAB_BINARY_DIR) + "/headless/packlab", {"study", file, "-o", out, "--no-report"});
        QVERIFY(p.waitForFinished(300000));
        QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0, p.readAll().constData());
        auto w = window();
        w->resize(1024, 768);
        QVERIFY(w->open_path(out));
        QTest::qWait(200);
        StudyView* view = w->study_view();
        // The window really is 1024x768 (a layout too wide for it would have grown it).
        QCOMPARE(w->size(), QSize(1024, 768));
        const QRect visible(0, 0, 1024, 768);
        auto inside = [&](QWidget* widget) {
            const QRect r(widget->mapTo(w.get(), QPoint(0, 0)), widget->size());
            return widget->isVisible() && visible.contains(r);
        };
        for (const char* name : {"start_study", "stop_study", "resume_study"}) QVERIFY2(inside(button(w.get(), name)), name);
        QVERIFY(inside(view->findChild<QWidget*>("study_file")));
        QVERIFY(inside(view->findChild<QWidget*>("study_output_dir")));
        QTableWidget* t = view->points_table();
        QVERIFY(inside(t));
        for (int c = 0; c < 3; ++c)  // point, the first swept key, the next: readable without scrolling
            QVERIFY2(t->horizontalHeader()->sectionViewportPosition(c) + t->horizontalHeader()->sectionSize(c) <= t->viewport()->width(),
                     qPrintable(QString("column %1").arg(c)));
        const QString points_png = QString(PACKLAB_BINARY_DIR) + "/gui-study-points.png";
        QVERIFY(w->grab().save(points_png, "PNG"));
        view->tabs()->setCurrentWidget(view->figure_list());
        QTest::qWait(100);
        QCOMPARE(view->figure_list()->count(), 1);
        QVERIFY(inside(view->figure_list()));
        const QString figures_png = QString(PACKLAB_BINARY_DIR) + "/gui-study-figures.png";
        QVERIFY(w->grab().save(figures_png, "PNG"));
        qInfo("wrote %s and %s", qPrintable(points_png), qPrintable(figures_png));
    }
};

int main(int argc, char** argv) {
    gui::set_default_surface_format();
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);  // recent files go to a test location
    gui::register_run_types();
    GuiStudyTest test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_gui_study.moc"
