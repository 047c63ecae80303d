#include "gl/shaderbuilder.h"

#include <QByteArray>
#include <QDir>
#include <QFile>
#include <QString>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

// The shader files are embedded into this static library as a Qt resource; make sure the
// resource initialiser runs even though nothing references it by symbol.
static void ensureShaderResources()
{
    static const bool once = [] {
        Q_INIT_RESOURCE(polyiso_shaders);
        return true;
    }();
    (void)once;
}

namespace polyiso::gl {

ShaderDefines& ShaderDefines::set(const std::string& name, const std::string& value)
{
    for (auto& kv : m_items)
        if (kv.first == name) {
            kv.second = value;
            return *this;
        }
    m_items.emplace_back(name, value);
    return *this;
}

std::string ShaderDefines::key() const
{
    std::string k;
    for (const auto& kv : m_items)
        k += kv.first + "=" + kv.second + ";";
    return k;
}

ShaderSourceLoader::ShaderSourceLoader(std::string directory) : m_dir(std::move(directory))
{
    if (m_dir.empty()) {
        if (const char* env = std::getenv("POLYISO_SHADER_DIR"); env && *env)
            m_dir = env;
    }
    ensureShaderResources();
}

bool ShaderSourceLoader::read(const std::string& name, std::string& text, std::string& error) const
{
    const QString path = m_dir.empty() ? QStringLiteral(":/polyiso/shaders/") + QString::fromStdString(name)
                                       : QDir(QString::fromStdString(m_dir)).filePath(QString::fromStdString(name));
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly)) {
        error = "shader file " + path.toStdString() + " cannot be read: " + file.errorString().toStdString();
        return false;
    }
    const QByteArray data = file.readAll();
    text.assign(data.constData(), std::size_t(data.size()));
    return true;
}

std::string ShaderSourceLoader::origin() const { return m_dir.empty() ? std::string("embedded resources") : m_dir; }

bool preprocessShader(const ShaderSourceLoader& loader, const std::string& mainFile, const ShaderDefines& defines,
                      PreprocessedSource& out, std::string& error)
{
    out = PreprocessedSource{};
    std::ostringstream os;
    os << "#version 450 core\n";
    for (const auto& kv : defines.items())
        os << "#define " << kv.first << ' ' << kv.second << '\n';

    std::set<std::string> included;
    std::vector<std::string> stack;
    static const std::regex includeRe(R"re(^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$)re");

    std::function<bool(const std::string&)> includeFile = [&](const std::string& name) -> bool {
        std::string text;
        if (!loader.read(name, text, error))
            return false;
        const int id = int(out.files.size());
        out.files.push_back(name);
        included.insert(name);
        stack.push_back(name);
        os << "#line 1 " << id << '\n';
        std::istringstream in(text);
        std::string line;
        int lineNo = 0;
        while (std::getline(in, line)) {
            ++lineNo;
            if (!line.empty() && line.back() == '\r')
                line.pop_back();
            std::smatch m;
            if (line.find("#version") != std::string::npos && line.find_first_not_of(" \t") == line.find('#')) {
                error = name + ":" + std::to_string(lineNo) + ": shader files must not contain #version (the builder adds it)";
                return false;
            }
            if (std::regex_match(line, m, includeRe)) {
                const std::string inc = m[1].str();
                for (const auto& s : stack)
                    if (s == inc) {
                        error = name + ":" + std::to_string(lineNo) + ": include cycle through \"" + inc + "\"";
                        return false;
                    }
                if (!included.count(inc)) {
                    if (!includeFile(inc)) {
                        if (error.find(':') == std::string::npos || error.rfind("shader file", 0) == 0)
                            error = name + ":" + std::to_string(lineNo) + ": " + error;
                        return false;
                    }
                }
                os << "#line " << (lineNo + 1) << ' ' << id << '\n';
                continue;
            }
            os << line << '\n';
        }
        stack.pop_back();
        return true;
    };
    if (!includeFile(mainFile))
        return false;
    out.text = os.str();
    return true;
}

