// The property contract (STYLE 10, 16), driven by QMetaObject so that every writable property of
// PolyIsoWidget is covered, a new one included: it has a NOTIFY signal; its setter emits once on
// a change and never on an equal value; out-of-range values are clamped to the documented range
// (and setting the clamped extreme again emits nothing); non-finite numbers are ignored. A
// writable property of a type or range this test does not know fails the coverage check.
#include <polyiso/polyisowidget.h>

#include <QtTest>

#include <QMetaProperty>
#include <QSignalSpy>
#include <QVector3D>

#include <cmath>
#include <limits>
#include <map>
#include <optional>

namespace {

/// Documented ranges of the numeric properties (polyisowidget.h); nullopt: any finite value.
struct Range {
    double lo, hi;
};
const std::map<QString, std::optional<Range>>& numericRanges()
{
    constexpr double inf = std::numeric_limits<double>::infinity();
    static const std::map<QString, std::optional<Range>> r = {
        {"isovalue", std::nullopt},
        {"surfaceOpacity", Range{0.0, 1.0}},
        {"slicePosition", Range{0.0, 1.0}},
        {"sliceOpacity", Range{0.0, 1.0}},
        {"maxSteps", Range{1.0, 10000.0}},
        {"gridResolution", Range{0.0, 2048.0}},
        {"smoothing", Range{0.25, 16.0}},
        {"memoryBudget", Range{0.0, inf}},
        {"pointBand", Range{0.0, 100.0}},
        {"pointTolerance", Range{0.0, 0.1}},
        {"pointNeighbours", Range{0.0, 256.0}},
        {"interactiveScale", Range{0.1, 1.0}},
        {"targetFrameMs", Range{0.0, 10000.0}},
        {"refineDelayMs", Range{0.0, 5000.0}},
    };
    return r;
}

bool isNumeric(int type) { return type == QMetaType::Double || type == QMetaType::Int || type == QMetaType::LongLong; }

QVariant numeric(int type, double v)
{
    if (type == QMetaType::Double)
        return v;
    if (type == QMetaType::Int)
        return int(std::clamp(v, double(std::numeric_limits<int>::min()), double(std::numeric_limits<int>::max())));
    return qint64(std::clamp(v, -9.0e18, 9.0e18));
}

bool sameValue(const QVariant& a, const QVariant& b)
{
    if (a.metaType().id() == QMetaType::Double)
        return std::abs(a.toDouble() - b.toDouble()) <= 1e-9 * std::max(1.0, std::abs(b.toDouble()));
    if (a.metaType().id() == QMetaType::QVector3D)
        return (a.value<QVector3D>() - b.value<QVector3D>()).length() <= 1e-6f;
    return a == b;
}

/// A valid value other than `current` (inside the documented range).
QVariant differentValue(const QMetaProperty& p, const QVariant& current)
{
    const QString name = QString::fromLatin1(p.name());
    const int type = p.metaType().id();
    if (p.isEnumType()) {
        const QMetaEnum e = p.enumerator();
        for (int i = 0; i < e.keyCount(); ++i)
            if (e.value(i) != current.toInt()) {
                const int v = e.value(i); // the enums are int-sized
                return QVariant(p.metaType(), &v);
            }
        return {};
    }
    if (type == QMetaType::Bool)
        return !current.toBool();
    if (isNumeric(type)) {
        const auto it = numericRanges().find(name);
        double v = current.toDouble() + 1.0;
        if (it != numericRanges().end() && it->second) {
            const Range r = *it->second;
            const double hi = std::isfinite(r.hi) ? r.hi : r.lo + 1000.0;
            v = r.lo + 0.37 * (hi - r.lo);
            if (type != QMetaType::Double)
                v = std::round(v);
        }
        return numeric(type, v);
    }
    if (type == QMetaType::QColor)
        return QColor(1, 2, 3);
    if (type == QMetaType::QPointF) {
        const QPointF c = current.toPointF();
        return QPointF(c.x() + 0.25, std::max(c.x() + 0.25, c.y()) + 1.5);
    }
    if (type == QMetaType::QVector3D) {
        if (name == QLatin1String("lightDirection"))
            return QVector3D(1, 2, 3).normalized();
        return name == QLatin1String("clipMax") ? QVector3D(0.9f, 0.8f, 0.7f) : QVector3D(0.1f, 0.2f, 0.3f);
    }
    if (p.metaType() == QMetaType::fromType<QList<PolyIsoSurface>>()) {
        PolyIsoSurface s;
        s.value = 0.25;
        s.color = QColor(10, 200, 30);
        s.opacity = 0.5;
        return QVariant::fromValue(QList<PolyIsoSurface>{s});
    }
    return {};
}

} // namespace

