// Exact mode: cell-by-cell 3D DDA in grid space, bricks skipped by the min/max pyramid (valid for
// every isovalue at once), cells skipped by their Bernstein bounds, and in each remaining cell the
// first root of (g - iso) along the segment for every surface, composited in hit order.
#ifndef POLYISO_TRAVERSE_GLSL
#define POLYISO_TRAVERSE_GLSL

#include "options.glsl"
#include "bspline.glsl"
#include "roots.glsl"
#include "composite.glsl"

uniform samplerBuffer uPyramid; // RG32F (min, max) per brick, all levels back to back
uniform int uLevelCount;
uniform ivec3 uLevelDims[POLYISO_MAX_PYRAMID_LEVELS];
uniform int uLevelOffset[POLYISO_MAX_PYRAMID_LEVELS];
uniform int uLevelBrick[POLYISO_MAX_PYRAMID_LEVELS]; // cells per brick edge
// The level tested first when the ray enters one of its bricks (dense grids: 0 = the finest, 2-cell
// bricks, or 1 where a pixel spans about a cell or more and the finer test costs more than it
// skips; sparse grids: always 0, the grid's bricks).
uniform int uBaseLevel;
// (min, max) of each cell's Bernstein control points, rounded outward: dense grid RG32F, one
// texel per cell; sparse grid RG16F, uSparseBrick^3 texels per atlas slot, same slot layout as
// the coefficient atlas.
uniform sampler3D uCellRange;

// The rays again, in double, for a second look at grazing rays. The float ray o + t d of
// raycast.frag is Camera::rayForPixel rounded (the origin and direction uniforms, the float sum
// and normalize, o + t d at |o| of ~100 cells): a cell segment's ends lie up to ~1e-5 cells off
// the double ray (kitten.xyz at N = 64, 160x160: 1.0e-5 cells), more than a grazing ray may dip
// into the surface (there: 1.1e-6 cells, g 2.2e-8 below iso). When a cell's float root search finds
// no root but comes closer to an isovalue than that rounding can move g (rayErrorOnG), the cell is
// searched again on its segment recomputed from these maps (preciseCellSegment). GL 4.0 has double;
// it runs for few cells (0.2-0.6% of the polynomials built in the quick bench's frames).
uniform dvec3 uRayOriginGS64[3]; // grid-space origin at pixel (0, 0), per +1 px, per +1 py
uniform dvec3 uRayDirWS64[3];    // world direction (not normalised), same affine form
uniform dvec3 uInvCellSizeWS64;
vec2 gPixel = vec2(0.0);         // (px, py) of the pixel, set by raycast.frag

// The ends of the cell's segment [tIn, tOut] on the double ray, in the cell's local coordinates.
void preciseCellSegment(ivec3 cell, float tIn, float tOut, out vec3 uIn, out vec3 uOut)
{
    double px = double(gPixel.x), py = double(gPixel.y);
    dvec3 o = uRayOriginGS64[0] + px * uRayOriginGS64[1] + py * uRayOriginGS64[2] - dvec3(cell);
    dvec3 d = normalize(uRayDirWS64[0] + px * uRayDirWS64[1] + py * uRayDirWS64[2]) * uInvCellSizeWS64;
    uIn = vec3(o + double(tIn) * d);
    uOut = vec3(o + double(tOut) * d);
}

// A bound of how far g on the float segment can be from g on the double ray in a cell whose
// Bernstein control points (or coefficients) span `width`: the segment's ends lie within
// e = POLYISO_RAY_ERROR_ULPS 2^-24 (|o| + tOut |d|) cells of the double ray on each axis (max
// norms), and |dg/du_a| <= 2 width in the cell, so |delta g| <= 6 width e.
float rayErrorOnG(vec3 o, vec3 d, float tOut, float width)
{
    vec3 ao = abs(o), ad = abs(d);
    float e = POLYISO_RAY_ERROR_ULPS * 5.9604645e-8 * (max(max(ao.x, ao.y), ao.z) + tOut * max(max(ad.x, ad.y), ad.z));
    return 6.0 * width * e;
}

float coefficientWidth(float c[27])
{
    float lo = c[0], hi = c[0];
    for (int q = 1; q < 27; ++q) {
        lo = min(lo, c[q]);
        hi = max(hi, c[q]);
    }
    return hi - lo;
}

