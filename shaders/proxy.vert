// Start-distance pass (Exact mode): one instanced cube per candidate brick (a brick of the
// bounds pyramid whose range holds an isovalue), each inflated by its margin on the CPU. The
// fragment shader writes the ray parameter of the face it rasterises; MIN blending keeps the
// nearest, where the ray caster then starts its traversal.
uniform samplerBuffer uProxyBoxes; // per box: lo.xyz (texel 2i), hi.xyz (texel 2i + 1), world space
uniform mat4 uViewProj;
out vec3 vPosWS;

void main()
{
    // 36 vertices: 6 faces x 2 triangles, counter-clockwise seen from outside.
    const int idx[36] = int[36](0, 2, 1, 1, 2, 3,  4, 5, 6, 5, 7, 6,  0, 1, 4, 1, 5, 4,
                                2, 6, 3, 3, 6, 7,  0, 4, 2, 2, 4, 6,  1, 3, 5, 3, 7, 5);
    int c = idx[gl_VertexID];
    vec3 lo = texelFetch(uProxyBoxes, 2 * gl_InstanceID).xyz;
    vec3 hi = texelFetch(uProxyBoxes, 2 * gl_InstanceID + 1).xyz;
    vec3 p = vec3((c & 1) != 0 ? hi.x : lo.x, (c & 2) != 0 ? hi.y : lo.y, (c & 4) != 0 ? hi.z : lo.z);
    vPosWS = p;
    gl_Position = uViewProj * vec4(p, 1.0);
}
