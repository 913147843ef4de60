#include "main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QInputDialog>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QSettings>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "chart_widget.hpp"
#include "compare_view.hpp"
#include "document_names.hpp"
#include "metrics_panel.hpp"
#include "packlab/error.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/render/particle_values.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/version.hpp"
#include "scene_panel.hpp"
#include "packlab/render/vector_figure.hpp"
#include "slice_export.hpp"
#include "slice_export_dialog.hpp"
#include "slice_widget.hpp"
#include "study_view.hpp"
#include "view3d_widget.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {
constexpr int max_recent = 10;

// As packlab does: the --plugin files first, then PACKLAB_PLUGIN_PATH and the plugin folder. A
// file that fails is recorded as refused (the scanned ones are by discovery), never fatal: the
// window opens with every plugin that loads.
Registry discovered_registry(const std::vector<std::string>& plugin_files) {
    Registry registry;
    for (const auto& file : plugin_files) {
        try {
            load_plugin(file, registry);
        } catch (const std::exception& e) {
            registry.add_refused({file, e.what()});
        }
    }
    try {
        discover_plugins({}, registry);
    } catch (const std::exception& e) {
        registry.add_refused({"(discovery)", e.what()});
    }
    return registry;
}
}  // namespace

MainWindow::MainWindow(const std::vector<std::string>& plugin_files, QWidget* parent) : QMainWindow(parent) {
    m_registry = discovered_registry(plugin_files);
    setWindowTitle(QString("packlab %1").arg(QString::fromStdString(version())));
    resize(1280, 860);

    m_tabs = new QTabWidget(this);
    m_view3d = new View3DWidget(m_tabs);
    m_slice = new SliceWidget(m_tabs);
    m_metrics = new MetricsPanel(m_registry, m_tabs);
    m_scene = new ScenePanel(m_registry, m_tabs);
    m_compare = new CompareView(m_registry, m_tabs);
    m_study = new StudyView(m_tabs);
    m_tabs->addTab(m_view3d, tr("3D"));
    m_tabs->addTab(m_slice, tr("Slice"));
    m_tabs->addTab(m_metrics, tr("Metrics"));
    m_tabs->addTab(m_scene, tr("Run"));
    m_tabs->addTab(m_compare, tr("Compare"));
    m_tabs->addTab(m_study, tr("Study"));
    setCentralWidget(m_tabs);

    auto* bar = addToolBar(tr("View"));
    bar->setObjectName("view_toolbar");
    bar->addWidget(new QLabel(tr(" packing "), bar));
    m_doc_box = new QComboBox(bar);
    m_doc_box->setObjectName("document_choice");
    m_doc_box->setMinimumContentsLength(24);
    bar->addWidget(m_doc_box);
    bar->addWidget(new QLabel(tr("  colour by "), bar));
    m_color_box = new QComboBox(bar);
    m_color_box->setObjectName("color_by");
    for (const auto& q : render::particle_quantities(Frame{}, {})) m_color_box->addItem(QString::fromStdString(q.name));
    bar->addWidget(m_color_box);

    QMenu* file = menuBar()->addMenu(tr("&File"));
    file->addAction(tr("&Open Packing or Scene..."), this, [this] { open_dialog(false); }, QKeySequence::Open);
    file->addAction(tr("Open Run or Study &Folder..."), this, [this] { open_dialog(true); });
    m_recent_menu = file->addMenu(tr("Open &Recent"));
    file->addSeparator();
    file->addAction(tr("&Export View as PNG..."), this, [this] { export_dialog(); }, QKeySequence(tr("Ctrl+E")));
    file->addAction(tr("Export &Slice at a Size..."), this, [this] { slice_export_dialog(); });
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);
    QMenu* run = menuBar()->addMenu(tr("&Run"));
    run->addAction(tr("&Run Scene"), this, [this] {
        show_tab("Run");
        m_scene->start_run();
    }, QKeySequence(tr("Ctrl+R")));
    run->addAction(tr("&Cancel"), m_scene, &ScenePanel::cancel_run, QKeySequence(tr("Ctrl+.")));
    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Plugins"), this, [this] {
        auto* box = new QMessageBox(QMessageBox::Information, tr("Plugins"), plugins_text(), QMessageBox::Ok, this);
        box->setAttribute(Qt::WA_DeleteOnClose);
        box->open();
    });
    rebuild_recent_menu();

    connect(m_doc_box, qOverload<int>(&QComboBox::activated), this, [this](int i) { select_document(i); });
    connect(m_color_box, qOverload<int>(&QComboBox::currentIndexChanged), this, [this] { refresh_views(true); });
    connect(m_slice, &SliceWidget::geometry_changed, this, [this] { refresh_slice(); });
    connect(m_slice, &SliceWidget::export_requested, this, [this] { slice_export_dialog(); });
    // A pick in either view is the same selection: outlined in both, described under both.
    connect(m_view3d, &View3DWidget::particle_picked, this, [this](long i) {
        m_slice->show_picked(i);
        show_pick(i);
    });
    connect(m_slice, &SliceWidget::particle_picked, this, [this](long i) {
        m_view3d->show_picked(i);
        show_pick(i);
    });
    connect(m_metrics, &MetricsPanel::computed, this, [this] {
        m_compare->set_documents(m_docs);
        refresh_color_choices();  // a metric may have brought per-particle series
    });
    connect(m_metrics, &MetricsPanel::failed, this, [this](const QString& m) { statusBar()->showMessage(m, 10000); });
    connect(m_scene, &ScenePanel::live_document, this, [this](std::shared_ptr<PackingDocument> doc) {
        add_document(std::move(doc), true);
    });
    connect(m_scene, &ScenePanel::run_finished, this, [this](std::shared_ptr<PackingDocument> doc) {
        add_document(std::move(doc), true);
        m_live.reset();
        statusBar()->showMessage(tr("run finished"), 10000);
    });
    connect(m_scene, &ScenePanel::folder_replaced, this, [this](const QString& dir) { close_documents_from(dir); });
    connect(m_study, &StudyView::open_run, this, [this](const QString& run_folder) {
        if (open_path(run_folder)) show_tab("3D");
    });
    connect(m_study, &StudyView::message, this, [this](const QString& m) { statusBar()->showMessage(m, 20000); });
    connect(m_scene, &ScenePanel::run_stopped, this, [this](bool, const QString& message) {
        m_live.reset();  // the last snapshot stays open as an ordinary packing
        statusBar()->showMessage(message, 20000);
    });

    statusBar()->showMessage(m_registry.refused().empty()
                                 ? tr("%1 plugins loaded").arg(m_registry.plugins().size())
                                 : tr("%1 plugins loaded, %2 refused (Help > Plugins says why)")
                                       .arg(m_registry.plugins().size())
                                       .arg(m_registry.refused().size()));
}

