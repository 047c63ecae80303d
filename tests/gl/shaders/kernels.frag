// tst_gl_kernels: the ray caster's GLSL functions evaluated on one case per pixel of an N x 1
// target, for comparison with their CPU twins in widget/core (bspline.h, roots.h). Built with
// the renderer's shader builder next to the shaders/ files it includes.
#include "options.glsl"
#include "bspline.glsl"
#include "roots.glsl"

// RGBA32F, one column per case. Rows 0..6: the 27 cell coefficients (x fastest; the 28th float
// unused); row 7: u (local point of the evaluation); rows 8, 9: uIn, uOut (the ray segment of
// rayCellBernstein); rows 10, 11: b[0..6] for firstRootBernstein6; row 12: x = its lower end.
uniform sampler2D uCases;

layout(location = 0) out vec4 oEval;    // evalCell27, gradCell27
layout(location = 1) out vec4 oBounds;  // cellBernsteinRange (x, y), firstRootBernstein6 (z)
layout(location = 2) out vec4 oRayLo;   // rayCellBernstein bz[0..3]
layout(location = 3) out vec4 oRayHi;   // bz[4..6]

vec4 caseRow(int row) { return texelFetch(uCases, ivec2(int(gl_FragCoord.x), row), 0); }

void main()
{
    float c[27];
    for (int i = 0; i < 27; ++i)
        c[i] = caseRow(i / 4)[i % 4];
    vec3 u = caseRow(7).xyz;
    oEval = vec4(evalCell27(c, u), gradCell27(c, u));
    float b[7];
    vec4 b0 = caseRow(10), b1 = caseRow(11);
    b = float[7](b0.x, b0.y, b0.z, b0.w, b1.x, b1.y, b1.z);
    oBounds = vec4(cellBernsteinRange(c), firstRootBernstein6(b, caseRow(12).x), 0.0);
    float bz[7];
    rayCellBernstein(c, caseRow(8).xyz, caseRow(9).xyz, bz);
    oRayLo = vec4(bz[0], bz[1], bz[2], bz[3]);
    oRayHi = vec4(bz[4], bz[5], bz[6], 0.0);
}
