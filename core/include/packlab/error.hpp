// User-facing errors: one clear line naming what and where; the front end maps them to exit code 2.
#pragma once
#include <stdexcept>
#include <string>

namespace packlab {

// A problem with the user's input (scene, packing file, command line). The message is complete:
// it names the file (and line where known) and what is allowed. Front ends print it and exit 2.
class UserError : public std::runtime_error {
public:
    explicit UserError(const std::string& message) : std::runtime_error(message) {}
};

// A computation that degenerated (NaN, a fit that cannot converge, ...): not the user's fault in
// the input's syntax, but the result would be meaningless. Front ends print it and exit 3.
class NumericalError : public std::runtime_error {
public:
    explicit NumericalError(const std::string& message) : std::runtime_error(message) {}
};

// A failure of the system, not of the input: a disk full, a folder that cannot be written, a
// file removed under us. The message names the file and gives the system's reason (strerror).
// Front ends print it and exit 4.
class IoError : public std::runtime_error {
public:
    explicit IoError(const std::string& message) : std::runtime_error(message) {}
};

// A plugin's component broke its contract: it threw something other than the errors above (a
// std::runtime_error, a bad_alloc, or no std::exception at all), its factory made no object, or
// its Result is malformed (a wrong metric name, ragged series rows). Not the user's input, not
// packlab's own bug: the message names the component, its plugin id and version, and the plugin
// file, so the user knows whom to tell. Front ends print it and exit 5.
class PluginError : public std::runtime_error {
public:
    explicit PluginError(const std::string& message) : std::runtime_error(message) {}
};

constexpr int exit_user_error = 2;
constexpr int exit_numerical_error = 3;
constexpr int exit_io_error = 4;
constexpr int exit_plugin_error = 5;

}  // namespace packlab
