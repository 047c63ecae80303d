// The ray caster: one ray per pixel (the rays of core Camera::rayForPixel), an opaque isosurface,
// transparent isosurfaces and slices composited front to back in one traversal, a clip box,
// per-pixel hit depth and gl_FragDepth of the first opaque hit.
#include "options.glsl"
#include "bspline.glsl"
#include "composite.glsl"
#if POLYISO_MODE == 0
#include "traverse.glsl"
#else
#include "paper.glsl"
#endif

// Pixel (px, py) with py = 0 the top row, px/py integer indices: grid-space origin
// uOrigin0GS + px uOriginDxGS + py uOriginDyGS and world direction normalize(uDir0WS + ...).
uniform vec2 uViewOrigin;  // window coordinates of the viewport's lower-left corner
uniform vec2 uViewSize;
uniform vec3 uOrigin0GS;
uniform vec3 uOriginDxGS;
uniform vec3 uOriginDyGS;
uniform vec3 uDir0WS;
uniform vec3 uDirDxWS;
uniform vec3 uDirDyWS;
uniform mat4 uViewProj;    // world -> clip, for gl_FragDepth
uniform vec3 uBackground;
// Exact mode: the start pass (startpass.cpp, proxy.vert/.frag) rasterised the candidate bricks
// (those whose range holds an isovalue), merged into boxes and inflated: uStartT holds per block
// of pixels a ray parameter at or before every block ray's first candidate brick, 3e38 where no
// ray of the block meets one.
// uUseStartT: 0 = no start pass; s > 0: one uStartT texel per s x s pixels.
uniform int uUseStartT;
uniform sampler2D uStartT;

in vec2 vNdc;
layout(location = 0) out vec4 fragColor;
layout(location = 1) out float fragHitDepth;
#if POLYISO_DEBUG_COUNTERS
layout(location = 2) out vec4 fragCounters;
#endif

// Slab test in grid space; zero direction components are handled (inside the slab or a miss).
bool intersectBoxGS(vec3 o, vec3 d, vec3 lo, vec3 hi, out float t0, out float t1)
{
    t0 = 0.0;
    t1 = POLYISO_FLT_BIG;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < lo[a] || o[a] > hi[a])
                return false;
            continue;
        }
        float inv = 1.0 / d[a];
        float ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    return t1 >= t0;
}

void main()
{
    vec2 pix = gl_FragCoord.xy - uViewOrigin - 0.5;
    float px = pix.x;
    float py = uViewSize.y - 1.0 - pix.y;
    vec3 o = uOrigin0GS + px * uOriginDxGS + py * uOriginDyGS;
    vec3 dirWS = normalize(uDir0WS + px * uDirDxWS + py * uDirDyWS);
    vec3 d = dirWS * uInvCellSizeWS;
    float tStart, tEnd;
    bool inside = intersectBoxGS(o, d, uRangeLoGS, uRangeHiGS, tStart, tEnd);
    if (inside) {
        initComposite(o, d, dirWS, tStart, tEnd);
        if (uSurfaceCount > 0) {
#if POLYISO_MODE == 0
            gPixel = vec2(px, py);
            float tSurf = tStart;
            if (uUseStartT > 0)
                tSurf = max(tStart, texelFetch(uStartT, ivec2(gl_FragCoord.xy - uViewOrigin) / uUseStartT, 0).r);
            if (tSurf <= tEnd)
                traceExact(o, d, tSurf, tEnd);
#else
            tracePaper(o, d);
#endif
        }
        flushSlices(POLYISO_FLT_BIG);
    }
    fragColor = vec4(gAccum + (1.0 - gAlpha) * uBackground, 1.0);
    if (gOpaqueT >= 0.0) {
        fragHitDepth = gOpaqueT;
        vec3 pWS = uGridLoWS + (o + gOpaqueT * d) * uCellSizeWS;
        vec4 clip = uViewProj * vec4(pWS, 1.0);
        gl_FragDepth = clamp(0.5 * (clip.z / clip.w) + 0.5, 0.0, 1.0);
    } else {
        fragHitDepth = uintBitsToFloat(0x7f800000u); // +inf: no opaque hit
        gl_FragDepth = 1.0;
    }
#if POLYISO_DEBUG_COUNTERS
    fragCounters = gCounters;
#endif
}
