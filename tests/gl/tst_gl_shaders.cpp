// The shader builder: #include resolution with a line map, compile errors reported as the real
// file:line, embedded sources, hot reload from POLYISO_SHADER_DIR that keeps the last good
// program when a rebuild fails.
#include "glhelpers.h"

#include "gl/shaderbuilder.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

namespace {
void writeFile(const QString& dir, const QString& name, const QByteArray& text)
{
    QFile f(dir + QLatin1Char('/') + name);
    QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
    f.write(text);
}
bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }
} // namespace

class TstGlShaders : public QObject {
    Q_OBJECT

private:
    OffscreenContext m_ctx;
    bool m_gl = false;
    std::string m_why;

    void requireGl()
    {
        if (m_gl)
            return;
        if (allowNoGl())
            QSKIP(qPrintable(QStringLiteral("no GL 4.5 context (POLYISO_ALLOW_NO_GL=1): ") + QString::fromStdString(m_why)));
        QFAIL(qPrintable(QStringLiteral("no GL 4.5 context: ") + QString::fromStdString(m_why)));
    }

private slots:
    void initTestCase()
    {
        qunsetenv("POLYISO_SHADER_DIR");
        m_gl = makeContext(m_ctx, m_why);
    }

    void includesAndLineMap()
    {
        QTemporaryDir tmp;
        QVERIFY(tmp.isValid());
        writeFile(tmp.path(), "a.glsl", "#ifndef A\n#define A\nfloat fa() { return 1.0; }\n#endif\n");
        writeFile(tmp.path(), "b.glsl", "#include \"a.glsl\"\nfloat fb() { return fa(); }\n");
        writeFile(tmp.path(), "main.frag", "// main\n#include \"a.glsl\"\n#include \"b.glsl\"  // twice via b\nvoid main() {}\n");
        ShaderSourceLoader loader(tmp.path().toStdString());
        ShaderDefines defs;
        defs.set("POLYISO_X", 3).set("POLYISO_Y", true).set("POLYISO_X", 4);
        PreprocessedSource src;
        std::string err;
        QVERIFY2(preprocessShader(loader, "main.frag", defs, src, err), err.c_str());
        QCOMPARE(src.files, (std::vector<std::string>{"main.frag", "a.glsl", "b.glsl"}));
        QVERIFY(src.text.rfind("#version 450 core\n#define POLYISO_X 4\n#define POLYISO_Y 1\n", 0) == 0);
        // a.glsl appears once; each file starts with "#line 1 id"; after an include the
        // includer resumes at its next line.
        QVERIFY(contains(src.text, "#line 1 0\n// main\n#line 1 1\n"));
        QVERIFY(contains(src.text, "#line 3 0\n#line 1 2\n"));
        QVERIFY(contains(src.text, "#line 4 0\nvoid main() {}"));
        QVERIFY(src.text.find("float fa()") == src.text.rfind("float fa()"));

        // Errors: missing include, cycle, #version in a file.
        writeFile(tmp.path(), "missing.frag", "void f();\n#include \"nowhere.glsl\"\n");
        QVERIFY(!preprocessShader(loader, "missing.frag", defs, src, err));
        QVERIFY2(contains(err, "missing.frag:2") && contains(err, "nowhere.glsl"), err.c_str());
        writeFile(tmp.path(), "c.glsl", "#include \"d.glsl\"\n");
        writeFile(tmp.path(), "d.glsl", "\n#include \"c.glsl\"\n");
        QVERIFY(!preprocessShader(loader, "c.glsl", defs, src, err));
        QVERIFY2(contains(err, "d.glsl:2") && contains(err, "cycle"), err.c_str());
        writeFile(tmp.path(), "v.frag", "#version 330\n");
        QVERIFY(!preprocessShader(loader, "v.frag", defs, src, err));
        QVERIFY2(contains(err, "v.frag:1") && contains(err, "#version"), err.c_str());
    }

    void infoLogMapping()
    {
        const std::vector<std::string> files{"raycast.frag", "roots.glsl"};
        QCOMPARE(mapInfoLog("0:12(5): error: foo\n1:3(17): warning: bar\n", files),
                 std::string("raycast.frag:12:5: error: foo\nroots.glsl:3:17: warning: bar\n"));
        QCOMPARE(mapInfoLog("1(7) : error C0000: syntax error", files), std::string("roots.glsl:7 : error C0000: syntax error"));
        QCOMPARE(mapInfoLog("5:1(1): error: x", files), std::string("<source 5>:1:1: error: x"));
    }

    void embeddedSourcesMatchFiles()
    {
        ShaderSourceLoader embedded;
        QCOMPARE(embedded.origin(), std::string("embedded resources"));
        const QDir dir(QStringLiteral(POLYISO_SHADER_SOURCE_DIR));
        const QStringList names = dir.entryList({"*.glsl", "*.vert", "*.frag"}, QDir::Files);
        QVERIFY(names.size() >= 9);
        for (const QString& n : names) {
            std::string text, err;
            QVERIFY2(embedded.read(n.toStdString(), text, err), err.c_str());
            QFile f(dir.filePath(n));
            QVERIFY(f.open(QIODevice::ReadOnly));
            QVERIFY2(text == f.readAll().toStdString(), qPrintable(n + QStringLiteral(" differs from its embedded copy")));
        }
        std::string text, err;
        QVERIFY(!embedded.read("no-such-file.glsl", text, err));
        QVERIFY2(contains(err, "no-such-file.glsl"), err.c_str());
    }

