// skin_feedback.vert -- the thesis's skinning (sections 3.4, 3.5.2; digest section 7) run
// with transform feedback: the skinned positions and normals are captured and read back, so
// skinlab.Renderer.skin_on_gpu can be compared with the numpy skinlab.skin.
#version 330 core

#include "skinning.glsl"

in mat4x3 in_positions;
in mat4x3 in_normals;
in ivec4 in_bones;
in vec4 in_weights;

out vec3 out_position;
out vec3 out_normal;

void main()
{
    skinVertex(in_positions, in_normals, in_bones, in_weights, out_position, out_normal);
}