QString MainWindow::plugins_text() const {
    QString text;
    for (const auto& p : m_registry.plugins())
        text += QString("%1 %2: %3\n  %4\n").arg(QString::fromStdString(p.id), QString::fromStdString(p.version),
                                                QString::fromStdString(p.summary), QString::fromStdString(p.file));
    if (text.isEmpty()) text = tr("none loaded\n");
    if (!m_registry.refused().empty()) {
        text += tr("\nRefused:\n");
        for (const auto& r : m_registry.refused()) text += QString::fromStdString(r.reason) + "\n";
    }
    return text;
}

MainWindow::~MainWindow() {
    // The tabs' worker threads use the registry and the documents, which are members and so go
    // before QObject deletes the children: delete the tabs first (their destructors stop a running
    // scene within a second and join a metric being computed).
    delete m_tabs;
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (m_study->confirm_close()) event->accept();
    else event->ignore();
}

std::shared_ptr<PackingDocument> MainWindow::current_document() const {
    return m_current >= 0 ? m_docs[static_cast<std::size_t>(m_current)] : nullptr;
}

void MainWindow::show_error(const QString& title, const QString& message) {
    m_last_error = message;
    // Non-blocking, so scripts and tests go on; the window stays as it was.
    auto* box = new QMessageBox(QMessageBox::Critical, title, message, QMessageBox::Ok, this);
    box->setObjectName("error_dialog");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();
    statusBar()->showMessage(message, 20000);
}

bool MainWindow::open_path(const QString& path, double box_edge) {
    const std::string p = path.toStdString();
    try {
        if (box_edge <= 0.0 && QFileInfo(path).suffix() != "toml" && needs_box_edge(p)) {
            bool ok = false;
            box_edge = QInputDialog::getDouble(this, tr("Box edge"),
                                               tr("%1 holds plain x y z r columns, which carry no box.\n"
                                                  "The periodic box edge, in the file's length unit:")
                                                   .arg(QFileInfo(path).fileName()),
                                               1.0, 0.0, 1e300, 10, &ok);
            if (!ok) return false;
        }
        if (is_study_folder(path)) {
            m_study->open_folder(path);
            show_tab("Study");
        } else if (QFileInfo(path).isDir() && open_unfinished_run(p)) {
            show_tab("Run");
        } else if (QFileInfo(path).suffix() == "toml") {
            m_scene->load_scene(p);
            show_tab("Run");
        } else {
            auto doc = open_document(p, box_edge);
            add_document(std::move(doc), false);
        }
    } catch (const std::exception& e) {
        show_error(tr("Cannot open %1").arg(QFileInfo(path).fileName()), QString::fromStdString(e.what()));
        return false;
    }
    remember_recent(QFileInfo(path).absoluteFilePath());
    statusBar()->showMessage(tr("opened %1").arg(path), 5000);
    return true;
}

