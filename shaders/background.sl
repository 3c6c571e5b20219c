/* background: the standard imager of RISpec 3.2. Composites a flat colour under the
 * image wherever it is not fully covered: Ci is premultiplied by alpha, so what is
 * missing is (1 - alpha) of bgcolor. The pixel is then opaque. */
imager background(color bgcolor = 1)
{
    Ci += (1 - alpha) * bgcolor;
    Oi = 1;
    alpha = 1;
}
