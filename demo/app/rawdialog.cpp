#include "rawdialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSpinBox>

#include <cmath>

namespace {
struct TypeEntry {
    const char* name;
    int bytes;
};
const TypeEntry kTypes[] = {{"uint8", 1}, {"int8", 1}, {"uint16", 2}, {"int16", 2}, {"uint32", 4},
                            {"int32", 4}, {"float", 4}, {"double", 8}};
} // namespace

QList<QPair<int, int>> RawDialog::cubicCandidates(qint64 fileBytes)
{
    QList<QPair<int, int>> out;
    for (int bytes : {1, 2, 4, 8}) {
        if (fileBytes % bytes)
            continue;
        const qint64 voxels = fileBytes / bytes;
        const qint64 n = qint64(std::llround(std::cbrt(double(voxels))));
        for (qint64 c = std::max<qint64>(1, n - 1); c <= n + 1; ++c)
            if (c * c * c == voxels && c > 1)
                out.append({int(c), bytes});
    }
    return out;
}

RawDialog::RawDialog(const QString& path, QWidget* parent) : QDialog(parent), m_path(path), m_size(QFileInfo(path).size())
{
    setWindowTitle(tr("Open raw volume"));
    auto* form = new QFormLayout(this);
    form->addRow(new QLabel(tr("File: %1 (%2 bytes)").arg(QFileInfo(path).fileName()).arg(m_size)));
    auto* dimsRow = new QHBoxLayout;
    auto* spacingRow = new QHBoxLayout;
    for (int a = 0; a < 3; ++a) {
        m_dims[a] = new QSpinBox;
        m_dims[a]->setRange(1, 4096);
        m_dims[a]->setValue(64);
        m_dims[a]->setToolTip(tr("Voxels along %1 (x fastest in the file)").arg(QChar("xyz"[a])));
        dimsRow->addWidget(m_dims[a]);
        m_spacing[a] = new QDoubleSpinBox;
        m_spacing[a]->setRange(1e-6, 1e6);
        m_spacing[a]->setDecimals(4);
        m_spacing[a]->setValue(1.0);
        m_spacing[a]->setToolTip(tr("Voxel spacing along %1 in world units").arg(QChar("xyz"[a])));
        spacingRow->addWidget(m_spacing[a]);
    }
    form->addRow(tr("Dimensions:"), dimsRow);
    m_type = new QComboBox;
    for (const TypeEntry& t : kTypes)
        m_type->addItem(QString::fromLatin1(t.name), t.bytes);
    form->addRow(tr("Value type:"), m_type);
    m_endian = new QComboBox;
    m_endian->addItem(tr("Little-endian"), QStringLiteral("le"));
    m_endian->addItem(tr("Big-endian"), QStringLiteral("be"));
    form->addRow(tr("Byte order:"), m_endian);
    form->addRow(tr("Spacing:"), spacingRow);
    m_offset = new QSpinBox;
    m_offset->setRange(0, 1 << 30);
    m_offset->setToolTip(tr("Bytes to skip before the voxel data (a header)"));
    form->addRow(tr("Header bytes:"), m_offset);
    m_check = new QLabel;
    form->addRow(m_check);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    form->addRow(buttons);

    const auto candidates = cubicCandidates(m_size);
    if (candidates.size() == 1) {
        for (QSpinBox* d : m_dims)
            d->setValue(candidates[0].first);
        for (int i = 0; i < m_type->count(); ++i)
            if (m_type->itemData(i).toInt() == candidates[0].second) {
                m_type->setCurrentIndex(i);
                break;
            }
    }
    for (QSpinBox* d : m_dims)
        connect(d, &QSpinBox::valueChanged, this, &RawDialog::updateCheck);
    connect(m_type, &QComboBox::currentIndexChanged, this, &RawDialog::updateCheck);
    connect(m_offset, &QSpinBox::valueChanged, this, &RawDialog::updateCheck);
    m_okButton = buttons->button(QDialogButtonBox::Ok);
    updateCheck();
}

void RawDialog::updateCheck()
{
    const qint64 need = qint64(m_dims[0]->value()) * m_dims[1]->value() * m_dims[2]->value() * m_type->currentData().toInt()
        + m_offset->value();
    const bool ok = need <= m_size;
    m_check->setText(ok ? tr("Layout needs %1 of the file's %2 bytes.").arg(need).arg(m_size)
                        : tr("Layout needs %1 bytes but the file has only %2.").arg(need).arg(m_size));
    if (m_okButton)
        m_okButton->setEnabled(ok);
}

QString RawDialog::layout() const
{
    QString s = QStringLiteral("%1x%2x%3:%4:%5").arg(m_dims[0]->value()).arg(m_dims[1]->value()).arg(m_dims[2]->value())
                    .arg(m_type->currentText(), m_endian->currentData().toString());
    s += QStringLiteral(":spacing=%1,%2,%3").arg(m_spacing[0]->value()).arg(m_spacing[1]->value()).arg(m_spacing[2]->value());
    if (m_offset->value() > 0)
        s += QStringLiteral(":offset=%1").arg(m_offset->value());
    return s;
}

QString RawDialog::sourceString() const { return QStringLiteral("raw:%1|%2").arg(layout(), m_path); }
