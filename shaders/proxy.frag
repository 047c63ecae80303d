// Start-distance pass: where the ray through the centre of this texel's uScale x uScale pixels (the
// rays of raycast.frag, the same uniforms and arithmetic) enters the box, less the margin; no
// output where it misses the box.
uniform vec2 uViewSize;
uniform int uScale;
uniform vec3 uOrigin0GS;
uniform vec3 uOriginDxGS;
uniform vec3 uOriginDyGS;
uniform vec3 uDir0WS;
uniform vec3 uDirDxWS;
uniform vec3 uDirDyWS;
uniform vec3 uInvCellSizeWS;
uniform float uMarginT; // subtracted from t: float slack

flat in vec3 vLoGS;
flat in vec3 vHiGS;
layout(location = 0) out float fragStartT;

void main()
{
    vec2 pix = (gl_FragCoord.xy - 0.5) * float(uScale) + 0.5 * float(uScale - 1);
    float px = pix.x;
    float py = uViewSize.y - 1.0 - pix.y;
    vec3 o = uOrigin0GS + px * uOriginDxGS + py * uOriginDyGS;
    vec3 d = normalize(uDir0WS + px * uDirDxWS + py * uDirDyWS) * uInvCellSizeWS;
    float t0 = 0.0, t1 = 3.0e38;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < vLoGS[a] || o[a] > vHiGS[a])
                discard;
            continue;
        }
        float inv = 1.0 / d[a];
        float ta = (vLoGS[a] - o[a]) * inv, tb = (vHiGS[a] - o[a]) * inv;
        t0 = max(t0, min(ta, tb));
        t1 = min(t1, max(ta, tb));
    }
    if (t1 < t0)
        discard;
    fragStartT = max(0.0, t0 - uMarginT);
}
