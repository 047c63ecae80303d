// The installed PolyIso package as a Qt developer uses it: `cmake --install` into a temporary
// prefix, the prefix moved elsewhere (relocatable), examples/embed configured and built there
// with find_package(PolyIso), run under the test suite's X display with --screenshot, and the
// grabbed frame compared with the CPU reference tracer.
#include <polyiso/polyisowidget.h>

#include "core/build.h"
#include "core/camera.h"
#include "core/tracer.h"
#include "framecompare.h"
#include "sources/sources.h"

#include <QtTest>

#include <QDir>
#include <QDirIterator>
#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

#include <cmath>

using namespace polyiso;

namespace {

struct Run {
    int exitCode = -1;
    QString output;
};

/// Runs a program to completion (stdout and stderr together). Environment: this process's,
/// minus LD_LIBRARY_PATH (the installed files must find each other through their RUNPATHs)
/// and POLYISO_SHADER_DIR (the installed library must use its embedded shaders).
Run run(const QString& program, const QStringList& args, int timeoutMs, const QString& workDir = QString())
{
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove(QStringLiteral("LD_LIBRARY_PATH"));
    env.remove(QStringLiteral("POLYISO_SHADER_DIR"));
    p.setProcessEnvironment(env);
    p.setProcessChannelMode(QProcess::MergedChannels);
    if (!workDir.isEmpty())
        p.setWorkingDirectory(workDir);
    p.start(program, args);
    Run r;
    if (!p.waitForStarted(10000)) {
        r.output = program + QStringLiteral(": ") + p.errorString();
        return r;
    }
    if (!p.waitForFinished(timeoutMs)) {
        p.kill();
        p.waitForFinished();
        r.output = QStringLiteral("%1 did not finish in %2 s\n").arg(program).arg(timeoutMs / 1000)
            + QString::fromLocal8Bit(p.readAll());
        return r;
    }
    r.output = QString::fromLocal8Bit(p.readAll());
    r.exitCode = p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -1;
    return r;
}

QString cmake() { return QStringLiteral(POLYISO_CMAKE_COMMAND); }

/// The shared libraries `file` resolves at run time (ldd: "name => path"), by soname.
QMap<QString, QString> resolvedLibraries(const QString& file)
{
    QMap<QString, QString> libs;
    const Run r = run(QStringLiteral("ldd"), {file}, 30000);
    static const QRegularExpression line(QStringLiteral("^\\s*(\\S+)\\s+=>\\s+(\\S+)"), QRegularExpression::MultilineOption);
    for (auto it = line.globalMatch(r.output); it.hasNext();) {
        const auto m = it.next();
        libs.insert(m.captured(1), m.captured(2));
    }
    return libs;
}

QStringList neededLibraries(const QString& file)
{
    const Run r = run(QStringLiteral("readelf"), {QStringLiteral("-d"), file}, 30000);
    QStringList needed;
    static const QRegularExpression line(QStringLiteral("\\(NEEDED\\).*\\[(.+)\\]"));
    for (auto it = line.globalMatch(r.output); it.hasNext();)
        needed << it.next().captured(1);
    return needed;
}

QString readAll(const QString& path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? QString::fromUtf8(f.readAll()) : QString();
}

} // namespace

class TestPackageInstall : public QObject {
    Q_OBJECT

    QTemporaryDir m_tmp;
    QString m_prefix;   ///< final (moved) prefix
    QString m_exe;      ///< examples/embed built against the installed package
    bool m_installed = false;
    bool m_built = false;

    QString lib() const { return m_prefix + QStringLiteral("/" POLYISO_INSTALL_LIBDIR); }

private slots:
    void initTestCase()
    {
        QVERIFY2(m_tmp.isValid(), qPrintable(m_tmp.errorString()));
        QVERIFY2(!qEnvironmentVariableIsEmpty("DISPLAY"), "needs the test suite's X display (./polyiso.sh test runs ctest under xvfb-run)");
    }