bool MainWindow::open_unfinished_run(const std::string& dir) {
    const FolderContents found = inspect_folder(dir);
    if (found.state.empty() || found.state == "finished") return false;
    m_scene->show_unfinished_run(dir, found);  // UserError when it records no scene
    // A run stopped while computing its metrics has written its packing: that one is current.
    if (found.stage == "metrics") add_document(open_document(dir), false);
    return true;
}

namespace {
// The same folder, however it was written (relative, trailing slash, symbolic links).
bool same_folder(const std::string& a, const std::string& b) {
    std::error_code e1, e2;
    const auto pa = std::filesystem::weakly_canonical(a, e1), pb = std::filesystem::weakly_canonical(b, e2);
    return !e1 && !e2 && (pa / "").lexically_normal() == (pb / "").lexically_normal();
}
}  // namespace

void MainWindow::close_documents_from(const QString& dir) {
    const std::string folder = dir.toStdString();
    bool closed = false;
    for (int i = static_cast<int>(m_docs.size()) - 1; i >= 0; --i) {
        const auto doc = m_docs[static_cast<std::size_t>(i)];
        const bool from_folder = same_folder(doc->source, folder) ||
                                 (!std::filesystem::is_directory(doc->source) &&
                                  same_folder(std::filesystem::path(doc->source).parent_path().string(), folder));
        if (!from_folder) continue;
        m_docs.erase(m_docs.begin() + i);
        m_doc_box->removeItem(i);
        if (m_live == doc) m_live.reset();
        if (m_current >= i) --m_current;
        closed = true;
    }
    if (!closed) return;
    name_documents();
    m_compare->set_documents(m_docs);
    if (m_docs.empty()) {
        // The views point into the closed documents' frames: empty them.
        m_current = -1;
        m_view3d->clear();
        m_view3d->set_info(tr("The packings of %1 were closed: a new run is replacing it.").arg(dir));
        m_slice->clear();
        m_metrics->set_document(nullptr);
        return;
    }
    m_current = std::clamp(m_current, 0, static_cast<int>(m_docs.size()) - 1);
    m_doc_box->setCurrentIndex(m_current);
    refresh_views(false);
}

void MainWindow::name_documents() {
    // By folder, as Compare names them (three runs of the quick scene are not "quick" three times).
    const std::vector<std::string> names = document_names(m_docs);
    for (std::size_t i = 0; i < m_docs.size(); ++i) {
        const int item = static_cast<int>(i);
        m_doc_box->setItemText(item, QString::fromStdString(names[i]));
        m_doc_box->setItemData(item, QString::fromStdString(document_path(*m_docs[i])), Qt::ToolTipRole);
    }
}

void MainWindow::add_document(std::shared_ptr<PackingDocument> doc, bool replace_live) {
    int index = -1;
    if (replace_live && m_live) {
        for (std::size_t i = 0; i < m_docs.size(); ++i)
            if (m_docs[i] == m_live) index = static_cast<int>(i);
    }
    if (index >= 0) {
        m_docs[static_cast<std::size_t>(index)] = doc;
        if (m_current != index) {
            // The user is looking at another packing: update the live one in the list only.
            m_live = doc;
            name_documents();
            m_compare->set_documents(m_docs);
            return;
        }
    } else {
        m_docs.push_back(doc);
        index = static_cast<int>(m_docs.size()) - 1;
        m_doc_box->addItem(QString());
    }
    name_documents();
    if (replace_live) m_live = doc;
    // A live update keeps the user's camera; a new packing gets the default view.
    const bool keep_camera = replace_live && m_current == index;
    m_current = index;
    m_doc_box->setCurrentIndex(index);
    m_compare->set_documents(m_docs);
    refresh_views(keep_camera);
}

void MainWindow::select_document(int index) {
    if (index < 0 || index >= static_cast<int>(m_docs.size())) return;
    m_current = index;
    refresh_views(false);
}

