#include "param_form.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QVBoxLayout>
#include <toml++/toml.h>

#include <sstream>

namespace packlab::gui {

std::string toml_literal(const toml::node& node) {
    if (const auto* s = node.as_string()) return format_value(ParamValue{s->get()});
    if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
    if (const auto* i = node.as_integer()) return std::to_string(i->get());
    if (const auto* f = node.as_floating_point()) return format_value(ParamValue{f->get()});
    std::ostringstream out;
    out << toml::toml_formatter(node, toml::format_flags::none);
    return out.str();
}

namespace {

// A string literal's text without the quotes, for a line editor.
QString unquoted(const std::string& literal) {
    toml::table t;
    try {
        t = toml::parse("v = " + literal);
    } catch (const toml::parse_error&) {
        return QString::fromStdString(literal);
    }
    if (const auto s = t["v"].value<std::string>()) return QString::fromStdString(*s);
    return QString::fromStdString(literal);
}

QString tooltip_of(const Param& p) {
    QString tip = QString::fromStdString(p.doc);
    tip += QString("\ntype: %1").arg(QString::fromStdString(to_string(p.type)));
    if (!p.unit.empty()) tip += QString("   unit: %1").arg(QString::fromStdString(p.unit));
    const std::string range = describe_range(p);
    if (!range.empty()) tip += QString("\nallowed: %1").arg(QString::fromStdString(range));
    tip += p.default_value ? QString("\ndefault: %1").arg(QString::fromStdString(format_value(*p.default_value)))
                           : QString("\nrequired");
    return tip;
}

}  // namespace

ParamForm::ParamForm(const Schema& schema, const QString& title, const toml::table* given, QWidget* parent)
    : QGroupBox(title, parent), m_schema(schema) {
    setToolTip(QString::fromStdString(schema.doc()));
    auto* form = new QFormLayout(this);
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    for (const Param& p : m_schema.params()) {
        Row row;
        row.param = &p;
        const toml::node* node = given ? given->get(p.name) : nullptr;
        row.original = node ? toml_literal(*node) : p.default_value ? format_value(*p.default_value) : std::string();
        const QString tip = tooltip_of(p);
        if (p.type == ParamType::boolean) {
            auto* box = new QCheckBox(this);
            box->setChecked(row.original == "true");
            connect(box, &QCheckBox::toggled, this, [this, name = p.name] {
                emit edited(QString::fromStdString(name), QString::fromStdString(literal(name)));
            });
            row.editor = box;
        } else if (p.type == ParamType::string && !p.choices.empty()) {
            auto* box = new QComboBox(this);
            for (const auto& c : p.choices) box->addItem(QString::fromStdString(c));
            box->setCurrentText(unquoted(row.original));
            connect(box, qOverload<int>(&QComboBox::currentIndexChanged), this, [this, name = p.name] {
                emit edited(QString::fromStdString(name), QString::fromStdString(literal(name)));
            });
            row.editor = box;
        } else {
            auto* line = new QLineEdit(this);
            line->setText(p.type == ParamType::string ? unquoted(row.original) : QString::fromStdString(row.original));
            if (!p.default_value) line->setPlaceholderText(tr("required"));
            connect(line, &QLineEdit::editingFinished, this, [this, name = p.name, line] {
                if (!line->isModified()) return;
                line->setModified(false);
                emit edited(QString::fromStdString(name), QString::fromStdString(literal(name)));
            });
            row.editor = line;
        }
        row.editor->setObjectName(QString::fromStdString(schema.component() + "." + p.name));
        row.editor->setToolTip(tip);
        row.problem = new QLabel(this);
        row.problem->setStyleSheet("color: #c0392b");
        row.problem->setWordWrap(true);
        // The reason wraps to the editor's width instead of widening the form past its pane.
        QSizePolicy wrap(QSizePolicy::Ignored, QSizePolicy::Preferred);
        wrap.setHeightForWidth(true);
        row.problem->setSizePolicy(wrap);
        row.problem->hide();
        QString label = QString::fromStdString(p.name);
        if (!p.unit.empty() && p.unit != "1") label += QString(" [%1]").arg(QString::fromStdString(p.unit));
        auto* name_label = new QLabel(label, this);
        name_label->setToolTip(tip);
        form->addRow(name_label, row.editor);
        // The reason under the row, as wide as the form: a long one ("--set protocol.key: ...
        // allowed 0 < key < bound") wraps instead of being cut at the editor's width.
        form->addRow(row.problem);
        m_rows.emplace(p.name, row);
    }
}

std::string ParamForm::literal(const std::string& key) const {
    const auto it = m_rows.find(key);
    if (it == m_rows.end()) return {};
    const Row& row = it->second;
    if (auto* box = qobject_cast<QCheckBox*>(row.editor)) return box->isChecked() ? "true" : "false";
    if (auto* choices = qobject_cast<QComboBox*>(row.editor))
        return format_value(ParamValue{choices->currentText().toStdString()});
    const std::string text = static_cast<QLineEdit*>(row.editor)->text().trimmed().toStdString();
    if (row.param->type == ParamType::string) return format_value(ParamValue{text});
    return text;
}

std::map<std::string, std::string> ParamForm::changed() const {
    std::map<std::string, std::string> out;
    for (const auto& [key, row] : m_rows) {
        const std::string now = literal(key);
        if (now != row.original) out.emplace(key, now);
    }
    return out;
}

void ParamForm::mark(const std::string& key, const QString& problem) {
    const auto it = m_rows.find(key);
    if (it == m_rows.end()) return;
    it->second.problem->setText(problem);
    it->second.problem->setVisible(!problem.isEmpty());
    it->second.editor->setStyleSheet(problem.isEmpty() ? QString() : QString("border: 1px solid #c0392b"));
}

bool ParamForm::has_problems() const {
    for (const auto& [key, row] : m_rows)
        if (!row.problem->text().isEmpty()) return true;
    return false;
}

QString ParamForm::problem(const std::string& key) const {
    const auto it = m_rows.find(key);
    return it == m_rows.end() ? QString() : it->second.problem->text();
}

QWidget* ParamForm::editor(const std::string& key) const {
    const auto it = m_rows.find(key);
    return it == m_rows.end() ? nullptr : it->second.editor;
}

QLabel* ParamForm::problem_label(const std::string& key) const {
    const auto it = m_rows.find(key);
    return it == m_rows.end() ? nullptr : it->second.problem;
}

bool ParamForm::set_text(const std::string& key, const QString& text) {
    const auto it = m_rows.find(key);
    if (it == m_rows.end()) return false;
    QWidget* e = it->second.editor;
    if (auto* box = qobject_cast<QCheckBox*>(e)) {
        const bool on = text == "true";
        if (box->isChecked() != on) box->setChecked(on);  // emits through toggled
        else emit edited(QString::fromStdString(key), QString::fromStdString(literal(key)));
    } else if (auto* choices = qobject_cast<QComboBox*>(e)) {
        const int index = choices->findText(text);
        if (index < 0) return false;
        if (choices->currentIndex() != index) choices->setCurrentIndex(index);
        else emit edited(QString::fromStdString(key), QString::fromStdString(literal(key)));
    } else {
        auto* line = static_cast<QLineEdit*>(e);
        line->setText(text);
        line->setModified(false);
        emit edited(QString::fromStdString(key), QString::fromStdString(literal(key)));
    }
    return true;
}

}  // namespace packlab::gui