    // cmake --install of the runtime, development and Designer components, then the whole
    // prefix renamed: nothing in it may depend on where it was installed.
    void installAndMove()
    {
        const QString staged = m_tmp.filePath(QStringLiteral("staged-prefix"));
        QStringList components{QStringLiteral("PolyIso_Runtime"), QStringLiteral("PolyIso_Development")};
#ifdef POLYISO_HAVE_DESIGNER_PLUGIN
        components << QStringLiteral("PolyIso_Designer");
#endif
        for (const QString& c : components) {
            const Run r = run(cmake(), {QStringLiteral("--install"), QStringLiteral(POLYISO_BUILD_DIR), QStringLiteral("--prefix"), staged,
                                        QStringLiteral("--component"), c},
                              120000);
            QVERIFY2(r.exitCode == 0, qPrintable(r.output));
        }
        m_prefix = m_tmp.filePath(QStringLiteral("moved/prefix"));
        QVERIFY(QDir().mkpath(m_tmp.filePath(QStringLiteral("moved"))));
        QVERIFY(QDir().rename(staged, m_prefix));
        m_installed = true;
    }

    // Versioned shared library with SOVERSION, public headers, package files; the exported
    // interface names Qt only and no path of the build, the source tree or the staged prefix.
    void installedLayout()
    {
        QVERIFY(m_installed);
        const QString so = lib() + QStringLiteral("/libpolyiso-widget.so");
        const QString soMajor = so + QStringLiteral("." POLYISO_SOVERSION);
        const QString soFull = so + QStringLiteral("." POLYISO_VERSION);
        QVERIFY2(QFileInfo(soFull).isFile() && !QFileInfo(soFull).isSymLink(), qPrintable(soFull));
        QCOMPARE(QFileInfo(soMajor).symLinkTarget(), QFileInfo(soFull).canonicalFilePath());
        QVERIFY(QFileInfo(so).isSymLink()); // the development namelink
        QCOMPARE(QFileInfo(so).canonicalFilePath(), QFileInfo(soFull).canonicalFilePath());
        const Run soname = run(QStringLiteral("readelf"), {QStringLiteral("-d"), soFull}, 30000);
        QVERIFY2(soname.output.contains(QStringLiteral("[libpolyiso-widget.so." POLYISO_SOVERSION "]")), qPrintable(soname.output));

        const QString inc = m_prefix + QStringLiteral("/" POLYISO_INSTALL_INCLUDEDIR "/polyiso/");
        for (const char* h : {"polyisowidget.h", "polyisocamera.h", "polyisotypes.h", "polyiso_export.h"})
            QVERIFY2(QFileInfo::exists(inc + QLatin1String(h)), h);
        // Only the public headers: nothing of the core, GL layer or readers.
        QCOMPARE(QDir(m_prefix + QStringLiteral("/" POLYISO_INSTALL_INCLUDEDIR)).entryList(QDir::AllEntries | QDir::NoDotAndDotDot),
                 QStringList{QStringLiteral("polyiso")});
        QCOMPARE(QDir(inc).entryList(QDir::Files).size(), 4);

        const QString cmakeDir = m_prefix + QStringLiteral("/" POLYISO_INSTALL_CMAKEDIR "/");
        for (const char* f : {"PolyIsoConfig.cmake", "PolyIsoConfigVersion.cmake", "PolyIsoTargets.cmake"})
            QVERIFY2(QFileInfo::exists(cmakeDir + QLatin1String(f)), f);
        const QString version = readAll(cmakeDir + QStringLiteral("PolyIsoConfigVersion.cmake"));
        QVERIFY(version.contains(QStringLiteral("set(PACKAGE_VERSION \"" POLYISO_VERSION "\")")));

        QString exported;
        for (QDirIterator it(cmakeDir, {QStringLiteral("*.cmake")}, QDir::Files); it.hasNext();)
            exported += readAll(it.next());
        for (const QString& forbidden : {QStringLiteral(POLYISO_BUILD_DIR), QStringLiteral(POLYISO_SOURCE_DIR), m_tmp.path(),
                                         QStringLiteral("polyiso_core"), QStringLiteral("polyiso_gl"), QStringLiteral("polyiso_sources"),
                                         QStringLiteral("OpenVDB"), QStringLiteral("OSMesa"), QStringLiteral("muparser"), QStringLiteral("teem")})
            QVERIFY2(!exported.contains(forbidden, Qt::CaseInsensitive), qPrintable(QStringLiteral("the package files mention ") + forbidden));
        QVERIFY(exported.contains(QStringLiteral("add_library(PolyIso::Widget SHARED IMPORTED)")));
        QVERIFY(exported.contains(QStringLiteral("INTERFACE_LINK_LIBRARIES \"Qt6::Widgets;Qt6::OpenGL;Qt6::OpenGLWidgets\"")));

        // libOSMesa exports every gl* symbol: if the library NEEDs it, it comes before GLVND's
        // libOpenGL in every application's symbol lookup and Qt's own direct GL calls
        // (glGetString in the xcb GLX integration, glBindTexture in QtOpenGL) bind to OSMesa.
        const QStringList needed = neededLibraries(soFull);
        QVERIFY2(needed.contains(QStringLiteral("libQt6Widgets.so.6")), qPrintable(needed.join(QLatin1Char(' '))));
        const bool needsOSMesa = !needed.filter(QStringLiteral("libOSMesa")).isEmpty();
        QVERIFY2(!needsOSMesa, "libpolyiso-widget NEEDs libOSMesa");
        // No shader files are installed: they are embedded (runExampleAndCheckFrame runs without
        // POLYISO_SHADER_DIR and would show no surface if the library could not find them).
        QDirIterator all(m_prefix, QDir::Files, QDirIterator::Subdirectories);
        while (all.hasNext()) {
            const QString f = all.next();
            QVERIFY2(!f.endsWith(QLatin1String(".frag")) && !f.endsWith(QLatin1String(".glsl")), qPrintable(f));
        }

#ifdef POLYISO_HAVE_DESIGNER_PLUGIN
        // The Designer plugin finds the installed library through its relative RUNPATH.
        const QString plugin = m_prefix + QStringLiteral("/" POLYISO_INSTALL_DESIGNERDIR "/libpolyiso-designer.so");
        QVERIFY2(QFileInfo::exists(plugin), qPrintable(plugin));
        const auto pluginLibs = resolvedLibraries(plugin);
        QCOMPARE(QFileInfo(pluginLibs.value(QStringLiteral("libpolyiso-widget.so." POLYISO_SOVERSION))).canonicalFilePath(),
                 QFileInfo(soFull).canonicalFilePath());
#endif
    }

