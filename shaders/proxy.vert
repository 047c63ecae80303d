// Start-distance pass (Exact mode): per candidate box (bricks of the bounds pyramid whose range
// holds an isovalue, merged into boxes and inflated by their margin on the CPU) its window
// rectangle as two triangles; proxy.frag intersects each covered pixel's ray with the box and MIN
// blending keeps the nearest entry, where the ray caster then starts its traversal.
// Per box: its window rectangle x0, y0, x1, y1 in frame pixels (texel 3i), lo.xyz, hi.xyz (grid
// space). The target has one texel per uScale x uScale pixels.
uniform samplerBuffer uProxyBoxes;
uniform vec2 uViewSize; // the frame's size in pixels
uniform int uScale;     // pixels per start texel (each way)
flat out vec3 vLoGS;
flat out vec3 vHiGS;

void main()
{
    int box = gl_VertexID / 6, k = gl_VertexID - 6 * (gl_VertexID / 6);
    const ivec2 corner[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(1, 1), ivec2(0, 0), ivec2(1, 1), ivec2(0, 1));
    vec4 r = texelFetch(uProxyBoxes, 3 * box);
    vec2 w = vec2(corner[k].x != 0 ? r.z : r.x, corner[k].y != 0 ? r.w : r.y);
    vLoGS = texelFetch(uProxyBoxes, 3 * box + 1).xyz;
    vHiGS = texelFetch(uProxyBoxes, 3 * box + 2).xyz;
    vec2 targetSize = floor((uViewSize + float(uScale - 1)) / float(uScale));
    gl_Position = vec4(2.0 * (w / float(uScale)) / targetSize - 1.0, 0.0, 1.0);
}
