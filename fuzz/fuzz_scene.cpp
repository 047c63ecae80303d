// libFuzzer target for the demo's scene files: the bytes as scene JSON, applied to fresh
// PolyIsoWidgets (never shown, so no GL) through applySceneProperties; scenecheck.h says what
// must hold. A violation prints what went wrong and aborts, which libFuzzer reports.
#include "scenecheck.h"

#include <QApplication>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv)
{
    qputenv("QT_QPA_PLATFORM", "offscreen");
    // Each widget warns that the offscreen platform has no OpenGL: never shown, it needs none.
    qInstallMessageHandler([](QtMsgType type, const QMessageLogContext&, const QString& message) {
        if (type == QtFatalMsg) {
            std::fprintf(stderr, "fuzz_scene: Qt fatal: %s\n", qPrintable(message));
            std::abort();
        }
    });
    static QApplication app(*argc, *argv);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const QString problem = polyiso::scenecheck::check(QByteArray(reinterpret_cast<const char*>(data), qsizetype(size)));
    if (!problem.isEmpty()) {
        std::fprintf(stderr, "fuzz_scene: %s\n", qPrintable(problem));
        std::abort();
    }
    return 0;
}
