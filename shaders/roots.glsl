// The spline along one cell segment as a degree-6 Bernstein polynomial, and first-root isolation
// by subdivision + safeguarded Newton (GLSL twin of widget/core/roots.cpp, in float).
#ifndef POLYISO_ROOTS_GLSL
#define POLYISO_ROOTS_GLSL

#include "options.glsl"
#include "bspline.glsl"

// Degree-2 Bernstein coefficients (on tau in [0,1]) of the three weights along u = a + b tau:
// q0 = w(a), q1 = w(a) + b w'(a)/2, q2 = w(a+b). Returned as rows: m[k] = weight k.
void axisWeightsBernstein(float a, float b, out vec3 m[3])
{
    vec3 w0 = bsplineWeights(a), w1 = bsplineWeights(a + b), d0 = bsplineWeightDerivs(a);
    for (int k = 0; k < 3; ++k)
        m[k] = vec3(w0[k], w0[k] + 0.5 * b * d0[k], w1[k]);
}

// Bernstein coefficients bz[0..6] of g(u(tau)), u from uIn (tau = 0) to uOut (tau = 1), local
// coordinates of the cell whose 27 coefficients are c.
void rayCellBernstein(float c[27], vec3 uIn, vec3 uOut, out float bz[7])
{
    vec3 px[3], py[3], pz[3];
    axisWeightsBernstein(uIn.x, uOut.x - uIn.x, px);
    axisWeightsBernstein(uIn.y, uOut.y - uIn.y, py);
    axisWeightsBernstein(uIn.z, uOut.z - uIn.z, pz);
    // The product of Bernstein polynomials of degrees m and n has the weights
    // C(m,i)C(n,j)/C(m+n,i+j); with each axis' coefficients scaled by C(2,i) = (1, 2, 1) the
    // numerators are in the factors, the C(4, .) of the y product cancels against the numerator
    // of the z product, and only 1 / C(6, s) is left, once per coefficient at the end.
    const vec3 binom2 = vec3(1.0, 2.0, 1.0);
    for (int a = 0; a < 3; ++a) {
        px[a] *= binom2;
        py[a] *= binom2;
        pz[a] *= binom2;
    }
    for (int i = 0; i < 7; ++i)
        bz[i] = 0.0;
    for (int k = 0; k < 3; ++k) {
        float r[5] = float[5](0.0, 0.0, 0.0, 0.0, 0.0);
        for (int j = 0; j < 3; ++j) {
            int row = 3 * j + 9 * k;
            vec3 q = c[row] * px[0] + c[row + 1] * px[1] + c[row + 2] * px[2];
            for (int i1 = 0; i1 < 3; ++i1)
                for (int i2 = 0; i2 < 3; ++i2)
                    r[i1 + i2] += q[i1] * py[j][i2];
        }
        for (int i1 = 0; i1 < 5; ++i1)
            for (int i2 = 0; i2 < 3; ++i2)
                bz[i1 + i2] += r[i1] * pz[k][i2];
    }
    const float invBinom6[7] = float[7](1.0, 1.0 / 6.0, 1.0 / 15.0, 1.0 / 20.0, 1.0 / 15.0, 1.0 / 6.0, 1.0);
    for (int i = 0; i < 7; ++i)
        bz[i] *= invBinom6[i];
}

// Coefficients on [t, 1] (in place).
void bernsteinRight(inout float b[7], float t)
{
    for (int r = 1; r <= 6; ++r)
        for (int i = 0; i <= 6 - r; ++i)
            b[i] = mix(b[i], b[i + 1], t);
}
// Coefficients on [0, s] (in place): left[r] is the first entry of de Casteljau row r.
void bernsteinLeft(inout float b[7], float s)
{
    float w[7] = b;
    for (int r = 1; r <= 6; ++r) {
        for (int i = 0; i <= 6 - r; ++i)
            w[i] = mix(w[i], w[i + 1], s);
        b[r] = w[0];
    }
}

// (Parameters are never modified in place: work on explicit local copies.)
float evalBernstein6(float b[7], float tau)
{
    float w[7] = b;
    for (int r = 1; r <= 6; ++r)
        for (int i = 0; i <= 6 - r; ++i)
            w[i] = mix(w[i], w[i + 1], tau);
    return w[0];
}

void evalBernsteinWithDerivative(float b[7], float x, out float p, out float dp)
{
    float w[7] = b;
    for (int r = 1; r < 6; ++r)
        for (int i = 0; i <= 6 - r; ++i)
            w[i] = mix(w[i], w[i + 1], x);
    dp = 6.0 * (w[1] - w[0]);
    p = mix(w[0], w[1], x);
}

