// A copy of the shader folder with a fragment shader that does not compile, for the tests of
// a driver whose GLSL compiler refuses the shaders (loaded through POLYISO_SHADER_DIR).
#pragma once

#include <QDir>
#include <QFile>
#include <QString>
#include <QTemporaryDir>

namespace polyiso::test {

/// Copies `sourceShaders` into `dir` and appends a function using an undeclared identifier
/// ("undeclaredIdentifier") to raycast.frag; false if a file cannot be copied or written.
inline bool writeBrokenShaderFolder(const QString& sourceShaders, const QString& dir)
{
    const QDir src(sourceShaders);
    const QStringList files = src.entryList(QDir::Files);
    if (files.isEmpty())
        return false;
    for (const QString& name : files)
        if (!QFile::copy(src.filePath(name), QDir(dir).filePath(name)))
            return false;
    QFile frag(QDir(dir).filePath(QStringLiteral("raycast.frag")));
    if (!frag.open(QIODevice::Append))
        return false;
    return frag.write("\nvoid brokenOnPurpose() { undeclaredIdentifier = 1; }\n") > 0;
}

/// Writes the broken copy of `sourceShaders` into the temporary folder `dir` and points
/// POLYISO_SHADER_DIR at it (the caller unsets it); false if `dir` is not valid or a file cannot
/// be copied or written.
inline bool useBrokenShaderFolder(const QString& sourceShaders, const QTemporaryDir& dir)
{
    if (!dir.isValid() || !writeBrokenShaderFolder(sourceShaders, dir.path()))
        return false;
    qputenv("POLYISO_SHADER_DIR", dir.path().toLocal8Bit());
    return true;
}

} // namespace polyiso::test
