// morph.glsl -- morph targets (blend shapes) on the GPU, applied to the rest vertex before skinning
// (glTF's order): p = p_rest + sum_t w_t dp_t, n = normalize(n_rest + sum_t w_t dn_t), the numpy
// skinlab.core.morph.apply_morph. Include file: no #version.
// The offsets sit in one RGBA float texture (skinlab.render.morph.pack_morph_targets): target t's
// offset of vertex v is texel (v % morphWidth, t * morphRows + v / morphWidth), positions in the
// texture's first half and normals in its second (morphNormals = 1 when the targets have them).
// morphCount = 0 (the default) leaves the vertex as it is.

#define MAX_MORPH_TARGETS 32

uniform sampler2D morphOffsets;
uniform int morphCount;
uniform int morphWidth;
uniform int morphRows;
uniform int morphNormals;
uniform float morphWeights[MAX_MORPH_TARGETS];

vec3 morphOffset(int vertex, int part)
{
    vec3 offset = vec3(0.0);
    for (int t = 0; t < morphCount; ++t) {
        ivec2 texel = ivec2(vertex % morphWidth, (part * morphCount + t) * morphRows + vertex / morphWidth);
        offset += morphWeights[t] * texelFetch(morphOffsets, texel, 0).xyz;
    }
    return offset;
}

void morphVertex(int vertex, inout vec3 position, inout vec3 normal)
{
    if (morphCount == 0) {
        return;
    }
    position += morphOffset(vertex, 0);
    if (morphNormals != 0) {
        normal = normalize(normal + morphOffset(vertex, 1));
    }
}
