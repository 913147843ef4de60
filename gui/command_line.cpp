#include "command_line.hpp"

namespace packlab::gui {

CommandLine parse_command_line(const QStringList& args) {
    CommandLine c;
    for (int i = 0; i < args.size(); ++i) {
        if (args[i] == "--plugin" && i + 1 < args.size()) c.plugin_files.push_back(args[++i].toStdString());
        else if (args[i].startsWith("--plugin=")) c.plugin_files.push_back(args[i].mid(9).toStdString());
        else c.paths << args[i];
    }
    return c;
}

}  // namespace packlab::gui