    // examples/embed on its own (not inside the PolyIso tree), with find_package(PolyIso).
    void buildExampleAgainstInstall()
    {
        QVERIFY(m_installed);
        const QString build = m_tmp.filePath(QStringLiteral("embed-build"));
        const Run conf = run(cmake(), {QStringLiteral("-S"), QStringLiteral(POLYISO_SOURCE_DIR "/examples/embed"), QStringLiteral("-B"), build,
                                       QStringLiteral("-G"), QStringLiteral(POLYISO_CMAKE_GENERATOR),
                                       QStringLiteral("-DCMAKE_MAKE_PROGRAM=" POLYISO_CMAKE_MAKE_PROGRAM),
                                       QStringLiteral("-DCMAKE_CXX_COMPILER=" POLYISO_CXX_COMPILER),
                                       QStringLiteral("-DCMAKE_BUILD_TYPE=Release"), QStringLiteral("-DCMAKE_PREFIX_PATH=") + m_prefix},
                             120000);
        QVERIFY2(conf.exitCode == 0, qPrintable(conf.output));
        const QString cache = readAll(build + QStringLiteral("/CMakeCache.txt"));
        QVERIFY2(cache.contains(QStringLiteral("PolyIso_DIR:PATH=") + m_prefix + QStringLiteral("/" POLYISO_INSTALL_CMAKEDIR)),
                 "find_package(PolyIso) did not use the installed package");
        const Run make = run(cmake(), {QStringLiteral("--build"), build, QStringLiteral("-j2")}, 240000);
        QVERIFY2(make.exitCode == 0, qPrintable(make.output));
        m_exe = build + QStringLiteral("/polyiso-embed");
        QVERIFY(QFileInfo(m_exe).isExecutable());
        const auto libs = resolvedLibraries(m_exe);
        const QString widgetLib = libs.value(QStringLiteral("libpolyiso-widget.so." POLYISO_SOVERSION));
        QVERIFY2(widgetLib.startsWith(lib() + QLatin1Char('/')), qPrintable(QStringLiteral("resolved to ") + widgetLib));
        m_built = true;
    }