void MainWindow::set_color_by(const QString& quantity) {
    int index = m_color_box->findText(quantity);
    // The METRIC or METRIC/SERIES shorthand: the column it stands for among the results.
    if (const auto doc = current_document(); index < 0 && doc) try {
            index = m_color_box->findText(QString::fromStdString(
                render::resolve_particle_quantity(quantity.toStdString(), doc->frame, doc->results)));
        } catch (const UserError&) {
        }
    if (index >= 0) m_color_box->setCurrentIndex(index);
}

void MainWindow::show_tab(const QString& name) {
    for (int i = 0; i < m_tabs->count(); ++i)
        if (m_tabs->tabText(i) == name) m_tabs->setCurrentIndex(i);
}

void MainWindow::refresh_color_choices() {
    const QString chosen = m_color_box->currentText();
    QStringList items;
    if (const auto doc = current_document())
        for (const auto& q : doc->color_choices()) items << QString::fromStdString(q);
    else
        for (const auto& q : render::particle_quantities(Frame{}, {})) items << QString::fromStdString(q.name);
    QStringList now;
    for (int i = 0; i < m_color_box->count(); ++i) now << m_color_box->itemText(i);
    if (now == items) return;
    m_color_box->blockSignals(true);
    m_color_box->clear();
    m_color_box->addItems(items);
    m_color_box->setCurrentIndex(std::max(0, static_cast<int>(items.indexOf(chosen))));
    m_color_box->blockSignals(false);
}

void MainWindow::refresh_views(bool keep_camera) {
    const auto doc = current_document();
    if (!doc) return;
    refresh_color_choices();
    const std::string quantity = m_color_box->currentText().toStdString();
    render::View3DOptions o;
    try {
        if (quantity != "species") {
            o.values = doc->values_of(quantity);
            o.color_by = doc->quantity_label(quantity);
        }
        m_view3d->show_frame(doc->frame, o, keep_camera);
    } catch (const std::exception& e) {
        // A quantity that cannot be computed here (e.g. Voronoi of a lattice): back to species.
        show_error(tr("Cannot colour by %1").arg(QString::fromStdString(quantity)), QString::fromStdString(e.what()));
        m_color_box->blockSignals(true);
        m_color_box->setCurrentIndex(0);
        m_color_box->blockSignals(false);
        m_view3d->show_frame(doc->frame, render::View3DOptions{}, keep_camera);
    }
    m_view3d->set_info(tr("%1: %2 particles, box edge %3. Click a particle to pick it.")
                           .arg(QString::fromStdString(doc->label))
                           .arg(doc->frame.size())
                           .arg(QString::fromStdString(render::format_length(doc->frame.box_edge))));
    refresh_slice();
    m_metrics->set_document(doc);
    m_compare->set_slice_options(m_slice->geometry());
}

void MainWindow::refresh_slice() {
    const auto doc = current_document();
    if (!doc) return;
    render::SliceOptions colors;
    const std::string quantity = m_color_box->currentText().toStdString();
    if (quantity != "species" && doc->values.count(quantity)) {
        colors.color_by = doc->quantity_label(quantity);
        colors.values = doc->values.at(quantity);
    }
    m_slice->show_frame(doc->frame, colors);
    m_compare->set_slice_options(m_slice->geometry());
}

void MainWindow::show_pick(long index) {
    const auto doc = current_document();
    if (!doc || index < 0) {
        statusBar()->showMessage(tr("no particle there"), 3000);
        return;
    }
    const Frame& f = doc->frame;
    const auto i = static_cast<std::size_t>(index);
    const int sp = f.species[i];
    const std::string species = sp < static_cast<int>(f.species_names.size()) ? f.species_names[static_cast<std::size_t>(sp)]
                                                                               : std::to_string(sp + 1);
    // Whatever the results publish per particle (their per-particle series), by their labels.
    QString values;
    for (const auto& q : render::particle_quantities(f, doc->results)) {
        if (q.name == "species" || q.name == "radius") continue;
        try {
            // NaN: the series has no row for this particle (e.g. coordination of another species).
            const double v = doc->values_of(q.name)[i];
            values += std::isnan(v) ? QString(", %1 no value").arg(QString::fromStdString(q.label))
                                    : QString(", %1 %2").arg(QString::fromStdString(q.label)).arg(v, 0, 'g', 4);
        } catch (const std::exception& e) {
            values += QString(", %1 n/a (%2)").arg(QString::fromStdString(q.label), e.what());
        }
    }
    const QString info = tr("particle id %1, species %2, radius %3 (%4 r_S)%5")
                             .arg(f.id[i])
                             .arg(QString::fromStdString(species))
                             .arg(QString::fromStdString(render::format_length(f.radius[i])))
                             .arg(f.radius[i] / f.reference_radius, 0, 'f', 3)
                             .arg(values);
    m_view3d->set_info(info);
    m_slice->set_info(info);
}

