// PaperMarch mode, kept faithful to the paper as the baseline: per-cell monomial coefficients
// (27 floats per cell, here in local cell coordinates), the ray range from the domain's bounding
// sphere, at most Mmax equal steps, a sign-change test between consecutive samples, 5 bisection
// steps, and the normal from the analytic gradient of the cell's polynomial.
#ifndef POLYISO_PAPER_GLSL
#define POLYISO_PAPER_GLSL

#include "options.glsl"
#include "bspline.glsl"
#include "composite.glsl"

uniform samplerBuffer uMonomials; // R32F, 27 per cell, cell index x fastest
uniform int uMaxSteps;            // Mmax
uniform vec3 uSphereCenterGS;     // bounding sphere of the domain (world radius uSphereRadiusWS)
uniform float uSphereRadiusWS;

int paperCellBase(vec3 s, out vec3 u)
{
    ivec3 cell = clamp(ivec3(floor(s)), ivec3(0), uDims - 1);
    u = s - vec3(cell);
    return 27 * (cell.x + uDims.x * (cell.y + uDims.y * cell.z));
}

// g at grid point s from the cell's monomials (Horner); valid = inside the domain and clip box.
float paperValue(vec3 s, out bool valid)
{
    valid = all(greaterThanEqual(s, uRangeLoGS)) && all(lessThanEqual(s, uRangeHiGS));
    if (!valid)
        return 0.0;
    vec3 u;
    int base = paperCellBase(s, u);
    float sum = 0.0;
    for (int c = 2; c >= 0; --c) {
        float sy = 0.0;
        for (int b = 2; b >= 0; --b) {
            int r = base + 3 * b + 9 * c;
            float m0 = texelFetch(uMonomials, r).r;
            float m1 = texelFetch(uMonomials, r + 1).r;
            float m2 = texelFetch(uMonomials, r + 2).r;
            sy = sy * u.y + ((m2 * u.x + m1) * u.x + m0);
        }
        sum = sum * u.z + sy;
    }
    return sum;
}

// Analytic gradient (grid space) of the cell's monomial form at s.
vec3 paperGradient(vec3 s)
{
    vec3 u;
    int base = paperCellBase(s, u);
    vec3 g = vec3(0.0);
    for (int c = 0; c < 3; ++c)
        for (int b = 0; b < 3; ++b)
            for (int a = 0; a < 3; ++a) {
                float m = texelFetch(uMonomials, base + a + 3 * b + 9 * c).r;
                float px = a == 0 ? 1.0 : (a == 1 ? u.x : u.x * u.x);
                float py = b == 0 ? 1.0 : (b == 1 ? u.y : u.y * u.y);
                float pz = c == 0 ? 1.0 : (c == 1 ? u.z : u.z * u.z);
                float dx = a == 0 ? 0.0 : (a == 1 ? 1.0 : 2.0 * u.x);
                float dy = b == 0 ? 0.0 : (b == 1 ? 1.0 : 2.0 * u.y);
                float dz = c == 0 ? 0.0 : (c == 1 ? 1.0 : 2.0 * u.z);
                g += m * vec3(dx * py * pz, px * dy * pz, px * py * dz);
            }
    return g;
}

void tracePaper(vec3 o, vec3 d)
{
    // Bounding-sphere range in world units (d is the grid-space image of a unit world direction).
    vec3 ocWS = (o - uSphereCenterGS) * uCellSizeWS;
    vec3 dWS = d * uCellSizeWS;
    float bq = dot(ocWS, dWS);
    float cq = dot(ocWS, ocWS) - uSphereRadiusWS * uSphereRadiusWS;
    float disc = bq * bq - cq;
    if (disc < 0.0)
        return;
    float sq = sqrt(disc);
    float t0 = max(-bq - sq, 0.0);
    float t1 = -bq + sq;
    if (t1 <= t0)
        return;
    int steps = clamp(uMaxSteps, 1, POLYISO_PAPER_MAX_STEPS_LIMIT);
    float dt = (t1 - t0) / float(steps);
    bool prevValid;
    float prevT = t0;
    float prevF = paperValue(o + t0 * d, prevValid);
    for (int i = 1; i <= steps && !gDone; ++i) {
        float t = t0 + float(i) * dt;
        bool valid;
        float f = paperValue(o + t * d, valid);
        if (valid && prevValid) {
            // Sign changes of (g - iso) for each surface; bisect each, composite in order.
            float hitT[POLYISO_MAX_SURFACES];
            for (int s = 0; s < POLYISO_MAX_SURFACES; ++s)
                hitT[s] = -1.0;
            for (int s = 0; s < uSurfaceCount; ++s) {
                float iso = uSurfaceIso[s];
                float fa = prevF - iso, fb = f - iso;
                if (!((fa < 0.0 && fb >= 0.0) || (fa >= 0.0 && fb < 0.0)))
                    continue;
                float a = prevT, b = t;
                for (int k = 0; k < POLYISO_PAPER_BISECTIONS; ++k) {
                    float m = 0.5 * (a + b);
                    bool vm;
                    float fm = paperValue(o + m * d, vm) - iso;
                    if ((fm < 0.0) == (fa < 0.0)) {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                    }
                }
                hitT[s] = 0.5 * (a + b);
            }
            for (int n = 0; n < POLYISO_MAX_SURFACES && !gDone; ++n) {
                int best = -1;
                for (int s = 0; s < uSurfaceCount; ++s)
                    if (hitT[s] >= 0.0 && (best < 0 || hitT[s] < hitT[best]))
                        best = s;
                if (best < 0)
                    break;
                float th = hitT[best];
                hitT[best] = -1.0;
                compositeSurface(best, th, paperGradient(o + th * d) * uInvCellSizeWS);
            }
        }
        prevT = t;
        prevF = f;
        prevValid = valid;
    }
}

#endif // POLYISO_PAPER_GLSL
