#include "slice_export_dialog.hpp"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QToolButton>

#include "packlab/error.hpp"
#include "slice_export.hpp"

namespace packlab::gui {

SliceExportDialog::SliceExportDialog(int view_width, int view_height, const QString& path, QWidget* parent)
    : QDialog(parent), m_view_width(view_width), m_view_height(view_height) {
    setObjectName("slice_export_dialog");
    setWindowTitle(tr("Export the slice at a size"));
    auto* form = new QFormLayout(this);
    auto* width_row = new QHBoxLayout;
    m_width = new QDoubleSpinBox(this);
    m_width->setObjectName("export_width");
    // Wide on purpose: check_image_size, not the spin box, says what is too large, and why.
    m_width->setRange(0.0, 1e6);
    m_width->setDecimals(1);
    m_width->setValue(85.0);  // a journal's single column
    m_unit = new QComboBox(this);
    m_unit->setObjectName("export_unit");
    m_unit->addItems({"mm", "in", "px"});
    width_row->addWidget(m_width, 1);
    width_row->addWidget(m_unit);
    form->addRow(tr("Width"), width_row);
    m_dpi = new QDoubleSpinBox(this);
    m_dpi->setObjectName("export_dpi");
    m_dpi->setRange(0.0, 1e6);
    m_dpi->setDecimals(0);
    m_dpi->setValue(300.0);
    m_dpi->setSuffix(" dpi");
    m_dpi->setToolTip(tr("Print resolution: turns mm or inches into pixels and is recorded in the PNG"));
    form->addRow(tr("Resolution"), m_dpi);
    auto* path_row = new QHBoxLayout;
    m_path = new QLineEdit(path, this);
    m_path->setObjectName("export_path");
    auto* browse = new QToolButton(this);
    browse->setText(tr("..."));
    path_row->addWidget(m_path, 1);
    path_row->addWidget(browse);
    m_path->setToolTip(tr("*.png, or *.svg / *.pdf for vector circles (the format follows the extension)"));
    form->addRow(tr("File (PNG, SVG, PDF)"), path_row);
    m_size = new QLabel(this);
    m_size->setObjectName("export_size");
    m_size->setWordWrap(true);
    form->addRow(m_size);
    // The format follows the extension; SVG and PDF are written by packlab itself (docs/gui.md:
    // VTK's GL2PS exporter rasterises the particles).
    form->addRow(new QLabel(tr("Drawn again at this size (height from the view's aspect): PNG pixels, or SVG / PDF "
                               "circles on a page of this size"),
                            this));
    m_buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    form->addRow(m_buttons);
    connect(m_buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(m_buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(browse, &QToolButton::clicked, this, &SliceExportDialog::browse);
    connect(m_width, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &SliceExportDialog::update_size);
    connect(m_dpi, qOverload<double>(&QDoubleSpinBox::valueChanged), this, &SliceExportDialog::update_size);
    connect(m_unit, qOverload<int>(&QComboBox::currentIndexChanged), this, &SliceExportDialog::update_size);
    connect(m_path, &QLineEdit::textChanged, this, &SliceExportDialog::update_size);
    update_size();
}

double SliceExportDialog::image_width() const { return m_width->value(); }
std::string SliceExportDialog::unit() const { return m_unit->currentText().toStdString(); }
double SliceExportDialog::dpi() const { return m_dpi->value(); }
QString SliceExportDialog::path() const { return m_path->text(); }

void SliceExportDialog::update_size() {
    bool ok = false;
    try {
        const SliceExportSize s = slice_export_size(image_width(), unit(), dpi(), m_view_width, m_view_height);
        QString text = tr("%1 x %2 pixels").arg(s.width).arg(s.height);
        if (s.dpi > 0.0)
            text += tr(", %1 x %2 mm at %3 dpi")
                        .arg(s.width / s.dpi * 25.4, 0, 'f', 1)
                        .arg(s.height / s.dpi * 25.4, 0, 'f', 1)
                        .arg(s.dpi, 0, 'f', 0);
        const QString lower = path().toLower();
        if (path().isEmpty()) {
            ok = false;
        } else if (!(lower.endsWith(".png") || lower.endsWith(".svg") || lower.endsWith(".pdf"))) {
            text = tr("%1: name the file *.png, *.svg or *.pdf (the format follows the extension)").arg(path());
            ok = false;
        } else {
            ok = true;
        }
        m_size->setText(text);
    } catch (const UserError& e) {
        m_size->setText(QString::fromStdString(e.what()));
    }
    m_buttons->button(QDialogButtonBox::Ok)->setEnabled(ok);
}

void SliceExportDialog::browse() {
    QString filter;
    const QString chosen = QFileDialog::getSaveFileName(this, tr("Export the slice"), path(),
                                                        tr("PNG (*.png);;SVG (*.svg);;PDF (*.pdf)"), &filter);
    if (chosen.isEmpty()) return;
    // No extension: the one of the chosen filter.
    const QString ext = filter.startsWith("SVG") ? ".svg" : filter.startsWith("PDF") ? ".pdf" : ".png";
    const QString lower = chosen.toLower();
    m_path->setText(lower.endsWith(".png") || lower.endsWith(".svg") || lower.endsWith(".pdf") ? chosen : chosen + ext);
}

}  // namespace packlab::gui
