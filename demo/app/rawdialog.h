// Asks for the layout of a headerless raw volume; pre-filled from the file size when exactly
// one cubic layout fits it.
#pragma once

#include <QDialog>

class QComboBox;
class QDoubleSpinBox;
class QSpinBox;
class QLabel;
class QPushButton;

class RawDialog : public QDialog {
    Q_OBJECT
public:
    explicit RawDialog(const QString& path, QWidget* parent = nullptr);
    /// The layout in the syntax of the "raw:LAYOUT|PATH" source string.
    QString layout() const;
    /// "raw:LAYOUT|PATH".
    QString sourceString() const;
    /// Cubic layouts (n, bytes per voxel) whose size equals `fileBytes` exactly.
    static QList<QPair<int, int>> cubicCandidates(qint64 fileBytes);

private:
    void updateCheck();

    QString m_path;
    qint64 m_size = 0;
    QSpinBox* m_dims[3];
    QDoubleSpinBox* m_spacing[3];
    QComboBox* m_type;
    QComboBox* m_endian;
    QSpinBox* m_offset;
    QLabel* m_check;
    QPushButton* m_okButton = nullptr;
};