#if POLYISO_SPARSE
// The brick the traversal is in (set whenever the DDA enters a new brick).
SparseBrick gBrick;
// Sub-bricks of stored bricks: 2^uSubBrickLevel cells per edge (0 = no sub-brick test); mip
// level uSubBrickLevel of uCellRange holds their ranges.
uniform int uSubBrickLevel;
#endif

// "No boundary ahead on this axis" (a direction component that is zero).
#define POLYISO_T_NEVER POLYISO_FLT_BIG

// Brick of `cell` at `level`: floor((cell + 1/2) / brick) in float, exact for these small
// integers and much cheaper than an integer division on CPU rasterisers (llvmpipe).
ivec3 brickOf(int level, ivec3 cell)
{
    return ivec3((vec3(cell) + 0.5) / float(uLevelBrick[level]));
}

bool brickActive(int level, ivec3 cell)
{
    ivec3 dims = uLevelDims[level];
    ivec3 b = min(brickOf(level, cell), dims - 1);
    POLYISO_COUNT(POLYISO_COUNTER_PYRAMID, 1);
    vec2 r = texelFetch(uPyramid, uLevelOffset[level] + b.x + dims.x * (b.y + dims.y * b.z)).rg;
    return isoInRange(r);
}

// Next boundary crossings of `cell` per axis.
vec3 nextBoundaryT(ivec3 cell, vec3 o, vec3 invD, ivec3 stepv)
{
    vec3 t;
    for (int a = 0; a < 3; ++a) {
        if (stepv[a] > 0)
            t[a] = (float(cell[a] + 1) - o[a]) * invD[a];
        else if (stepv[a] < 0)
            t[a] = (float(cell[a]) - o[a]) * invD[a];
        else
            t[a] = POLYISO_T_NEVER;
    }
    return t;
}

// The cheap part of a cell visit: false where the cell's range (where one is stored) shows it
// cannot hold an isovalue; r is that range (or the brick's value, or everything).
bool cellCandidate(ivec3 cell, out vec2 r)
{
    POLYISO_COUNT(POLYISO_COUNTER_CELLS, 1);
#if POLYISO_SPARSE
    // Constant bricks reach here only when an isovalue equals their value.
    r = vec2(gBrick.value);
#if POLYISO_USE_CELL_BOUNDS == 1
    if (gBrick.slot >= 0)
        r = texelFetch(uCellRange, gBrick.slotPos * uSparseBrick + cell - gBrick.brick * uSparseBrick, 0).rg;
    return isoInRange(r);
#else
    r = vec2(-POLYISO_FLT_BIG, POLYISO_FLT_BIG); // POLYISO_USE_CELL_BOUNDS 2: processCell's range
    return true;
#endif
#else // dense
#if POLYISO_USE_CELL_BOUNDS == 1
    r = texelFetch(uCellRange, cell, 0).rg;
    return isoInRange(r);
#else
    r = vec2(-POLYISO_FLT_BIG, POLYISO_FLT_BIG);
    return true;
#endif
#endif
}

