// skin_feedback.vert -- the thesis's skinning (thesis sections 3.4, 3.5.2) run
// with transform feedback: the skinned positions and normals are captured and read back, so
// skinlab.Renderer.skin_on_gpu can be compared with the numpy skinlab.skin. With SKINNING_DQS
// defined it runs the dual quaternion skinning of skinning_dqs.glsl, with SKINNING_PALETTE the
// matrix palette of skinning_palette.glsl, as skin.vert does.
#version 330 core

// quaternion.glsl first: the loader includes a file once, so it must not first appear inside
// one #ifdef branch. Only the chosen method's skinning file is compiled.
#include "quaternion.glsl"
#if defined(SKINNING_DQS)
#include "skinning_dqs.glsl"
#elif defined(SKINNING_PALETTE)
#include "skinning_palette.glsl"
#else
#include "skinning.glsl"
#endif

#if defined(SKINNING_DQS) || defined(SKINNING_PALETTE)
in vec3 in_position;
in vec3 in_normal;
#else
in mat4x3 in_positions;
in mat4x3 in_normals;
#endif
in ivec4 in_bones;
in vec4 in_weights;

out vec3 out_position;
out vec3 out_normal;

void main()
{
#if defined(SKINNING_DQS)
    skinVertexDqs(in_position, in_normal, in_bones, in_weights, out_position, out_normal);
#elif defined(SKINNING_PALETTE)
    skinVertexPalette(in_position, in_normal, in_bones, in_weights, out_position, out_normal);
#else
    skinVertex(in_positions, in_normals, in_bones, in_weights, out_position, out_normal);
#endif
}
