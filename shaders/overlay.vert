// overlay.vert -- world-space overlays: the skeleton's bones (octahedra or lines, thesis
// sections 3.1 and 3.3, Figs. 5-6), joint markers and coordinate axes, drawn as instances of
// unit meshes (skinlab.render.overlay): each instance moves, rotates and scales its unit mesh
// and tints it. `overlayDepth` < 1 squeezes the depth into the front of the depth range, so the
// overlay shows through the mesh while its own parts still hide each other correctly.
#version 330 core

#include "quaternion.glsl"

uniform mat4 m_proj;
uniform mat4 m_view;
uniform float overlayDepth;

// per vertex of the unit mesh
in vec3 in_position;
in vec3 in_normal;
in vec4 in_color;
// per instance
in vec3 in_offset;
in vec4 in_rotation;   // unit quaternion, scalar part first
in float in_scale;
in vec4 in_tint;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    v_position = in_offset + rotateVector(in_scale * in_position, in_rotation);
    v_normal = rotateVector(in_normal, in_rotation);
    v_color = in_color * in_tint;
    gl_Position = m_proj * m_view * vec4(v_position, 1.0);
    gl_Position.z = mix(-gl_Position.w, gl_Position.z, overlayDepth);
}
