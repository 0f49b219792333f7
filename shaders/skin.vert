// skin.vert -- the skinning vertex shader of the thesis (sections 3.4, 3.5.2,
// 3.5.3): per vertex 4 bone-local positions, 4 bone-local normals, 4 bone indices and
// 4 weights in, one world position and normal out. Also colours the vertex for teaching:
// the influence zones (section 3.2, Fig. 7) or a heat map of one bone's weight.
// The skinning itself is the method's file: skinning.glsl (the thesis's linear blend
// skinning), or the file of another method the renderer puts in its place (skinlab.render.methods:
// dual quaternions in skinning_dqs.glsl, the matrix palette in skinning_palette.glsl). Every
// such file declares its own vertex inputs besides the bone indices and weights, and defines
// skinAttributes.
#version 330 core

// quaternion.glsl first: the loader includes a file once, and every method may use it.
#include "quaternion.glsl"
#include "skinning.glsl"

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
    skinAttributes(in_bones, in_weights, v_position, v_normal);
    gl_Position = m_proj * m_view * vec4(v_position, 1.0);

    if (colorMode == COLOR_INFLUENCE) {
        vec3 c = vec3(0.0);
        for (int i = 0; i < 4; ++i) {
            c += boneColor[in_bones[i] % MAX_BONES] * in_weights[i];  // colours repeat past MAX_BONES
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