std::string mapInfoLog(const std::string& log, const std::vector<std::string>& files)
{
    // Mesa: "0:12(5): error: ..."; NVIDIA: "0(12) : error ...".
    static const std::regex mesaRe(R"((^|\n)(\d+):(\d+)\((\d+)\))");
    static const std::regex nvRe(R"((^|\n)(\d+)\((\d+)\))");
    auto fileOf = [&](const std::string& s) -> std::string {
        const int idx = std::atoi(s.c_str());
        return idx >= 0 && idx < int(files.size()) ? files[std::size_t(idx)] : ("<source " + s + ">");
    };
    std::string result;
    std::smatch m;
    std::string rest = log;
    bool any = false;
    while (std::regex_search(rest, m, mesaRe)) {
        any = true;
        result += m.prefix().str() + m[1].str() + fileOf(m[2].str()) + ":" + m[3].str() + ":" + m[4].str();
        rest = m.suffix().str();
    }
    result += rest;
    if (any)
        return result;
    result.clear();
    rest = log;
    while (std::regex_search(rest, m, nvRe)) {
        result += m.prefix().str() + m[1].str() + fileOf(m[2].str()) + ":" + m[3].str();
        rest = m.suffix().str();
    }
    result += rest;
    return result;
}

static bool compileStage(const GlFunctions& f, GLenum stage, const ShaderSourceLoader& loader, const std::string& file,
                         const ShaderDefines& defines, Shader& shader, std::string& error)
{
    PreprocessedSource src;
    if (!preprocessShader(loader, file, defines, src, error))
        return false;
    shader = Shader::create(f, stage);
    const char* text = src.text.c_str();
    const GLint len = GLint(src.text.size());
    f.ShaderSource(shader.id(), 1, &text, &len);
    f.CompileShader(shader.id());
    GLint ok = 0;
    f.GetShaderiv(shader.id(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint logLen = 0;
        f.GetShaderiv(shader.id(), GL_INFO_LOG_LENGTH, &logLen);
        std::string log(std::size_t(std::max(logLen, 1)), '\0');
        f.GetShaderInfoLog(shader.id(), GLsizei(log.size()), nullptr, log.data());
        log.resize(std::strlen(log.c_str()));
        error = "compiling " + file + " (from " + loader.origin() + ") failed:\n" + mapInfoLog(log, src.files);
        shader.reset();
        return false;
    }
    return true;
}

bool buildProgram(const GlFunctions& f, const ShaderSourceLoader& loader, const std::string& vertexFile,
                  const std::string& fragmentFile, const ShaderDefines& defines, Program& program, std::string& error)
{
    Shader vs, fs;
    if (!compileStage(f, GL_VERTEX_SHADER, loader, vertexFile, defines, vs, error))
        return false;
    if (!compileStage(f, GL_FRAGMENT_SHADER, loader, fragmentFile, defines, fs, error))
        return false;
    Program p = Program::create(f);
    f.AttachShader(p.id(), vs.id());
    f.AttachShader(p.id(), fs.id());
    f.LinkProgram(p.id());
    GLint ok = 0;
    f.GetProgramiv(p.id(), GL_LINK_STATUS, &ok);
    f.DetachShader(p.id(), vs.id());
    f.DetachShader(p.id(), fs.id());
    if (!ok) {
        GLint logLen = 0;
        f.GetProgramiv(p.id(), GL_INFO_LOG_LENGTH, &logLen);
        std::string log(std::size_t(std::max(logLen, 1)), '\0');
        f.GetProgramInfoLog(p.id(), GLsizei(log.size()), nullptr, log.data());
        log.resize(std::strlen(log.c_str()));
        error = "linking " + vertexFile + " + " + fragmentFile + " failed:\n" + log;
        return false;
    }
    program = std::move(p);
    return true;
}

} // namespace polyiso::gl
