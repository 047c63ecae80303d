// Front-to-back compositing of surface hits and slices along one ray, in hit order, with early
// termination when the accumulated opacity saturates.
#ifndef POLYISO_COMPOSITE_GLSL
#define POLYISO_COMPOSITE_GLSL

#include "options.glsl"
#include "bspline.glsl"
#include "shade.glsl"

// Surfaces: index 0..uSurfaceCount-1; rgb = colour, a = opacity (1 = the opaque isosurface).
#define POLYISO_MAX_SURFACES (POLYISO_MAX_TRANSPARENT + 1)
uniform int uSurfaceCount;
uniform float uSurfaceIso[POLYISO_MAX_SURFACES];
uniform vec4 uSurfaceColor[POLYISO_MAX_SURFACES];

// Slices: plane n.s = w in grid space (xyz = n, w), value window, colour-map row, opacity.
uniform int uSliceCount;
uniform vec4 uSlicePlaneGS[POLYISO_MAX_SLICES];
uniform vec2 uSliceWindow[POLYISO_MAX_SLICES];
uniform int uSliceMap[POLYISO_MAX_SLICES];
uniform float uSliceOpacity[POLYISO_MAX_SLICES];
uniform sampler2D uColorMaps; // one colour map per row, linear filtering along x

vec3 gAccum = vec3(0.0);   // premultiplied colour
float gAlpha = 0.0;
bool gDone = false;
float gOpaqueT = -1.0;     // t of the opaque hit (< 0: none)
float gLastHitT[POLYISO_MAX_SURFACES];

float gSliceT[POLYISO_MAX_SLICES]; // sorted slice crossings within the ray's range
int gSliceId[POLYISO_MAX_SLICES];
int gSliceN = 0;
int gSliceNext = 0;
vec3 gRayO;   // grid-space ray of this pixel
vec3 gRayD;
vec3 gRayDirWS;

void compositeRgba(vec3 c, float a)
{
    gAccum += (1.0 - gAlpha) * a * c;
    gAlpha += (1.0 - gAlpha) * a;
    if (gAlpha >= POLYISO_OPACITY_SATURATION)
        gDone = true;
}

bool isoInRange(vec2 r)
{
    for (int s = 0; s < uSurfaceCount; ++s)
        if (r.x <= uSurfaceIso[s] && uSurfaceIso[s] <= r.y)
            return true;
    return false;
}

void initComposite(vec3 o, vec3 d, vec3 dirWS, float tStart, float tEnd)
{
    gRayO = o;
    gRayD = d;
    gRayDirWS = dirWS;
    for (int s = 0; s < POLYISO_MAX_SURFACES; ++s)
        gLastHitT[s] = -POLYISO_FLT_BIG; // no hit yet
    gSliceN = 0;
    for (int i = 0; i < uSliceCount; ++i) {
        float den = dot(uSlicePlaneGS[i].xyz, d);
        if (den == 0.0)
            continue;
        float t = (uSlicePlaneGS[i].w - dot(uSlicePlaneGS[i].xyz, o)) / den;
        if (!(t >= tStart && t <= tEnd))
            continue;
        // insertion sort by t
        int j = gSliceN;
        while (j > 0 && gSliceT[j - 1] > t) {
            gSliceT[j] = gSliceT[j - 1];
            gSliceId[j] = gSliceId[j - 1];
            --j;
        }
        gSliceT[j] = t;
        gSliceId[j] = i;
        ++gSliceN;
    }
    gSliceNext = 0;
}

// Composites every slice crossing with t < tUpTo that is not composited yet.
void flushSlices(float tUpTo)
{
    while (!gDone && gSliceNext < gSliceN && gSliceT[gSliceNext] < tUpTo) {
        int i = gSliceId[gSliceNext];
        float t = gSliceT[gSliceNext];
        ++gSliceNext;
        float g;
        if (!evalPointGS(gRayO + t * gRayD, g))
            continue; // an empty brick of a sparse grid: no slice there
        vec2 win = uSliceWindow[i];
        // An empty window maps every value to the middle of the colour map.
        float v = win.y > win.x ? clamp((g - win.x) / (win.y - win.x), 0.0, 1.0) : 0.5;
        vec2 size = vec2(textureSize(uColorMaps, 0));
        vec2 tc = vec2((v * (size.x - 1.0) + 0.5) / size.x, (float(uSliceMap[i]) + 0.5) / size.y);
        compositeRgba(texture(uColorMaps, tc).rgb, uSliceOpacity[i]);
    }
}

// Composites a hit of surface s at ray parameter t with world-space gradient gradWS.
void compositeSurface(int s, float t, vec3 gradWS)
{
    flushSlices(t);
    if (gDone)
        return;
    vec4 sc = uSurfaceColor[s];
    compositeRgba(shadeBlinnPhong(sc.rgb, gradWS, gRayDirWS), sc.a);
    gLastHitT[s] = t;
    if (sc.a >= 1.0) {
        if (gOpaqueT < 0.0)
            gOpaqueT = t;
        gDone = true;
    }
}

#endif // POLYISO_COMPOSITE_GLSL
