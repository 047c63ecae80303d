// Quadratic B-spline evaluation from the padded coefficient texture (GLSL twin of
// widget/core/bspline.h). Grid space (GS): cell j covers s in [j, j+1); coefficient k of an axis
// is stored at texel k+1, so cell j uses texels j, j+1, j+2.
#ifndef POLYISO_BSPLINE_GLSL
#define POLYISO_BSPLINE_GLSL

#include "options.glsl"

uniform sampler3D uCoeffTex; // R32F, (N+2)^3, GL_LINEAR (texelFetch ignores the filter); sparse: the atlas
uniform ivec3 uDims;         // cells per axis
uniform vec3 uGridLoWS;      // world position of grid point s = 0
uniform vec3 uCellSizeWS;    // world size of one cell per axis
uniform vec3 uInvCellSizeWS; // 1 / uCellSizeWS
uniform vec3 uRangeLoGS;     // domain box intersected with the clip box, grid space
uniform vec3 uRangeHiGS;

vec3 bsplineWeights(float u)
{
    return vec3(0.5 * (1.0 - u) * (1.0 - u), -u * u + u + 0.5, 0.5 * u * u);
}
vec3 bsplineWeightDerivs(float u)
{
    return vec3(u - 1.0, 1.0 - 2.0 * u, u);
}

#if POLYISO_SPARSE
// Sparse grid (widget/sparse/sparsegrid.h): uCoeffTex is the brick atlas (R32F or R16F), slots
// of (uSparseBrick + 2)^3 coefficients (brick cells + apron) laid out uAtlasSlots per axis, and
// uBrickSlot holds per brick (slot, value): slot >= 0 stored, -2 constant brick (g = value),
// -1 empty brick (g is outside the range of interest there and not stored: the pyramid skips
// it, and slices are not drawn over it).
uniform sampler3D uBrickSlot; // RG32F, bricks per axis
uniform ivec3 uAtlasSlots;
uniform int uSparseBrick;

// One brick of the sparse grid: its index, atlas slot (or -1 / -2), constant value and the
// slot's position in the atlas in slot units (stored bricks only).
struct SparseBrick {
    ivec3 brick;
    int slot;
    float value;
    ivec3 slotPos;
};

// Brick of a cell: floor((cell + 1/2) / B) in float (exact here, cheap on llvmpipe).
ivec3 sparseBrickOfCell(ivec3 cell)
{
    return ivec3((vec3(cell) + 0.5) / float(uSparseBrick));
}

SparseBrick sparseBrick(ivec3 b)
{
    SparseBrick sb;
    sb.brick = b;
    vec2 sv = texelFetch(uBrickSlot, b, 0).rg;
    sb.slot = int(sv.r);
    sb.value = sv.g;
    sb.slotPos = ivec3(0);
    if (sb.slot >= 0) {
        int perLayer = uAtlasSlots.x * uAtlasSlots.y;
        int sz = int((float(sb.slot) + 0.5) / float(perLayer));
        int rest = sb.slot - sz * perLayer;
        int sy = int((float(rest) + 0.5) / float(uAtlasSlots.x));
        sb.slotPos = ivec3(rest - sy * uAtlasSlots.x, sy, sz);
    }
    return sb;
}

// The 27 coefficients of `cell` of brick `sb` (not empty), c[a + 3b + 9c] (x fastest).
void fetchBrickCell27(SparseBrick sb, ivec3 cell, out float c[27])
{
    if (sb.slot < 0) {
        for (int q = 0; q < 27; ++q)
            c[q] = sb.value;
        return;
    }
    ivec3 base = sb.slotPos * (uSparseBrick + 2) + cell - sb.brick * uSparseBrick;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                c[i + 3 * j + 9 * k] = texelFetch(uCoeffTex, base + ivec3(i, j, k), 0).r;
}
#else
// The 27 coefficients of cell `cell`, c[a + 3b + 9c] (x fastest).
#if POLYISO_COEFF_BUFFER
// The same coefficients as a buffer texture, x fastest: one index per fetch (on llvmpipe much
// cheaper than a 3D texel fetch).
uniform samplerBuffer uCoeffBuf;
void fetchCell27(ivec3 cell, out float c[27])
{
    ivec3 cd = uDims + 2;
    int base = cell.x + cd.x * (cell.y + cd.y * cell.z);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                c[i + 3 * j + 9 * k] = texelFetch(uCoeffBuf, base + i + cd.x * (j + cd.y * k)).r;
}
#else
void fetchCell27(ivec3 cell, out float c[27])
{
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i)
                c[i + 3 * j + 9 * k] = texelFetch(uCoeffTex, cell + ivec3(i, j, k), 0).r;
}
#endif
#endif

float evalCell27(float c[27], vec3 u)
{
    vec3 wx = bsplineWeights(u.x), wy = bsplineWeights(u.y), wz = bsplineWeights(u.z);
    float sum = 0.0;
    for (int k = 0; k < 3; ++k) {
        float sy = 0.0;
        for (int j = 0; j < 3; ++j) {
            int r = 3 * j + 9 * k;
            sy += wy[j] * (wx[0] * c[r] + wx[1] * c[r + 1] + wx[2] * c[r + 2]);
        }
        sum += wz[k] * sy;
    }
    return sum;
}

