#include "gl/raycastprogram.h"

#include <algorithm>
#include <glm/gtc/type_ptr.hpp>

namespace polyiso::gl {

bool RaycastProgram::build(const GlFunctions& f, const ShaderSourceLoader& loader, const ShaderDefines& defines,
                           RaycastProgram& out, std::string& error)
{
    Program p;
    if (!buildProgram(f, loader, "raycast.vert", "raycast.frag", defines, p, error))
        return false;
    const GLuint id = p.id();
    auto at = [&](const char* name) { return f.GetUniformLocation(id, name); };
    Locations l;
    l.viewOrigin = at("uViewOrigin");
    l.viewSize = at("uViewSize");
    l.origin0GS = at("uOrigin0GS");
    l.originDxGS = at("uOriginDxGS");
    l.originDyGS = at("uOriginDyGS");
    l.dir0WS = at("uDir0WS");
    l.dirDxWS = at("uDirDxWS");
    l.dirDyWS = at("uDirDyWS");
    l.viewProj = at("uViewProj");
    l.originGS64 = at("uRayOriginGS64");
    l.dirWS64 = at("uRayDirWS64");
    l.invCellSizeWS64 = at("uInvCellSizeWS64");
    l.dims = at("uDims");
    l.gridLoWS = at("uGridLoWS");
    l.cellSizeWS = at("uCellSizeWS");
    l.invCellSizeWS = at("uInvCellSizeWS");
    l.rangeLoGS = at("uRangeLoGS");
    l.rangeHiGS = at("uRangeHiGS");
    l.lightWS = at("uLightWS");
    l.ambient = at("uAmbient");
    l.diffuse = at("uDiffuse");
    l.specular = at("uSpecular");
    l.shininess = at("uShininess");
    l.background = at("uBackground");
    l.surfaceCount = at("uSurfaceCount");
    l.surfaceIso = at("uSurfaceIso");
    l.surfaceColor = at("uSurfaceColor");
    l.sliceCount = at("uSliceCount");
    l.slicePlaneGS = at("uSlicePlaneGS");
    l.sliceWindow = at("uSliceWindow");
    l.sliceMap = at("uSliceMap");
    l.sliceOpacity = at("uSliceOpacity");
    l.levelCount = at("uLevelCount");
    l.levelDims = at("uLevelDims");
    l.levelOffset = at("uLevelOffset");
    l.levelBrick = at("uLevelBrick");
    l.baseLevel = at("uBaseLevel");
    l.maxSteps = at("uMaxSteps");
    l.sphereCenterGS = at("uSphereCenterGS");
    l.sphereRadiusWS = at("uSphereRadiusWS");
    l.atlasSlots = at("uAtlasSlots");
    l.sparseBrick = at("uSparseBrick");
    l.subBrickLevel = at("uSubBrickLevel");
    l.useStartT = at("uUseStartT");
    // Samplers: fixed units for the program's lifetime.
    const std::pair<const char*, TextureUnit> samplers[] = {
        {"uCoeffTex", TextureUnit::Coefficients}, {"uPyramid", TextureUnit::Pyramid},     {"uColorMaps", TextureUnit::ColorMaps},
        {"uMonomials", TextureUnit::Monomials}, {"uCoeffBuf", TextureUnit::CoeffBuffer},   {"uCellRange", TextureUnit::CellRange}, {"uBrickSlot", TextureUnit::BrickSlots},
        {"uStartT", TextureUnit::StartT}};
    for (const auto& [name, u] : samplers)
        f.ProgramUniform1i(id, at(name), GLint(u));
    out.m_f = &f;
    out.m_program = std::move(p);
    out.m_loc = l;
    return true;
}

void RaycastProgram::setRays(const RayUniforms& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform2fv(p, m_loc.viewOrigin, 1, &u.viewOrigin.x);
    m_f->ProgramUniform2fv(p, m_loc.viewSize, 1, &u.viewSize.x);
    m_f->ProgramUniform3fv(p, m_loc.origin0GS, 1, &u.origin0GS.x);
    m_f->ProgramUniform3fv(p, m_loc.originDxGS, 1, &u.originDxGS.x);
    m_f->ProgramUniform3fv(p, m_loc.originDyGS, 1, &u.originDyGS.x);
    m_f->ProgramUniform3fv(p, m_loc.dir0WS, 1, &u.dir0WS.x);
    m_f->ProgramUniform3fv(p, m_loc.dirDxWS, 1, &u.dirDxWS.x);
    m_f->ProgramUniform3fv(p, m_loc.dirDyWS, 1, &u.dirDyWS.x);
    m_f->ProgramUniformMatrix4fv(p, m_loc.viewProj, 1, GL_FALSE, glm::value_ptr(u.viewProj));
    m_f->ProgramUniform3dv(p, m_loc.originGS64, 3, &u.originGS64[0].x);
    m_f->ProgramUniform3dv(p, m_loc.dirWS64, 3, &u.dirWS64[0].x);
    m_f->ProgramUniform3dv(p, m_loc.invCellSizeWS64, 1, &u.invCellSizeWS64.x);
}

void RaycastProgram::setGrid(const GridUniforms& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform3iv(p, m_loc.dims, 1, &u.dims.x);
    m_f->ProgramUniform3fv(p, m_loc.gridLoWS, 1, &u.gridLoWS.x);
    m_f->ProgramUniform3fv(p, m_loc.cellSizeWS, 1, &u.cellSizeWS.x);
    m_f->ProgramUniform3fv(p, m_loc.invCellSizeWS, 1, &u.invCellSizeWS.x);
    m_f->ProgramUniform3fv(p, m_loc.rangeLoGS, 1, &u.rangeLoGS.x);
    m_f->ProgramUniform3fv(p, m_loc.rangeHiGS, 1, &u.rangeHiGS.x);
}

void RaycastProgram::setShading(const ShadingUniforms& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform3fv(p, m_loc.lightWS, 1, &u.lightWS.x);
    m_f->ProgramUniform1f(p, m_loc.ambient, u.ambient);
    m_f->ProgramUniform1f(p, m_loc.diffuse, u.diffuse);
    m_f->ProgramUniform1f(p, m_loc.specular, u.specular);
    m_f->ProgramUniform1f(p, m_loc.shininess, u.shininess);
    m_f->ProgramUniform3fv(p, m_loc.background, 1, &u.background.x);
}

void RaycastProgram::setIsovalues(const IsovalueParameters& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform1i(p, m_loc.surfaceCount, u.count);
    m_f->ProgramUniform1fv(p, m_loc.surfaceIso, GLsizei(u.isovalue.size()), u.isovalue.data());
    m_f->ProgramUniform4fv(p, m_loc.surfaceColor, GLsizei(u.color.size()), &u.color[0].x);
}

void RaycastProgram::setSlices(const SliceParameters& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform1i(p, m_loc.sliceCount, u.count);
    m_f->ProgramUniform4fv(p, m_loc.slicePlaneGS, kMaxSlices, &u.planeGS[0].x);
    m_f->ProgramUniform2fv(p, m_loc.sliceWindow, kMaxSlices, &u.window[0].x);
    m_f->ProgramUniform1iv(p, m_loc.sliceMap, kMaxSlices, u.colorMap.data());
    m_f->ProgramUniform1fv(p, m_loc.sliceOpacity, kMaxSlices, u.opacity.data());
}

void RaycastProgram::setPyramid(const PyramidParameters& u) const
{
    const GLuint p = id();
    const GLsizei n = GLsizei(u.levelDims.size());
    m_f->ProgramUniform1i(p, m_loc.levelCount, n);
    if (n == 0)
        return;
    m_f->ProgramUniform3iv(p, m_loc.levelDims, n, &u.levelDims[0].x);
    m_f->ProgramUniform1iv(p, m_loc.levelOffset, n, u.levelOffset.data());
    m_f->ProgramUniform1iv(p, m_loc.levelBrick, n, u.levelBrick.data());
    m_f->ProgramUniform1i(p, m_loc.baseLevel, std::clamp(u.baseLevel, 0, int(n) - 1));
}

void RaycastProgram::setPaper(const PaperParameters& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform1i(p, m_loc.maxSteps, u.maxSteps);
    m_f->ProgramUniform3fv(p, m_loc.sphereCenterGS, 1, &u.sphereCenterGS.x);
    m_f->ProgramUniform1f(p, m_loc.sphereRadiusWS, u.sphereRadiusWS);
}

void RaycastProgram::setSparse(const SparseParameters& u) const
{
    const GLuint p = id();
    m_f->ProgramUniform3iv(p, m_loc.atlasSlots, 1, &u.atlasSlots.x);
    m_f->ProgramUniform1i(p, m_loc.sparseBrick, u.brickCells);
    m_f->ProgramUniform1i(p, m_loc.subBrickLevel, u.subBrickLevel);
}

void RaycastProgram::setStartPass(int scale) const
{
    m_f->ProgramUniform1i(id(), m_loc.useStartT, scale > 0 ? scale : 0);
}

} // namespace polyiso::gl
