// A study folder as `packlab study STUDY.toml -o DIR` writes it (docs/studies.md), read for the
// Study view: the recorded study (DIR/study.toml + DIR/base_scene.toml), each run folder's state,
// the points' aggregates and fits from DIR/study.json, each [[table]]'s DIR/NAME.csv and any
// figures in DIR/figures/*.png. Nothing here names a metric: the scalars shown are study.json's.
#pragma once
#include <QString>
#include <QStringList>
#include <map>
#include <optional>
#include <vector>

#include "packlab/render/csv_text.hpp"

namespace packlab::gui {

struct StudyRunEntry {
    QString folder;   // relative to the study folder: "runs/<point>-s<seed>"
    QString path;     // absolute
    QString point;    // the point's label
    long long seed = 0;
    QString state;    // run.json's state (running, stopped, finished, failed), "not started", or
                      // "died" (run.json says running but no process holds the folder)
    bool finished() const { return state == "finished"; }
};

struct StudyPointEntry {
    QString label;
    std::map<QString, QString> set;  // swept key -> value as text
    QStringList runs;                // the finished runs aggregated (relative folders)
    QStringList unfinished;          // the point's other runs
    int n = 0;
    std::map<QString, double> mean, sd;
};

// One parameter of one fit entry, as study.json gives it.
struct StudyFitEntry {
    QString fit;        // the [[fit]]'s name
    QString part;       // what the entry is for: its group and description ("volume_fraction = 0.4, y = 1/voronoi.k")
    QString parameter;  // "" for an entry that is only an error
    double value = 0;
    bool error_known = false;  // study.json's null error: unknown (e.g. a line through two points)
    double error = 0;
    std::optional<double> r2;
    QString problem;  // the fit's {"error": ...}
};

struct StudyTableEntry {
    QString name;
    QString file;
    render::CsvText csv;
    QString problem;  // why the table cannot be shown (missing until the study has finished once)
};

struct StudyFolder {
    QString dir;    // absolute
    QString name;   // the study's name
    QStringList keys;
    std::vector<StudyRunEntry> runs;
    std::vector<StudyPointEntry> points;
    bool has_summary = false;  // study.json was there (it is written when the study ends or stops)
    QStringList scalars;       // every scalar name study.json's points carry, sorted
    std::vector<StudyFitEntry> fits;
    std::vector<StudyTableEntry> tables;
    QStringList figures;       // absolute paths of DIR/figures/*.png, sorted
    std::size_t finished_runs() const;
};

// True for a folder holding study.toml and runs/ (what `packlab study -o DIR` writes first).
bool is_study_folder(const QString& dir);

// Reads everything above. UserError naming the file for a study.toml that does not load or a
// study.json that is not valid; a table that is missing or unreadable is kept with its problem.
StudyFolder read_study_folder(const QString& dir);

// Re-reads only the runs' states (cheap: one run.json per run), for watching a running study.
void refresh_run_states(StudyFolder& study);

}  // namespace packlab::gui
