// packlab-gui: explore packings, run scenes live, compare heterogeneity side by side.
//   packlab-gui [FILE_OR_FOLDER...]   packings, run folders or scenes to open
#include <QApplication>
#include <QStringList>

#include "main_window.hpp"
#include "run_worker.hpp"
#include "vtk_canvas.hpp"

int main(int argc, char** argv) {
    // The GL surface format must be the default before the application object exists (RENDERING.md).
    packlab::gui::set_default_surface_format();
    QApplication app(argc, argv);
    QApplication::setApplicationName("packlab-gui");
    QApplication::setOrganizationName("packlab");
    packlab::gui::register_run_types();
    packlab::gui::MainWindow window;
    window.show();
    const QStringList args = QApplication::arguments();
    for (int i = 1; i < args.size(); ++i) window.open_path(args[i]);
    return QApplication::exec();
}
