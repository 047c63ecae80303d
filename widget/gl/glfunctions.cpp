#include "gl/glfunctions.h"

#include <string>

namespace polyiso::gl {

bool GlFunctions::load(const ProcResolver& resolve, std::string& error)
{
    *this = GlFunctions{};
    if (!resolve) {
        error = "no GL proc-address resolver was given";
        return false;
    }
    std::string missing;
#define POLYISO_GL_RESOLVE(name, type)                                                 \
    name = reinterpret_cast<type>(resolve("gl" #name));                                \
    if (!name && missing.empty())                                                      \
        missing = "gl" #name;
    POLYISO_GL_FUNCTIONS(POLYISO_GL_RESOLVE)
#undef POLYISO_GL_RESOLVE
    if (!GetString || !GetIntegerv) {
        error = "the GL context does not provide " + missing + " (is a context current?)";
        *this = GlFunctions{};
        return false;
    }
    const auto* ver = reinterpret_cast<const char*>(GetString(GL_VERSION));
    if (!ver) {
        error = "glGetString(GL_VERSION) returned nothing: no GL context is current";
        *this = GlFunctions{};
        return false;
    }
    GLint major = 0, minor = 0;
    GetIntegerv(GL_MAJOR_VERSION, &major);
    GetIntegerv(GL_MINOR_VERSION, &minor);
    if (major < 4 || (major == 4 && minor < 5)) {
        error = "PolyIso needs OpenGL 4.5 core, but the context provides \"" + std::string(ver)
            + "\" (version " + std::to_string(major) + "." + std::to_string(minor) + ")";
        *this = GlFunctions{};
        return false;
    }
    if (!missing.empty()) {
        error = "the GL context reports version " + std::to_string(major) + "." + std::to_string(minor)
            + " but does not provide the GL 4.5 function " + missing;
        *this = GlFunctions{};
        return false;
    }
    majorVersion = major;
    minorVersion = minor;
    return true;
}

std::string GlFunctions::renderer() const
{
    if (!GetString)
        return {};
    const auto* s = reinterpret_cast<const char*>(GetString(GL_RENDERER));
    return s ? std::string(s) : std::string();
}

std::string GlFunctions::version() const
{
    if (!GetString)
        return {};
    const auto* s = reinterpret_cast<const char*>(GetString(GL_VERSION));
    return s ? std::string(s) : std::string();
}

std::string GlFunctions::takeError() const
{
    if (!GetError)
        return {};
    std::string first;
    for (int i = 0; i < 16; ++i) {
        const GLenum e = GetError();
        if (e == GL_NO_ERROR)
            break;
        if (first.empty())
            first = glErrorName(e);
    }
    return first;
}

const char* glErrorName(GLenum e)
{
    switch (e) {
    case GL_NO_ERROR: return "GL_NO_ERROR";
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW: return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW: return "GL_STACK_UNDERFLOW";
    default: return "unknown GL error";
    }
}

} // namespace polyiso::gl
