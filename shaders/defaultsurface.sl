/* defaultsurface: lit from the eye, brightest where the surface faces it. */
surface defaultsurface(float Ka = .2; float Kd = .8;)
{
    float d = abs(normalize(I) . normalize(N));
    Oi = Os;
    Ci = Os * Cs * (Ka + Kd * d);
}
