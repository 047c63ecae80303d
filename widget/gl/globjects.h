// Move-only RAII owners of GL object names. Each remembers the function table it was created
// with and deletes its name in the destructor, so the owning context must be current whenever
// one is destroyed or reset (Renderer::release() does that explicitly).
#pragma once

#include "gl/glfunctions.h"

#include <utility>

namespace polyiso::gl {

/// Kinds of GL object names we own; each knows its create/delete entry points.
enum class ObjectKind { Texture, Buffer, Framebuffer, VertexArray, Program, Shader };

template <ObjectKind K>
class GlObject {
public:
    GlObject() = default;
    /// Creates one object. For textures `target` is the texture target; for shaders the stage.
    static GlObject create(const GlFunctions& f, GLenum target = 0)
    {
        GlObject o;
        o.m_f = &f;
        switch (K) {
        case ObjectKind::Texture: f.CreateTextures(target, 1, &o.m_id); break;
        case ObjectKind::Buffer: f.CreateBuffers(1, &o.m_id); break;
        case ObjectKind::Framebuffer: f.CreateFramebuffers(1, &o.m_id); break;
        case ObjectKind::VertexArray: f.CreateVertexArrays(1, &o.m_id); break;
        case ObjectKind::Program: o.m_id = f.CreateProgram(); break;
        case ObjectKind::Shader: o.m_id = f.CreateShader(target); break;
        }
        return o;
    }
    ~GlObject() { reset(); }
    GlObject(const GlObject&) = delete;
    GlObject& operator=(const GlObject&) = delete;
    GlObject(GlObject&& o) noexcept : m_f(std::exchange(o.m_f, nullptr)), m_id(std::exchange(o.m_id, 0u)) {}
    GlObject& operator=(GlObject&& o) noexcept
    {
        if (this != &o) {
            reset();
            m_f = std::exchange(o.m_f, nullptr);
            m_id = std::exchange(o.m_id, 0u);
        }
        return *this;
    }

    GLuint id() const { return m_id; }
    explicit operator bool() const { return m_id != 0; }

    /// Deletes the object (context must be current).
    void reset()
    {
        if (m_id && m_f) {
            switch (K) {
            case ObjectKind::Texture: m_f->DeleteTextures(1, &m_id); break;
            case ObjectKind::Buffer: m_f->DeleteBuffers(1, &m_id); break;
            case ObjectKind::Framebuffer: m_f->DeleteFramebuffers(1, &m_id); break;
            case ObjectKind::VertexArray: m_f->DeleteVertexArrays(1, &m_id); break;
            case ObjectKind::Program: m_f->DeleteProgram(m_id); break;
            case ObjectKind::Shader: m_f->DeleteShader(m_id); break;
            }
        }
        m_id = 0;
        m_f = nullptr;
    }

private:
    const GlFunctions* m_f = nullptr;
    GLuint m_id = 0;
};

using Texture = GlObject<ObjectKind::Texture>;
using Buffer = GlObject<ObjectKind::Buffer>;
using Framebuffer = GlObject<ObjectKind::Framebuffer>;
using VertexArray = GlObject<ObjectKind::VertexArray>;
using Program = GlObject<ObjectKind::Program>;
using Shader = GlObject<ObjectKind::Shader>;

} // namespace polyiso::gl