    void compileErrorsNameFileAndLine()
    {
        requireGl();
        GlFunctions f;
        std::string err;
        QVERIFY2(f.load(m_ctx.resolver(), err), err.c_str());
        QTemporaryDir tmp;
        writeFile(tmp.path(), "ok.vert", "void main() { gl_Position = vec4(0.0); }\n");
        writeFile(tmp.path(), "helper.glsl", "// helper\nfloat h(float x)\n{\n    return x +* 2.0;\n}\n");
        writeFile(tmp.path(), "bad.frag", "// bad\n#include \"helper.glsl\"\nout vec4 c;\nvoid main() { c = vec4(h(1.0)); }\n");
        ShaderSourceLoader loader(tmp.path().toStdString());
        Program prog;
        QVERIFY(!buildProgram(f, loader, "ok.vert", "bad.frag", {}, prog, err));
        QVERIFY2(contains(err, "helper.glsl:4"), err.c_str());
        QVERIFY(!prog);
        // An error in the main file after the include is reported at its own line.
        writeFile(tmp.path(), "helper.glsl", "float h(float x) { return x; }\n");
        writeFile(tmp.path(), "bad.frag", "// bad\n#include \"helper.glsl\"\nout vec4 c;\nvoid main() { c = undefinedThing; }\n");
        QVERIFY(!buildProgram(f, loader, "ok.vert", "bad.frag", {}, prog, err));
        QVERIFY2(contains(err, "bad.frag:4"), err.c_str());
        writeFile(tmp.path(), "bad.frag", "// fixed\n#include \"helper.glsl\"\nout vec4 c;\nvoid main() { c = vec4(h(1.0)); }\n");
        QVERIFY2(buildProgram(f, loader, "ok.vert", "bad.frag", {}, prog, err), err.c_str());
        QVERIFY(bool(prog));
    }

    void hotReloadKeepsLastGoodProgram()
    {
        requireGl();
        QTemporaryDir tmp;
        const QDir src(QStringLiteral(POLYISO_SHADER_SOURCE_DIR));
        for (const QString& n : src.entryList(QDir::Files))
            QVERIFY(QFile::copy(src.filePath(n), tmp.path() + QLatin1Char('/') + n));
        qputenv("POLYISO_SHADER_DIR", tmp.path().toLocal8Bit());
        Renderer r;
        QVERIFY2(r.initialize(m_ctx.resolver()), r.errorString().c_str());
        const BuiltGrid g = analyticGrid("torus", 16);
        QVERIFY(r.setGrid(*g.grid, *g.pyramid));
        FrameParams p = orbitFrame(g, 48, 0.0625);
        RenderImage good, img;
        QVERIFY(r.draw(p) && r.readback(good));

        // Break roots.glsl at a known line: the reload fails with that file:line ...
        QFile roots(tmp.path() + QStringLiteral("/roots.glsl"));
        QVERIFY(roots.open(QIODevice::ReadOnly));
        QByteArray text = roots.readAll();
        roots.close();
        const int lines = int(text.count('\n'));
        QByteArray broken = text;
        broken.append("float broken( { }\n");
        writeFile(tmp.path(), "roots.glsl", broken);
        QVERIFY(!r.reloadShaders());
        QVERIFY2(contains(r.errorString(), "roots.glsl:" + std::to_string(lines + 1)), r.errorString().c_str());
        QVERIFY2(contains(r.errorString(), "keeping the last good program"), r.errorString().c_str());
        // ... and the last good program still draws the same frame.
        QVERIFY(r.draw(p) && r.readback(img));
        QVERIFY(img.rgba == good.rgba);

        // A fixed file reloads; a real change (no specular term) shows up in the frame.
        QByteArray shade;
        {
            QFile f(tmp.path() + QStringLiteral("/shade.glsl"));
            QVERIFY(f.open(QIODevice::ReadOnly));
            shade = f.readAll();
        }
        writeFile(tmp.path(), "roots.glsl", text);
        QVERIFY(shade.contains("vec3(uSpecular * spec)"));
        writeFile(tmp.path(), "shade.glsl", QByteArray(shade).replace("vec3(uSpecular * spec)", "vec3(0.0)"));
        QVERIFY2(r.reloadShaders(), r.errorString().c_str());
        QVERIFY(r.draw(p) && r.readback(img));
        QVERIFY(img.rgba != good.rgba);
        QCOMPARE(img.depth, good.depth);

        // A renderer initialised from a broken folder fails with the file:line.
        writeFile(tmp.path(), "roots.glsl", broken);
        Renderer r2;
        QVERIFY(!r2.initialize(m_ctx.resolver()));
        QVERIFY2(contains(r2.errorString(), "roots.glsl:" + std::to_string(lines + 1)), r2.errorString().c_str());
        qunsetenv("POLYISO_SHADER_DIR");
        m_ctx.makeCurrent();
        r.release();
    }
};

QTEST_GUILESS_MAIN(TstGlShaders)
#include "tst_gl_shaders.moc"
