// skin_compute.comp -- pre-skinning with a compute shader (OpenGL 4.3): every vertex skinned once
// into a buffer that any number of draws then read as a plain mesh (mesh.vert), where the vertex
// shader path (skin.vert) skins again in every draw. Engines do this when one skinned mesh is drawn
// several times in a frame (views, shadow passes) or when later passes need the skinned vertices.
// The blend is the matrix palette's (palette.glsl), so the result equals skinlab.skin(method="palette").
#version 430 core

#include "palette.glsl"

layout(local_size_x = 64) in;  // one invocation per vertex, 64 per work group

// The palette method's vertex data (skinlab.render.methods.rest_vertex_data), 14 floats per vertex:
// rest position (3), rest normal (3), 4 bone indices (int32 bits), 4 weights.
layout(std430, binding = 0) readonly buffer RestVertices { float rest[]; };
// Out: 6 floats per vertex, skinned position then normal: mesh.vert's "3f 3f" layout.
layout(std430, binding = 1) writeonly buffer SkinnedVertices { float skinned[]; };

uniform int vertexCount;

vec3 restVec3(int v, int k) { return vec3(rest[14 * v + k], rest[14 * v + k + 1], rest[14 * v + k + 2]); }

void main()
{
    int v = int(gl_GlobalInvocationID.x);
    if (v >= vertexCount) {
        return;  // the last work group runs past the end
    }
    ivec4 bones = ivec4(floatBitsToInt(rest[14 * v + 6]), floatBitsToInt(rest[14 * v + 7]),
                        floatBitsToInt(rest[14 * v + 8]), floatBitsToInt(rest[14 * v + 9]));
    vec4 weights = vec4(rest[14 * v + 10], rest[14 * v + 11], rest[14 * v + 12], rest[14 * v + 13]);
    vec3 position, normal;
    skinVertexPalette(restVec3(v, 0), restVec3(v, 3), bones, weights, position, normal);
    for (int k = 0; k < 3; ++k) {
        skinned[6 * v + k] = position[k];
        skinned[6 * v + 3 + k] = normal[k];
    }
}
