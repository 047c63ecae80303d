// Two-sided Blinn–Phong with the analytic normal (GLSL twin of core shadeBlinnPhong).
#ifndef POLYISO_SHADE_GLSL
#define POLYISO_SHADE_GLSL

uniform vec3 uLightWS;   // unit vector towards the light, world space (from the view-space light)
uniform float uAmbient;
uniform float uDiffuse;
uniform float uSpecular;
uniform float uShininess;

// base: surface colour; gradWS: world-space gradient (any length); viewDirWS: unit ray direction.
vec3 shadeBlinnPhong(vec3 base, vec3 gradWS, vec3 viewDirWS)
{
    vec3 V = -viewDirWS;
    float len = length(gradWS);
    vec3 N = len > 0.0 ? gradWS / len : V;
    if (dot(N, V) < 0.0)
        N = -N; // two-sided
    float diff = max(dot(N, uLightWS), 0.0);
    vec3 H = normalize(uLightWS + V);
    float spec = diff > 0.0 ? pow(max(dot(N, H), 0.0), uShininess) : 0.0;
    return clamp(base * (uAmbient + uDiffuse * diff) + vec3(uSpecular * spec), 0.0, 1.0);
}

#endif // POLYISO_SHADE_GLSL
