/* depthcue: blends towards the background colour with depth between mindistance and
   maxdistance (depths from 0 at the near clipping plane to 1 at the far one). */
volume depthcue(float mindistance = 0; float maxdistance = 1; color background = 0;)
{
    float d = clamp((depth(P) - mindistance) / (maxdistance - mindistance), 0, 1);
    Ci = mix(Ci, background, d);
    Oi = mix(Oi, color(1, 1, 1), d);
}
