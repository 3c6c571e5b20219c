/* ambientlight: light from no direction, seen only by ambient(). */
light ambientlight(float intensity = 1; color lightcolor = 1;)
{
    Cl = intensity * lightcolor;
}
