// skinning.glsl -- linear blend skinning with quaternions, the core of the thesis's vertex
// shader (thesis sections 3.4 and 3.5.2). Include file: no #version.
// Shared by skin.vert (drawing) and skin_feedback.vert (transform feedback), so the image and
// skinlab.Renderer.skin_on_gpu come from the same code.
// MAX_BONES is defined by the loader from skinlab.render.uniforms.MAX_BONES.

#include "quaternion.glsl"

uniform vec4 boneRotation[MAX_BONES];  // world orientation q of every bone, scalar first
uniform vec3 bonePosition[MAX_BONES];  // world position t of every bone's head (its begin)

// One vertex: column i of `positions` / `normals` is the vertex position / normal in the
// frame of bone `bones[i]`, stored at binding time; `weights` sum to 1.
//   p = sum_i (rotate(p_i, q_i) + t_i) w_i        n = normalize(sum_i rotate(n_i, q_i) w_i)
void skinVertex(mat4x3 positions, mat4x3 normals, ivec4 bones, vec4 weights,
                out vec3 position, out vec3 normal)
{
    position = vec3(0.0);
    normal = vec3(0.0);
    for (int i = 0; i < 4; ++i) {
        vec4 q = boneRotation[bones[i]];
        position += (rotateVector(positions[i], q) + bonePosition[bones[i]]) * weights[i];
        normal += rotateVector(normals[i], q) * weights[i];
    }
    normal = normalize(normal);
}

// The vertex inputs of this method and the entry point every skinning method's file defines
// (skinlab.render.methods): skin.vert and skin_feedback.vert call skinAttributes, and include
// this file unless the renderer puts another method's file in its place.
in mat4x3 in_positions;  // p_0 .. p_3, one per column
in mat4x3 in_normals;    // n_0 .. n_3

void skinAttributes(ivec4 bones, vec4 weights, out vec3 position, out vec3 normal)
{
    skinVertex(in_positions, in_normals, bones, weights, position, normal);
}
