// Start-distance pass: the ray parameter (world distance along the unit ray) of this point of a
// candidate brick's inflated box, less the margin that covers interpolation error.
uniform vec3 uEyeWS;
uniform vec3 uForwardWS;
uniform int uOrtho;     // 1: rays along uForwardWS from the eye's plane; 0: rays from uEyeWS
uniform float uMarginT; // subtracted from t

in vec3 vPosWS;
layout(location = 0) out float fragStartT;

void main()
{
    vec3 v = vPosWS - uEyeWS;
    float t = uOrtho != 0 ? dot(v, uForwardWS) : length(v);
    fragStartT = max(0.0, t - uMarginT);
}
