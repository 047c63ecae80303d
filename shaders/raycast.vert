// Full-screen triangle from gl_VertexID (no vertex buffers; a VAO is still bound in core profile).
out vec2 vNdc;

void main()
{
    const vec2 corners[3] = vec2[3](vec2(-1.0, -1.0), vec2(3.0, -1.0), vec2(-1.0, 3.0));
    vNdc = corners[gl_VertexID];
    gl_Position = vec4(vNdc, 0.0, 1.0);
}
