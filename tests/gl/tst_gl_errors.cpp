// Bad input for the GL layer: grids beyond the GL limits or the memory budget, PaperMarch data
// that does not fit, contexts without GL 4.5, invalid frame parameters. Each gives a clear
// error, keeps the previous state and never crashes.
#include "brokenshaders.h"
#include "glhelpers.h"

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <QTest>

using namespace polyiso;
using namespace polyiso::gl;
using namespace polyiso::test;

namespace {
// A resolver that reports an older GL version (wraps glGetIntegerv and glGetString).
ProcResolver g_real;
int g_fakeMajor = 3, g_fakeMinor = 3;
void APIENTRY fakeGetIntegerv(GLenum pname, GLint* data)
{
    if (pname == GL_MAJOR_VERSION) {
        *data = g_fakeMajor;
        return;
    }
    if (pname == GL_MINOR_VERSION) {
        *data = g_fakeMinor;
        return;
    }
    reinterpret_cast<PFNGLGETINTEGERVPROC>(g_real("glGetIntegerv"))(pname, data);
}
const GLubyte* APIENTRY fakeGetString(GLenum name)
{
    if (name == GL_VERSION)
        return reinterpret_cast<const GLubyte*>("3.3 (Core Profile) Mesa (version spoofed by the test)");
    return reinterpret_cast<PFNGLGETSTRINGPROC>(g_real("glGetString"))(name);
}
} // namespace

class TstGlErrors : public QObject {
    Q_OBJECT

private:
    OffscreenContext m_ctx;

private slots:
    void initTestCase()
    {
        POLYISO_REQUIRE_GL_CONTEXT(m_ctx);
    }

    void contextWithoutGl45()
    {
        // An older version reported by the context.
        g_real = m_ctx.resolver();
        Renderer r;
        const ProcResolver old = [](const char* name) -> void* {
            if (std::string(name) == "glGetIntegerv")
                return reinterpret_cast<void*>(&fakeGetIntegerv);
            if (std::string(name) == "glGetString")
                return reinterpret_cast<void*>(&fakeGetString);
            return g_real(name);
        };
        QVERIFY(!r.initialize(old));
        QVERIFY(!r.isInitialized());
        QCOMPARE(r.initFailure(), Renderer::InitFailure::MissingFunctions);
        QVERIFY2(r.errorString().find("needs OpenGL 4.5") != std::string::npos, r.errorString().c_str());
        QVERIFY2(r.errorString().find("3.3") != std::string::npos, r.errorString().c_str());

        // A context that claims 4.5 but lacks a 4.5 entry point.
        const ProcResolver missing = [](const char* name) -> void* {
            return std::string(name) == "glCreateTextures" ? nullptr : g_real(name);
        };
        QVERIFY(!r.initialize(missing));
        QVERIFY2(r.errorString().find("glCreateTextures") != std::string::npos, r.errorString().c_str());

        // No GL at all behind the resolver, and no resolver.
        QVERIFY(!r.initialize([](const char*) -> void* { return nullptr; }));
        QVERIFY2(r.errorString().find("glGetString") != std::string::npos, r.errorString().c_str());
        QVERIFY(!r.initialize(ProcResolver{}));
        QVERIFY(!r.errorString().empty());
        // Every call on an uninitialised renderer fails cleanly.
        QVERIFY(!r.draw(FrameParams{}));
        QVERIFY2(r.errorString().find("not initialised") != std::string::npos, r.errorString().c_str());

        // OSMesa asked for a version it does not have.
        OffscreenContext tooNew;
        QVERIFY(!tooNew.create(16, 16, 9, 9));
        QVERIFY2(tooNew.errorString().find("9.9") != std::string::npos, tooNew.errorString().c_str());
        QVERIFY(!tooNew.create(0, 16));
        QVERIFY(m_ctx.makeCurrent());
    }

    void shaderThatDoesNotBuild()
    {
        // The shader folder of a hot reload (POLYISO_SHADER_DIR) with a broken fragment shader:
        // initialisation fails as a shader failure, naming the compile error, and nothing is left
        // half made; the embedded shaders initialise again afterwards.
        QTemporaryDir dir;
        QVERIFY(polyiso::test::useBrokenShaderFolder(QStringLiteral(POLYISO_SOURCE_DIR "/shaders"), dir));
        Renderer r;
        const bool ok = r.initialize(m_ctx.resolver());
        qunsetenv("POLYISO_SHADER_DIR");
        QVERIFY(!ok);
        QVERIFY(!r.isInitialized());
        QCOMPARE(r.initFailure(), Renderer::InitFailure::Shaders);
        QVERIFY2(r.errorString().find("undeclaredIdentifier") != std::string::npos, r.errorString().c_str());
        QVERIFY(!r.draw(FrameParams{}));
        QVERIFY(r.initialize(m_ctx.resolver()));
        QCOMPARE(r.initFailure(), Renderer::InitFailure::None);
        r.release();
    }

