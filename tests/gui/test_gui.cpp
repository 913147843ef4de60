// packlab-gui driven with QTest under Xvfb (label gui): open packings, move the slice, pick, compute
// metrics, run and cancel scenes, compare, export; every view checked for the particles' colours
// where they are expected, not only for "not blank".
#include <QApplication>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QLineEdit>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QFontInfo>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPlainTextEdit>
#include <QProcess>
#include <QProgressBar>
#include <QScrollArea>
#include <QPushButton>
#include <QSignalSpy>
#include <QSlider>
#include <QStandardPaths>
#include <QHeaderView>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QXmlStreamReader>
#include <QToolButton>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkInteractorObserver.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkChartXY.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkPlotLine.h>
#include <vtkTable.h>
#include <vtkStringArray.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkActor2DCollection.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkRendererCollection.h>
#include <vtkGenericOpenGLRenderWindow.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include "chart_widget.hpp"
#include "command_line.hpp"
#include "compare_view.hpp"
#include "main_window.hpp"
#include "metrics_panel.hpp"
#include "packlab/analysis.hpp"
#include "packlab/box.hpp"
#include "packlab/result_io.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/packing.hpp"
#include "packlab/placement.hpp"
#include "packlab/random.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/style.hpp"
#include "packlab/simulation.hpp"
#include "packlab/state.hpp"
#include "param_form.hpp"
#include "run_worker.hpp"
#include "scene_panel.hpp"
#include "slice_export_dialog.hpp"
#include "slice_widget.hpp"
#include "slice_overlay.hpp"
#include "view3d_camera.hpp"
#include "view3d_widget.hpp"
#include "vtk_canvas.hpp"

namespace fs = std::filesystem;
using namespace packlab;
using packlab::gui::CommandLine;
using packlab::gui::MainWindow;
using packlab::gui::parse_command_line;

namespace {

constexpr double r_s = 2.5e-7;  // the paper's structural radius, m

// A random packing of two species (radius r_S and 0.7 r_S) at volume fraction 0.3, no overlaps.
Packing two_species_packing(std::int64_t n0, std::int64_t n1, std::uint64_t seed) {
    // 4/3 pi r^3 in units of r_S, for r = 1 and 0.7.
    const double v = static_cast<double>(n0) * 4.18879 + static_cast<double>(n1) * 4.18879 * 0.343;
    const double edge = std::cbrt(v / 0.3);
    State state;
    Random rng(seed);
    place_random(state, PeriodicBox(edge), {{0, n0, 1.0, 1.0}, {1, n1, 0.7, 0.343}}, rng);
    return packing_from_state(state, edge, r_s, {"S", "T"}, {2500.0, 2500.0});
}

std::string write_packing_file(const QTemporaryDir& dir, const std::string& name, const Packing& p) {
    const std::string path = dir.filePath(QString::fromStdString(name)).toStdString();
    write_packing(path, p);
    return path;
}

// A VEM scene small enough for seconds: 150 structural and 150 void particles (as tests/vem).
std::string tiny_scene(const QTemporaryDir& dir, const std::string& name, const std::string& extra,
                       int steps_per_cycle = 1500) {
    const std::string path = dir.filePath(QString::fromStdString(name + ".toml")).toStdString();
    std::ofstream(path) << "[scene]\nname = \"" << name << "\"\n[protocol]\nname = \"vem\"\nn_structural = 150\n"
                        << "n_void = 150\nvolume_fraction = 0.4\nsteps_per_cycle = " << steps_per_cycle
                        << "\nblowup_steps = 4\nblowup_relax_steps = 800\nseed = 3\n" << extra;
    return path;
}

// True when `c` has the hue of `target`: shading scales a colour, so compare chromaticities
// (r, g, b) / (r + g + b), and skip near-black and near-white pixels.
bool same_hue(QRgb c, const render::Rgb& target) {
    const double r = qRed(c), g = qGreen(c), b = qBlue(c), sum = r + g + b;
    if (sum < 60 || (r > 235 && g > 235 && b > 235)) return false;
    const double tsum = target[0] + target[1] + target[2];
    return std::abs(r / sum - target[0] / tsum) < 0.04 && std::abs(g / sum - target[1] / tsum) < 0.04 &&
           std::abs(b / sum - target[2] / tsum) < 0.04;
}

double fraction_like(const QImage& img, const render::Rgb& target) {
    std::size_t n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) n += same_hue(img.pixel(x, y), target);
    return static_cast<double>(n) / std::max(1, img.width() * img.height());
}

// The share of pixels that carry colour (not white, black or grey): drawn particles.
double colourful_fraction(const QImage& img) {
    std::size_t n = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const QRgb c = img.pixel(x, y);
            const int hi = std::max({qRed(c), qGreen(c), qBlue(c)}), lo = std::min({qRed(c), qGreen(c), qBlue(c)});
            n += hi - lo > 40;
        }
    return static_cast<double>(n) / std::max(1, img.width() * img.height());
}

// The pixel of the slice image at which the top-most sphere of the slab (largest w + r: nothing
// can cover its centre) is drawn, and its species: from the same geometry the view uses.
struct Expected {
    int x, y, species;
    long index = -1;  // into the frame
};
Expected top_particle_pixel(const Frame& frame, const render::SliceOptions& o, const QImage& img) {
    const auto members = render::particles_in_slab(frame, o);
    const render::SliceRect rect = render::slice_rect(frame, o, double(img.width()) / img.height());
    const render::SlabParticle* best = nullptr;
    for (const auto& m : members)
        if (m.u > 0 && m.u < frame.box_edge && m.v > 0 && m.v < frame.box_edge && (!best || m.w + m.radius > best->w + best->radius))
            best = &m;
    if (!best) return {-1, -1, -1};
    const int px = static_cast<int>((best->u - rect.u_min) / (rect.u_max - rect.u_min) * img.width());
    const int py = static_cast<int>((best->v - rect.v_min) / (rect.v_max - rect.v_min) * img.height());
    return {px, img.height() - 1 - py, frame.species[best->index], static_cast<long>(best->index)};
}

// Saves a screenshot for docs/gui.md in 256 colours, so that a view full of shaded spheres stays
// a small file (< 100 kB) in the repository.
// Ordered dithering keeps a view filled with shaded spheres from banding, for a larger file.
bool save_docs_screenshot(const QImage& image, const QString& path, Qt::ImageConversionFlags dither = Qt::ThresholdDither | Qt::AvoidDither) {
    return image.convertToFormat(QImage::Format_Indexed8, dither).save(path, "PNG");
}

// Answers the next question box named `name` with `button` once it is up.
void answer_question(const QString& name, QMessageBox::StandardButton button) {
    auto* timer = new QTimer;
    QObject::connect(timer, &QTimer::timeout, [timer, name, button] {
        auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget());
        if (!box || box->objectName() != name) return;
        timer->stop();
        timer->deleteLater();
        QTest::mouseClick(box->button(button), Qt::LeftButton);
    });
    timer->start(50);
}

// Collects what VTK prints (warnings included) while it is the output window.
class CapturedVtkOutput : public vtkOutputWindow {
public:
    static CapturedVtkOutput* New();
    vtkTypeMacro(CapturedVtkOutput, vtkOutputWindow)
    void DisplayText(const char* text) override { captured += text ? text : ""; }
    std::string captured;
};
vtkStandardNewMacro(CapturedVtkOutput)

// The labels of the x axis's custom ticks.
QStringList x_tick_labels(vtkChartXY* chart) {
    QStringList out;
    vtkStringArray* labels = chart->GetAxis(vtkAxis::BOTTOM)->GetTickLabels();
    for (vtkIdType i = 0; labels && i < labels->GetNumberOfValues(); ++i)
        out << QString::fromStdString(labels->GetValue(i));
    return out;
}

// A widget's rectangle in its window's coordinates.
QRect rect_in_window(const QWidget* w) { return QRect(w->mapTo(w->window(), QPoint(0, 0)), w->size()); }

}  // namespace

class GuiTest : public QObject {
    Q_OBJECT
    QTemporaryDir m_dir;
    std::string m_packing_a, m_packing_b;

    // A fresh window, shown and exposed, with `path` open (when given).
    // Computes `metric` with its defaults in the Metrics tab, as a user does, and waits for it.
    static void compute_metric_in(MainWindow& w, const char* metric) {
        auto* m = w.metrics();
        QVERIFY(m->choose_metric(metric));
        QVERIFY(m->compute());
        QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
        QVERIFY(w.current_document()->result(metric));
    }

    // One species (particles of both kinds as species 0), species 0 grown by 25 % from a
    // non-overlapping packing: contact numbers from 0 to several, all counted by the coordination
    // metric (which counts one species), so its contacts series covers every particle.
    static Packing touching_packing() {
        Packing p = two_species_packing(300, 300, 11);
        for (auto& q : p.particles) {
            if (q.species == 0) q.radius *= 1.25;
            q.species = 0;
        }
        p.species_names = {"S"};
        return p;
    }

    std::unique_ptr<MainWindow> window_with(const std::string& path = {}, const std::vector<std::string>& plugins = {}) {
        auto w = std::make_unique<MainWindow>(plugins);
        w->resize(1100, 800);
        w->show();
        [&] { QVERIFY(QTest::qWaitForWindowExposed(w.get())); }();
        if (!path.empty()) [&] { QVERIFY2(w->open_path(QString::fromStdString(path)), qPrintable(w->last_error())); }();
        QTest::qWait(50);
        return w;
    }

private slots:
    void initTestCase() {
        QVERIFY(m_dir.isValid());
        m_packing_a = write_packing_file(m_dir, "a.packing", two_species_packing(300, 300, 11));
        m_packing_b = write_packing_file(m_dir, "b.data", two_species_packing(500, 100, 12));
    }

    // Opening a packing draws it in 3D in both species' colours.
    void opens_a_packing_in_3d() {
        auto w = window_with(m_packing_a);
        QVERIFY(w->current_document());
        QCOMPARE(w->current_document()->frame.size(), std::size_t(600));
        w->show_tab("3D");
        QTest::qWait(50);
        const QImage img = w->view3d()->canvas()->snapshot();
        QVERIFY(!img.isNull());
        // Both species cover a visible share of the view (palette colours 0 and 1).
        QVERIFY2(fraction_like(img, render::palette_color(0)) > 0.01, "species S not drawn");
        QVERIFY2(fraction_like(img, render::palette_color(1)) > 0.005, "species T not drawn");
    }

