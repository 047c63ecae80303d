// The GL 4.5 core entry points PolyIso uses, resolved through the *current context's*
// get-proc-address (OSMesaGetProcAddress, eglGetProcAddress, QOpenGLContext::getProcAddress)
// into one table. Direct gl* calls are never made: libOSMesa and GLVND's libOpenGL both export
// gl* symbols, and in one process a direct call may go to the wrong library (docs/HEADLESS.md).
#pragma once

#include <GL/glcorearb.h>

#include <functional>
#include <string>

namespace polyiso::gl {

/// Returns the address of a GL entry point for the current context, or nullptr.
using ProcResolver = std::function<void*(const char*)>;

// X(name, PFN type). Every function here is part of core GL 4.5; loading fails if one is missing.
#define POLYISO_GL_FUNCTIONS(X)                                                   \
    X(GetString, PFNGLGETSTRINGPROC)                                              \
    X(GetIntegerv, PFNGLGETINTEGERVPROC)                                          \
    X(GetInteger64v, PFNGLGETINTEGER64VPROC)                                      \
    X(GetBooleanv, PFNGLGETBOOLEANVPROC)                                          \
    X(GetError, PFNGLGETERRORPROC)                                                \
    X(IsEnabled, PFNGLISENABLEDPROC)                                              \
    X(Enable, PFNGLENABLEPROC)                                                    \
    X(Disable, PFNGLDISABLEPROC)                                                  \
    X(DepthFunc, PFNGLDEPTHFUNCPROC)                                              \
    X(DepthMask, PFNGLDEPTHMASKPROC)                                              \
    X(Viewport, PFNGLVIEWPORTPROC)                                                \
    X(Finish, PFNGLFINISHPROC)                                                    \
    X(PixelStorei, PFNGLPIXELSTOREIPROC)                                          \
    X(ReadPixels, PFNGLREADPIXELSPROC)                                            \
    X(CreateShader, PFNGLCREATESHADERPROC)                                        \
    X(ShaderSource, PFNGLSHADERSOURCEPROC)                                        \
    X(CompileShader, PFNGLCOMPILESHADERPROC)                                      \
    X(GetShaderiv, PFNGLGETSHADERIVPROC)                                          \
    X(GetShaderInfoLog, PFNGLGETSHADERINFOLOGPROC)                                \
    X(DeleteShader, PFNGLDELETESHADERPROC)                                        \
    X(CreateProgram, PFNGLCREATEPROGRAMPROC)                                      \
    X(AttachShader, PFNGLATTACHSHADERPROC)                                        \
    X(DetachShader, PFNGLDETACHSHADERPROC)                                        \
    X(LinkProgram, PFNGLLINKPROGRAMPROC)                                          \
    X(GetProgramiv, PFNGLGETPROGRAMIVPROC)                                        \
    X(GetProgramInfoLog, PFNGLGETPROGRAMINFOLOGPROC)                              \
    X(DeleteProgram, PFNGLDELETEPROGRAMPROC)                                      \
    X(UseProgram, PFNGLUSEPROGRAMPROC)                                            \
    X(GetUniformLocation, PFNGLGETUNIFORMLOCATIONPROC)                            \
    X(ProgramUniform1i, PFNGLPROGRAMUNIFORM1IPROC)                                \
    X(ProgramUniform1f, PFNGLPROGRAMUNIFORM1FPROC)                                \
    X(ProgramUniform1iv, PFNGLPROGRAMUNIFORM1IVPROC)                              \
    X(ProgramUniform1fv, PFNGLPROGRAMUNIFORM1FVPROC)                              \
    X(ProgramUniform2fv, PFNGLPROGRAMUNIFORM2FVPROC)                              \
    X(ProgramUniform3fv, PFNGLPROGRAMUNIFORM3FVPROC)                              \
    X(ProgramUniform3dv, PFNGLPROGRAMUNIFORM3DVPROC)                              \
    X(ProgramUniform4fv, PFNGLPROGRAMUNIFORM4FVPROC)                              \
    X(ProgramUniform3iv, PFNGLPROGRAMUNIFORM3IVPROC)                              \
    X(ProgramUniformMatrix4fv, PFNGLPROGRAMUNIFORMMATRIX4FVPROC)                  \
    X(CreateTextures, PFNGLCREATETEXTURESPROC)                                    \
    X(DeleteTextures, PFNGLDELETETEXTURESPROC)                                    \
    X(TextureStorage2D, PFNGLTEXTURESTORAGE2DPROC)                                \
    X(TextureStorage3D, PFNGLTEXTURESTORAGE3DPROC)                                \
    X(TextureSubImage2D, PFNGLTEXTURESUBIMAGE2DPROC)                              \
    X(TextureSubImage3D, PFNGLTEXTURESUBIMAGE3DPROC)                              \
    X(TextureParameteri, PFNGLTEXTUREPARAMETERIPROC)                              \
    X(TextureBuffer, PFNGLTEXTUREBUFFERPROC)                                      \
    X(BindTextureUnit, PFNGLBINDTEXTUREUNITPROC)                                  \
    X(CreateBuffers, PFNGLCREATEBUFFERSPROC)                                      \
    X(DeleteBuffers, PFNGLDELETEBUFFERSPROC)                                      \
    X(NamedBufferStorage, PFNGLNAMEDBUFFERSTORAGEPROC)                            \
    X(CreateFramebuffers, PFNGLCREATEFRAMEBUFFERSPROC)                            \
    X(DeleteFramebuffers, PFNGLDELETEFRAMEBUFFERSPROC)                            \
    X(NamedFramebufferTexture, PFNGLNAMEDFRAMEBUFFERTEXTUREPROC)                  \
    X(NamedFramebufferDrawBuffers, PFNGLNAMEDFRAMEBUFFERDRAWBUFFERSPROC)          \
    X(NamedFramebufferReadBuffer, PFNGLNAMEDFRAMEBUFFERREADBUFFERPROC)            \
    X(CheckNamedFramebufferStatus, PFNGLCHECKNAMEDFRAMEBUFFERSTATUSPROC)          \
    X(BindFramebuffer, PFNGLBINDFRAMEBUFFERPROC)                                  \
    X(BlitNamedFramebuffer, PFNGLBLITNAMEDFRAMEBUFFERPROC)                        \
    X(CreateVertexArrays, PFNGLCREATEVERTEXARRAYSPROC)                            \
    X(DeleteVertexArrays, PFNGLDELETEVERTEXARRAYSPROC)                            \
    X(BindVertexArray, PFNGLBINDVERTEXARRAYPROC)                                  \
    X(DrawArrays, PFNGLDRAWARRAYSPROC)                                            \
    X(DrawArraysInstanced, PFNGLDRAWARRAYSINSTANCEDPROC)                          \
    X(BlendEquation, PFNGLBLENDEQUATIONPROC)                                      \
    X(CullFace, PFNGLCULLFACEPROC)                                                \
    X(Scissor, PFNGLSCISSORPROC)                                                  \
    X(ClearNamedFramebufferfv, PFNGLCLEARNAMEDFRAMEBUFFERFVPROC)                  \
    X(GetBooleani_v, PFNGLGETBOOLEANI_VPROC)                                      \
    X(GetIntegeri_v, PFNGLGETINTEGERI_VPROC)                                      \
    X(IsEnabledi, PFNGLISENABLEDIPROC)                                            \
    X(Enablei, PFNGLENABLEIPROC)                                                  \
    X(Disablei, PFNGLDISABLEIPROC)                                                \
    X(ColorMaski, PFNGLCOLORMASKIPROC)                                            \
    X(BlendEquationSeparatei, PFNGLBLENDEQUATIONSEPARATEIPROC)                    \
    X(PolygonMode, PFNGLPOLYGONMODEPROC)

/// The function table. Members are named like the GL functions without the "gl" prefix.
struct GlFunctions {
#define POLYISO_GL_MEMBER(name, type) type name = nullptr;
    POLYISO_GL_FUNCTIONS(POLYISO_GL_MEMBER)
#undef POLYISO_GL_MEMBER

    int majorVersion = 0;
    int minorVersion = 0;

    /// Resolves every entry point and checks that the current context is GL >= 4.5 core.
    /// Needs the context current. On failure returns false and sets `error` to a sentence that
    /// names the missing function or the version found.
    bool load(const ProcResolver& resolve, std::string& error);
    bool loaded() const { return GetString != nullptr && DrawArrays != nullptr; }
    /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    std::string renderer() const;
    /// GL_VERSION string.
    std::string version() const;
    /// Drains the GL error queue; returns the first error as text ("" if none).
    std::string takeError() const;
};

/// Name of a GL error code ("GL_OUT_OF_MEMORY", ...).
const char* glErrorName(GLenum e);

} // namespace polyiso::gl