bool MainWindow::export_view(const QString& png_path) {
    QImage image;
    QWidget* tab = m_tabs->currentWidget();
    if (tab == m_view3d) image = m_view3d->canvas()->snapshot();
    else if (tab == m_slice) image = m_slice->canvas()->snapshot();
    else if (tab == m_metrics) image = m_metrics->chart()->canvas()->snapshot();
    else if (tab == m_scene) image = m_scene->history_chart()->canvas()->snapshot();
    else image = tab->grab().toImage();  // Compare, Study: Qt widgets
    // Save beside and rename, so a failed write never leaves half a file.
    const QString temp = png_path + ".tmp.png";
    if (image.isNull() || !image.save(temp, "PNG") || (QFile::exists(png_path) && !QFile::remove(png_path)) ||
        !QFile::rename(temp, png_path)) {
        QFile::remove(temp);
        show_error(tr("Export failed"), tr("%1: the view could not be written as PNG").arg(png_path));
        return false;
    }
    statusBar()->showMessage(tr("wrote %1").arg(png_path), 5000);
    return true;
}

bool MainWindow::export_slice(const QString& png_path, double width, const std::string& unit, double dpi) {
    try {
        const SliceExportSize size = slice_export_size(width, unit, dpi, m_slice->view_width(), m_slice->view_height());
        // The file's extension picks the format: *.svg and *.pdf as vector circles, *.png pixels.
        const QString lower = png_path.toLower();
        if (!lower.endsWith(".png") && !render::vector_format_of(png_path.toStdString()))
            throw UserError(png_path.toStdString() + ": the slice is exported as PNG, SVG or PDF, from the file's "
                                                     "extension; name it *.png, *.svg or *.pdf");
        std::vector<std::string> warnings;
        if (render::vector_format_of(png_path.toStdString()))
            m_slice->export_vector(png_path.toStdString(), size, warnings);
        else
            m_slice->export_png(png_path.toStdString(), size);
        QString message = tr("wrote %1 (%2 x %3 pixels)").arg(png_path).arg(size.width).arg(size.height);
        for (const std::string& w : warnings) message += tr("; note: %1").arg(QString::fromStdString(w));
        m_last_export_warnings.clear();
        for (const std::string& w : warnings) m_last_export_warnings << QString::fromStdString(w);
        statusBar()->showMessage(message, warnings.empty() ? 5000 : 15000);
        return true;
    } catch (const UserError& e) {
        show_error(tr("Export failed"), QString::fromStdString(e.what()));
        return false;
    }
}

void MainWindow::slice_export_dialog() {
    auto* dialog = new SliceExportDialog(m_slice->view_width(), m_slice->view_height(), "slice.png", this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &QDialog::accepted, this, [this, dialog] {
        export_slice(dialog->path(), dialog->image_width(), dialog->unit(), dialog->dpi());
    });
    dialog->open();
}

void MainWindow::open_dialog(bool folder) {
    const QString path =
        folder ? QFileDialog::getExistingDirectory(this, tr("Open a run or study folder"))
               : QFileDialog::getOpenFileName(this, tr("Open a packing or a scene"), QString(),
                                              tr("Packings and scenes (*.packing *.data *.lammps *.xyz *.extxyz *.toml);;"
                                                 "All files (*)"));
    if (!path.isEmpty()) open_path(path);
}

void MainWindow::export_dialog() {
    const QString path = QFileDialog::getSaveFileName(this, tr("Export the view as PNG"), "view.png", tr("PNG (*.png)"));
    if (!path.isEmpty()) export_view(path.endsWith(".png") ? path : path + ".png");
}

void MainWindow::remember_recent(const QString& path) {
    QSettings settings("packlab", "packlab-gui");
    QStringList recent = settings.value("recent").toStringList();
    recent.removeAll(path);
    recent.prepend(path);
    while (recent.size() > max_recent) recent.removeLast();
    settings.setValue("recent", recent);
    rebuild_recent_menu();
}

void MainWindow::rebuild_recent_menu() {
    m_recent_menu->clear();
    const QStringList recent = QSettings("packlab", "packlab-gui").value("recent").toStringList();
    for (const QString& path : recent) m_recent_menu->addAction(path, this, [this, path] { open_path(path); });
    m_recent_menu->setEnabled(!recent.isEmpty());
}

}  // namespace packlab::gui
