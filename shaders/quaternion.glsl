// quaternion.glsl -- quaternion rotation in GLSL, as in the thesis's vertex shader
// (thesis sections 1.3.2 and 3.5.3). Include file: no #version.
// A quaternion is a vec4 with the scalar part first, in .x: q = (s, v) = (q.x, q.yzw).

// Quaternion product in the vector form (eq. 3):
// (s1, v1)(s2, v2) = (s1 s2 - v1.v2, s1 v2 + s2 v1 + v1 x v2).
vec4 multiplyQuaternions(vec4 p, vec4 q)
{
    return vec4(p.x * q.x - dot(p.yzw, q.yzw),
                p.x * q.yzw + q.x * p.yzw + cross(p.yzw, q.yzw));
}

// Rotate v by the unit quaternion q (eq. 4): extend v to (0, v), form q (0, v) q*,
// and keep the vector part.
vec3 rotateVector(vec3 v, vec4 q)
{
    vec4 vector = vec4(0.0, v);
    vector = multiplyQuaternions(q, vector);
    q.yzw = -q.yzw;
    vector = multiplyQuaternions(vector, q);
    return vector.yzw;
}
