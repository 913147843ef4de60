// packlab-gui: explore packings, run scenes live, compare heterogeneity side by side.
//   packlab-gui [--plugin FILE]... [FILE_OR_FOLDER...]   plugins to load first (as packlab's
//   --plugin), then packings, run folders or scenes to open
#include <QApplication>

#include "command_line.hpp"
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
    const packlab::gui::CommandLine command = packlab::gui::parse_command_line(QApplication::arguments().mid(1));
    packlab::gui::MainWindow window(command.plugin_files);
    window.show();
    for (const QString& path : command.paths) window.open_path(path);
    return QApplication::exec();
}
