// mesh.vert -- a mesh without skinning: the static model of the thesis's speed comparison
// (thesis section 4.3) and unbound meshes in their rest pose.
#version 330 core

uniform mat4 m_proj;
uniform mat4 m_view;
uniform vec4 color;

in vec3 in_position;
in vec3 in_normal;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;

void main()
{
    v_position = in_position;
    v_normal = in_normal;
    v_color = color;
    gl_Position = m_proj * m_view * vec4(in_position, 1.0);
}