    void gridBeyondGlLimits()
    {
        Renderer r;
        QVERIFY2(r.initialize(m_ctx.resolver()), r.errorString().c_str());
        const BuiltGrid good = analyticGrid("sphere", 16);
        QVERIFY(r.setGrid(*good.grid, *good.pyramid));
        FrameParams p = orbitFrame(good, 64, 0.36);
        RenderImage before, after;
        QVERIFY(r.draw(p) && r.readback(before));
        QVERIFY(before.hitCount() > 100);

        // One axis longer than GL_MAX_3D_TEXTURE_SIZE allows (N + 2 coefficients).
        const int maxSize = r.limits().max3DTextureSize;
        QVERIFY(maxSize > 0);
        GridSpec spec;
        spec.dims = glm::ivec3(maxSize - 1, 1, 1);
        spec.box = Box3{glm::dvec3(-1.0), glm::dvec3(1.0)};
        const CoefficientGrid huge = CoefficientGrid::fromCoefficients(spec, std::vector<double>(std::size_t(maxSize + 1) * 9, 0.5));
        const BoundsPyramid hugePyr = BoundsPyramid::build(huge);
        QVERIFY(!r.setGrid(huge, hugePyr));
        QVERIFY2(r.errorString().find("GL_MAX_3D_TEXTURE_SIZE") != std::string::npos, r.errorString().c_str());
        // The previous grid is kept and renders the same frame.
        QVERIFY(r.hasGrid());
        QVERIFY(r.draw(p) && r.readback(after));
        QVERIFY(before.rgba == after.rgba);

        // Over the memory budget.
        r.setMemoryBudget(4096);
        const BuiltGrid big = analyticGrid("torus", 32);
        QVERIFY(!r.setGrid(*big.grid, *big.pyramid));
        QVERIFY2(r.errorString().find("budget") != std::string::npos, r.errorString().c_str());
        QVERIFY(r.draw(p) && r.readback(after));
        QVERIFY(before.rgba == after.rgba);

        // A pyramid of another grid.
        r.setMemoryBudget(std::int64_t(1) << 30);
        QVERIFY(!r.setGrid(*big.grid, *good.pyramid));
        QVERIFY2(r.errorString().find("pyramid") != std::string::npos, r.errorString().c_str());
        m_ctx.makeCurrent();
        r.release();
    }

    void paperMarchDoesNotFit()
    {
        Renderer r;
        QVERIFY(r.initialize(m_ctx.resolver()));
        const BuiltGrid g = analyticGrid("sphere", 32);
        const std::int64_t mono = Renderer::paperMonomialBytes(g.grid->dims());
        QCOMPARE(mono, std::int64_t(32) * 32 * 32 * 27 * 4);
        // Room for the grid and a frame, not for 27 floats per cell.
        r.setMemoryBudget(g.grid->floatBytes() + g.pyramid->bytes() + (std::int64_t(1) << 20));
        QVERIFY2(r.setGrid(*g.grid, *g.pyramid), r.errorString().c_str());
        QVERIFY2(r.paperMarchError().find("27 floats per cell") != std::string::npos, r.paperMarchError().c_str());
        QCOMPARE(r.gpuMemory().paperMonomials, std::int64_t(0));
        FrameParams p;
        p.width = p.height = 32;
        p.camera = Camera::orbit(g.grid->grid().box, 30, 20, 1.6);
        p.isovalue = 0.36;
        p.mode = RenderMode::PaperMarch;
        QVERIFY(!r.draw(p));
        QVERIFY2(r.errorString().find("PaperMarch") != std::string::npos, r.errorString().c_str());
        p.mode = RenderMode::Exact;
        QVERIFY2(r.draw(p), r.errorString().c_str());
        // With a larger budget the monomials are uploaded and counted.
        r.setMemoryBudget(std::int64_t(1) << 30);
        QVERIFY(r.setGrid(*g.grid, *g.pyramid));
        QCOMPARE(r.gpuMemory().paperMonomials, mono);
        QCOMPARE(r.gpuMemory().coefficients, std::int64_t(34) * 34 * 34 * 4);
        p.mode = RenderMode::PaperMarch;
        QVERIFY2(r.draw(p), r.errorString().c_str());
        m_ctx.makeCurrent();
        r.release();
    }

    void invalidFrameParams()
    {
        Renderer r;
        QVERIFY(r.initialize(m_ctx.resolver()));
        FrameParams p;
        p.width = p.height = 32;
        QVERIFY(!r.draw(p));
        QVERIFY2(r.errorString().find("no grid") != std::string::npos, r.errorString().c_str());
        const BuiltGrid g = analyticGrid("sphere", 8);
        QVERIFY(r.setGrid(*g.grid, *g.pyramid));
        p.camera = Camera::orbit(g.grid->grid().box, 30, 20, 1.6);
        p.isovalue = 0.36;
        QVERIFY(r.draw(p));

        auto expectFail = [&](FrameParams q, const char* what) {
            QVERIFY2(!r.draw(q), what);
            QVERIFY2(!r.errorString().empty(), what);
        };
        FrameParams q = p;
        q.width = 0;
        expectFail(q, "zero width");
        q = p;
        q.transparent.assign(kMaxTransparentSurfaces + 1, TransparentSurface{});
        expectFail(q, "too many transparent surfaces");
        QVERIFY(r.errorString().find(std::to_string(kMaxTransparentSurfaces)) != std::string::npos);
        q = p;
        q.slices.assign(kMaxSlices + 1, Slice{});
        expectFail(q, "too many slices");
        q = p;
        q.isovalue = std::nan("");
        expectFail(q, "NaN isovalue");
        q = p;
        q.camera.target = q.camera.eye;
        expectFail(q, "degenerate camera");
        q = p;
        q.slices = {Slice{}};
        q.slices[0].normalWS = glm::dvec3(0.0);
        expectFail(q, "zero slice normal");
        q = p;
        q.mode = RenderMode::PaperMarch;
        q.maxSteps = 0;
        expectFail(q, "zero steps");
        q = p;
        q.nearPlane = 0.0;
        expectFail(q, "near plane 0");
        // readback without an offscreen frame
        RenderImage img;
        QVERIFY(r.draw(p));
        QVERIFY(!r.readback(img));
        QVERIFY(r.errorString().find("outputHitDepth") != std::string::npos);
        m_ctx.makeCurrent();
        r.release();
    }
};

QTEST_GUILESS_MAIN(TstGlErrors)
#include "tst_gl_errors.moc"