    // Opened while another tab shows, the 3D view still draws when its tab comes up.
    void hidden_3d_view_draws_when_shown() {
        auto w = std::make_unique<MainWindow>();
        w->resize(1100, 800);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        w->show_tab("Run");
        QTest::qWait(50);
        QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));
        QVERIFY(w->open_path(QString::fromStdString(m_packing_b)));
        w->show_tab("3D");
        QTest::qWait(100);
        QVERIFY2(colourful_fraction(w->view3d()->canvas()->grabFramebuffer()) > 0.02, "3D view blank");
        w->show_tab("Slice");
        QTest::qWait(100);
        QVERIFY2(colourful_fraction(w->slice()->canvas()->grabFramebuffer()) > 0.02, "slice blank");
    }

    // The slice shows the top-most particle of the slab, in its species colour, where the slab
    // geometry puts it; dragging the slider redraws another slab (a different image, again right).
    void slice_follows_the_slider() {
        auto w = window_with(m_packing_a);
        w->show_tab("Slice");
        QTest::qWait(50);
        const Frame& frame = w->current_document()->frame;
        auto check = [&](const QImage& img) {
            const Expected e = top_particle_pixel(frame, w->slice()->drawn_geometry(), img);
            QVERIFY(e.x >= 0);
            QVERIFY2(same_hue(img.pixel(e.x, e.y), render::palette_color(e.species)),
                     qPrintable(QString("pixel %1,%2 is #%3, expected species %4's colour")
                                    .arg(e.x).arg(e.y).arg(img.pixel(e.x, e.y), 0, 16).arg(e.species)));
        };
        const QImage before = w->slice()->canvas()->snapshot();
        check(before);
        w->slice()->position_slider()->setValue(150);  // as a drag does: valueChanged
        QTest::qWait(50);
        const QImage after = w->slice()->canvas()->snapshot();
        QVERIFY(after != before);
        check(after);
        w->slice()->axis_box()->setCurrentIndex(0);
        QTest::qWait(50);
        check(w->slice()->canvas()->snapshot());
    }

    // A click on the middle of the 3D view picks the particle the ray meets and shows its data.
    void picks_a_particle() {
        auto w = window_with(m_packing_a);
        w->show_tab("3D");
        QTest::qWait(50);
        auto* canvas = w->view3d()->canvas();
        QSignalSpy picked(w->view3d(), &gui::View3DWidget::particle_picked);
        QTest::mouseClick(canvas, Qt::LeftButton, {}, QPoint(canvas->width() / 2, canvas->height() / 2));
        QTRY_COMPARE(picked.count(), 1);
        const long index = picked.at(0).at(0).value<long>();
        QVERIFY2(index >= 0, "the centre of a 600-particle box view hit nothing");
        QString info = w->view3d()->findChild<QLabel*>("pick_info")->text();
        QVERIFY2(info.contains(QString("particle id %1").arg(w->current_document()->frame.id[std::size_t(index)])),
                 qPrintable(info));
        // With the voronoi metric computed, the pick shows what its per-particle series has for that
        // particle, each column by its label.
        compute_metric_in(*w, "voronoi");
        w->show_tab("3D");
        QTest::qWait(50);
        QTest::mouseClick(canvas, Qt::LeftButton, {}, QPoint(canvas->width() / 2, canvas->height() / 2));
        QTRY_COMPARE(picked.count(), 2);
        info = w->view3d()->findChild<QLabel*>("pick_info")->text();
        const double nu = w->current_document()->values_of("voronoi/volumes:nu")[std::size_t(picked.at(1).at(0).value<long>())];
        QVERIFY2(info.contains(QString("nu (voronoi) %1").arg(nu, 0, 'g', 4)), qPrintable(info));
        QVERIFY2(info.contains("volume_m3 (voronoi)"), qPrintable(info));
        QVERIFY(!info.contains("n/a"));
        // coordination counts species 0 only (its README): a species-0 particle shows its contact
        // number, a species-1 particle "no value" (its series has no row for it), not "nan" or 0.
        compute_metric_in(*w, "coordination");
        const Frame& f = w->current_document()->frame;
        const auto first_of = [&](int species) {
            return static_cast<long>(std::find(f.species.begin(), f.species.end(), species) - f.species.begin());
        };
        const auto label = [&] { return w->view3d()->findChild<QLabel*>("pick_info")->text(); };
        emit w->view3d()->particle_picked(first_of(1));
        QVERIFY2(label().contains("contacts no value"), qPrintable(label()));
        QVERIFY2(!label().contains("nan"), qPrintable(label()));
        const long s0 = first_of(0);
        emit w->view3d()->particle_picked(s0);
        const double z = w->current_document()->values_of("coordination/contacts:contacts")[std::size_t(s0)];
        QVERIFY2(label().contains(QString("contacts %1").arg(z, 0, 'g', 4)), qPrintable(label()));
    }

    // A metric plugin computes on a worker thread; its scalars fill the table, its chart shows.
    void computes_a_metric_with_a_chart() {
        auto w = window_with(m_packing_a);
        w->show_tab("Metrics");
        auto* m = w->metrics();
        QVERIFY(m->choose_metric("voronoi"));
        QVERIFY(m->compute());
        QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
        QVERIFY(w->current_document()->result("voronoi"));
        QVERIFY(m->table()->rowCount() > 0);
        QVERIFY(m->choose_series("voronoi/histogram"));
        QTest::qWait(50);
        const QImage chart = m->chart()->canvas()->snapshot();
        QVERIFY2(fraction_like(chart, render::palette_color(0)) > 0.0005, "no data points in the chart");
        // The metric's per-particle series (first column id) became a colouring choice.
        auto* color_by = w->findChild<QComboBox*>("color_by");
        QVERIFY(color_by->findText("voronoi/volumes:nu") >= 0);
        w->show_tab("3D");
        w->set_color_by("voronoi/volumes:nu");
        QTest::qWait(50);
        const auto& nu = w->current_document()->values.at("voronoi/volumes:nu");
        QCOMPARE(nu.size(), std::size_t(600));
        double mean = 0;
        for (double v : nu) mean += v / 600.0;
        // nu is each cell's free volume over the mean free volume, so its mean is 1 by definition
        // (a wrong column, e.g. volume_m3 ~ 1e-20 m^3, would not be).
        QVERIFY2(std::abs(mean - 1.0) < 1e-9, qPrintable(QString::number(mean, 'g', 17)));
        QVERIFY(fraction_like(w->view3d()->canvas()->snapshot(), render::palette_color(1)) < 0.001);
    }

    // The scene form refuses an impossible value with the loader's reason and blocks Run.
    void scene_form_refuses_invalid_values() {
        QTemporaryDir out;
        auto w = window_with(tiny_scene(m_dir, "form", ""));
        auto* panel = w->scene_panel();
        QVERIFY(panel->form("protocol"));
        QVERIFY(panel->form("damping"));
        const QString problem = panel->edit("protocol", "volume_fraction", "0.9");
        QVERIFY2(problem.contains("volume_fraction"), qPrintable(problem));
        QVERIFY(!panel->findChild<QPushButton*>("run_button")->isEnabled());
        QVERIFY(panel->edit("protocol", "volume_fraction", "0.35").isEmpty());
        QVERIFY(panel->findChild<QPushButton*>("run_button")->isEnabled());
        QCOMPARE(panel->overrides(), std::vector<std::string>{"protocol.volume_fraction=0.35"});
        QVERIFY(!panel->edit("damping", "local", "1.5").isEmpty());  // local < 1
    }

    // A tiny scene runs to the end on the worker thread: live snapshots, the final packing (voids
    // deleted) with its metrics, the history chart drawn, outputs on disk.
    void runs_a_tiny_scene_to_the_end() {
        auto w = window_with(tiny_scene(m_dir, "tiny", "[[metric]]\nname = \"coordination\"\n"));
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("tiny_out");
        panel->set_output_dir(out);
        int live = 0;
        connect(panel, &gui::ScenePanel::live_document, this, [&live] { ++live; });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 120000);
        QVERIFY(live >= 5);  // placement and 4 blow-up steps at least
        const auto doc = w->current_document();
        QVERIFY(doc);
        QCOMPARE(QString::fromStdString(doc->label), QString("tiny"));
        QCOMPARE(doc->frame.size(), std::size_t(150));
        QVERIFY(doc->result("coordination"));
        QVERIFY(QFile::exists(out + "/results.json") && QFile::exists(out + "/history.csv") &&
                QFile::exists(out + "/packing.packing"));
        QCOMPARE(panel->progress_bar()->value(), 1000);
        QTest::qWait(50);
        const QImage history = panel->history_chart()->canvas()->snapshot();
        QVERIFY2(fraction_like(history, render::palette_color(0)) > 0.0005, "history chart blank");
        // The run folder opens again as a document with its results and history.
        QVERIFY(w->open_path(out));
        QVERIFY(w->current_document()->history.has_value());
        QVERIFY(w->current_document()->result("coordination"));
    }

    // A plain job (no protocol) gets the plain job's sections as forms and runs to its packing.
    void runs_a_plain_scene() {
        auto w = window_with(std::string(PACKLAB_SOURCE_DIR) + "/scenes/relax.toml");
        auto* panel = w->scene_panel();
        for (const char* section : {"scene", "box", "damping", "integrator", "start", "relax", "output"})
            QVERIFY2(panel->form(section), section);
        QVERIFY(!panel->form("protocol"));
        QVERIFY(panel->edit("relax", "steps", "2000").isEmpty());
        QVERIFY(!panel->edit("box", "volume_fraction", "0.8").isEmpty());  // above FCC (0.7405): refused
        QVERIFY(panel->edit("box", "volume_fraction", "0.64").isEmpty());  // the file's value again
        const QString out = m_dir.filePath("relax_out");
        panel->set_output_dir(out);
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 120000);
        QCOMPARE(QString::fromStdString(w->current_document()->label), QString("relax"));
        QCOMPARE(w->current_document()->frame.size(), std::size_t(2000));
        QVERIFY(QFile::exists(out + "/packing.packing") && QFile::exists(out + "/stages.csv"));
    }

    // Cancel stops a running scene within a second, keeps the last finished stage loaded, and the
    // checkpoint on disk is that stage (the stage in progress is discarded).
    void cancel_stops_within_a_second() {
        auto w = window_with(tiny_scene(m_dir, "long", "max_cycles = 200\n", 40000));
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("long_out");
        panel->set_output_dir(out);
        QString last_live;
        connect(panel, &gui::ScenePanel::live_document, this,
                [&last_live](std::shared_ptr<gui::PackingDocument> d) { last_live = QString::fromStdString(d->label); });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(last_live.contains("cycle 1"), 120000);
        QElapsedTimer timer;
        timer.start();
        panel->cancel_run();
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 5000);
        const qint64 ms = timer.elapsed();
        qInfo("cancel took %lld ms", static_cast<long long>(ms));
        QVERIFY2(ms < 1000, qPrintable(QString("cancel took %1 ms").arg(ms)));
        QCOMPARE(QString::fromStdString(w->current_document()->label), last_live);
        QCOMPARE(w->current_document()->frame.size(), std::size_t(300));  // voids still there mid-run
        // history.csv ends with the stage that is loaded.
        QFile history(out + "/history.csv");
        QVERIFY(history.open(QIODevice::ReadOnly));
        const QStringList rows = QString(history.readAll()).trimmed().split('\n');
        const QString stage = last_live.mid(last_live.indexOf('(') + 1).chopped(1);  // "cycle N"
        QVERIFY2(rows.last().startsWith(stage.section(' ', 0, 0) + "," + stage.section(' ', 1, 1) + ","),
                 qPrintable(rows.last() + " vs " + stage));
        QVERIFY(QFile::exists(out + "/checkpoint.bin"));
        QVERIFY(!QFile::exists(out + "/packing.packing"));
    }

    // Cancel while the VEM refines its last cycle: the refinement's trials are shown but never
    // checkpointed (plugins/protocols/vem/README.md: a resumed run repeats the cycle that reached
    // the target and its refinement), so what is kept is the cycle before it. The status line and
    // run.json say so, not "refine 1"; Resume's first stage is that cycle again, which proves it.
    void cancel_while_refining_says_what_the_checkpoint_holds() {
        // 20000 steps per trial: the Cancel at the first trial's snapshot lands in the second.
        auto w = window_with(tiny_scene(m_dir, "refining", "cn_tolerance = 0.01\nrefine_bisections = 6\n", 20000));
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("refining_out");
        panel->set_output_dir(out);
        QStringList stages;
        connect(panel, &gui::ScenePanel::live_document, panel, [&stages, panel](std::shared_ptr<gui::PackingDocument> d) {
            const QString label = QString::fromStdString(d->label);
            stages << label.mid(label.indexOf('(') + 1).chopped(1);
            if (stages.last() == "refine 1") panel->cancel_run();
        });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 180000);
        QVERIFY2(stages.contains("refine 1"), qPrintable("the scene did not refine: " + stages.join(", ")));
        QCOMPARE(stages.last(), QString("refine 1"));
        // The cycle that reached the target is the one before the refinement; the checkpoint
        // holds the cycle before that (cycle 1 reaching it would leave the last blow-up step).
        const int reached = stages.at(stages.indexOf("refine 1") - 1).section(' ', 1, 1).toInt();
        QVERIFY2(reached > 1, qPrintable(stages.join(", ")));
        const QString kept = QString("cycle %1").arg(reached - 1);
        const QString status = panel->findChild<QLabel*>("run_status")->text();
        QVERIFY2(status.contains("Kept: " + kept + " (the checkpoint)") && !status.contains("Kept: refine"),
                 qPrintable(status + " / expected " + kept));
        QVERIFY2(status.contains("The view shows refine 1, which is not kept"), qPrintable(status));
        QFile run_json(out + "/run.json");
        QVERIFY(run_json.open(QIODevice::ReadOnly));
        const QString run = run_json.readAll();
        QVERIFY2(run.contains("\"kept\": \"" + kept + "\""), qPrintable(run));
        // Resume (offered at once) runs the cycle after the kept one first.
        stages.clear();
        disconnect(panel, &gui::ScenePanel::live_document, panel, nullptr);
        connect(panel, &gui::ScenePanel::live_document, panel, [&stages](std::shared_ptr<gui::PackingDocument> d) {
            const QString label = QString::fromStdString(d->label);
            stages << label.mid(label.indexOf('(') + 1).chopped(1);
        });
        auto* resume = panel->findChild<QPushButton*>("resume_button");
        QVERIFY(resume->isVisible() && resume->isEnabled());
        QTest::mouseClick(resume, Qt::LeftButton);
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 180000);
        QVERIFY(!stages.isEmpty());
        QCOMPARE(stages.front(), QString("cycle %1").arg(reached));
    }

    // A run started here writes the files `packlab run --no-report` writes of the same scene (the
    // report is the documented difference), [output] formats "vtk" among them: NAME.vtp, which the
    // GUI's runs left out. The packing and the .vtp are the same bytes (the engine is
    // bit-identical for any thread count, README; both call render::write_run_vtp).
    void gui_run_writes_what_packlab_run_writes() {
        const std::string scene = tiny_scene(m_dir, "formats", "[output]\nformats = [\"native\", \"vtk\"]\n");
        auto w = window_with(scene);
        auto* panel = w->scene_panel();
        const QString gui_out = m_dir.filePath("formats_gui");
        panel->set_output_dir(gui_out);
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 180000);
        const QString status = panel->findChild<QLabel*>("run_status")->text();
        QVERIFY2(status.startsWith("Finished: outputs in"), qPrintable(status));
        const QString cli_out = m_dir.filePath("formats_cli");
        QProcess cli;
        cli.setProcessChannelMode(QProcess::MergedChannels);
        cli.start(PACKLAB_BINARY_DIR "/headless/packlab",
                  {"run", QString::fromStdString(scene), "-o", cli_out, "--no-report"});
        QVERIFY(cli.waitForFinished(180000));
        QVERIFY2(cli.exitStatus() == QProcess::NormalExit && cli.exitCode() == 0, cli.readAll().constData());
        const auto names = [](const QString& dir) {
            QStringList n = QDir(dir).entryList(QDir::Files | QDir::Hidden);
            n.sort();
            return n;
        };
        QCOMPARE(names(gui_out), names(cli_out));
        QVERIFY2(names(gui_out).contains("packing.vtp"), qPrintable(names(gui_out).join(", ")));
        for (const char* same : {"packing.packing", "packing.vtp"}) {
            QFile a(gui_out + "/" + same), b(cli_out + "/" + same);
            QVERIFY(a.open(QIODevice::ReadOnly) && b.open(QIODevice::ReadOnly));
            QVERIFY2(a.readAll() == b.readAll(), same);
        }
        const QString log = panel->findChild<QPlainTextEdit*>("run_log")->toPlainText();
        QVERIFY2(log.contains("wrote " + gui_out + "/packing.vtp"), qPrintable(log.right(600)));
    }

    // A run cancelled before its end leaves a stopped run folder (run.json "stopped", history.csv
    // and checkpoint.bin, no packing). Opened again in a new window, the Run tab says it stopped
    // and offers Resume, which continues it from its checkpoint as `packlab run --resume` does:
    // the first stage it runs is the one after the last stage in history.csv, and it ends with
    // the final packing.
    void resumes_a_stopped_run_folder() {
        const QString out = m_dir.filePath("stopped_out");
        {
            // 10000 steps per cycle: the cancel at cycle 1 lands within cycle 2 (~1 s), not after it.
            auto w = window_with(tiny_scene(m_dir, "stopped", "", 10000));
            auto* panel = w->scene_panel();
            panel->set_output_dir(out);
            connect(panel, &gui::ScenePanel::live_document, panel, [panel](std::shared_ptr<gui::PackingDocument> d) {
                if (QString::fromStdString(d->label).contains("cycle 1")) panel->cancel_run();
            });
            QVERIFY(panel->start_run());
            QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 120000);
        }
        QVERIFY(QFile::exists(out + "/checkpoint.bin"));
        QVERIFY(!QFile::exists(out + "/packing.packing"));
        QFile history(out + "/history.csv");
        QVERIFY(history.open(QIODevice::ReadOnly));
        const QStringList last = QString(history.readAll()).trimmed().split('\n').last().split(',');
        history.close();
        // The stage after the last one recorded: the tiny scene has 4 blow-up steps, then cycles.
        const int index = last.value(1).toInt();
        const QString next = last.value(0) == "blowup" && index < 4 ? QString("blowup %1").arg(index + 1)
                             : last.value(0) == "blowup"            ? QString("cycle 1")
                                                                    : QString("cycle %1").arg(index + 1);

        auto w = window_with();
        QVERIFY2(w->open_path(out), qPrintable(w->last_error()));
        auto* panel = w->scene_panel();
        auto* state = panel->findChild<QLabel*>("folder_state");
        QVERIFY(state->isVisible());
        QVERIFY2(state->text().contains("Stopped") && state->text().contains("Resume"), qPrintable(state->text()));
        auto* resume = panel->findChild<QPushButton*>("resume_button");
        QVERIFY(resume->isVisible() && resume->isEnabled());
        QCOMPARE(panel->output_dir(), out);
        // docs/gui.md's stopped-run screenshot: the note and Resume, at 1024x768.
        w->resize(1024, 768);
        w->show_tab("Run");
        QTest::qWait(100);
        QVERIFY(QRect(QPoint(0, 0), w->size()).contains(rect_in_window(resume)));
        QVERIFY(save_docs_screenshot(w->grab().toImage(), QString(PACKLAB_BINARY_DIR) + "/gui-resume-1024.png"));
        QStringList stages;
        connect(panel, &gui::ScenePanel::live_document, this, [&stages](std::shared_ptr<gui::PackingDocument> d) {
            stages << QString::fromStdString(d->label);
        });
        QTest::mouseClick(resume, Qt::LeftButton);
        QVERIFY(panel->running());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 120000);
        QVERIFY(!stages.isEmpty());
        QVERIFY2(stages.front() == QString("stopped (%1)").arg(next), qPrintable(stages.front() + ", expected " + next));
        const QString log = panel->findChild<QPlainTextEdit*>("run_log")->toPlainText();
        QVERIFY2(log.contains("resuming after"), qPrintable(log.left(400)));
        QVERIFY(QFile::exists(out + "/packing.packing"));
        QVERIFY(!QFile::exists(out + "/checkpoint.bin"));  // finished: nothing left to resume
        QCOMPARE(QString::fromStdString(w->current_document()->label), QString("stopped"));
        QCOMPARE(w->current_document()->frame.size(), std::size_t(150));
        QVERIFY(!resume->isVisible());
    }

    // Re-running into a finished run folder replaces it (the user says Yes): cancelled at once,
    // the folder holds the stopped new run only, and no packing of the old run stays open as if
    // it were the folder's; opened again, the folder shows as stopped.
    void rerun_into_a_finished_folder_closes_its_old_packing() {
        auto w = window_with(tiny_scene(m_dir, "again", "[[metric]]\nname = \"coordination\"\n"));
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("again_out");
        panel->set_output_dir(out);
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 120000);
        QVERIFY(w->open_path(out));  // the finished folder, as a user opens it
        QVERIFY(w->current_document()->result("coordination"));
        answer_question("replace_run_question", QMessageBox::Yes);
        connect(panel, &gui::ScenePanel::live_document, panel, [panel] { panel->cancel_run(); });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 60000);
        QVERIFY(!QFile::exists(out + "/packing.packing") && !QFile::exists(out + "/results.json"));
        QVERIFY(QFile::exists(out + "/checkpoint.bin"));
        QVERIFY(!w->documents().empty());
        for (const auto& doc : w->documents()) {
            // Only the new run's snapshot (voids included, no metrics) is left.
            QVERIFY2(doc->results.empty() && doc->frame.size() == 300, doc->label.c_str());
        }
        QVERIFY(w->open_path(out));
        QVERIFY(panel->findChild<QLabel*>("folder_state")->text().contains("Stopped"));
        QVERIFY(panel->findChild<QPushButton*>("resume_button")->isVisible());
    }

    // At 1024x768 every pane shows its content without dragging a splitter: the Run tab's fields
    // lie whole inside the window (not cut by the forms' pane), a refused value's reason is
    // wrapped to its full height, and the metrics table shows every column (± error, unit) and
    // whole names. Screenshots of both tabs go to the build folder (docs/gui.md).
    void every_pane_fits_at_1024x768() {
        auto w = std::make_unique<MainWindow>();
        w->resize(1024, 768);
        w->show();
        QVERIFY(QTest::qWaitForWindowExposed(w.get()));
        QVERIFY(w->open_path(QString::fromStdString(tiny_scene(m_dir, "layout", ""))));
        QTest::qWait(100);
        const QRect window = w->rect();
        // A widget's rectangle in window coordinates, and whether its full width is drawn.
        auto in_window = [&](const QWidget* x) { return QRect(x->mapTo(w.get(), QPoint(0, 0)), x->size()); };
        auto whole_width = [](const QWidget* x) { return x->visibleRegion().boundingRect().width() == x->width(); };
        auto* panel = w->scene_panel();
        auto* scroll = panel->findChild<QScrollArea*>();
        QVERIFY(scroll);
        int editors = 0;
        for (const char* section : {"scene", "protocol", "damping", "integrator", "output"}) {
            gui::ParamForm* form = panel->form(section);
            QVERIFY2(form, section);
            for (const Param& p : form->schema().params()) {
                QWidget* editor = form->editor(p.name);
                scroll->ensureWidgetVisible(editor, 0, 50);
                QTest::qWait(10);
                const QString what = QString("%1.%2 at %3,%4 %5x%6").arg(section, QString::fromStdString(p.name))
                                         .arg(in_window(editor).x()).arg(in_window(editor).y())
                                         .arg(editor->width()).arg(editor->height());
                QVERIFY2(editor->isVisible() && window.contains(in_window(editor)), qPrintable(what));
                QVERIFY2(whole_width(editor) && editor->width() >= 80, qPrintable(what));
                ++editors;
            }
        }
        QVERIFY(editors >= 10);
        // The forms are as wide as their pane shows: nothing hides to the right or left.
        QVERIFY2(scroll->widget()->width() <= scroll->viewport()->width(),
                 qPrintable(QString("forms %1 px wide in a %2 px pane").arg(scroll->widget()->width()).arg(scroll->viewport()->width())));
        // A refused value: the reason is shown whole, wrapped within the pane.
        QVERIFY(!panel->edit("protocol", "volume_fraction", "0.9").isEmpty());
        QTest::qWait(50);
        QLabel* reason = panel->form("protocol")->problem_label("volume_fraction");
        scroll->ensureWidgetVisible(reason, 0, 50);
        QTest::qWait(50);
        QVERIFY2(scroll->widget()->width() <= scroll->viewport()->width(),
                 qPrintable(QString("with the reason: forms %1 px wide in a %2 px pane").arg(scroll->widget()->width()).arg(scroll->viewport()->width())));
        QVERIFY(reason->isVisible() && reason->text().contains("volume_fraction <"));
        QVERIFY2(window.contains(in_window(reason)) && whole_width(reason), qPrintable(reason->text()));
        for (const QString& word : reason->text().split(' ', Qt::SkipEmptyParts))
            QVERIFY2(reason->fontMetrics().horizontalAdvance(word) <= reason->contentsRect().width(),
                     qPrintable(QString("'%1' is wider than the %2 px reason").arg(word).arg(reason->contentsRect().width())));
        QVERIFY2(reason->height() >= reason->heightForWidth(reason->width()),
                 qPrintable(QString("%1 px high, needs %2").arg(reason->height()).arg(reason->heightForWidth(reason->width()))));
        // The text as the label lays it out (wrapped only if it wraps) inside the label: a reason
        // on one unwrapped line longer than the label is cut at its right edge.
        const QRect needs = reason->fontMetrics().boundingRect(
            reason->contentsRect(), (reason->wordWrap() ? int(Qt::TextWordWrap) : 0) | int(reason->alignment()), reason->text());
        QVERIFY2(needs.width() <= reason->contentsRect().width() && needs.height() <= reason->contentsRect().height(),
                 qPrintable(QString("'%1' needs %2x%3 px, the reason has %4x%5").arg(reason->text()).arg(needs.width())
                                .arg(needs.height()).arg(reason->contentsRect().width()).arg(reason->contentsRect().height())));
        QVERIFY(w->grab().save(QString(PACKLAB_BINARY_DIR) + "/gui-run-1024.png", "PNG"));

        // The metrics table after two metrics: every column inside the table's viewport, each
        // name, value, error and unit as wide as its column allows.
        QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));
        w->show_tab("Metrics");
        auto* m = w->metrics();
        for (const char* metric : {"voronoi", "coordination"}) {
            QVERIFY(m->choose_metric(metric));
            QVERIFY(m->compute());
            QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
        }
        QTest::qWait(100);
        QVERIFY(w->grab().save(QString(PACKLAB_BINARY_DIR) + "/gui-metrics-1024.png", "PNG"));
        QTableWidget* table = m->table();
        QVERIFY(table->rowCount() > 3);
        qInfo("table %d wide (min %d), viewport %d", table->width(), table->minimumWidth(), table->viewport()->width());
        QVERIFY2(window.contains(in_window(table)), "the table reaches beyond the window");
        auto* header = table->horizontalHeader();
        const int viewport = table->viewport()->width();
        for (int c = 0; c < table->columnCount(); ++c) {
            const QString name = table->horizontalHeaderItem(c)->text();
            QVERIFY2(header->sectionViewportPosition(c) + header->sectionSize(c) <= viewport,
                     qPrintable(QString("column '%1' ends at %2 of %3 px").arg(name)
                                    .arg(header->sectionViewportPosition(c) + header->sectionSize(c)).arg(viewport)));
            for (int r = 0; r < table->rowCount(); ++r) {
                const QTableWidgetItem* item = table->item(r, c);
                if (!item) continue;
                const int text = table->fontMetrics().horizontalAdvance(item->text());
                QVERIFY2(text < header->sectionSize(c), qPrintable(QString("'%1' (%2 px) is cut in a %3 px column")
                                                                     .arg(item->text()).arg(text).arg(header->sectionSize(c))));
            }
        }
    }

    // The slice view keeps the user's zoom when the slab moves; its scale bar stays in the view's
    // corner at any zoom and spans, in the view's world coordinates, exactly the n d_S it names;
    // the position reads in d_S and metres; the in-plane axes are named (u = normal + 1, v =
    // normal + 2, as render::SlabParticle); Fit frames the box face again.
    void slice_keeps_the_zoom_and_its_scale_bar() {
        auto w = window_with(m_packing_a);
        w->resize(1024, 768);
        w->show_tab("Slice");
        QTest::qWait(100);
        auto* slice = w->slice();
        auto renderer = [&] { return slice->canvas()->render_window()->GetRenderers()->GetFirstRenderer(); };
        const double fitted = renderer()->GetActiveCamera()->GetParallelScale();
        const QString unzoomed = slice->overlay().scale_text();
        renderer()->GetActiveCamera()->Zoom(4.0);  // as four wheel turns do: a parallel camera's scale / 4
        slice->canvas()->redraw();
        slice->position_slider()->setValue(300);
        QTest::qWait(50);
        const double kept = renderer()->GetActiveCamera()->GetParallelScale();
        QVERIFY2(std::abs(kept - fitted / 4.0) < 1e-9 * fitted, qPrintable(QString("scale %1, zoomed %2").arg(kept).arg(fitted / 4)));
        const QImage img = slice->canvas()->snapshot();
        const auto& bar = slice->overlay();
        QVERIFY2(bar.scale_text() != unzoomed, qPrintable(bar.scale_text()));
        // The bar's ends, from display pixels back to the world: n d_S apart.
        const double n = bar.scale_text().section(' ', 0, 0).toDouble();
        const double d_s = 2.0 * w->current_document()->frame.reference_radius;
        double a[4], b[4];
        renderer()->SetDisplayPoint(bar.bar_x0(), bar.bar_y(), 0.0);
        renderer()->DisplayToWorld();
        renderer()->GetWorldPoint(a);
        renderer()->SetDisplayPoint(bar.bar_x1(), bar.bar_y(), 0.0);
        renderer()->DisplayToWorld();
        renderer()->GetWorldPoint(b);
        const double world = std::abs(b[0] / b[3] - a[0] / a[3]);
        QVERIFY2(n > 0 && std::abs(world - n * d_s) < 0.02 * n * d_s,
                 qPrintable(QString("bar %1 m, says %2 d_S = %3 m").arg(world).arg(n).arg(n * d_s)));
        // Drawn in the corner of the zoomed view, in the foreground colour, on its backing.
        QVERIFY(bar.bar_x1() < img.width() / 2 && bar.bar_y() < img.height() / 4);
        const QRgb mid = img.pixel((bar.bar_x0() + bar.bar_x1()) / 2, img.height() - 1 - bar.bar_y());
        QVERIFY2(qGray(mid) < 80, qPrintable(QString("bar pixel #%1").arg(mid, 0, 16)));
        const QRgb backing = img.pixel((bar.bar_x0() + bar.bar_x1()) / 2, img.height() - 1 - bar.bar_y() + 6);
        QVERIFY2(qGray(backing) > 230, qPrintable(QString("backing pixel #%1").arg(backing, 0, 16)));
        // 0.3 of the box edge in d_S and metres.
        const Frame& f = w->current_document()->frame;
        const QString at = slice->position_label()->text();
        QVERIFY2(at.contains(QString("z = %1 d_S").arg(0.3 * f.box_edge / d_s, 0, 'f', 1)) &&
                     at.contains(QString::fromStdString(render::format_length(0.3 * f.box_edge))),
                 qPrintable(at));
        QCOMPARE(bar.axis_labels(), (QStringList{"x", "y"}));
        QVERIFY(save_docs_screenshot(w->grab().toImage(), QString(PACKLAB_BINARY_DIR) + "/gui-slice-1024.png"));
        slice->axis_box()->setCurrentIndex(0);
        QTest::qWait(50);
        QCOMPARE(bar.axis_labels(), (QStringList{"y", "z"}));
        QVERIFY(slice->position_label()->text().startsWith("x = "));
        QTest::mouseClick(slice->findChild<QToolButton*>("slice_fit"), Qt::LeftButton);
        QTest::qWait(50);
        QVERIFY(std::abs(renderer()->GetActiveCamera()->GetParallelScale() - fitted) < 1e-9 * fitted);
    }

    // The 3D view's default camera shows the whole box (its 8 corners inside the canvas, left of
    // the colour bar when there is one) at 1024x768, 1280x860 and 1600x1000; the axis buttons
    // look along their axis at the whole box and Reset returns; the triad is drawn bottom left;
    // a picked particle is outlined in the highlight colour where it is drawn.
    // A click in the slice picks the particle drawn on top there (at the centre of the top-most
    // sphere nothing covers it), the same selection as a 3D pick: described under both views and
    // outlined in both; a 3D pick is outlined in the slice, a recolouring keeps the pick in both,
    // a click off the box face picks nothing.
    void slice_picks_a_particle_like_3d() {
        auto w = window_with(m_packing_a);
        w->show_tab("Slice");
        QTest::qWait(50);
        auto* slice = w->slice();
        const Frame& frame = w->current_document()->frame;
        const QImage before = slice->canvas()->snapshot();
        QVERIFY(fraction_like(before, gui::View3DWidget::highlight_color()) < 0.0001);
        const Expected top = top_particle_pixel(frame, slice->drawn_geometry(), before);
        QVERIFY(top.index >= 0);
        const double ratio = slice->canvas()->devicePixelRatioF();
        QSignalSpy picked(slice, &gui::SliceWidget::particle_picked);
        QTest::mouseClick(slice->canvas(), Qt::LeftButton, {}, QPoint(int(top.x / ratio), int(top.y / ratio)));
        QTRY_COMPARE(picked.count(), 1);
        QCOMPARE(picked.at(0).at(0).value<long>(), top.index);
        QCOMPARE(slice->picked(), top.index);
        QCOMPARE(w->view3d()->picked(), top.index);
        const QString id = QString("particle id %1").arg(frame.id[std::size_t(top.index)]);
        QVERIFY2(slice->pick_info()->text().contains(id), qPrintable(slice->pick_info()->text()));
        QVERIFY2(w->view3d()->findChild<QLabel*>("pick_info")->text().contains(id), "the 3D view does not describe it");
        QTest::qWait(50);
        const QImage after = slice->canvas()->snapshot();
        const QImage around = after.copy(top.x - 60, top.y - 60, 120, 120);
        QVERIFY2(fraction_like(around, gui::View3DWidget::highlight_color()) > 0.002, "the slice does not outline the pick");
        // Recoloured, both views keep it.
        w->set_color_by("radius");
        QTest::qWait(50);
        QCOMPARE(slice->picked(), top.index);
        QCOMPARE(w->view3d()->picked(), top.index);
        // A pick in 3D is the slice's pick too.
        w->show_tab("3D");
        QTest::qWait(50);
        auto* canvas3d = w->view3d()->canvas();
        QTest::mouseClick(canvas3d, Qt::LeftButton, {}, QPoint(canvas3d->width() / 2, canvas3d->height() / 2));
        QTRY_VERIFY(w->view3d()->picked() >= 0);
        QCOMPARE(slice->picked(), w->view3d()->picked());
        // Another packing: its indices are other particles, so no pick and no old description.
        QVERIFY(w->open_path(QString::fromStdString(m_packing_b)));
        QCOMPARE(slice->picked(), -1L);
        QVERIFY2(!slice->pick_info()->text().contains("particle id"), qPrintable(slice->pick_info()->text()));
        // Off the box face (the view's bottom-right corner, beyond the mask): nothing, in both.
        w->show_tab("Slice");
        QTest::qWait(50);
        QTest::mouseClick(slice->canvas(), Qt::LeftButton, {}, QPoint(slice->canvas()->width() - 3, slice->canvas()->height() - 3));
        QTRY_COMPARE(slice->picked(), -1L);
        QCOMPARE(w->view3d()->picked(), -1L);
    }

    // File > Export Slice at a Size: the slice drawn again offscreen at the asked width (85 mm at
    // 300 dpi = 85 / 25.4 x 300 = 1003.9 -> 1004 px), its height from the view's aspect, the dpi
    // recorded (300 / 0.0254 = 11811 dots per metre), the same view (the top-most sphere's colour
    // at its pixel scaled to the new size), not a grab of the widget; a size that cannot be
    // exported is refused with its reason and leaves the file as it was; the dialog says both.
    void slice_exports_at_a_chosen_size() {
        auto w = window_with(m_packing_a);
        w->show_tab("Slice");
        QTest::qWait(50);
        auto* slice = w->slice();
        const QImage view = slice->canvas()->snapshot();
        const Expected top = top_particle_pixel(w->current_document()->frame, slice->drawn_geometry(), view);
        QVERIFY(top.index >= 0);
        const QString path = m_dir.filePath("print.png");
        QVERIFY2(w->export_slice(path, 85.0, "mm", 300.0), qPrintable(w->last_error()));
        const QImage img(path);
        QCOMPARE(img.width(), 1004);
        QCOMPARE(img.height(), int(std::lround(1004.0 * view.height() / view.width())));
        QVERIFY(img.width() != view.width());
        QCOMPARE(img.dotsPerMeterX(), 11811);
        QCOMPARE(img.dotsPerMeterY(), 11811);
        const double k = double(img.width()) / view.width();
        const QImage around = img.copy(int(top.x * k) - 2, int(top.y * k) - 2, 5, 5);
        QVERIFY2(fraction_like(around, render::palette_color(top.species)) > 0.5, "not the view's slab at the new size");
        // Panned to the top particle and zoomed 2.5x, the export is panned and zoomed too: the top
        // particle where the view's camera now puts it (the default framing puts it elsewhere).
        vtkRenderer* renderer = slice->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        renderer->SetDisplayPoint(top.x, view.height() - 1 - top.y, 0.0);
        renderer->DisplayToWorld();
        double world[4];
        renderer->GetWorldPoint(world);
        vtkCamera* camera = renderer->GetActiveCamera();
        double focal[3], position[3];
        camera->GetFocalPoint(focal);
        camera->GetPosition(position);
        for (int c = 0; c < 3; ++c) world[c] /= world[3];
        world[3] = 1.0;
        camera->SetFocalPoint(world[0], world[1], focal[2]);
        camera->SetPosition(world[0], world[1], position[2]);
        camera->Zoom(2.5);
        slice->canvas()->snapshot();
        renderer->SetWorldPoint(world);
        renderer->WorldToDisplay();
        double display[3];
        renderer->GetDisplayPoint(display);
        const QString zoomed = m_dir.filePath("zoomed.png");
        QVERIFY2(w->export_slice(zoomed, 85.0, "mm", 300.0), qPrintable(w->last_error()));
        const QImage zimg(zoomed);
        const int zx = int(display[0] * k), zy = zimg.height() - 1 - int(display[1] * k);
        QVERIFY2(zx > 3 && zy > 3 && zx < zimg.width() - 3 && zy < zimg.height() - 3, "the top particle left the zoomed view");
        QVERIFY2(fraction_like(zimg.copy(zx - 2, zy - 2, 5, 5), render::palette_color(top.species)) > 0.5,
                 "the export does not keep the view's zoom");
        // Too large (100 in at 10000 dpi), a dpi of 0 for mm, an unknown unit: refused, file intact.
        const QByteArray before = [&] { QFile f(path); f.open(QIODevice::ReadOnly); return f.readAll(); }();
        for (const auto& [width, unit, dpi, needle] : {std::tuple{100.0, "in", 10000.0, "too large"}, std::tuple{85.0, "mm", 0.0, "dpi 0"},
                                                      std::tuple{85.0, "cm", 300.0, "unit 'cm'"}, std::tuple{0.0, "px", 0.0, "positive"}}) {
            QVERIFY(!w->export_slice(path, width, unit, dpi));
            QVERIFY2(w->last_error().contains(needle) && !w->last_error().contains('\n'), qPrintable(w->last_error()));
            QFile f(path);
            QVERIFY(f.open(QIODevice::ReadOnly));
            QVERIFY(f.readAll() == before);
        }
        // The dialog, from the view's Export button: the pixel size as the fields change, OK only
        // for a size that can be exported.
        QTest::mouseClick(slice->findChild<QToolButton*>("slice_export"), Qt::LeftButton);
        gui::SliceExportDialog* dialog = nullptr;
        QTRY_VERIFY((dialog = w->findChild<gui::SliceExportDialog*>("slice_export_dialog")) != nullptr);
        auto* ok = dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok);
        dialog->findChild<QComboBox*>("export_unit")->setCurrentText("px");
        dialog->findChild<QDoubleSpinBox*>("export_width")->setValue(640);
        QVERIFY2(dialog->size_label()->text().startsWith("640 x "), qPrintable(dialog->size_label()->text()));
        QVERIFY(ok->isEnabled());
        dialog->findChild<QDoubleSpinBox*>("export_width")->setValue(9000);
        QVERIFY2(dialog->size_label()->text().contains("too large"), qPrintable(dialog->size_label()->text()));
        QVERIFY(!ok->isEnabled());
        dialog->findChild<QDoubleSpinBox*>("export_width")->setValue(640);
        dialog->findChild<QLineEdit*>("export_path")->setText(m_dir.filePath("dialog.png"));
        QTest::mouseClick(ok, Qt::LeftButton);
        QTRY_VERIFY(QFile::exists(m_dir.filePath("dialog.png")));
        QCOMPARE(QImage(m_dir.filePath("dialog.png")).width(), 640);
    }

    // The slice as SVG from the Export dialog (issue 15), and as PDF: vector circles, one per
    // entry of the slab the view draws (render::particles_in_slab, periodic images included), where
    // the view's camera puts them (pixel x = (u - u_min) / du * W over the camera's rectangle); the
    // view's overlay (scale bar, axes) comes along as shapes and text; zooming the view 2x doubles
    // each circle's distance from the page's centre; the flat spheres are said in a warning; a
    // bad extension is refused with its reason and leaves the file as it was.
    void slice_exports_svg_and_pdf_from_the_dialog() {
        auto w = window_with(m_packing_a);
        w->show_tab("Slice");
        QTest::qWait(50);
        auto* slice = w->slice();
        struct Circle {
            long index;
            double cx, cy, r;
        };
        struct Svg {
            double width = 0, height = 0;
            std::vector<Circle> circles;
            QStringList overlay_text;
        };
        auto read_svg = [](const QString& path) {
            Svg out;
            QFile f(path);
            if (!f.open(QIODevice::ReadOnly)) return out;
            QXmlStreamReader xml(&f);
            QString group;
            while (!xml.atEnd()) {
                xml.readNext();
                if (xml.isStartElement()) {
                    const auto a = xml.attributes();
                    if (xml.name() == QLatin1String("svg")) {
                        const QStringList box = a.value("viewBox").toString().split(' ');
                        if (box.size() == 4) out.width = box[2].toDouble(), out.height = box[3].toDouble();
                    } else if (xml.name() == QLatin1String("g")) {
                        group = a.value("id").toString();
                    } else if (xml.name() == QLatin1String("circle") && group == "particles") {
                        out.circles.push_back({a.value("data-index").toLong(), a.value("cx").toDouble(),
                                               a.value("cy").toDouble(), a.value("r").toDouble()});
                    } else if (xml.name() == QLatin1String("text") && group == "overlay") {
                        out.overlay_text << xml.readElementText();
                    }
                } else if (xml.isEndElement() && xml.name() == QLatin1String("g")) {
                    group.clear();
                }
            }
            if (xml.hasError()) out.width = -1;  // not well-formed XML
            return out;
        };
        // From the dialog: 800 px wide, the file's extension says SVG.
        QTest::mouseClick(slice->findChild<QToolButton*>("slice_export"), Qt::LeftButton);
        gui::SliceExportDialog* dialog = nullptr;
        QTRY_VERIFY((dialog = w->findChild<gui::SliceExportDialog*>("slice_export_dialog")) != nullptr);
        auto* ok = dialog->findChild<QDialogButtonBox*>()->button(QDialogButtonBox::Ok);
        dialog->findChild<QComboBox*>("export_unit")->setCurrentText("px");
        dialog->findChild<QDoubleSpinBox*>("export_width")->setValue(800);
        dialog->findChild<QLineEdit*>("export_path")->setText(m_dir.filePath("slice.jpg"));
        QVERIFY2(!ok->isEnabled() && dialog->size_label()->text().contains("*.svg"), qPrintable(dialog->size_label()->text()));
        const QString path = m_dir.filePath("dialog.svg");
        dialog->findChild<QLineEdit*>("export_path")->setText(path);
        QVERIFY(ok->isEnabled());
        QTest::mouseClick(ok, Qt::LeftButton);
        QTRY_VERIFY(QFile::exists(path));
        const Svg svg = read_svg(path);
        QCOMPARE(svg.width, 800.0);
        QCOMPARE(svg.height, double(std::lround(800.0 * slice->view_height() / slice->view_width())));
        const render::SliceOptions o = slice->export_options();
        const auto slab = render::particles_in_slab(w->current_document()->frame, o);
        QCOMPARE(svg.circles.size(), slab.size());
        vtkRenderer* renderer = slice->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        vtkCamera* camera = renderer->GetActiveCamera();
        double focal[3];
        camera->GetFocalPoint(focal);
        const double half_v = camera->GetParallelScale(), half_u = half_v * svg.width / svg.height;
        const double k = svg.height / (2.0 * half_v);
        for (const Circle& c : svg.circles) {
            bool found = false;
            for (const auto& p : slab) {
                if (static_cast<long>(p.index) != c.index) continue;
                const double x = (p.u - (focal[0] - half_u)) * k, y = svg.height - (p.v - (focal[1] - half_v)) * k;
                found = found || (std::abs(c.cx - x) < 2e-3 && std::abs(c.cy - y) < 2e-3 && std::abs(c.r - p.radius * k) < 2e-3);
            }
            QVERIFY2(found, qPrintable(QString("circle of particle %1 at %2, %3 is not a slab entry").arg(c.index).arg(c.cx).arg(c.cy)));
        }
        // The overlay: its scale bar text and the in-plane axis names.
        QVERIFY2(!svg.overlay_text.isEmpty() && svg.overlay_text[0].contains("d_S"), qPrintable(svg.overlay_text.join("|")));
        QVERIFY2(svg.overlay_text.size() == 3 && svg.overlay_text[1] == "x" && svg.overlay_text[2] == "y",
                 qPrintable(svg.overlay_text.join("|")));
        if (o.style == render::SliceOptions::Style::spheres)
            QVERIFY2(w->last_export_warnings().join(" ").contains("flat circles"), qPrintable(w->last_export_warnings().join("|")));

        // Zoomed 2x about the focal point: every circle twice as far from the page's centre.
        camera->Zoom(2.0);
        slice->canvas()->snapshot();
        const QString zoomed = m_dir.filePath("zoomed.svg");
        QVERIFY2(w->export_slice(zoomed, 800.0, "px", 0.0), qPrintable(w->last_error()));
        const Svg z = read_svg(zoomed);
        QCOMPARE(z.circles.size(), svg.circles.size());
        for (std::size_t j = 0; j < z.circles.size(); ++j) {
            QCOMPARE(z.circles[j].index, svg.circles[j].index);
            QVERIFY(std::abs((z.circles[j].cx - 0.5 * z.width) - 2.0 * (svg.circles[j].cx - 0.5 * svg.width)) < 5e-3);
            QVERIFY(std::abs(z.circles[j].r - 2.0 * svg.circles[j].r) < 5e-3);
        }

        // PDF: a PDF document with a page of 85 mm (240.94 pt) and one closed path per circle.
        const QString pdf = m_dir.filePath("slice.pdf");
        QVERIFY2(w->export_slice(pdf, 85.0, "mm", 300.0), qPrintable(w->last_error()));
        QFile pf(pdf);
        QVERIFY(pf.open(QIODevice::ReadOnly));
        const QByteArray bytes = pf.readAll();
        QVERIFY(bytes.startsWith("%PDF-1.") && bytes.endsWith("%%EOF\n"));
        QVERIFY(bytes.count(" c\nh\n") >= static_cast<int>(slab.size()));

        // A bad extension: refused in one line naming the file, the file as it was.
        const QString bad = m_dir.filePath("slice.eps");
        { QFile f(bad); QVERIFY(f.open(QIODevice::WriteOnly)); f.write("keep"); }
        QVERIFY(!w->export_slice(bad, 800.0, "px", 0.0));
        QVERIFY2(w->last_error().contains("slice.eps") && w->last_error().contains("*.svg") && !w->last_error().contains('\n'),
                 qPrintable(w->last_error()));
        QFile bf(bad);
        QVERIFY(bf.open(QIODevice::ReadOnly));
        QCOMPARE(bf.readAll(), QByteArray("keep"));
    }

    void view3d_fits_the_box_and_outlines_the_pick() {
        for (const QSize size : {QSize(1024, 768), QSize(1280, 860), QSize(1600, 1000)}) {
            auto w = std::make_unique<MainWindow>();
            w->resize(size);
            w->show();
            QVERIFY(QTest::qWaitForWindowExposed(w.get()));
            QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));
            w->show_tab("3D");
            QTest::qWait(100);
            auto* view = w->view3d();
            // The scene's renderer (a recolouring makes a new one).
            auto renderer = [&] { return view->canvas()->render_window()->GetRenderers()->GetFirstRenderer(); };
            const double L = w->current_document()->frame.box_edge;
            auto corners_inside = [&](double limit_x) {
                view->canvas()->snapshot();  // renders at the current size
                double x = 0, y = 0;
                gui::box_extent_in_view(renderer(), L, x, y);
                return x < limit_x && y < 1.0;
            };
            QVERIFY2(corners_inside(1.0), qPrintable(QString("a corner is cut at %1x%2").arg(size.width()).arg(size.height())));
            double dop[3];
            for (const char* button : {"view_+x", "view_-y", "view_+z"}) {
                QTest::mouseClick(view->findChild<QToolButton*>(button), Qt::LeftButton);
                QVERIFY2(corners_inside(1.0), button);
                renderer()->GetActiveCamera()->GetDirectionOfProjection(dop);
                const int axis = button[6] - 'x';
                QVERIFY2(std::abs(dop[axis] - (button[5] == '+' ? 1.0 : -1.0)) < 1e-9, button);
            }
            QTest::mouseClick(view->findChild<QToolButton*>("view_reset"), Qt::LeftButton);
            renderer()->GetActiveCamera()->GetDirectionOfProjection(dop);
            QVERIFY2(std::abs(dop[2]) > 0.2 && std::abs(dop[0]) > 0.2, "Reset is not the default oblique view");
            // Coloured by values, the box stays left of the colour bar (x < 0.68 in view units).
            w->set_color_by("radius");
            QTest::mouseClick(view->findChild<QToolButton*>("view_reset"), Qt::LeftButton);
            QVERIFY2(corners_inside(0.68), "the box runs under the colour bar");
            if (size.width() != 1024) continue;
            w->set_color_by("species");
            QTest::qWait(50);
            // The triad: its x (red) and y (green) axes bottom left.
            const QImage img = view->canvas()->snapshot();
            const QImage corner = img.copy(0, img.height() - 90, 90, 90);
            QVERIFY2(fraction_like(corner, {0.85, 0.1, 0.1}) > 0.002 && fraction_like(corner, {0.1, 0.7, 0.1}) > 0.002,
                     "no triad in the bottom-left corner");
            QVERIFY(fraction_like(img, gui::View3DWidget::highlight_color()) < 0.0001);
            auto* canvas = view->canvas();
            QTest::mouseClick(canvas, Qt::LeftButton, {}, QPoint(canvas->width() / 2, canvas->height() / 2));
            QTRY_VERIFY(view->picked() >= 0);
            QTest::qWait(50);
            const QImage picked = view->canvas()->snapshot();
            // The outline around the click (the picked sphere is under the canvas centre).
            const QImage around = picked.copy(picked.width() / 2 - 60, picked.height() / 2 - 60, 120, 120);
            QVERIFY2(fraction_like(around, gui::View3DWidget::highlight_color()) > 0.002, "the pick is not outlined");
            QVERIFY(save_docs_screenshot(w->grab().toImage(), QString(PACKLAB_BINARY_DIR) + "/gui-3d-1024.png"));
        }
    }

    // Level of detail: a packing above the view's detail limit (here 100 of 600 particles) draws
    // every 6th sphere (ceil(600 / 100) = 6: 100 spheres) while a drag lasts, and all 600 again
    // once the camera has been still; a packing under the limit always draws all of them.
    void view3d_draws_fewer_spheres_while_dragging() {
        auto w = window_with();
        auto* view = w->view3d();
        view->set_detail_limit(100);
        QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));
        w->show_tab("3D");
        QTest::qWait(50);
        QCOMPARE(view->spheres_shown(), std::size_t(600));
        const double full = fraction_like(view->canvas()->snapshot(), render::palette_color(0));
        auto* canvas = view->canvas();
        const QPoint centre(canvas->width() / 2, canvas->height() / 2);
        auto mouse = [&](QEvent::Type type, QPoint at, Qt::MouseButton button, Qt::MouseButtons held) {
            QMouseEvent e(type, at, canvas->mapToGlobal(at), button, held, Qt::NoModifier);
            QApplication::sendEvent(canvas, &e);
        };
        mouse(QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
        for (int k = 1; k <= 5; ++k) mouse(QEvent::MouseMove, centre + QPoint(8 * k, 3 * k), Qt::NoButton, Qt::LeftButton);
        QCOMPARE(view->spheres_shown(), std::size_t(100));
        const double moving = fraction_like(view->canvas()->snapshot(), render::palette_color(0));
        QVERIFY2(moving < 0.5 * full, qPrintable(QString("%1 vs %2 of the view in species 0").arg(moving).arg(full)));
        mouse(QEvent::MouseButtonRelease, centre + QPoint(40, 15), Qt::LeftButton, Qt::NoButton);
        QTRY_COMPARE(view->spheres_shown(), std::size_t(600));
        // Under the limit: no stand-in at all.
        view->set_detail_limit(1000);
        w->set_color_by("radius");
        mouse(QEvent::MouseButtonPress, centre, Qt::LeftButton, Qt::LeftButton);
        mouse(QEvent::MouseMove, centre + QPoint(30, 0), Qt::NoButton, Qt::LeftButton);
        QCOMPARE(view->spheres_shown(), std::size_t(600));
        mouse(QEvent::MouseButtonRelease, centre + QPoint(30, 0), Qt::LeftButton, Qt::NoButton);
    }

    // Every format the core reads opens to the same particles: native, LAMMPS data, extended XYZ,
    // and plain columns with the box edge given.
    void opens_every_packing_format() {
        const Packing p = two_species_packing(100, 50, 21);
        auto w = window_with();
        for (const char* name : {"f.packing", "f.data", "f.xyz", "f.xyzr"}) {
            const std::string path = write_packing_file(m_dir, name, p);
            QVERIFY2(w->open_path(QString::fromStdString(path), p.box_edge), qPrintable(w->last_error()));
            const Frame& f = w->current_document()->frame;
            QCOMPARE(f.size(), std::size_t(150));
            QCOMPARE(f.box_edge, p.box_edge);
        }
        QCOMPARE(w->documents().size(), std::size_t(4));
    }

    // A packing the user opens while a scene runs stays in view; later snapshots update the live
    // entry in the packing list only.
    void live_run_keeps_the_users_view() {
        auto w = window_with(tiny_scene(m_dir, "keep", "max_cycles = 200\n", 20000));
        auto* panel = w->scene_panel();
        panel->set_output_dir(m_dir.filePath("keep_out"));
        int snapshots = 0;
        connect(panel, &gui::ScenePanel::live_document, this, [&snapshots] { ++snapshots; });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(snapshots >= 1, 60000);
        QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));
        const auto mine = w->current_document();
        const int seen = snapshots;
        QTRY_VERIFY_WITH_TIMEOUT(snapshots > seen + 1, 60000);
        QCOMPARE(w->current_document(), mine);
        QCOMPARE(w->documents().size(), std::size_t(2));  // the live entry was replaced, not added
        QVERIFY(QString::fromStdString(w->documents().front()->label).startsWith("keep ("));
        panel->cancel_run();
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 5000);
    }

    // Closing the window while a scene runs stops the run (within a second) and crashes nothing.
    void closing_during_a_run_stops_it() {
        auto w = window_with(tiny_scene(m_dir, "closing", "max_cycles = 200\n", 40000));
        w->scene_panel()->set_output_dir(m_dir.filePath("closing_out"));
        bool live = false;
        connect(w->scene_panel(), &gui::ScenePanel::live_document, this, [&live] { live = true; });
        QVERIFY(w->scene_panel()->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(live, 60000);
        QElapsedTimer timer;
        timer.start();
        w.reset();
        qInfo("closing took %lld ms", static_cast<long long>(timer.elapsed()));
        QVERIFY(timer.elapsed() < 2000);
        QVERIFY(QFile::exists(m_dir.filePath("closing_out/checkpoint.bin")));  // resumable
    }

    // A corrupt file gives an error dialog naming the file, and the open packing stays.
    void corrupt_file_keeps_the_packing() {
        auto w = window_with(m_packing_a);
        const auto before = w->current_document();
        const QString bad = m_dir.filePath("corrupt.packing");
        {
            QFile f(bad);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("packlab packing 1\nbox 1e-6\nparticles 3\n1 0 0.1 0.2\n");
        }
        QVERIFY(!w->open_path(bad));
        auto* dialog = w->findChild<QMessageBox*>("error_dialog");
        QVERIFY(dialog);
        QVERIFY(dialog->isVisible());
        QVERIFY2(dialog->text().contains("corrupt.packing"), qPrintable(dialog->text()));
        QCOMPARE(w->current_document(), before);
        QCOMPARE(w->documents().size(), std::size_t(1));
        dialog->close();
        QVERIFY(!w->open_path(m_dir.filePath("missing.packing")));
        QCOMPARE(w->current_document(), before);
    }

    // Two packings side by side: two slice panels and both packings' curves in one chart.
    void compares_two_packings() {
        auto w = window_with(m_packing_a);
        QVERIFY(w->open_path(QString::fromStdString(m_packing_b)));
        w->show_tab("Compare");
        QTest::qWait(50);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("voronoi/histogram"));
        QTest::qWait(50);
        const QImage chart = w->compare()->chart()->canvas()->snapshot();
        QVERIFY2(fraction_like(chart, render::palette_color(0)) > 0.0003, "first packing's curve missing");
        QVERIFY2(fraction_like(chart, render::palette_color(1)) > 0.0003, "second packing's curve missing");
        const QImage panels = w->compare()->panels()->snapshot();
        // Both halves of the panel row hold particles.
        const QImage left = panels.copy(0, 0, panels.width() / 2, panels.height());
        const QImage right = panels.copy(panels.width() / 2, 0, panels.width() / 2, panels.height());
        QVERIFY(fraction_like(left, render::palette_color(0)) > 0.01);
        QVERIFY(fraction_like(right, render::palette_color(0)) > 0.01);
    }

    // Before any result exists the series box offers each loaded metric by name, which compares
    // its headline series (render::headline_series).
    void compares_a_metric_by_name_before_it_has_results() {
        auto w = window_with(m_packing_a);
        QVERIFY(w->open_path(QString::fromStdString(m_packing_b)));
        w->show_tab("Compare");
        QVERIFY(w->compare()->series_box()->findText("coordination") >= 0);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("coordination"));
        QTest::qWait(50);
        const QImage chart = w->compare()->chart()->canvas()->snapshot();
        // Neither packing has a contact: each curve is the one point (z 0, fraction 1), the second
        // drawn over the first, a marker of some 50 pixels (the legend is under the plot, so its
        // colour samples are not counted here).
        const double second = fraction_like(chart, render::palette_color(1)) * chart.width() * chart.height();
        QVERIFY2(second >= 12, qPrintable(QString("second packing's curve missing (%1 px)").arg(second)));
        const QString legend = w->compare()->chart()->legend()->text();
        QVERIFY2(legend.contains("a.packing") && legend.contains("b.data"), qPrintable(legend));
    }

    // Run folders compare by their VEM histories too: CN and overlap per stage of each, overlaid.
    void compares_vem_histories_of_run_folders() {
        const Packing p = two_species_packing(100, 0, 31);
        for (const char* name : {"run_a", "run_b"}) {
            QDir(m_dir.path()).mkpath(name);
            write_packing(m_dir.filePath(QString(name) + "/packing.packing").toStdString(), p);
            std::ofstream(m_dir.filePath(QString(name) + "/history.csv").toStdString())
                << "stage,index,void_radius_rS,cn,max_overlap\nblowup,1,0.1,0.5,0.01\ncycle,1,0.2,2.5,0.02\n"
                << "cycle,2,0.3," << (name[4] == 'a' ? "4.8" : "4.1") << ",0.04\n";
        }
        auto w = window_with(m_dir.filePath("run_a").toStdString());
        QVERIFY(w->open_path(m_dir.filePath("run_b")));
        QCOMPARE(w->documents().size(), std::size_t(2));
        QVERIFY(w->compare()->series_box()->findText("vem/history") >= 0);
        w->show_tab("Compare");
        QTest::qWait(50);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("vem/history"));
        QTest::qWait(50);
        const QImage chart = w->compare()->chart()->canvas()->snapshot();
        QVERIFY2(fraction_like(chart, render::palette_color(0)) > 0.0003, "first run's history missing");
        QVERIFY2(fraction_like(chart, render::palette_color(1)) > 0.0003, "second run's history missing");
    }

    // Compare overlays VEM histories of different stage counts with each run's own stage marks:
    // run a has 2 blow-up steps, 3 cycles and a refinement, run b 4 blow-up steps and 6 cycles, so
    // a's cycles begin at stage 2 and b's at stage 4 (x counts stages from 0, read_vem_history).
    // The ticks name both (the first history's alone named b's stage 4 "cycle 3"), and each run
    // has a dotted vertical line in its colour where each of its kinds begins.
    void compare_marks_each_runs_own_stages() {
        const Packing p = two_species_packing(100, 0, 37);
        const char* header = "stage,index,void_radius_rS,cn,max_overlap\n";
        QDir(m_dir.path()).mkpath("stages_a");
        QDir(m_dir.path()).mkpath("stages_b");
        write_packing(m_dir.filePath("stages_a/packing.packing").toStdString(), p);
        write_packing(m_dir.filePath("stages_b/packing.packing").toStdString(), p);
        std::ofstream(m_dir.filePath("stages_a/history.csv").toStdString())
            << header << "blowup,1,0.1,0.5,0.01\nblowup,2,0.1,0.9,0.01\ncycle,1,0.2,2.5,0.02\ncycle,2,0.3,3.5,0.03\n"
            << "cycle,3,0.4,4.9,0.04\nrefine,1,0.35,4.6,0.03\n";
        std::ofstream(m_dir.filePath("stages_b/history.csv").toStdString())
            << header << "blowup,1,0.1,0.4,0.01\nblowup,2,0.1,0.6,0.01\nblowup,3,0.1,0.8,0.01\nblowup,4,0.1,1.0,0.01\n"
            << "cycle,1,0.2,2.0,0.02\ncycle,2,0.3,2.8,0.03\ncycle,3,0.4,3.4,0.03\ncycle,4,0.5,4.0,0.04\n"
            << "cycle,5,0.6,4.5,0.04\ncycle,6,0.7,4.8,0.05\n";
        auto w = window_with(m_dir.filePath("stages_a").toStdString());
        QVERIFY(w->open_path(m_dir.filePath("stages_b")));
        w->show_tab("Compare");
        QTest::qWait(50);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("vem/history"));
        w->compare()->chart()->canvas()->snapshot();
        vtkChartXY* chart = w->compare()->chart()->chart();
        QVERIFY(chart);
        vtkAxis* x = chart->GetAxis(vtkAxis::BOTTOM);
        std::map<double, QString> ticks;
        for (vtkIdType i = 0; x->GetTickLabels() && i < x->GetTickLabels()->GetNumberOfValues(); ++i)
            ticks[x->GetTickPositions()->GetValue(i)] = QString::fromStdString(x->GetTickLabels()->GetValue(i));
        QString all;
        for (const auto& [at, label] : ticks) all += QString("%1: %2 | ").arg(at).arg(label);
        QCOMPARE(ticks[0.0], QString("blow-up 1"));
        QVERIFY2(ticks[2.0] == "cycle 1" && ticks[4.0] == "cycle 1" && ticks[5.0] == "refine 1", qPrintable(all));
        // The marks: two-point vertical plots, by colour.
        std::map<int, std::set<double>> marks;
        for (vtkIdType i = 0; i < chart->GetNumberOfPlots(); ++i) {
            vtkPlot* plot = chart->GetPlot(i);
            vtkTable* t = plot->GetInput();
            if (!t || t->GetNumberOfRows() != 2 || t->GetValue(0, 0).ToDouble() != t->GetValue(1, 0).ToDouble()) continue;
            double rgb[3];
            plot->GetColor(rgb);
            for (int k = 0; k < 2; ++k) {
                const render::Rgb c = render::palette_color(k);
                if (std::abs(rgb[0] - c[0]) + std::abs(rgb[1] - c[1]) + std::abs(rgb[2] - c[2]) < 0.01)
                    marks[k].insert(t->GetValue(0, 0).ToDouble());
            }
        }
        QCOMPARE(marks[0], (std::set<double>{2.0, 5.0}));
        QCOMPARE(marks[1], (std::set<double>{4.0}));
    }

    // Compare shows the open packings' slices as soon as they are open, before Compare is pressed
    // (the panels were black until then), and names packings by folder where their labels are
    // alike (two run folders both called "quick"), the full path in the tooltip.
    void compare_shows_packings_at_once_named_by_folder() {
        const Packing p = two_species_packing(200, 100, 41);
        for (const char* sub : {"cmp1/a/quick", "cmp1/b/quick"}) {
            QDir(m_dir.path()).mkpath(sub);
            write_packing(m_dir.filePath(QString(sub) + "/packing.packing").toStdString(), p);
        }
        auto w = window_with(m_dir.filePath("cmp1/a/quick").toStdString());
        QVERIFY(w->open_path(m_dir.filePath("cmp1/b/quick")));
        QCOMPARE(QString::fromStdString(w->documents()[0]->label), QString("quick"));
        QCOMPARE(QString::fromStdString(w->documents()[1]->label), QString("quick"));
        w->show_tab("Compare");
        QTest::qWait(100);
        QListWidget* list = w->compare()->list();
        QCOMPARE(list->count(), 2);
        QCOMPARE(list->item(0)->text(), QString("a/quick"));
        QCOMPARE(list->item(1)->text(), QString("b/quick"));
        QVERIFY2(list->item(0)->toolTip().endsWith("cmp1/a/quick") && QDir::isAbsolutePath(list->item(0)->toolTip()),
                 qPrintable(list->item(0)->toolTip()));
        QCOMPARE(list->item(1)->checkState(), Qt::Checked);
        // What the panels show now, Compare not pressed: both halves hold particles.
        const QImage panels = w->compare()->panels()->grabFramebuffer();
        const QImage left = panels.copy(0, 0, panels.width() / 2, panels.height());
        const QImage right = panels.copy(panels.width() / 2, 0, panels.width() / 2, panels.height());
        QVERIFY2(fraction_like(left, render::palette_color(0)) > 0.01, "left panel empty before Compare");
        QVERIFY2(fraction_like(right, render::palette_color(0)) > 0.01, "right panel empty before Compare");
        // Unticking one redraws the row with the other alone.
        list->item(1)->setCheckState(Qt::Unchecked);
        QTest::qWait(50);
        const QImage one = w->compare()->panels()->grabFramebuffer();
        QVERIFY(fraction_like(one.copy(one.width() / 4, 0, one.width() / 2, one.height()), render::palette_color(0)) > 0.01);
    }

    // The toolbar's packing chooser names packings as Compare does (document_names): three run
    // folders of the quick scene are x/quick, y/quick and z/quick, not "quick" three times, with
    // the full path as tooltip.
    void packing_chooser_names_by_folder() {
        const Packing p = two_species_packing(200, 100, 47);
        for (const char* sub : {"choose/x/quick", "choose/y/quick", "choose/z/quick"}) {
            QDir(m_dir.path()).mkpath(sub);
            write_packing(m_dir.filePath(QString(sub) + "/packing.packing").toStdString(), p);
        }
        auto w = window_with(m_dir.filePath("choose/x/quick").toStdString());
        QVERIFY(w->open_path(m_dir.filePath("choose/y/quick")));
        QVERIFY(w->open_path(m_dir.filePath("choose/z/quick")));
        auto* chooser = w->findChild<QComboBox*>("document_choice");
        QVERIFY(chooser);
        QCOMPARE(chooser->count(), 3);
        for (int i = 0; i < 3; ++i) {
            const QString sub = QString("%1/quick").arg(QChar('x' + i));
            QCOMPARE(QString::fromStdString(w->documents()[std::size_t(i)]->label), QString("quick"));
            QCOMPARE(chooser->itemText(i), sub);
            const QString tip = chooser->itemData(i, Qt::ToolTipRole).toString();
            QVERIFY2(QDir::isAbsolutePath(tip) && tip.endsWith("choose/" + sub), qPrintable(tip));
            QCOMPARE(chooser->itemText(i), w->compare()->list()->item(i)->text());  // one naming
        }
    }

    // At 1024x768 the Compare chart of a result read from results.json and one computed in the
    // GUI has one style, with text as large as the window's (not ~7 px), the same as the Metrics
    // tab's chart; the legend is under the plot, inside the window, naming both packings; and
    // the points carry the error bars the series' hints give (pore_size's P_error).
    void compare_chart_has_one_style_a_legend_outside_and_error_bars() {
        const Packing p = two_species_packing(300, 0, 43);
        for (const char* sub : {"cmp2/a/quick", "cmp2/b/quick"}) {
            QDir(m_dir.path()).mkpath(sub);
            write_packing(m_dir.filePath(QString(sub) + "/packing.packing").toStdString(), p);
        }
        auto w = window_with();
        w->resize(1024, 768);
        QTest::qWait(50);
        {
            const auto doc = gui::open_document(m_dir.filePath("cmp2/a/quick").toStdString());
            const Registry& reg = w->registry();
            write_results(m_dir.filePath("cmp2/a/quick").toStdString(),
                          {compute_metric(reg, "pore_size", default_metric_requests(reg, {"pore_size"}).front().params,
                                          doc->frame)});
        }
        QVERIFY(w->open_path(m_dir.filePath("cmp2/a/quick")));
        QVERIFY(w->current_document()->result("pore_size"));  // from disk
        QVERIFY(w->open_path(m_dir.filePath("cmp2/b/quick")));
        QVERIFY(!w->current_document()->result("pore_size"));  // Compare computes it
        w->show_tab("Compare");
        QTest::qWait(50);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("pore_size"));
        QTest::qWait(100);
        gui::ChartWidget* cw = w->compare()->chart();
        vtkChartXY* chart = cw->chart();
        QVERIFY(chart);
        const int window_px = QFontInfo(w->font()).pixelSize();
        const int labels = chart->GetAxis(vtkAxis::BOTTOM)->GetLabelProperties()->GetFontSize();
        QVERIFY2(labels >= window_px, qPrintable(QString("axis numbers %1 px, the window's text %2 px").arg(labels).arg(window_px)));
        int bars = 0;
        std::vector<float> markers;
        for (vtkIdType i = 0; i < chart->GetNumberOfPlots(); ++i) {
            auto* line = vtkPlotLine::SafeDownCast(chart->GetPlot(i));
            if (line && !line->GetPolyLine()) ++bars;
            else if (auto* pts = vtkPlotPoints::SafeDownCast(chart->GetPlot(i)))
                if (pts->GetMarkerStyle() != vtkPlotPoints::NONE) markers.push_back(pts->GetMarkerSize());
        }
        QCOMPARE(bars, 2);  // one set of error bars per packing
        QCOMPARE(markers.size(), std::size_t(2));
        QCOMPARE(markers[0], markers[1]);
        // The legend: not VTK's box over the data, but a list under the plot, inside the window.
        QVERIFY(!chart->GetShowLegend());
        QLabel* legend = cw->legend();
        QVERIFY(legend->isVisible());
        QVERIFY2(legend->text().contains("a/quick") && legend->text().contains("b/quick"), qPrintable(legend->text()));
        const QRect in_window = rect_in_window(legend), canvas = rect_in_window(cw->canvas());
        QVERIFY2(QRect(QPoint(0, 0), w->size()).contains(in_window), "the legend is cut at the window's edge");
        QVERIFY2(in_window.top() >= canvas.bottom(), "the legend overlaps the plot");
        // docs/gui.md's Compare screenshot, at 1024x768.
        const QString shot = QString(PACKLAB_BINARY_DIR) + "/gui-compare-1024.png";
        QVERIFY(save_docs_screenshot(w->grab().toImage(), shot));
        qInfo("wrote %s", qPrintable(shot));
        // The Metrics tab's chart of the result read from disk has the same style.
        QVERIFY(w->open_path(m_dir.filePath("cmp2/a/quick")));
        w->show_tab("Metrics");
        QVERIFY(w->metrics()->choose_series("pore_size/exclusion_probability"));
        QTest::qWait(50);
        vtkChartXY* metrics_chart = w->metrics()->chart()->chart();
        QVERIFY(metrics_chart);
        QCOMPARE(metrics_chart->GetAxis(vtkAxis::BOTTOM)->GetLabelProperties()->GetFontSize(), labels);
        QCOMPARE(metrics_chart->GetTitleProperties()->GetFontSize(), chart->GetTitleProperties()->GetFontSize());
    }

    // The VEM history's x axis counts stages of three kinds, and says which: ticks named where
    // the blow-up, the cycles and the refinement begin. A history of one stage (the first of
    // every run) draws without VTK's "Attempted to paint a line with <2 points" warning.
    void history_chart_marks_stage_kinds_and_draws_one_stage_quietly() {
        QDir(m_dir.path()).mkpath("hist");
        const std::string one = m_dir.filePath("hist/one.csv").toStdString(), all = m_dir.filePath("hist/all.csv").toStdString();
        const char* header = "stage,index,void_radius_rS,cn,max_overlap\n";
        std::ofstream(one) << header << "blowup,1,0.1,0.5,0.01\n";
        std::ofstream(all) << header << "blowup,1,0.1,0.5,0.01\nblowup,2,0.1,0.9,0.01\ncycle,1,0.2,2.5,0.02\n"
                           << "cycle,2,0.3,3.5,0.03\ncycle,3,0.4,4.9,0.04\nrefine,1,0.35,4.6,0.03\nrefine,2,0.37,4.75,0.03\n";
        gui::ChartWidget chart_widget;
        chart_widget.resize(700, 400);
        chart_widget.show();
        QVERIFY(QTest::qWaitForWindowExposed(&chart_widget));
        vtkNew<CapturedVtkOutput> output;
        vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
        vtkOutputWindow::SetInstance(output);
        const Result first = render::read_vem_history(one);
        chart_widget.show_curves(render::curves_for_series(first, "history", "run"),
                                 render::chart_options_for_series(first, "history"));
        const QImage img = chart_widget.canvas()->snapshot();
        vtkOutputWindow::SetInstance(previous);
        QVERIFY2(output->captured.find("<2 points") == std::string::npos, output->captured.c_str());
        const double marker_pixels = fraction_like(img, render::palette_color(0)) * img.width() * img.height();
        QVERIFY2(marker_pixels >= 12, qPrintable(QString("the first stage's point is not drawn (%1 px)").arg(marker_pixels)));

        const Result history = render::read_vem_history(all);
        chart_widget.show_curves(render::curves_for_series(history, "history", "run"),
                                 render::chart_options_for_series(history, "history"));
        chart_widget.canvas()->snapshot();
        vtkChartXY* chart = chart_widget.chart();
        QVERIFY(chart);
        QVERIFY(QString::fromStdString(chart->GetAxis(vtkAxis::BOTTOM)->GetTitle()).startsWith("stage"));
        const QStringList ticks = x_tick_labels(chart);
        for (const char* kind : {"blow-up 1", "cycle 1", "refine 1"})
            QVERIFY2(ticks.contains(kind), qPrintable(ticks.join(" | ")));
    }

    // A real run in the window, from its first stage on, draws its live VEM history without VTK's
    // "vtkContext2D: Attempted to paint a line with <2 points" warning (issue 15: it came at the
    // first stage of every run, when history.csv has one row). VTK prints its warnings through
    // its output window (stderr by default); the test makes that window its own for the whole
    // run, Run tab shown, and checks that the chart was drawn with a one-row history.
    void a_run_draws_its_first_stage_without_vtk_warnings() {
        // tiny_scene's, with blow-up steps long enough (4e6 particle-steps each, about a second)
        // that the window draws the history before the worker writes the second row.
        const std::string scene = m_dir.filePath("quiet.toml").toStdString();
        std::ofstream(scene) << "[scene]\nname = \"quiet\"\n[protocol]\nname = \"vem\"\nn_structural = 150\n"
                             << "n_void = 150\nvolume_fraction = 0.4\nsteps_per_cycle = 1500\nblowup_steps = 2\n"
                             << "blowup_relax_steps = 20000\nseed = 3\n";
        auto w = window_with(scene);
        w->show_tab("Run");
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("quiet_out");
        panel->set_output_dir(out);
        vtkNew<CapturedVtkOutput> output;
        vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
        vtkOutputWindow::SetInstance(output);
        // live_document comes just before the panel redraws its history from history.csv: the
        // rows it will draw then.
        std::vector<int> rows_drawn;
        connect(panel, &gui::ScenePanel::live_document, this, [&] {
            QFile csv(out + "/history.csv");
            if (csv.open(QIODevice::ReadOnly)) rows_drawn.push_back(int(QString(csv.readAll()).trimmed().count('\n')));
        });
        QVERIFY(panel->start_run());
        // Past the first stages the history has lines of two points and more: stop there.
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running() || rows_drawn.size() >= 3, 120000);
        panel->cancel_run();
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 30000);
        QTest::qWait(50);
        vtkOutputWindow::SetInstance(previous);
        QStringList seen;
        for (int r : rows_drawn) seen << QString::number(r);
        qInfo("history rows at each stage: %s", qPrintable(seen.join(' ')));
        QVERIFY2(std::find(rows_drawn.begin(), rows_drawn.end(), 1) != rows_drawn.end(),
                 "the history was never drawn with its first stage alone");
        QVERIFY2(output->captured.find("<2 points") == std::string::npos, output->captured.c_str());
    }

    // A run with refinement: the progress bar counts the work of every stage kind, so at the cycle
    // that reaches the target it stands below the share of the work done by then (the refinement
    // trials still to come are counted), where it used to read blow-ups plus cycles over the
    // estimated count (87 % before a long refinement); each refinement trial moves it on. The
    // per-stage lines with CN and ETA, which packlab prints to stderr, are in the log pane.
    void run_progress_counts_every_stage_and_the_log_shows_cycle_lines() {
        auto w = window_with(tiny_scene(m_dir, "honest", "cn_tolerance = 0.01\nrefine_bisections = 6\n"));
        auto* panel = w->scene_panel();
        const QString out = m_dir.filePath("honest_out");
        panel->set_output_dir(out);
        struct Seen {
            QString what;
            int value, maximum;
        };
        std::vector<Seen> seen;
        connect(panel, &gui::ScenePanel::live_document, this, [&](std::shared_ptr<gui::PackingDocument> d) {
            const QString label = QString::fromStdString(d->label);
            seen.push_back({label.mid(label.indexOf('(') + 1).chopped(1), panel->progress_bar()->value(),
                            panel->progress_bar()->maximum()});
        });
        QVERIFY(panel->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!panel->running(), 180000);
        // The work of each stage as history.csv records it: a blow-up step's relaxation (steps
        // column, cumulative), a cycle's and a refinement trial's steps_per_cycle (1500).
        QFile history(out + "/history.csv");
        QVERIFY(history.open(QIODevice::ReadOnly));
        QStringList rows = QString(history.readAll()).trimmed().split('\n');
        rows.removeFirst();
        std::vector<QString> stage;
        std::vector<double> work_after;
        double work = 0, last_steps = 0;
        for (const QString& row : rows) {
            const QStringList f = row.split(',');
            const double steps = f[9].toDouble();
            work += f[0] == "blowup" ? steps - last_steps : 1500.0;
            if (f[0] != "refine") last_steps = steps;
            stage.push_back(f[0] + " " + f[1]);
            work_after.push_back(work);
        }
        QVERIFY2(std::count_if(stage.begin(), stage.end(), [](const QString& x) { return x.startsWith("refine"); }) >= 2,
                 "the scene did not refine: no test of the refinement's share");
        const auto at = [&](const QString& what) {
            for (const Seen& s : seen)
                if (s.what == what) return s;
            return Seen{what, -1, -1};
        };
        const auto first_refine = std::find_if(stage.begin(), stage.end(), [](const QString& x) { return x.startsWith("refine"); });
        const QString reached = *(first_refine - 1);  // the cycle that reached the target
        const Seen bar = at(reached);
        QVERIFY2(bar.maximum == 1000, qPrintable(QString("%1: bar max %2").arg(reached).arg(bar.maximum)));
        const double share = work_after[std::size_t(first_refine - stage.begin() - 1)] / work;
        qInfo("at %s the bar reads %.1f %% with %.1f %% of the work done; refine 1 at %.1f %%", qPrintable(reached),
              bar.value / 10.0, 100 * share, at("refine 1").value / 10.0);
        QVERIFY2(bar.value / 1000.0 <= share + 0.01,
                 qPrintable(QString("at %1 the bar read %2 %, %3 % of the work was done")
                                .arg(reached).arg(bar.value / 10.0).arg(100 * share, 0, 'f', 1)));
        const Seen refine = at("refine 1");
        QVERIFY2(refine.maximum == 1000 && refine.value > bar.value, "the refinement does not move the bar");
        QCOMPARE(panel->progress_bar()->value(), 1000);
        const QString log = panel->findChild<QPlainTextEdit*>("run_log")->toPlainText();
        QVERIFY2(log.contains("VEM blow-up 1/4"), qPrintable(log));
        const int cycle = log.indexOf("VEM cycle 1 ");
        QVERIFY2(cycle >= 0, qPrintable(log));
        const QString line = log.mid(cycle, log.indexOf('\n', cycle) - cycle);
        QVERIFY2(line.contains("CN ") && line.contains("ETA"), qPrintable(line));
        QVERIFY2(log.contains("VEM refine 1/6"), qPrintable(log));
    }

    // docs/gui.md: colouring by species comes with a legend, one species too (a finished VEM
    // packing has only "structural"). The slice named its species only when there were several;
    // now it names one, as the 3D view does, in the view (right of the box face), with its marker
    // in the species' colour beside it.
    void slice_legend_names_one_species() {
        auto w = window_with(write_packing_file(m_dir, "one_species_slice.packing", two_species_packing(300, 0, 19)));
        w->show_tab("Slice");
        QTest::qWait(50);
        const QImage img = w->slice()->canvas()->snapshot();
        vtkRenderer* r = w->slice()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        vtkTextActor* legend = nullptr;
        vtkActor2DCollection* actors = r->GetActors2D();
        actors->InitTraversal();
        while (vtkActor2D* a = actors->GetNextActor2D())
            if (auto* t = vtkTextActor::SafeDownCast(a); t && t->GetInput() && std::string(t->GetInput()) == "S") legend = t;
        QVERIFY2(legend, "one species: the slice has no legend");
        const int* at = legend->GetPositionCoordinate()->GetComputedDisplayValue(r);
        const int x = at[0], y = img.height() - 1 - at[1];  // VTK counts rows from the bottom
        QVERIFY2(x > 0 && x < img.width() && y > 0 && y < img.height(),
                 qPrintable(QString("the legend is at %1,%2, outside the %3x%4 view").arg(x).arg(y).arg(img.width()).arg(img.height())));
        // Its marker: the species' colour just left of the name (0.05 L left, a disk of 0.025 L).
        const QImage marker = img.copy(std::max(0, x - img.width() / 12), std::max(0, y - 12), img.width() / 12, 24);
        QVERIFY2(fraction_like(marker, render::palette_color(0)) > 0.02, "no legend marker in the species' colour");
    }

    // The 3D view's colour bar has its title and labels on a panel of the background colour, so
    // spheres behind it (the view zoomed in until they fill it) do not show through the labels;
    // a packing of one species still names it in the legend, on the background too.
    void view3d_colour_bar_on_a_background_and_a_one_species_legend() {
        Packing p = two_species_packing(400, 0, 13);
        for (auto& q : p.particles) q.radius *= 1.3;  // contacts: a colour bar of several values
        auto w = window_with(write_packing_file(m_dir, "one_species_bar.packing", p));
        w->show_tab("3D");
        QTest::qWait(50);
        vtkRenderer* r = w->view3d()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        const auto text_actor = [&](const char* text) -> vtkTextActor* {
            vtkActor2DCollection* actors = r->GetActors2D();
            actors->InitTraversal();
            while (vtkActor2D* a = actors->GetNextActor2D())
                if (auto* t = vtkTextActor::SafeDownCast(a); t && t->GetInput() && std::string(t->GetInput()) == text) return t;
            return nullptr;
        };
        vtkTextActor* legend = text_actor("S");
        QVERIFY2(legend, "one species: no legend");
        QVERIFY(legend->GetTextProperty()->GetBackgroundOpacity() > 0.5);
        compute_metric_in(*w, "coordination");  // colour by its per-particle contacts
        w->show_tab("3D");
        w->set_color_by("coordination");
        QTest::qWait(50);
        r = w->view3d()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        r->GetActiveCamera()->Zoom(6.0);  // spheres everywhere behind the bar
        const QImage img = w->view3d()->canvas()->snapshot();
        // The bar spans x 0.84-0.98 and y 0.1-0.9 of the view, its labels right of its swatches.
        const QImage labels = img.copy(int(0.915 * img.width()), int(0.15 * img.height()), int(0.06 * img.width()),
                                       int(0.7 * img.height()));
        const QImage behind = img.copy(int(0.3 * img.width()), int(0.3 * img.height()), int(0.3 * img.width()),
                                       int(0.4 * img.height()));
        QVERIFY2(colourful_fraction(behind) > 0.5, "the zoomed view is not full of spheres");
        QVERIFY2(colourful_fraction(labels) < 0.05,
                 qPrintable(QString("spheres show through the labels: %1").arg(colourful_fraction(labels))));
    }

    // Export writes the current view as a PNG that reads back with the view's content.
    void exports_the_view_as_png() {
        auto w = window_with(m_packing_a);
        w->show_tab("Slice");
        QTest::qWait(50);
        const QString png = m_dir.filePath("slice.png");
        QVERIFY(w->export_view(png));
        QImage img(png);
        QVERIFY(!img.isNull());
        QVERIFY(fraction_like(img, render::palette_color(0)) > 0.01);
        QVERIFY(!QFile::exists(png + ".tmp.png"));
    }

    // Colour by a per-particle value: the colour bar's map replaces the species colours, and the
    // particles show the map's colours of their own contact numbers.
    void colours_by_coordination() {
        const std::string path = write_packing_file(m_dir, "touching.packing", touching_packing());
        auto w = window_with(path);
        compute_metric_in(*w, "coordination");
        w->show_tab("3D");
        w->set_color_by("coordination");  // the metric's per-particle series, by the metric's name
        QTest::qWait(50);
        QCOMPARE(w->findChild<QComboBox*>("color_by")->currentText(), QString("coordination/contacts:contacts"));
        QVERIFY(w->current_document()->values.count("coordination/contacts:contacts"));
        std::vector<double> cn = w->current_document()->values.at("coordination/contacts:contacts");
        QCOMPARE(cn.size(), std::size_t(600));
        std::sort(cn.begin(), cn.end());
        const double lo = cn.front(), hi = cn.back();
        QVERIFY2(hi - lo >= 3, "the test packing should have a spread of contact numbers");
        const QImage img = w->view3d()->canvas()->snapshot();
        QVERIFY(fraction_like(img, render::palette_color(0)) < 0.001);  // no species colour left
        // Left of the colour bar (which holds every colour of the map, view3d.cpp puts it at x >=
        // 0.84 of the width): the colours of the 10th and 90th percentile contact numbers, viridis
        // (the default map) at (z - lo) / (hi - lo), are both drawn on the particles.
        const QImage particles = img.copy(0, 0, img.width() * 80 / 100, img.height());
        for (double q : {0.1, 0.9}) {
            const double z = cn[static_cast<std::size_t>(q * static_cast<double>(cn.size() - 1))];
            const render::Rgb c = render::colormap_color("viridis", (z - lo) / (hi - lo));
            const double f = fraction_like(particles, c);
            QVERIFY2(f > 0.002, qPrintable(QString("contact number %1: colour share %2").arg(z).arg(f)));
        }
    }

    // Contact numbers are integers: the colour bar has one colour per value from the lowest to the
    // highest (each the particles' colour for that value) and integer labels; a packing of one
    // radius coloured by radius gets one colour and one label, its radius, instead of five labels
    // that differ in their last digit.
    void colour_bar_fits_integer_and_single_values() {
        auto w = window_with(write_packing_file(m_dir, "touching_bar.packing", touching_packing()));
        compute_metric_in(*w, "coordination");
        w->show_tab("3D");
        w->set_color_by("coordination");
        QTest::qWait(50);
        auto bar_of = [&]() -> vtkScalarBarActor* {
            vtkRenderer* r = w->view3d()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
            vtkActor2DCollection* actors = r->GetActors2D();
            actors->InitTraversal();
            while (vtkActor2D* a = actors->GetNextActor2D())
                if (auto* b = vtkScalarBarActor::SafeDownCast(a)) return b;
            return nullptr;
        };
        const auto& cn = w->current_document()->values.at("coordination/contacts:contacts");
        const double lo = *std::min_element(cn.begin(), cn.end()), hi = *std::max_element(cn.begin(), cn.end());
        QVERIFY(hi - lo >= 3);
        vtkScalarBarActor* bar = bar_of();
        QVERIFY(bar);
        auto* lut = vtkLookupTable::SafeDownCast(bar->GetLookupTable());
        QVERIFY(lut);
        const int n = static_cast<int>(hi - lo) + 1;
        QCOMPARE(lut->GetNumberOfTableValues(), vtkIdType(n));
        for (int k = 0; k < n; ++k) {
            double rgba[4];
            lut->GetTableValue(k, rgba);
            // As the particles of CN lo + k are coloured; the table keeps 8 bits per channel.
            const render::Rgb c = render::colormap_color("viridis", k / double(n - 1));
            QVERIFY2(std::abs(rgba[0] - c[0]) + std::abs(rgba[1] - c[1]) + std::abs(rgba[2] - c[2]) < 3.0 / 255, qPrintable(QString::number(k)));
        }
        QVERIFY(bar->GetUseCustomLabels());
        vtkDoubleArray* labels = bar->GetCustomLabels();
        QVERIFY(labels && labels->GetNumberOfTuples() >= 2);
        QCOMPARE(labels->GetValue(0), lo);
        for (vtkIdType k = 0; k < labels->GetNumberOfTuples(); ++k)
            QVERIFY(labels->GetValue(k) == std::round(labels->GetValue(k)) && labels->GetValue(k) <= hi);

        QVERIFY(w->open_path(QString::fromStdString(write_packing_file(m_dir, "one_radius.packing", two_species_packing(300, 0, 7)))));
        w->set_color_by("radius");
        QTest::qWait(50);
        bar = bar_of();
        QVERIFY(bar);
        QCOMPARE(vtkLookupTable::SafeDownCast(bar->GetLookupTable())->GetNumberOfTableValues(), vtkIdType(1));
        QVERIFY(bar->GetUseCustomLabels());
        QCOMPARE(bar->GetCustomLabels()->GetNumberOfTuples(), vtkIdType(1));
        QCOMPARE(bar->GetCustomLabels()->GetValue(0), w->current_document()->values.at("radius").front());
    }

    // A metric plugin on PACKLAB_PLUGIN_PATH shows up and computes, with no change to the GUI.
    void plugin_on_the_path_shows_up() {
        qputenv("PACKLAB_PLUGIN_PATH", PACKLAB_GUI_TEST_PLUGIN_DIR);
        auto w = window_with(m_packing_a);
        qunsetenv("PACKLAB_PLUGIN_PATH");
        auto* m = w->metrics();
        QVERIFY(m->choose_metric("gui_test_radius"));
        QVERIFY(m->compute());
        QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
        const Result* r = w->current_document()->result("gui_test_radius");
        QVERIFY(r);
        // 300 of radius 1 and 300 of 0.7 r_S: mean 0.85 r_S.
        QVERIFY(std::abs(r->scalar("mean_radius")->value - 0.85) < 1e-12);
    }

    // Colour by a plugin's per-particle series: test_count (tests/plugins/fixtures/metrics.cpp)
    // reports each particle's r / r_S as radii (id, r_over_rS); once computed, the GUI offers that
    // column for colouring and in the pick info, as it does the in-tree metrics' (nothing in the
    // GUI names either).
    void colours_by_a_plugins_per_particle_series() {
        auto w = window_with(m_packing_a, {PACKLAB_TEST_PLUGIN_ROOT "/metrics/metrics.packlab.so"});
        auto* color_by = w->findChild<QComboBox*>("color_by");
        QCOMPARE(color_by->findText("test_count/radii:r_over_rS"), -1);  // nothing to offer before it is computed
        compute_metric_in(*w, "test_count");
        QVERIFY(color_by->findText("test_count/radii:r_over_rS") >= 0);
        w->show_tab("3D");
        w->set_color_by("test_count");
        QTest::qWait(50);
        QCOMPARE(color_by->currentText(), QString("test_count/radii:r_over_rS"));
        const Frame& f = w->current_document()->frame;
        const auto& v = w->current_document()->values.at("test_count/radii:r_over_rS");
        QCOMPARE(v.size(), f.size());
        for (std::size_t i = 0; i < f.size(); ++i) QCOMPARE(v[i], f.radius[i] / f.reference_radius);
        QCOMPARE(QString::fromStdString(w->current_document()->quantity_label("test_count/radii:r_over_rS")),
                 QString("r_over_rS (test_count)"));
        const QImage img = w->view3d()->canvas()->snapshot();
        QVERIFY(fraction_like(img, render::palette_color(1)) < 0.001);  // coloured by values, not species
    }

    // `packlab-gui --plugin FILE` (tests/plugins/fixtures/metrics.cpp) with broken files on
    // PACKLAB_PLUGIN_PATH: those are refused and listed in Help > Plugins, the rest load. A metric
    // that throws 42, one whose factory returns nullptr and one with a ragged series are each a
    // message naming the metric and its plugin; the window stays and computes the next metric.
    void broken_plugins_keep_the_window() {
        const CommandLine command = parse_command_line(
            {"--plugin", PACKLAB_TEST_PLUGIN_ROOT "/metrics/metrics.packlab.so", QString::fromStdString(m_packing_a)});
        QCOMPARE(command.paths, QStringList{QString::fromStdString(m_packing_a)});
        qputenv("PACKLAB_PLUGIN_PATH", PACKLAB_TEST_PLUGIN_ROOT "/broken");
        auto w = window_with(command.paths.front().toStdString(), command.plugin_files);
        qunsetenv("PACKLAB_PLUGIN_PATH");
        const QString plugins = w->plugins_text();
        QVERIFY2(plugins.contains("test.metrics 0.4.0"), qPrintable(plugins));
        QVERIFY2(plugins.contains("bad_tag.packlab.so: refused: build tag"), qPrintable(plugins));
        QVERIFY2(plugins.contains("throws.packlab.so: refused: register failed"), qPrintable(plugins));
        QVERIFY(w->registry().find(ComponentKind::metric, "coordination"));  // the in-tree ones load too
        auto* m = w->metrics();
        QSignalSpy failed(m, &packlab::gui::MetricsPanel::failed);
        int n = 0;
        for (const char* name : {"test_throws_int", "test_null", "test_ragged"}) {
            QVERIFY(m->choose_metric(name));
            QVERIFY(m->compute());
            QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
            QCOMPARE(failed.count(), ++n);
            const QString message = failed.last().at(0).toString();
            QVERIFY2(message.contains(QString("metric '%1' (plugin test.metrics 0.4.0").arg(name)), qPrintable(message));
        }
        QVERIFY(m->choose_metric("test_count"));
        QVERIFY(m->compute());
        QTRY_VERIFY_WITH_TIMEOUT(!m->busy(), 30000);
        QVERIFY(w->current_document()->result("test_count"));
        QCOMPARE(w->current_document()->result("test_count")->scalar("count")->value, 600.0);  // 300 + 300 particles
    }

    // Not a test (not registered with CTest, asserts no time): the slice view's redraw rate on an
    // 8000-particle packing, as a user dragging the slider sees it. Run by bench/gui_slice.sh.
    void bench_slice_redraw_8000() {
        const std::string path = write_packing_file(m_dir, "big.packing", two_species_packing(6000, 2000, 5));
        auto w = window_with(path);
        w->show_tab("Slice");
        QTest::qWait(100);
        QElapsedTimer timer;
        const int moves = 40;
        timer.start();
        for (int k = 0; k < moves; ++k) {
            w->slice()->position_slider()->setValue(100 + 20 * k);  // redraws the slab
            w->slice()->canvas()->snapshot();                       // and waits for the frame
        }
        const double ms = static_cast<double>(timer.elapsed()) / moves;
        qInfo("slice redraw on 8000 particles: %.1f ms per slider move (%.1f frames/s), window %dx%d", ms, 1000.0 / ms,
              w->slice()->canvas()->width(), w->slice()->canvas()->height());
        timer.restart();
        for (int k = 0; k < 10; ++k) {
            w->set_color_by(k % 2 ? "species" : "radius");
            w->view3d()->canvas()->snapshot();
        }
        qInfo("3D recolour + redraw on 8000 particles: %.1f ms", static_cast<double>(timer.elapsed()) / 10.0);
    }

    // Not a test (not registered with CTest): opens the packing $PACKLAB_GUI_LARGE_PACKING and
    // prints the load time, peak memory and the 3D and slice frame times, wall and CPU (the
    // process's CPU includes llvmpipe's threads). Run by bench/gui_large.sh on 1e5 and 1e6 spheres.
    void bench_large_packing() {
        const QString path = qEnvironmentVariable("PACKLAB_GUI_LARGE_PACKING");
        if (path.isEmpty()) QSKIP("set PACKLAB_GUI_LARGE_PACKING");
        auto cpu = [] {
            timespec t{};
            clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
            return t.tv_sec + 1e-9 * t.tv_nsec;
        };
        auto peak_mb = [] {
            std::ifstream status("/proc/self/status");
            std::string line;
            while (std::getline(status, line))
                if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
            return 0.0;
        };
        QElapsedTimer wall;
        auto report = [&](const char* what, int frames, double wall0, double cpu0) {
            const double w = (wall.nsecsElapsed() * 1e-9 - wall0) / frames, c = (cpu() - cpu0) / frames;
            qInfo("%-34s %9.3f s wall %9.3f s cpu  (per frame, %d frames)", what, w, c, frames);
        };
        wall.start();
        auto w = window_with();
        const double mb0 = peak_mb();
        double w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        QVERIFY2(w->open_path(path), qPrintable(w->last_error()));
        w->show_tab("3D");
        w->view3d()->canvas()->snapshot();
        qInfo("%zu particles; window %dx%d", w->current_document()->frame.size(), w->view3d()->canvas()->width(),
              w->view3d()->canvas()->height());
        report("open + first 3D frame", 1, w0, c0);
        qInfo("peak memory %.0f MB (%.0f MB before opening)", peak_mb(), mb0);
        auto* renderer3d = w->view3d()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        auto* interactor = w->view3d()->canvas()->render_window()->GetInteractor();
        // A drag: the interactor says so (LOD), the camera turns, each frame is rendered.
        const int frames = 5;
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        interactor->GetInteractorStyle()->InvokeEvent(vtkCommand::StartInteractionEvent);
        for (int k = 0; k < frames; ++k) {
            renderer3d->GetActiveCamera()->Azimuth(5.0);
            w->view3d()->canvas()->snapshot();
        }
        report("3D rotate (while dragging)", frames, w0, c0);
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        interactor->GetInteractorStyle()->InvokeEvent(vtkCommand::EndInteractionEvent);
        QTest::qWait(gui::View3DWidget::settle_ms + 50);
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();  // the frame, not the wait
        w->view3d()->canvas()->snapshot();
        report("3D frame after the drag", 1, w0, c0);
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        w->show_tab("Slice");
        w->slice()->canvas()->snapshot();
        report("first slice frame", 1, w0, c0);
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        for (int k = 0; k < frames; ++k) {
            w->slice()->position_slider()->setValue(300 + 50 * k);  // rebuilds the slab
            w->slice()->canvas()->snapshot();
        }
        report("slice slider move", frames, w0, c0);
        // Of which finding the slab's members (a pass over every particle):
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        std::size_t members = 0;
        for (int k = 0; k < frames; ++k)
            members = render::particles_in_slab(w->current_document()->frame, w->slice()->drawn_geometry()).size();
        report("  of which the slab query", frames, w0, c0);
        qInfo("%zu slab entries (periodic images included)", members);
        auto* renderer2d = w->slice()->canvas()->render_window()->GetRenderers()->GetFirstRenderer();
        w0 = wall.nsecsElapsed() * 1e-9, c0 = cpu();
        for (int k = 0; k < frames; ++k) {
            renderer2d->GetActiveCamera()->Zoom(1.1);
            w->slice()->canvas()->snapshot();
        }
        report("slice zoom (no rebuild)", frames, w0, c0);
        qInfo("peak memory %.0f MB", peak_mb());
    }

    // Not a test (not registered with CTest): opens the run folder $PACKLAB_GUI_TOUR_RUN, goes
    // through every tab and exports each as PNG into $PACKLAB_GUI_TOUR_OUT. Run by
    // bench/gui_cancel.sh: click -> "Cancelled" on a real scene (default the quick scene), as a
    // user sees it: the Cancel button clicked at varied points of the blow-up and the cycles,
    // the time until the status line says Cancelled. Prints each trial and the median; asserts
    // nothing about the time (a bench, not a test; not in CTest).
    void bench_cancel_latency() {
        const QString scene = qEnvironmentVariable("PACKLAB_GUI_BENCH_CANCEL_SCENE");
        if (scene.isEmpty()) QSKIP("set PACKLAB_GUI_BENCH_CANCEL_SCENE (bench/gui_cancel.sh does)");
        const int trials = std::max(1, qEnvironmentVariableIntValue("PACKLAB_GUI_BENCH_CANCEL_TRIALS"));
        auto w = window_with(scene.toStdString());
        auto* panel = w->scene_panel();
        auto* cancel = panel->findChild<QPushButton*>("cancel_button");
        auto* status = panel->findChild<QLabel*>("run_status");
        std::vector<double> ms;
        for (int t = 0; t < trials; ++t) {
            panel->set_output_dir(m_dir.filePath(QString("cancel_bench_%1").arg(t)));
            int stages = 0;
            QString last;
            const auto c = connect(panel, &gui::ScenePanel::live_document, this,
                                   [&](std::shared_ptr<gui::PackingDocument> d) { ++stages, last = QString::fromStdString(d->label); });
            QVERIFY(panel->start_run());
            // After the placement and 3t more stages (blow-up steps, then cycles), partway into the next.
            QTRY_VERIFY_WITH_TIMEOUT(stages >= 1 + 3 * t, 600000);
            QTest::qWait(150 + 233 * (t % 4));
            QVERIFY(panel->running());
            QElapsedTimer timer;
            timer.start();
            QTest::mouseClick(cancel, Qt::LeftButton);
            QTRY_VERIFY_WITH_TIMEOUT(status->text().startsWith("Cancelled"), 60000);
            ms.push_back(static_cast<double>(timer.elapsed()));
            disconnect(c);
            qInfo("trial %d: cancelled after %s: %.0f ms from the click to \"Cancelled\"", t + 1, qPrintable(last), ms.back());
        }
        std::sort(ms.begin(), ms.end());
        qInfo("cancel latency over %d trials: median %.0f ms, max %.0f ms", trials, ms[ms.size() / 2], ms.back());
    }

    // bench/gui_tour.sh, to look at the GUI on a real run (e.g. the quick scene's out/quick).
    void tour_of_a_run_folder() {
        const QString run = qEnvironmentVariable("PACKLAB_GUI_TOUR_RUN"), out = qEnvironmentVariable("PACKLAB_GUI_TOUR_OUT");
        if (run.isEmpty() || out.isEmpty()) QSKIP("set PACKLAB_GUI_TOUR_RUN and PACKLAB_GUI_TOUR_OUT");
        QDir().mkpath(out);
        auto w = window_with(run.toStdString());
        w->show_tab("3D");
        QTest::qWait(100);
        QVERIFY(w->export_view(out + "/3d.png"));
        w->set_color_by("voronoi");
        QTest::qWait(100);
        QVERIFY(w->export_view(out + "/3d_voronoi.png"));
        w->show_tab("Slice");
        QTest::qWait(100);
        QVERIFY(w->export_view(out + "/slice.png"));
        w->show_tab("Metrics");
        auto* m = w->metrics();
        for (const char* series : {"pore_size/exclusion_probability", "density_fluctuation/fluctuations",
                                   "voronoi/histogram", "coordination/distribution"}) {
            if (!m->choose_series(series)) continue;
            QTest::qWait(100);
            QVERIFY(w->export_view(out + "/" + QString(series).replace('/', '_') + ".png"));
        }
        QVERIFY(w->open_path(QString::fromStdString(m_packing_a)));  // a second packing to compare with
        w->show_tab("Compare");
        QTest::qWait(100);
        w->compare()->set_checked({0, 1});
        QVERIFY(w->compare()->compare("pore_size/exclusion_probability"));
        QTest::qWait(100);
        QVERIFY(w->export_view(out + "/compare.png"));
        qInfo("wrote the tour into %s", qPrintable(out));
    }

    // The README's screenshot, made here: a tiny VEM run's porous packing in 3D, coloured by each
    // particle's contact number.
    void screenshot_for_the_readme() {
        auto w = window_with(tiny_scene(m_dir, "readme", "[[metric]]\nname = \"coordination\"\n"));
        w->scene_panel()->set_output_dir(m_dir.filePath("readme_out"));
        QVERIFY(w->scene_panel()->start_run());
        QTRY_VERIFY_WITH_TIMEOUT(!w->scene_panel()->running(), 120000);
        QCOMPARE(QString::fromStdString(w->current_document()->label), QString("readme"));
        // At 1024x768, as docs/gui.md's screenshots, in 256 colours: a small file for the repository.
        w->resize(1024, 768);
        w->set_color_by("coordination");
        w->show_tab("3D");
        QTest::qWait(100);
        w->view3d()->reset_view();  // framed for this size
        QTest::qWait(100);
        const QString path = QString(PACKLAB_BINARY_DIR) + "/gui-screenshot.png";
        QVERIFY(save_docs_screenshot(w->grab().toImage(), path, Qt::OrderedDither));
        qInfo("wrote %s (%lld bytes)", qPrintable(path), static_cast<long long>(QFileInfo(path).size()));
        QVERIFY2(QFileInfo(path).size() < 150 * 1024, "docs/images/gui.png should stay under 150 kB");
        QImage img(path);
        QVERIFY(!img.isNull());
        QVERIFY(fraction_like(img, render::palette_color(0)) < 0.001);  // coloured by values, not species
        const QImage view = w->view3d()->canvas()->grabFramebuffer();
        QVERIFY2(colourful_fraction(view) > 0.02, "the 3D view is blank");
        QVERIFY2(colourful_fraction(img) > 0.02, "the screenshot's 3D view is blank");
    }
};

int main(int argc, char** argv) {
    gui::set_default_surface_format();
    QApplication app(argc, argv);
    QStandardPaths::setTestModeEnabled(true);  // recent files go to a test location
    gui::register_run_types();
    GuiTest test;
    return QTest::qExec(&test, argc, argv);
}

#include "test_gui.moc"
