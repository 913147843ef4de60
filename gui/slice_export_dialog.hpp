// File > Export Slice at a Size: the image width in pixels, or in mm or inches at a dpi, its
// height following the view's aspect, and the PNG file. Shows the pixel size as the fields change
// and refuses (OK disabled, the reason in one line) a size that cannot be exported.
#pragma once
#include <QDialog>
#include <string>

class QComboBox;
class QDialogButtonBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;

namespace packlab::gui {

class SliceExportDialog : public QDialog {
    Q_OBJECT
public:
    // view_width x view_height: the slice view's pixels (the export keeps its aspect).
    SliceExportDialog(int view_width, int view_height, const QString& path, QWidget* parent = nullptr);
    double image_width() const;
    std::string unit() const;  // "px", "mm" or "in"
    double dpi() const;
    QString path() const;
    QLabel* size_label() const { return m_size; }

private:
    void update_size();
    void browse();

    int m_view_width, m_view_height;
    QDoubleSpinBox* m_width;
    QComboBox* m_unit;
    QDoubleSpinBox* m_dpi;
    QLineEdit* m_path;
    QLabel* m_size;
    QDialogButtonBox* m_buttons;
};

}  // namespace packlab::gui
