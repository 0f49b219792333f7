// crowd.vert -- an instanced crowd: one draw call for N characters, each in its own pose. The bone
// texture holds N palettes one after another (instance k's bone i in row k * boneCount + i; its
// place in the crowd is baked into its palette), and gl_InstanceID picks the instance's rows.
// Colours and lighting as mesh.vert's plain surface.
#version 330 core

#include "palette.glsl"

uniform mat4 m_proj;
uniform mat4 m_view;
uniform vec4 color;
uniform int boneCount;

in vec3 in_position;
in vec3 in_normal;
in ivec4 in_bones;
in vec4 in_weights;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    ivec4 rows = in_bones + ivec4(gl_InstanceID * boneCount);
    skinVertexPalette(in_position, in_normal, rows, in_weights, v_position, v_normal);
    v_color = color;
    gl_Position = m_proj * m_view * vec4(v_position, 1.0);
}
