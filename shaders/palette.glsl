// palette.glsl -- the matrix palette in a bone texture and the blend of one vertex with it:
// what the palette's vertex shader (skinning_palette.glsl), the compute shader that pre-skins
// (skin_compute.comp) and the instanced crowd (crowd.vert) share. Include file: no #version.
// The same blend as the numpy skinlab.core.skinning.skin_palette.

// Every bone's bind-to-pose matrix M_i = G_i(pose) G_i(bind)^-1 (skinlab.render.uniforms.pack_palette)
// in a bone texture: row i holds bone i's matrix as four RGBA float texels, its columns. A texture
// has no MAX_BONES: the palette skins a rig of any size (engines do the same; three.js's boneTexture).
uniform sampler2D bonePalette;

mat4 paletteMatrix(int bone)
{
    return mat4(texelFetch(bonePalette, ivec2(0, bone), 0), texelFetch(bonePalette, ivec2(1, bone), 0),
                texelFetch(bonePalette, ivec2(2, bone), 0), texelFetch(bonePalette, ivec2(3, bone), 0));
}

// One vertex: `position` / `normal` in the rest (bind) pose, world space; `weights` sum to 1.
// Instead of the thesis's four bone-local copies, one rest position and the blended matrix:
//   M = sum_i w_i M_i        p = (M (p_rest, 1)).xyz        n = normalize(cofactor(mat3(M)) n_rest)
// Normals move by the inverse transpose of the blend's 3x3 part A (tangents move by A), taken as
// its cofactor matrix det(A) A^-T, cross products of A's columns (no inverse needed); the
// determinant's sign keeps normals outwards (skinlab.core.skinning.normal_matrices).
mat3 normalMatrix(mat3 a)
{
    // a[i] is column i of A; det(A) A^-T has the columns a1 x a2, a2 x a0, a0 x a1
    mat3 cofactor = mat3(cross(a[1], a[2]), cross(a[2], a[0]), cross(a[0], a[1]));
    return dot(a[0], cross(a[1], a[2])) < 0.0 ? -cofactor : cofactor;
}

void skinVertexPalette(vec3 position, vec3 normal, ivec4 bones, vec4 weights,
                       out vec3 skinnedPosition, out vec3 skinnedNormal)
{
    mat4 blended = mat4(0.0);
    for (int i = 0; i < 4; ++i) {
        blended += paletteMatrix(bones[i]) * weights[i];
    }
    skinnedPosition = (blended * vec4(position, 1.0)).xyz;
    skinnedNormal = normalize(normalMatrix(mat3(blended)) * normal);
}