// Gradient with respect to grid coordinates at local u.
vec3 gradCell27(float c[27], vec3 u)
{
    vec3 wx = bsplineWeights(u.x), wy = bsplineWeights(u.y), wz = bsplineWeights(u.z);
    vec3 dx = bsplineWeightDerivs(u.x), dy = bsplineWeightDerivs(u.y), dz = bsplineWeightDerivs(u.z);
    vec3 g = vec3(0.0);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
            int r = 3 * j + 9 * k;
            float vx = dx[0] * c[r] + dx[1] * c[r + 1] + dx[2] * c[r + 2];
            float vw = wx[0] * c[r] + wx[1] * c[r + 1] + wx[2] * c[r + 2];
            g.x += vx * wy[j] * wz[k];
            g.y += vw * dy[j] * wz[k];
            g.z += vw * wy[j] * dz[k];
        }
    return g;
}

// [min, max] of the 27 Bezier control points of the cell (a bound of g over the cell).
// Per axis b0 = (c_{j-1}+c_j)/2, b1 = c_j, b2 = (c_j+c_{j+1})/2 (core cellBernstein27).
vec2 cellBernsteinRange(float c[27])
{
    float t1[27];
    for (int q = 0; q < 9; ++q) {
        int r = 3 * q;
        t1[r] = 0.5 * (c[r] + c[r + 1]);
        t1[r + 1] = c[r + 1];
        t1[r + 2] = 0.5 * (c[r + 1] + c[r + 2]);
    }
    float t2[27];
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 3; ++i) {
            int r = i + 9 * k;
            t2[r] = 0.5 * (t1[r] + t1[r + 3]);
            t2[r + 3] = t1[r + 3];
            t2[r + 6] = 0.5 * (t1[r + 3] + t1[r + 6]);
        }
    float lo = POLYISO_FLT_BIG, hi = -POLYISO_FLT_BIG;
    for (int r = 0; r < 9; ++r) {
        float b0 = 0.5 * (t2[r] + t2[r + 9]);
        float b1 = t2[r + 9];
        float b2 = 0.5 * (t2[r + 9] + t2[r + 18]);
        lo = min(lo, min(b0, min(b1, b2)));
        hi = max(hi, max(b0, max(b1, b2)));
    }
    return vec2(lo, hi);
}

// Cell containing grid point s (clamped to the grid) and the local coordinate.
ivec3 cellOfGS(vec3 s, out vec3 u)
{
    ivec3 cell = clamp(ivec3(floor(s)), ivec3(0), uDims - 1);
    u = s - vec3(cell);
    return cell;
}

// g at a grid-space point (clamped into the domain). False where the grid does not know g: in
// an empty brick of a sparse grid (the slice is not drawn there).
bool evalPointGS(vec3 s, out float g)
{
    s = clamp(s, vec3(0.0), vec3(uDims));
    vec3 u;
    ivec3 cell = cellOfGS(s, u);
#if POLYISO_POINT_EVAL_TRILINEAR
    // Two linear fetches per axis: (w0 c_j + w1 c_{j+1}) at j + 1/2 + w1/(w0+w1), and c_{j+2}
    // at its texel centre; 2^3 = 8 trilinear fetches.
    vec3 w0 = vec3(bsplineWeights(u.x).x, bsplineWeights(u.y).x, bsplineWeights(u.z).x);
    vec3 w1 = vec3(bsplineWeights(u.x).y, bsplineWeights(u.y).y, bsplineWeights(u.z).y);
    vec3 w2 = vec3(bsplineWeights(u.x).z, bsplineWeights(u.y).z, bsplineWeights(u.z).z);
    vec3 wa = w0 + w1;
    vec3 size = vec3(uDims + 2);
    vec3 pa = (vec3(cell) + 0.5 + w1 / wa) / size;
    vec3 pb = (vec3(cell) + 2.5) / size;
    float sum = 0.0;
    sum += wa.x * wa.y * wa.z * texture(uCoeffTex, vec3(pa.x, pa.y, pa.z)).r;
    sum += w2.x * wa.y * wa.z * texture(uCoeffTex, vec3(pb.x, pa.y, pa.z)).r;
    sum += wa.x * w2.y * wa.z * texture(uCoeffTex, vec3(pa.x, pb.y, pa.z)).r;
    sum += w2.x * w2.y * wa.z * texture(uCoeffTex, vec3(pb.x, pb.y, pa.z)).r;
    sum += wa.x * wa.y * w2.z * texture(uCoeffTex, vec3(pa.x, pa.y, pb.z)).r;
    sum += w2.x * wa.y * w2.z * texture(uCoeffTex, vec3(pb.x, pa.y, pb.z)).r;
    sum += wa.x * w2.y * w2.z * texture(uCoeffTex, vec3(pa.x, pb.y, pb.z)).r;
    sum += w2.x * w2.y * w2.z * texture(uCoeffTex, vec3(pb.x, pb.y, pb.z)).r;
    g = sum;
    return true;
#elif POLYISO_SPARSE
    SparseBrick sb = sparseBrick(sparseBrickOfCell(cell));
    if (sb.slot == -1) {
        g = 0.0;
        return false;
    }
    if (sb.slot < 0) {
        g = sb.value; // exactly the constant (the weights sum to 1)
        return true;
    }
    float c[27];
    fetchBrickCell27(sb, cell, c);
    g = evalCell27(c, u);
    return true;
#else
    float c[27];
    fetchCell27(cell, c);
    g = evalCell27(c, u);
    return true;
#endif
}

#endif // POLYISO_BSPLINE_GLSL