// The rest of a cell visit (cellCandidate passed, r its range): the 27 coefficients, the ray's
// polynomial on [tIn, tOut] and its roots.
void processCell(ivec3 cell, vec3 o, vec3 d, float tIn, float tOut, vec2 r)
{
    float c[27];
#if POLYISO_SPARSE
    fetchBrickCell27(gBrick, cell, c);
#else
    fetchCell27(cell, c);
#endif
#if POLYISO_USE_CELL_BOUNDS == 2
    r = cellBernsteinRange(c);
    if (!isoInRange(r))
        return;
#endif
    vec3 fc = vec3(cell);
    vec3 uIn = o + tIn * d - fc;
    vec3 uOut = o + tOut * d - fc;
    float span = tOut - tIn;
    float gapT = POLYISO_REHIT_GAP_CELLS / length(d);
    // fromTau[s] >= 0: surface s is to be searched from there; nextTau[s] >= 0: its next root.
    float fromTau[POLYISO_MAX_SURFACES], nextTau[POLYISO_MAX_SURFACES];
    for (int s = 0; s < POLYISO_MAX_SURFACES; ++s) {
        nextTau[s] = -1.0;
        fromTau[s] = -1.0;
        if (s >= uSurfaceCount || uSurfaceIso[s] < r.x || uSurfaceIso[s] > r.y)
            continue;
        float from = max(0.0, (gLastHitT[s] + gapT - tIn) / span);
        if (from < 1.0)
            fromTau[s] = from;
    }
    // Each pass searches the pending surfaces, then composites the nearest root; one call site of
    // each kernel (the compiler inlines them). A search that finds no root but came closer to the
    // isovalue than the float ray's rounding can move g (rayErrorOnG) rebuilds the polynomial on
    // the double ray's segment, once per cell, and the pass starts again. A degree-6 polynomial
    // has at most 6 roots per surface.
    float B[7];
    bool rebuild = true, refined = false;
    float tolG = -1.0; // rayErrorOnG of this cell, computed when first needed
    for (int n = 0; n < 6 * POLYISO_MAX_SURFACES + 2; ++n) {
        if (rebuild) {
            POLYISO_COUNT(POLYISO_COUNTER_POLYS, 1);
            rayCellBernstein(c, uIn, uOut, B);
            rebuild = false;
        }
        for (int s = 0; s < uSurfaceCount && !rebuild; ++s) {
            if (fromTau[s] < 0.0)
                continue;
            float iso = uSurfaceIso[s];
            float q[7];
            for (int i = 0; i < 7; ++i)
                q[i] = B[i] - iso;
            float closest;
            float tau = firstRootBernstein6(q, fromTau[s], closest);
            if (tau < 0.0 && !refined) {
                if (tolG < 0.0) {
                    // The slope bound: the cell's range r where it has one, else its coefficients'.
                    float width = r.y - r.x;
                    if (!(width < POLYISO_FLT_BIG))
                        width = coefficientWidth(c);
                    tolG = rayErrorOnG(o, d, tOut, width);
                }
                if (closest <= tolG) {
                    preciseCellSegment(cell, tIn, tOut, uIn, uOut);
                    refined = true;
                    rebuild = true; // ends this pass; the search runs again on the new polynomial
                    continue;
                }
            }
            nextTau[s] = tau;
            fromTau[s] = -1.0;
        }
        if (rebuild)
            continue;
        int best = -1;
        for (int s = 0; s < uSurfaceCount; ++s)
            if (nextTau[s] >= 0.0 && (best < 0 || nextTau[s] < nextTau[best]))
                best = s;
        if (best < 0)
            return;
        float tau = nextTau[best];
        float t = tIn + tau * span;
        vec3 u = uIn + tau * (uOut - uIn);
        compositeSurface(best, t, gradCell27(c, u) * uInvCellSizeWS);
        if (gDone)
            return;
        nextTau[best] = -1.0;
        float from = tau + gapT / span;
        if (from < 1.0)
            fromTau[best] = from;
    }
}

// Moves the DDA (t, cell, tNext) to the first cell beyond the box of cells [bmin, bmax) that the
// ray o + t d is in. False when the ray then leaves the grid or passes tEnd.
bool exitBox(ivec3 bmin, ivec3 bmax, vec3 o, vec3 d, vec3 invD, ivec3 stepv, float tEnd, inout float t,
             inout ivec3 cell, inout vec3 tNext)
{
    float tx = POLYISO_T_NEVER;
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
        if (stepv[a] == 0)
            continue;
        float ta = (float(stepv[a] > 0 ? bmax[a] : bmin[a]) - o[a]) * invD[a];
        if (ta < tx) {
            tx = ta;
            axis = a;
        }
    }
    t = max(t, tx);
    if (t >= tEnd)
        return false;
    ivec3 nc = clamp(ivec3(floor(o + t * d)), bmin, bmax - 1);
    nc[axis] = stepv[axis] > 0 ? bmax[axis] : bmin[axis] - 1;
    if (any(lessThan(nc, ivec3(0))) || any(greaterThanEqual(nc, uDims)))
        return false;
    cell = nc;
    tNext = nextBoundaryT(cell, o, invD, stepv);
    return true;
}

// One DDA step to the next cell along the ray; false when it leaves the grid.
bool stepCell(ivec3 stepv, vec3 tDelta, inout ivec3 cell, inout vec3 tNext)
{
    if (tNext.x <= tNext.y && tNext.x <= tNext.z) {
        cell.x += stepv.x;
        tNext.x += tDelta.x;
    } else if (tNext.y <= tNext.z) {
        cell.y += stepv.y;
        tNext.y += tDelta.y;
    } else {
        cell.z += stepv.z;
        tNext.z += tDelta.z;
    }
    return !(any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, uDims)));
}

