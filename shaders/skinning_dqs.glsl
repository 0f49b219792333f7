// skinning_dqs.glsl -- dual quaternion skinning (Kavan, Collins, Zara and O'Sullivan 2007),
// the fix for the candy-wrapper collapse that the thesis lists among linear blend skinning's
// weaknesses (thesis section 4.2). Include file: no #version.
// The same blend as the numpy skinlab.core.dual_quaternion.skin_dqs; shared by skin.vert
// (drawing) and skin_feedback.vert (transform feedback), in the place of skinning.glsl.
// MAX_BONES is defined by the loader from skinlab.render.uniforms.MAX_BONES.

#include "quaternion.glsl"

// Every bone's rigid rest-to-pose motion "rotate by r, then translate by t" as the unit dual
// quaternion r + e (1/2) (0, t) r (skinlab.render.uniforms.pack_dqs): two quaternions per bone,
// scalar first in .x like every quaternion in skinlab's GLSL.
uniform vec4 boneReal[MAX_BONES];  // r
uniform vec4 boneDual[MAX_BONES];  // (1/2) (0, t) r

// One vertex: `position` / `normal` in the rest (bind) pose, world space; `weights` sum to 1.
// Blend the dual quaternions, each flipped into the hemisphere of the first influence's real
// part (q and -q are the same rotation, but their average is zero), divide by the norm of the
// real part, and move the rest vertex rigidly with the result:
//   c = sum_i w_i s_i dq_i,  s_i = sign(r_i . r_0)        c = c / |real(c)|
//   p = rotate(p_rest, r) + t,  t = 2 (d r*).yzw            n = normalize(rotate(n_rest, r))
void skinVertexDqs(vec3 position, vec3 normal, ivec4 bones, vec4 weights,
                   out vec3 skinnedPosition, out vec3 skinnedNormal)
{
    vec4 first = boneReal[bones[0]];
    vec4 real = vec4(0.0);
    vec4 dual = vec4(0.0);
    for (int i = 0; i < 4; ++i) {
        vec4 r = boneReal[bones[i]];
        float w = dot(r, first) < 0.0 ? -weights[i] : weights[i];
        real += r * w;
        dual += boneDual[bones[i]] * w;
    }
    float scale = 1.0 / length(real);
    real *= scale;
    dual *= scale;
    vec3 translation = 2.0 * multiplyQuaternions(dual, vec4(real.x, -real.yzw)).yzw;
    skinnedPosition = rotateVector(position, real) + translation;
    skinnedNormal = normalize(rotateVector(normal, real));
}

// The vertex inputs of this method and its entry point for skin.vert and skin_feedback.vert
// (skinlab.render.methods).
in vec3 in_position;  // rest (bind pose) position, world space
in vec3 in_normal;    // rest normal

void skinAttributes(ivec4 bones, vec4 weights, out vec3 position, out vec3 normal)
{
    skinVertexDqs(in_position, in_normal, bones, weights, position, normal);
}
