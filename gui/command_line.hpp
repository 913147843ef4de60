// packlab-gui's command line: `packlab-gui [--plugin FILE]... [PATH...]`, as packlab's --plugin.
#pragma once
#include <QStringList>
#include <string>
#include <vector>

namespace packlab::gui {

struct CommandLine {
    std::vector<std::string> plugin_files;  // --plugin FILE or --plugin=FILE, in order
    QStringList paths;                      // packings, run folders or scenes to open
};

// `args` without the program name.
CommandLine parse_command_line(const QStringList& args);

}  // namespace packlab::gui