// Traverses [tStart, tEnd] of the grid-space ray o + t d (t = world distance).
void traceExact(vec3 o, vec3 d, float tStart, float tEnd)
{
    ivec3 stepv = ivec3(sign(d));
    vec3 invD;
    for (int a = 0; a < 3; ++a)
        invD[a] = d[a] != 0.0 ? 1.0 / d[a] : POLYISO_T_NEVER;
    vec3 tDelta = abs(invD);
    float t = tStart;
    ivec3 cell = clamp(ivec3(floor(o + t * d)), ivec3(0), uDims - 1);
    vec3 tNext = nextBoundaryT(cell, o, invD, stepv);
    ivec3 lastBrick = ivec3(-1);
#if POLYISO_SPARSE
    ivec3 lastSub = ivec3(-1);
#endif
    // A DDA visits at most sum(dims) + 3 cells (core CellDDA); each brick skip replaces visits.
    int budget = 2 * (uDims.x + uDims.y + uDims.z) + 8;
    // Two nested loops ("while-while"): the inner one walks cells and skips bricks until the
    // cell in hand may hold an isovalue, the outer one then does that cell's heavy part. llvmpipe
    // runs a SIMD group's lanes in lockstep and a masked branch costs whenever any lane takes it:
    // with one loop the heavy part ran at every step where some lane had a candidate, so lanes
    // whose candidates came at different steps paid for each other's; now the lanes meet at their
    // next candidates and the heavy part runs once for all of them.
    int it = 0;
    while (it < budget) {
        bool pending = false;
        float tOut = t;
        vec2 r = vec2(0.0);
        for (; it < budget; ++it) {
#if POLYISO_USE_PYRAMID || POLYISO_SPARSE
#if POLYISO_SPARSE
            ivec3 brick = brickOf(0, cell);
#else
            ivec3 brick = brickOf(uBaseLevel, cell);
#endif
            if (brick != lastBrick) {
#if POLYISO_USE_PYRAMID
#if POLYISO_SPARSE
                const int base = 0;
#else
                int base = uBaseLevel;
#endif
                if (!brickActive(base, cell)) {
                    int level = base;
                    while (level + 1 < uLevelCount && !brickActive(level + 1, cell))
                        ++level;
                    int bs = uLevelBrick[level];
                    ivec3 bmin = brickOf(level, cell) * bs;
                    if (!exitBox(bmin, min(bmin + bs, uDims), o, d, invD, stepv, tEnd, t, cell, tNext)) {
                        it = budget;
                        break;
                    }
                    lastBrick = ivec3(-1);
                    continue;
                }
#endif
#if POLYISO_SPARSE
                // Level 0 of the sparse pyramid is the grid's bricks: one slot lookup per brick.
                // (Without the pyramid an empty brick's NaN value rejects its cells.)
                gBrick = sparseBrick(brick);
                lastSub = ivec3(-1);
#endif
                lastBrick = brick;
            }
#endif
#if POLYISO_SPARSE && POLYISO_USE_CELL_BOUNDS == 1
            // Inside a stored brick: sub-bricks of 2^uSubBrickLevel cells, skipped by their range
            // (mip level uSubBrickLevel of the slot's cell ranges), as the dense pyramid's bricks.
            if (uSubBrickLevel > 0 && gBrick.slot >= 0) {
                ivec3 sub = cell >> uSubBrickLevel;
                if (sub != lastSub) {
                    ivec3 texel = (gBrick.slotPos * uSparseBrick + cell - gBrick.brick * uSparseBrick) >> uSubBrickLevel;
                    POLYISO_COUNT(POLYISO_COUNTER_PYRAMID, 1);
                    if (!isoInRange(texelFetch(uCellRange, texel, uSubBrickLevel).rg)) {
                        ivec3 smin = sub << uSubBrickLevel;
                        if (!exitBox(smin, min(smin + (1 << uSubBrickLevel), uDims), o, d, invD, stepv, tEnd, t, cell, tNext)) {
                            it = budget;
                            break;
                        }
                        continue;
                    }
                    lastSub = sub;
                }
            }
#endif
            tOut = max(t, min(min(tNext.x, tNext.y), min(tNext.z, tEnd)));
            if (tOut > t && cellCandidate(cell, r)) {
                pending = true;
                break;
            }
            t = tOut;
            if (t >= tEnd || !stepCell(stepv, tDelta, cell, tNext)) {
                it = budget;
                break;
            }
        }
        if (!pending)
            break;
        ++it;
        processCell(cell, o, d, t, tOut, r);
        if (gDone)
            break;
        t = tOut;
        if (t >= tEnd || !stepCell(stepv, tDelta, cell, tNext))
            break;
    }
}

#endif // POLYISO_TRAVERSE_GLSL
