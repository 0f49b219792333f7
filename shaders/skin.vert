// skin.vert -- the skinning vertex shader of the thesis (sections 3.4, 3.5.2,
// 3.5.3): per vertex 4 bone-local positions, 4 bone-local normals, 4 bone indices and
// 4 weights in, one world position and normal out. Also colours the vertex for teaching:
// the influence zones (section 3.2, Fig. 7) or a heat map of one bone's weight.
// Compiled with SKINNING_DQS defined it skins with dual quaternions instead (skinning_dqs.glsl):
// per vertex the rest position and normal, the same 4 bone indices and 4 weights. With
// SKINNING_PALETTE defined it blends 4x4 palette matrices (skinning_palette.glsl), from the
// same rest position and normal.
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

const int COLOR_INFLUENCE = 0;  // every bone its own colour, blended by the weights
const int COLOR_WEIGHT = 1;     // heat map of the weight of bone `weightBone`
const int COLOR_UNIFORM = 2;    // the single colour `color`

uniform mat4 m_proj;
uniform mat4 m_view;
uniform int colorMode;
uniform vec4 color;
uniform vec3 boneColor[MAX_BONES];
uniform int weightBone;
uniform vec3 weightRamp[5];     // colours at weight 0, 1/4, 1/2, 3/4, 1

#if defined(SKINNING_DQS) || defined(SKINNING_PALETTE)
in vec3 in_position;     // rest (bind pose) position, world space
in vec3 in_normal;       // rest normal
#else
in mat4x3 in_positions;  // p_0 .. p_3, one per column
in mat4x3 in_normals;    // n_0 .. n_3
#endif
in ivec4 in_bones;
in vec4 in_weights;

out vec3 v_position;
out vec3 v_normal;
out vec4 v_color;

vec3 heat(float w)
{
    float x = clamp(w, 0.0, 1.0) * 4.0;
    int i = min(int(x), 3);
    return mix(weightRamp[i], weightRamp[i + 1], x - float(i));
}

void main()
{
#if defined(SKINNING_DQS)
    skinVertexDqs(in_position, in_normal, in_bones, in_weights, v_position, v_normal);
#elif defined(SKINNING_PALETTE)
    skinVertexPalette(in_position, in_normal, in_bones, in_weights, v_position, v_normal);
#else
    skinVertex(in_positions, in_normals, in_bones, in_weights, v_position, v_normal);
#endif
    gl_Position = m_proj * m_view * vec4(v_position, 1.0);

    if (colorMode == COLOR_INFLUENCE) {
        vec3 c = vec3(0.0);
        for (int i = 0; i < 4; ++i) {
            c += boneColor[in_bones[i]] * in_weights[i];
        }
        v_color = vec4(c, 1.0);
    } else if (colorMode == COLOR_WEIGHT) {
        float w = 0.0;
        for (int i = 0; i < 4; ++i) {
            w += in_bones[i] == weightBone ? in_weights[i] : 0.0;
        }
        v_color = vec4(heat(w), 1.0);
    } else {
        v_color = color;
    }
}
