// surface.frag -- shading for every skinlab image: the thesis interpolates the skinned normal
// and colour from the vertex shader to the fragments (section 1.2 "varying" and
// section 3.4) and lights them per pixel. Soft studio lighting in (approximately) linear colour:
// a hemisphere ambient, a wrapped key light, a fill light, a faint rim and a small highlight.
// Gamma 2 (square in, square root out) and powers by multiplication keep it cheap on a
// software rasteriser (llvmpipe). `lit` = 0 outputs the interpolated colour unchanged
// (wireframes, lines, exact false colours).
#version 330 core

uniform int lit;
uniform vec3 eyePosition;
uniform vec3 keyDirection;   // unit vectors towards the lights, world space
uniform vec3 fillDirection;

in vec3 v_position;
in vec3 v_normal;
in vec4 v_color;

out vec4 f_color;

const vec3 SKY = vec3(1.00, 0.98, 0.95);
const vec3 GROUND = vec3(0.42, 0.40, 0.45);

float wrapped(vec3 n, vec3 l, float wrap)
{
    return max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
}

void main()
{
    if (lit == 0) {
        f_color = v_color;
        return;
    }
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) {
        n = -n;
    }
    vec3 v = normalize(eyePosition - v_position);
    vec3 albedo = v_color.rgb * v_color.rgb;

    vec3 ambient = mix(GROUND, SKY, 0.5 + 0.5 * n.y) * 0.24;
    float key = wrapped(n, keyDirection, 0.2) * 0.95;
    float fill = wrapped(n, fillDirection, 0.5) * 0.16;
    float edge = 1.0 - max(dot(n, v), 0.0);
    float rim = edge * edge * edge * 0.18;
    float highlight = max(dot(n, normalize(keyDirection + v)), 0.0);
    highlight *= highlight;   // ^2
    highlight *= highlight;   // ^4
    highlight *= highlight;   // ^8
    highlight *= highlight;   // ^16
    highlight *= highlight * 0.10;   // ^32

    vec3 linear = albedo * (ambient + vec3(key + fill)) + vec3(rim + highlight);
    f_color = vec4(sqrt(clamp(linear, 0.0, 1.0)), v_color.a);
}
