#include "run_worker.hpp"

#include <QMetaType>
#include <fmt/format.h>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/render/vtp_file.hpp"
#include "packlab/scene.hpp"

Q_DECLARE_METATYPE(std::shared_ptr<const packlab::StageSnapshot>)
Q_DECLARE_METATYPE(std::shared_ptr<const packlab::SceneRunOutcome>)

namespace packlab::gui {

void register_run_types() {
    qRegisterMetaType<std::shared_ptr<const packlab::StageSnapshot>>();
    qRegisterMetaType<std::shared_ptr<const packlab::SceneRunOutcome>>();
}

RunWorker::RunWorker(const Registry& registry, RunRequest request, const std::atomic<bool>* stop)
    : m_registry(registry), m_request(std::move(request)), m_stop(stop) {}

void RunWorker::run() {
    std::ostringstream log;
    std::size_t sent = 0;
    auto flush_log = [&] {
        const std::string text = log.str();
        if (text.size() > sent) {
            emit log_text(QString::fromStdString(text.substr(sent)));
            sent = text.size();
        }
    };
    try {
        const Scene scene = load_scene(m_request.scene_path, m_request.overrides, &m_registry);
        SceneRunHooks hooks;
        hooks.log = &log;
        hooks.progress_log = &log;  // the per-cycle CN and ETA lines, in the log pane with the rest
        hooks.stop_requested = m_stop;
        hooks.progress = [&](const std::string& stage, std::int64_t step, std::int64_t of, const Diagnostics&, double) {
            emit progress(of > 0 ? static_cast<double>(step) / static_cast<double>(of) : 0.0,
                          QString::fromStdString(fmt::format("{}: step {} of {}", stage, step, of)));
            flush_log();
        };
        hooks.on_snapshot = [&](const StageSnapshot& shot) {
            emit progress(shot.fraction, QString::fromStdString(shot.what));
            emit snapshot(std::make_shared<const StageSnapshot>(shot));
            flush_log();
        };
        auto outcome = std::make_shared<SceneRunOutcome>(
            run_scene(scene, m_registry, m_request.scene_path, m_request.overrides, m_request.out_dir, m_request.mode, hooks));
        if (!outcome->interrupted && !outcome->already_finished) {
            // The scene's "vtk" output, as packlab run writes it (the same function): the run's
            // files are the same whichever front end ran it. A failure leaves the others complete.
            try {
                const std::string vtp = render::write_run_vtp(scene, outcome->packing, m_request.out_dir);
                if (!vtp.empty()) log << "wrote " << vtp << "\n";
            } catch (const std::exception& e) {
                const std::string why =
                    vtk_output_not_written(vtk_output_path(scene, m_request.out_dir), e.what(), m_request.out_dir);
                log << "error: " << why << "\n";
                flush_log();
                emit output_problem(QString::fromStdString(why));
            }
        }
        flush_log();
        emit finished(outcome);
    } catch (const std::exception& e) {
        flush_log();
        emit failed(QString::fromStdString(e.what()));
    }
}

}  // namespace packlab::gui
