// skinning_palette.glsl -- linear blend skinning in the matrix palette form every engine and
// file format uses (glTF: jointMatrix = global(joint) * inverseBind). Include file: no #version.
// The same blend as the numpy skinlab.core.skinning.skin_palette; shared by skin.vert (drawing)
// and skin_feedback.vert (transform feedback), in the place of skinning.glsl. The bone texture and
// the blend itself are palette.glsl's; morph targets (morph.glsl) move the rest vertex first.

#include "palette.glsl"
#include "morph.glsl"

// The vertex inputs of this method and its entry point for skin.vert and skin_feedback.vert
// (skinlab.render.methods).
in vec3 in_position;  // rest (bind pose) position, world space
in vec3 in_normal;    // rest normal

void skinAttributes(ivec4 bones, vec4 weights, out vec3 position, out vec3 normal)
{
    vec3 restPosition = in_position, restNormal = in_normal;
    morphVertex(gl_VertexID, restPosition, restNormal);  // morph targets first, then the bones
    skinVertexPalette(restPosition, restNormal, bones, weights, position, normal);
}