    // Run the example: its first finished frame must show the hydrogen orbital the way the CPU
    // reference tracer sees it with the widget's documented defaults.
    void runExampleAndCheckFrame()
    {
        QVERIFY(m_built);
        const QString shot = m_tmp.filePath(QStringLiteral("embed.png"));
        const Run r = run(m_exe, {QStringLiteral("analytic:hydrogen"), QStringLiteral("--screenshot"), shot}, 120000);
        QVERIFY2(r.exitCode == 0, qPrintable(r.output));
        const QImage frame = QImage(shot).convertToFormat(QImage::Format_RGB32);
        QVERIFY2(!frame.isNull(), "no screenshot written");
        QVERIFY(frame.width() >= 200 && frame.height() >= 200);

        // The widget's defaults, read from an unshown widget of the same library version.
        const PolyIsoWidget defaults;
        const FieldInput in = openSource("analytic:hydrogen");
        const BuiltGrid built = buildGrid(in, BuildOptions{96}); // analytic sources: 96 cells (gridResolution 0)
        const Box3 box = in.domain();
        const PolyIsoCamera* c = defaults.camera();
        Camera cam = Camera::orbit(box, c->azimuth(), c->elevation(), c->distance(), c->fieldOfView());
        QCOMPARE(c->projection(), PolyIsoCamera::Projection::Perspective);
        Shading s;
        const QColor sc = defaults.surfaceColor(), bg = defaults.backgroundColor();
        s.surfaceColor = glm::dvec3(sc.redF(), sc.greenF(), sc.blueF());
        s.backgroundColor = glm::dvec3(bg.redF(), bg.greenF(), bg.blueF());
        const QVector3D l = defaults.lightDirection();
        s.lightDirView = glm::dvec3(l.x(), l.y(), l.z());

        // Every 3rd pixel in each direction: enough to see the shape, fast on two cores.
        const int step = 3;
        int samples = 0, refHits = 0, mismatch = 0, both = 0, maxAbs = 0;
        double sum = 0;
        for (int y = 1; y < frame.height(); y += step)
            for (int x = 1; x < frame.width(); x += step) {
                const Ray ray = cam.rayForPixel(x, y, frame.width(), frame.height());
                const auto hit = traceFirstHit(*built.grid, built.pyramid.get(), ray, in.defaultIsovalue);
                const QColor a = frame.pixelColor(x, y);
                const bool frameHit = polyiso::test::isHit(a, bg);
                ++samples;
                refHits += bool(hit);
                if (bool(hit) != frameHit) {
                    ++mismatch;
                } else if (hit) {
                    const glm::dvec3 col = glm::clamp(shadeBlinnPhong(s, cam, hit->normalWS, ray.dir), 0.0, 1.0) * 255.0;
                    const int m = std::max({std::abs(a.red() - int(std::lround(col.r))), std::abs(a.green() - int(std::lround(col.g))),
                                            std::abs(a.blue() - int(std::lround(col.b)))});
                    ++both;
                    sum += m;
                    maxAbs = std::max(maxAbs, m);
                }
            }
        const double hitFraction = double(refHits) / samples, mismatchFraction = double(mismatch) / samples;
        const double meanAbs = both ? sum / both : 0.0;
        qInfo("embed frame %dx%d: hits %.3f, mask mismatch %.4f, colour mean %.2f max %d (%d samples)", frame.width(),
              frame.height(), hitFraction, mismatchFraction, meanAbs, maxAbs, samples);
        if (mismatchFraction > 0.005 || meanAbs > 3.0) {
            QDir().mkpath(QStringLiteral(POLYISO_TEST_OUT));
            frame.save(QStringLiteral(POLYISO_TEST_OUT "/package_embed_actual.png"));
        }
        QVERIFY2(hitFraction > 0.05, "the reference sees almost no isosurface: the check would be empty");
        QVERIFY2(mismatchFraction <= 0.005, "hit masks differ beyond the silhouette band");
        QVERIFY2(meanAbs <= 3.0, "mean colour error too large");
    }
};

QTEST_MAIN(TestPackageInstall)
#include "tst_package_install.moc"
