// overlay.vert -- world-space overlays: the skeleton's bones (octahedra or lines, thesis
// sections 3.1 and 3.3, Figs. 5-6), joint markers and coordinate axes. `overlayDepth` < 1
// squeezes the depth into the front of the depth range, so the overlay shows through the mesh
// while its own parts still hide each other correctly.
#version 330 core

uniform mat4 m_proj;
uniform mat4 m_view;
uniform float overlayDepth;

in vec3 in_position;
in vec3 in_normal;
in vec4 in_color;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    v_position = in_position;
    v_normal = in_normal;
    v_color = in_color;
    gl_Position = m_proj * m_view * vec4(in_position, 1.0);
    gl_Position.z = mix(-gl_Position.w, gl_Position.z, overlayDepth);
}
