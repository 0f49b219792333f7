// skin_feedback.vert -- the thesis's skinning (thesis sections 3.4, 3.5.2) run
// with transform feedback: the skinned positions and normals are captured and read back, so
// skinlab.Renderer.skin_on_gpu can be compared with the numpy skinlab.skin. The skinning is
// skinning.glsl or the method's file in its place, as in skin.vert.
#version 330 core

#include "quaternion.glsl"
#include "skinning.glsl"

in ivec4 in_bones;
in vec4 in_weights;

out vec3 out_position;
out vec3 out_normal;

void main()
{
    skinAttributes(in_bones, in_weights, out_position, out_normal);
}
