// packlab-gui's window: open packings, scenes and run folders; the 3D view with picking, the slice
// view, metrics with charts, the scene editor and runner, and side-by-side comparison in tabs.
#pragma once
#include <QMainWindow>
#include <memory>
#include <string>
#include <vector>

#include "packing_document.hpp"
#include "packlab/registry.hpp"

class QComboBox;
class QMenu;
class QTabWidget;

namespace packlab::gui {

class CompareView;
class MetricsPanel;
class ScenePanel;
class SliceWidget;
class StudyView;
class View3DWidget;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    // Plugins are discovered as by packlab (PACKLAB_PLUGIN_PATH, then the build's or install's folder).
    // `plugin_files`: loaded first, as `packlab --plugin FILE` (a file that fails is reported in the
    // status bar and Help > Plugins; the window opens with the others).
    explicit MainWindow(const std::vector<std::string>& plugin_files = {}, QWidget* parent = nullptr);
    ~MainWindow() override;

    // Opens a packing file, a run folder, a study folder (study.toml + runs/: the Study tab) or a
    // scene (*.toml). On failure shows an error dialog
    // (non-blocking), keeps what was open and returns false.
    // Plain x y z r columns ask for the box edge (m) unless `box_edge` > 0 gives it.
    bool open_path(const QString& path, double box_edge = 0.0);
    // Writes the current tab's view (3D, slice, chart, run history, comparison) as a PNG.
    bool export_view(const QString& png_path);
    // Writes the slice view drawn again offscreen `width` wide in `unit` (px, mm, in) at `dpi`,
    // its height from the view's aspect (File > Export Slice at a Size). On bad values shows the
    // reason (last_error), leaves an existing file as it was and returns false.
    // A path *.svg or *.pdf writes vector circles instead (render/slice_figure.hpp); what that file
    // shows differently from the PNG is in the status bar and last_export_warnings().
    bool export_slice(const QString& png_path, double width, const std::string& unit, double dpi);
    QStringList last_export_warnings() const { return m_last_export_warnings; }
    void set_color_by(const QString& quantity);
    void show_tab(const QString& name);  // "3D", "Slice", "Metrics", "Run", "Compare", "Study"

    const Registry& registry() const { return m_registry; }
    std::shared_ptr<PackingDocument> current_document() const;
    const std::vector<std::shared_ptr<PackingDocument>>& documents() const { return m_docs; }
    View3DWidget* view3d() const { return m_view3d; }
    SliceWidget* slice() const { return m_slice; }
    MetricsPanel* metrics() const { return m_metrics; }
    ScenePanel* scene_panel() const { return m_scene; }
    CompareView* compare() const { return m_compare; }
    StudyView* study_view() const { return m_study; }
    QString last_error() const { return m_last_error; }
    // What Help > Plugins shows: the loaded plugins, then the refused files and why.
    QString plugins_text() const;

protected:
    void closeEvent(QCloseEvent* event) override;  // a running study: asks, and stops it first

private:
    void add_document(std::shared_ptr<PackingDocument> doc, bool replace_live);
    // The packing chooser's entries named by folder, the full path as tooltip (document_names).
    void name_documents();
    void select_document(int index);
    // Closes the packings opened from run folder `dir` (or from a file in it): a new run replaced it.
    void close_documents_from(const QString& dir);
    // An unfinished run folder (run.json says stopped, failed or running): the Run tab shows its
    // state and Resume; a packing it already wrote (stopped during the metrics) opens too.
    bool open_unfinished_run(const std::string& dir);
    void refresh_views(bool keep_camera);
    void refresh_slice();
    void refresh_color_choices();  // the base quantities plus the current packing's per-particle series
    void show_error(const QString& title, const QString& message);
    void show_pick(long index);
    void remember_recent(const QString& path);
    void rebuild_recent_menu();
    void open_dialog(bool folder);
    void export_dialog();
    void slice_export_dialog();  // non-blocking; exports when accepted

    Registry m_registry;
    std::vector<std::shared_ptr<PackingDocument>> m_docs;
    std::shared_ptr<PackingDocument> m_live;  // the running scene's latest snapshot, replaced in place
    int m_current = -1;
    QTabWidget* m_tabs;
    View3DWidget* m_view3d;
    SliceWidget* m_slice;
    MetricsPanel* m_metrics;
    ScenePanel* m_scene;
    CompareView* m_compare;
    StudyView* m_study;
    QComboBox* m_doc_box;
    QComboBox* m_color_box;
    QMenu* m_recent_menu;
    QString m_last_error;
    QStringList m_last_export_warnings;
};

}  // namespace packlab::gui