class TestWidgetProperties : public QObject {
    Q_OBJECT
private slots:
    void everyWritablePropertyKeepsTheContract_data()
    {
        QTest::addColumn<int>("index");
        const QMetaObject& mo = PolyIsoWidget::staticMetaObject;
        int writable = 0;
        for (int i = mo.propertyOffset(); i < mo.propertyCount(); ++i)
            if (mo.property(i).isWritable()) {
                QTest::newRow(mo.property(i).name()) << i;
                ++writable;
            }
        QVERIFY2(writable >= 30, "PolyIsoWidget's writable properties went missing");
    }
    void everyWritablePropertyKeepsTheContract()
    {
        QFETCH(int, index);
        const QMetaProperty p = PolyIsoWidget::staticMetaObject.property(index);
        const QString name = QString::fromLatin1(p.name());
        const int type = p.metaType().id();
        QVERIFY2(p.hasNotifySignal(), "a writable property needs a NOTIFY signal");
        PolyIsoWidget w; // never shown: no GL and no source, so no build starts
        QSignalSpy spy(&w, p.notifySignal());
        QVERIFY(spy.isValid());

        // A change emits once, and reads back.
        const QVariant changed = differentValue(p, p.read(&w));
        QVERIFY2(changed.isValid(), qPrintable(QStringLiteral("no test value for a property of type %1").arg(p.typeName())));
        QVERIFY(!sameValue(changed, p.read(&w)));
        QVERIFY(p.write(&w, changed));
        QCOMPARE(spy.count(), 1);
        QVERIFY2(sameValue(p.read(&w), changed), qPrintable(p.read(&w).toString()));
        // An equal value emits nothing.
        QVERIFY(p.write(&w, p.read(&w)));
        QVERIFY(p.write(&w, changed));
        QCOMPARE(spy.count(), 1);

        if (isNumeric(type)) {
            const auto it = numericRanges().find(name);
            QVERIFY2(it != numericRanges().end(), "a numeric property needs its documented range in this test");
            for (const double extreme : {1e12, -1e12}) {
                spy.clear();
                QVERIFY(p.write(&w, numeric(type, extreme)));
                const double got = p.read(&w).toDouble();
                if (it->second) {
                    const double bound = extreme > 0 ? it->second->hi : it->second->lo;
                    QCOMPARE(got, std::isfinite(bound) ? bound : extreme);
                }
                QVERIFY(spy.count() <= 1);
                const int emitted = int(spy.count());
                QVERIFY(p.write(&w, numeric(type, extreme))); // the clamped extreme again
                QCOMPARE(int(spy.count()), emitted);
            }
            if (type == QMetaType::Double) {
                spy.clear();
                const double before = p.read(&w).toDouble();
                for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()})
                    p.write(&w, bad);
                QCOMPARE(spy.count(), 0);
                QCOMPARE(p.read(&w).toDouble(), before);
            }
        } else if (type == QMetaType::QVector3D && name != QLatin1String("lightDirection")) {
            // Clip corners: each component clamped to [0, 1].
            QVERIFY(p.write(&w, QVector3D(5.0f, -5.0f, 0.5f)));
            const QVector3D v = p.read(&w).value<QVector3D>();
            for (int c = 0; c < 3; ++c)
                QVERIFY2(v[c] >= 0.0f && v[c] <= 1.0f, qPrintable(name));
        } else if (type == QMetaType::QVector3D || type == QMetaType::QPointF) {
            // Zero light directions and non-finite points are ignored.
            spy.clear();
            const QVariant before = p.read(&w);
            const double nan = std::nan("");
            p.write(&w, type == QMetaType::QVector3D ? QVariant(QVector3D(0, 0, 0)) : QVariant(QPointF(nan, 1.0)));
            QCOMPARE(spy.count(), 0);
            QVERIFY(sameValue(p.read(&w), before));
        } else if (type == QMetaType::QColor) {
            spy.clear();
            p.write(&w, QColor()); // invalid: ignored
            QCOMPARE(spy.count(), 0);
        }
    }
};

QTEST_MAIN(TestWidgetProperties)
#include "tst_widget_properties.moc"
