/* ripple: concentric waves in s and t, moving the surface along its normal. */
displacement ripple(float Km = 0.05; float freq = 12;)
{
    float r = distance(point(s, t, 0), point(0.5, 0.5, 0));
    P += Km * sin(2 * PI * freq * r) * normalize(N);
    N = calculatenormal(P);
}