// One simple root in (0,1) with b[0], b[6] of opposite signs: safeguarded Newton.
float polishSimpleRoot(float b[7])
{
    float a = 0.0, c = 1.0;
    float pa = b[0];
    float x = b[0] / (b[0] - b[6]);
    if (!(x > 0.0 && x < 1.0))
        x = 0.5;
    for (int it = 0; it < POLYISO_ROOT_POLISH_STEPS; ++it) {
        POLYISO_COUNT(POLYISO_COUNTER_ROOT_ITERS, 1);
        float p, dp;
        evalBernsteinWithDerivative(b, x, p, dp);
        if (p == 0.0)
            return x;
        if ((p > 0.0) == (pa > 0.0)) {
            a = x;
            pa = p;
        } else {
            c = x;
        }
        if (c - a <= POLYISO_ROOT_POLISH_TOL)
            break;
        float xn = dp != 0.0 ? x - p / dp : 0.5 * (a + c);
        if (!(xn > a && xn < c))
            xn = 0.5 * (a + c);
        if (abs(xn - x) <= 0.25 * POLYISO_ROOT_POLISH_TOL) {
            x = xn;
            break;
        }
        x = xn;
    }
    return clamp(x, a, c);
}

int signVariations(float b[7])
{
    int changes = 0;
    float prev = 0.0;
    for (int i = 0; i <= 6; ++i) {
        if (b[i] == 0.0)
            continue;
        if (prev != 0.0 && (b[i] > 0.0) != (prev > 0.0))
            ++changes;
        prev = b[i];
    }
    return changes;
}

// First tau in [lo, 1] with p(tau) = 0 (p given by b on [0,1]); negative if there is none.
// Depth-first over dyadic sub-intervals of [lo, 1], left first, without a stack: node (L, idx)
// covers [idx 2^-L, (idx+1) 2^-L] and its coefficients are recomputed from the parent segment.
// `closest`: the smallest distance from 0 of the hull of a rejected node; when there is no root,
// every node of [lo, 1] was rejected, so |p| >= closest there (POLYISO_FLT_BIG if none was).
float firstRootBernstein6(float b[7], float lo, out float closest)
{
    closest = POLYISO_FLT_BIG;
    float seg[7] = b;
    if (lo > 0.0)
        bernsteinRight(seg, lo);
    int level = 0;
    int idx = 0;
    for (int node = 0; node < POLYISO_ROOT_MAX_NODES; ++node) {
        POLYISO_COUNT(POLYISO_COUNTER_ROOT_ITERS, 1);
        float w = exp2(-float(level));
        float a = float(idx) * w;
        float q[7] = seg;
        if (level > 0) {
            bernsteinRight(q, a);
            bernsteinLeft(q, w / (1.0 - a));
        }
        float mn = q[0], mx = q[0];
        for (int i = 1; i <= 6; ++i) {
            mn = min(mn, q[i]);
            mx = max(mx, q[i]);
        }
        bool reject = mn > 0.0 || mx < 0.0 || isnan(mn) || isnan(mx);
        if (!reject) {
            if (q[0] == 0.0)
                return lo + (1.0 - lo) * a;
            int changes = signVariations(q);
            if (q[6] == 0.0 && changes == 0)
                return lo + (1.0 - lo) * (a + w);
            if (changes == 1 && (q[0] > 0.0) != (q[6] > 0.0))
                return lo + (1.0 - lo) * (a + w * polishSimpleRoot(q));
            if (level >= POLYISO_ROOT_MAX_DEPTH)
                return lo + (1.0 - lo) * a; // tangency resolved to 2^-depth: the contact point
            ++level; // descend into the left child
            idx *= 2;
            continue;
        }
        if (!isnan(mn) && !isnan(mx))
            closest = min(closest, mn > 0.0 ? mn : -mx);
        // Rejected: go to the next node to the right (the sibling, or an ancestor's sibling).
        while ((idx & 1) == 1) {
            idx >>= 1;
            --level;
        }
        if (level == 0)
            return -1.0;
        ++idx;
    }
    // Node budget exhausted without a decision: report the current node's start (conservative).
    return lo + (1.0 - lo) * float(idx) * exp2(-float(level));
}

float firstRootBernstein6(float b[7], float lo)
{
    float closest;
    return firstRootBernstein6(b, lo, closest);
}

#endif // POLYISO_ROOTS_GLSL
