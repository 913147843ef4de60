// A form generated from a component's Schema: one editor per parameter (by type: a line for numbers,
// strings and lists, a box for choices, a check box for booleans) labelled with its unit, its
// range, default and doc as a tooltip. The form only edits; whoever owns it validates each change
// (the scene's own loader, or the schema) and marks a refused value with the reason.
#pragma once
#include <QGroupBox>
#include <map>
#include <string>

#include "packlab/schema.hpp"

class QLabel;
namespace toml { inline namespace v3 { class node; } }

namespace packlab::gui {

class ParamForm : public QGroupBox {
    Q_OBJECT
public:
    // `given`: the component's table as the file gives it (may be null: every value its default).
    ParamForm(const Schema& schema, const QString& title, const toml::table* given, QWidget* parent = nullptr);
    const Schema& schema() const { return m_schema; }
    // The TOML literal the editor of `key` holds now ("0.4", "\"steps\"", "true", "[1, 2]").
    std::string literal(const std::string& key) const;
    // Every key whose editor differs from what the file gives (or from the default), as literals.
    std::map<std::string, std::string> changed() const;
    // Shows `problem` under the editor of `key` (red), or clears it when empty.
    void mark(const std::string& key, const QString& problem);
    bool has_problems() const;
    QString problem(const std::string& key) const;  // "" when the value was accepted
    QWidget* editor(const std::string& key) const;
    QLabel* problem_label(const std::string& key) const;  // where mark() shows the reason
    // Sets the editor's text as a user would (numbers, strings, "true"/"false", a choice) and emits
    // edited. For scripting and tests. False for an unknown key.
    bool set_text(const std::string& key, const QString& text);

signals:
    void edited(QString key, QString literal);

private:
    struct Row {
        const Param* param = nullptr;
        QWidget* editor = nullptr;
        QLabel* problem = nullptr;
        std::string original;  // the literal the form started with
    };
    Schema m_schema;
    std::map<std::string, Row> m_rows;
};

// The TOML literal of a node (strings quoted), as format_value writes parameter values.
std::string toml_literal(const toml::node& node);

}  // namespace packlab::gui
