// The .ts files are real translations, kept current: every message is translated, keeps its
// placeholders, and the set of messages equals what lupdate finds in the sources today.
#include <QtTest>

#include <QXmlStreamReader>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

namespace {

struct Message {
    QString context, source, translation;
    bool unfinished = false;
};

QList<Message> readTs(const QString& path, QString* error)
{
    QFile f(path);
    QList<Message> out;
    if (!f.open(QIODevice::ReadOnly)) {
        *error = f.errorString();
        return out;
    }
    QXmlStreamReader xml(&f);
    QString context;
    Message msg;
    while (!xml.atEnd()) {
        xml.readNext();
        if (!xml.isStartElement())
            continue;
        const QString name = xml.name().toString();
        if (name == QLatin1String("name")) {
            context = xml.readElementText();
        } else if (name == QLatin1String("message")) {
            msg = Message();
            msg.context = context;
        } else if (name == QLatin1String("source")) {
            msg.source = xml.readElementText();
        } else if (name == QLatin1String("translation")) {
            const QString type = xml.attributes().value(QLatin1String("type")).toString();
            msg.unfinished = type == QLatin1String("unfinished") || type == QLatin1String("vanished") || type == QLatin1String("obsolete");
            msg.translation = xml.readElementText(QXmlStreamReader::IncludeChildElements);
            out.append(msg);
        }
    }
    if (xml.hasError())
        *error = path + QStringLiteral(": ") + xml.errorString();
    return out;
}

QSet<QString> placeholders(const QString& s)
{
    QSet<QString> p;
    static const QRegularExpression re(QStringLiteral("%\\d+"));
    for (auto it = re.globalMatch(s); it.hasNext();)
        p.insert(it.next().captured());
    return p;
}

} // namespace

class TestTranslations : public QObject {
    Q_OBJECT
private slots:
    void everyMessageIsTranslated_data()
    {
        QTest::addColumn<QString>("ts");
        for (const QString& f : QStringLiteral(POLYISO_TS_FILES).split(QLatin1Char('|')))
            QTest::newRow(qPrintable(QFileInfo(f).fileName())) << f;
    }
    void everyMessageIsTranslated()
    {
        QFETCH(QString, ts);
        QString err;
        const QList<Message> msgs = readTs(ts, &err);
        QVERIFY2(err.isEmpty(), qPrintable(err));
        QVERIFY(msgs.size() > 100);
        for (const Message& m : msgs) {
            QVERIFY2(!m.unfinished && !m.translation.trimmed().isEmpty(), qPrintable(m.context + ": " + m.source));
            QVERIFY2(placeholders(m.source) == placeholders(m.translation), qPrintable(m.context + ": " + m.source + " -> " + m.translation));
        }
    }

    void filesAreCurrent()
    {
        // Run lupdate on today's sources into a fresh file: same messages as the committed one.
        QTemporaryDir dir;
        const QString fresh = dir.filePath(QStringLiteral("fresh_de.ts"));
        QStringList args = QStringLiteral(POLYISO_LUPDATE_SOURCES).split(QLatin1Char('|'));
        args << QStringLiteral("-locations") << QStringLiteral("none") << QStringLiteral("-ts") << fresh;
        QProcess p;
        p.start(QStringLiteral(POLYISO_LUPDATE), args);
        QVERIFY(p.waitForFinished(120000));
        QCOMPARE(p.exitCode(), 0);
        QString err;
        QSet<QString> expected;
        for (const Message& m : readTs(fresh, &err))
            expected.insert(m.context + QLatin1Char('\x1f') + m.source);
        QVERIFY2(err.isEmpty(), qPrintable(err));
        for (const QString& f : QStringLiteral(POLYISO_TS_FILES).split(QLatin1Char('|'))) {
            QSet<QString> have;
            for (const Message& m : readTs(f, &err))
                if (!m.unfinished || !m.translation.isEmpty())
                    have.insert(m.context + QLatin1Char('\x1f') + m.source);
            const QSet<QString> missing = expected - have, stale = have - expected;
            QStringList report;
            for (const QString& s : missing)
                report << QStringLiteral("missing: ") + QString(s).replace(QLatin1Char('\x1f'), QLatin1String(": "));
            for (const QString& s : stale)
                report << QStringLiteral("stale: ") + QString(s).replace(QLatin1Char('\x1f'), QLatin1String(": "));
            QVERIFY2(report.isEmpty(), qPrintable(QFileInfo(f).fileName() + QLatin1Char('\n') + report.join(QLatin1Char('\n'))));
        }
    }
};

QTEST_GUILESS_MAIN(TestTranslations)
#include "tst_translations.moc"
