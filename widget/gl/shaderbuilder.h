// Shader sources as files: loading (embedded Qt resources under ":/polyiso/shaders", or the
// folder named by the environment variable POLYISO_SHADER_DIR for hot reload), #include
// resolution with a line map, #defines from typed options, and compile/link errors reported as
// the real "file:line".
#pragma once

#include "gl/globjects.h"

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace polyiso::gl {

/// Ordered list of preprocessor definitions (name, value). Only the builder writes #defines.
class ShaderDefines {
public:
    ShaderDefines& set(const std::string& name, const std::string& value);
    ShaderDefines& set(const std::string& name, int value) { return set(name, std::to_string(value)); }
    ShaderDefines& set(const std::string& name, bool value) { return set(name, value ? 1 : 0); }
    const std::vector<std::pair<std::string, std::string>>& items() const { return m_items; }
    /// Canonical text of all definitions (a cache key).
    std::string key() const;

private:
    std::vector<std::pair<std::string, std::string>> m_items;
};

/// Where shader files come from.
class ShaderSourceLoader {
public:
    /// Uses `directory` if not empty, else $POLYISO_SHADER_DIR if set, else the embedded files.
    explicit ShaderSourceLoader(std::string directory = {});
    /// Reads one file by its name relative to the shader root ("raycast.frag"). False + error
    /// naming the file when it does not exist.
    bool read(const std::string& name, std::string& text, std::string& error) const;
    /// Description of the source root, for messages ("embedded resources" or a path).
    std::string origin() const;

private:
    std::string m_dir;
};

/// One preprocessed stage: the text handed to glShaderSource and the file of each source-string
/// number used in its #line directives.
struct PreprocessedSource {
    std::string text;
    std::vector<std::string> files; ///< index = GLSL source-string number
};

/// Resolves #include "name" (recursively, each file at most once per stage: include guards are
/// still written in the files), prepends "#version 450 core" and the defines, and emits
/// "#line L S" so the compiler's messages map back to files. False + error on a missing file or
/// an include cycle (the message names the including file and line).
bool preprocessShader(const ShaderSourceLoader& loader, const std::string& mainFile, const ShaderDefines& defines,
                      PreprocessedSource& out, std::string& error);

/// Rewrites a driver info log so that "S:L(C)" (Mesa) and "S(L)" (NVIDIA) locations become
/// "file:L:C" / "file:L".
std::string mapInfoLog(const std::string& log, const std::vector<std::string>& files);

/// Compiles and links a vertex + fragment program from files. False + error ("file:line: ...")
/// on failure; `program` is untouched then, so a failed rebuild keeps the last good program.
bool buildProgram(const GlFunctions& f, const ShaderSourceLoader& loader, const std::string& vertexFile,
                  const std::string& fragmentFile, const ShaderDefines& defines, Program& program,
                  std::string& error);

} // namespace polyiso::gl
