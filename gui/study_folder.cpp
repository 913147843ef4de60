#include "study_folder.hpp"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "packlab/error.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/study.hpp"

namespace packlab::gui {

namespace {

// The names `packlab study` records in its folder (headless/study_command.cpp).
constexpr const char* study_file = "study.toml";
constexpr const char* base_scene_file = "base_scene.toml";
constexpr const char* summary_file = "study.json";

QString text_of(const QJsonValue& v) {
    if (v.isDouble()) return QString::number(v.toDouble(), 'g', 12);
    if (v.isString()) return v.toString();
    if (v.isBool()) return v.toBool() ? "true" : "false";
    if (v.isNull()) return "null";
    const QJsonDocument doc = v.isArray() ? QJsonDocument(v.toArray()) : QJsonDocument(v.toObject());
    return QString::fromUtf8(doc.toJson(QJsonDocument::Compact));
}

QString run_state(const QString& path) {
    const FolderContents c = inspect_folder(path.toStdString());
    if (!c.exists || !c.holds_run()) return "not started";
    if (c.state.empty()) return "unknown (no run.json)";
    if (c.stale) return "died";
    return QString::fromStdString(c.state);
}

// One fit entry of study.json: an object whose parameters are the keys that have a "KEY_error"
// sibling (null: unknown), with "r2" and any other keys describing what the entry is for.
void add_fit_entry(const QString& fit, const QString& part_in, const QJsonObject& o, std::vector<StudyFitEntry>& out) {
    if (o.contains("error") && o.value("error").isString()) {
        StudyFitEntry e;
        e.fit = fit;
        e.part = part_in;
        e.problem = o.value("error").toString();
        out.push_back(e);
        return;
    }
    QStringList about;
    if (!part_in.isEmpty()) about << part_in;
    std::optional<double> r2;
    if (o.value("r2").isDouble()) r2 = o.value("r2").toDouble();
    QStringList parameters;
    for (auto it = o.begin(); it != o.end(); ++it) {
        const QString key = it.key();
        if (key == "r2" || key.endsWith("_error")) continue;
        if (it.value().isDouble() && o.contains(key + "_error")) parameters << key;
        else if (!it.value().isObject() && !it.value().isArray()) about << QString("%1 = %2").arg(key, text_of(it.value()));
    }
    const QString part = about.join(", ");
    for (const QString& p : parameters) {
        StudyFitEntry e;
        e.fit = fit;
        e.part = part;
        e.parameter = p;
        e.value = o.value(p).toDouble();
        const QJsonValue err = o.value(p + "_error");
        e.error_known = err.isDouble();
        e.error = err.toDouble();
        e.r2 = r2;
        out.push_back(e);
    }
    // Sub-objects (a_extremes' a_max, a_min, delta_a, intersection) are entries of their own.
    for (auto it = o.begin(); it != o.end(); ++it)
        if (it.value().isObject()) add_fit_entry(fit, part.isEmpty() ? it.key() : part + ": " + it.key(), it.value().toObject(), out);
}

std::vector<StudyFitEntry> fits_of(const QJsonObject& fits) {
    std::vector<StudyFitEntry> out;
    for (auto it = fits.begin(); it != fits.end(); ++it) {
        if (it.value().isArray())
            for (const QJsonValue& entry : it.value().toArray()) add_fit_entry(it.key(), {}, entry.toObject(), out);
        else if (it.value().isObject())
            add_fit_entry(it.key(), {}, it.value().toObject(), out);
    }
    return out;
}

void read_summary(const QString& path, StudyFolder& s) {
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        throw UserError(fmt::format("{}: cannot be read", path.toStdString()));
    QJsonParseError error{};
    const QJsonDocument doc = QJsonDocument::fromJson(f.readAll(), &error);
    if (error.error != QJsonParseError::NoError || !doc.isObject())
        throw UserError(fmt::format("{}: not a study.json (invalid JSON at byte {}: {})", path.toStdString(), error.offset,
                                    error.errorString().toStdString()));
    const QJsonObject root = doc.object();
    s.has_summary = true;
    std::set<QString> scalars;
    std::vector<StudyPointEntry> points;
    for (const QJsonValue& pv : root.value("points").toArray()) {
        const QJsonObject p = pv.toObject();
        StudyPointEntry e;
        e.label = p.value("label").toString();
        const QJsonObject set = p.value("set").toObject();
        for (auto it = set.begin(); it != set.end(); ++it) e.set[it.key()] = text_of(it.value());
        for (const QJsonValue& r : p.value("runs").toArray()) e.runs << r.toString();
        for (const QJsonValue& r : p.value("unfinished").toArray()) e.unfinished << r.toString();
        e.n = p.value("n").toInt();
        const QJsonObject mean = p.value("mean").toObject(), sd = p.value("sd").toObject();
        for (auto it = mean.begin(); it != mean.end(); ++it) {
            if (!it.value().isDouble()) continue;
            e.mean[it.key()] = it.value().toDouble();
            scalars.insert(it.key());
        }
        for (auto it = sd.begin(); it != sd.end(); ++it)
            if (it.value().isDouble()) e.sd[it.key()] = it.value().toDouble();
        points.push_back(std::move(e));
    }
    s.points = std::move(points);
    s.scalars = QStringList(scalars.begin(), scalars.end());
    s.fits = fits_of(root.value("fits").toObject());
}

}  // namespace

std::size_t StudyFolder::finished_runs() const {
    return static_cast<std::size_t>(std::count_if(runs.begin(), runs.end(), [](const StudyRunEntry& r) { return r.finished(); }));
}

bool is_study_folder(const QString& dir) {
    const QDir d(dir);
    return QFileInfo(dir).isDir() && QFileInfo(d.filePath(study_file)).isFile() && QFileInfo(d.filePath("runs")).isDir();
}

StudyFolder read_study_folder(const QString& dir_in) {
    StudyFolder s;
    s.dir = QFileInfo(dir_in).absoluteFilePath();
    const QDir dir(s.dir);
    if (!is_study_folder(s.dir))
        throw UserError(fmt::format("{}: not a study folder (no {} and runs/)", s.dir.toStdString(), study_file));
    // The recorded study, with the recorded base scene (as `packlab study --resume` reads it); no
    // registry: its values were checked when the study started.
    const Study study = load_study(dir.filePath(study_file).toStdString(), nullptr, dir.filePath(base_scene_file).toStdString());
    s.name = QString::fromStdString(study.name);
    for (const auto& k : study.keys) s.keys << QString::fromStdString(k);
    for (const StudyRun& r : study.runs()) {
        StudyRunEntry e;
        e.folder = QString::fromStdString(r.folder);
        e.path = dir.filePath(e.folder);
        e.point = QString::fromStdString(study.points[r.point].label);
        e.seed = r.seed;
        s.runs.push_back(e);
    }
    refresh_run_states(s);

    if (QFileInfo(dir.filePath(summary_file)).isFile()) {
        read_summary(dir.filePath(summary_file), s);
    } else {
        // Before the study first ends, the points are the study file's, with nothing aggregated.
        for (const SweepPoint& p : study.points) {
            StudyPointEntry e;
            e.label = QString::fromStdString(p.label);
            for (const auto& [key, literal] : p.values) e.set[QString::fromStdString(key)] = QString::fromStdString(literal);
            for (const auto& r : s.runs)
                if (r.point == e.label) e.unfinished << r.folder;
            s.points.push_back(std::move(e));
        }
    }
    for (const StudyTableSpec& t : study.tables) {
        StudyTableEntry e;
        e.name = QString::fromStdString(t.name);
        e.file = dir.filePath(e.name + ".csv");
        try {
            e.csv = render::read_csv_text(e.file.toStdString(), "not written yet (the study writes it when it ends or stops)",
                                          "empty table (no header)");
        } catch (const std::exception& ex) {
            e.problem = QString::fromStdString(ex.what());
        }
        s.tables.push_back(std::move(e));
    }
    const QDir figures(dir.filePath("figures"));
    for (const QString& png : figures.entryList({"*.png"}, QDir::Files, QDir::Name)) s.figures << figures.filePath(png);
    return s;
}

void refresh_run_states(StudyFolder& study) {
    for (auto& r : study.runs) {
        try {
            r.state = run_state(r.path);
        } catch (const std::exception& e) {
            r.state = QString("unreadable: %1").arg(e.what());
        }
    }
}

}  // namespace packlab::gui
