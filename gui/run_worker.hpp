// Runs a scene on a worker thread (core run_scene), so the window never freezes: snapshots after each
// stage, the log as it grows, and the outcome come back as queued signals.
#pragma once
#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "packlab/registry.hpp"
#include "packlab/scene_run.hpp"

namespace packlab::gui {

struct RunRequest {
    std::string scene_path;
    std::vector<std::string> overrides;  // "section.key=literal", as --set
    std::string out_dir;
    FolderMode mode = FolderMode::fresh;  // replace once the user agreed to replace a previous run
};

class RunWorker : public QObject {
    Q_OBJECT
public:
    // `registry` and `stop` must outlive the run.
    RunWorker(const Registry& registry, RunRequest request, const std::atomic<bool>* stop);

public slots:
    void run();

signals:
    void snapshot(std::shared_ptr<const packlab::StageSnapshot> shot);
    void progress(double fraction, QString what);
    void log_text(QString text);
    void finished(std::shared_ptr<const packlab::SceneRunOutcome> outcome);
    // An output the run could not write after its end (the scene's .vtp), before finished().
    void output_problem(QString message);
    void failed(QString message);

private:
    const Registry& m_registry;
    RunRequest m_request;
    const std::atomic<bool>* m_stop;
};

// Registers the signal argument types for queued connections (call once, before any run).
void register_run_types();

}  // namespace packlab::gui
