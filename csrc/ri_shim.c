/*
 * The variadic half of Streak's C binding. Stable Rust cannot define C variadic
 * functions, so each variadic Ri call is gathered here into token and value arrays and
 * handed to its V form, which Rust implements. The standard token data symbols live here
 * too. Linked whole into the streak binary, which exports every symbol to plugins.
 */
#include <stdarg.h>
#include <stddef.h>
#include "ri.h"

RtToken RI_P = "P", RI_PW = "Pw", RI_PZ = "Pz", RI_N = "N", RI_NP = "Np", RI_CS = "Cs",
        RI_OS = "Os", RI_S = "s", RI_T = "t", RI_ST = "st";
RtToken RI_BOUND = "bound", RI_FILENAME = "filename", RI_NAME = "name",
        RI_IDENTIFIER = "identifier";
RtToken RI_KA = "Ka", RI_KD = "Kd", RI_KS = "Ks", RI_ROUGHNESS = "roughness",
        RI_SPECULARCOLOR = "specularcolor", RI_INTENSITY = "intensity";
RtToken RI_LIGHTCOLOR = "lightcolor", RI_FROM = "from", RI_TO = "to",
        RI_CONEANGLE = "coneangle", RI_CONEDELTAANGLE = "conedeltaangle";
RtToken RI_BEAMDISTRIBUTION = "beamdistribution", RI_FOV = "fov",
        RI_PERSPECTIVE = "perspective", RI_ORTHOGRAPHIC = "orthographic";
RtToken RI_LH = "lh", RI_RH = "rh", RI_INSIDE = "inside", RI_OUTSIDE = "outside",
        RI_COMMENT = "comment", RI_STRUCTURE = "structure";
RtToken RI_VERBATIM = "verbatim", RI_CONSTANT = "constant", RI_SMOOTH = "smooth";

/* More pairs than this in one call are dropped; Rust reports the call as truncated. */
#define MAX_PAIRS 256

/* Reported to Rust so that a parameter list cut short is an error, not a silent loss. */
extern void streak_param_list_truncated(const char *request);

typedef struct {
    RtInt n;
    RtToken tokens[MAX_PAIRS];
    RtPointer values[MAX_PAIRS];
} PairList;

static void gather(PairList *pl, va_list ap, const char *request) {
    pl->n = 0;
    for (;;) {
        RtToken t = va_arg(ap, RtToken);
        if (t == RI_NULL)
            break;
        RtPointer v = va_arg(ap, RtPointer);
        if (pl->n == MAX_PAIRS) {
            streak_param_list_truncated(request);
            break;
        }
        pl->tokens[pl->n] = t;
        pl->values[pl->n] = v;
        pl->n++;
    }
}

#define GATHERED(last, request, call)  \
    do {                               \
        PairList pl;                   \
        va_list ap;                    \
        va_start(ap, last);            \
        gather(&pl, ap, request);      \
        va_end(ap);                    \
        call;                          \
    } while (0)

RtVoid RiAttribute(RtToken name, ...) {
    GATHERED(name, "RiAttribute", RiAttributeV(name, pl.n, pl.tokens, pl.values));
}

RtVoid RiSurface(RtToken name, ...) {
    GATHERED(name, "RiSurface", RiSurfaceV(name, pl.n, pl.tokens, pl.values));
}

RtVoid RiSphere(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiSphere",
             RiSphereV(radius, zmin, zmax, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiCylinder(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiCylinder",
             RiCylinderV(radius, zmin, zmax, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiCone(RtFloat height, RtFloat radius, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiCone", RiConeV(height, radius, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiDisk(RtFloat height, RtFloat radius, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiDisk", RiDiskV(height, radius, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiParaboloid(RtFloat rmax, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiParaboloid",
             RiParaboloidV(rmax, zmin, zmax, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiHyperboloid(RtPoint point1, RtPoint point2, RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiHyperboloid",
             RiHyperboloidV(point1, point2, thetamax, pl.n, pl.tokens, pl.values));
}

RtVoid RiTorus(RtFloat majorradius, RtFloat minorradius, RtFloat phimin, RtFloat phimax,
               RtFloat thetamax, ...) {
    GATHERED(thetamax, "RiTorus",
             RiTorusV(majorradius, minorradius, phimin, phimax, thetamax, pl.n, pl.tokens,
                      pl.values));
}

RtVoid RiPolygon(RtInt nvertices, ...) {
    GATHERED(nvertices, "RiPolygon", RiPolygonV(nvertices, pl.n, pl.tokens, pl.values));
}

RtVoid RiGeneralPolygon(RtInt nloops, RtInt nverts[], ...) {
    GATHERED(nverts, "RiGeneralPolygon",
             RiGeneralPolygonV(nloops, nverts, pl.n, pl.tokens, pl.values));
}

RtVoid RiPointsPolygons(RtInt npolys, RtInt nverts[], RtInt verts[], ...) {
    GATHERED(verts, "RiPointsPolygons",
             RiPointsPolygonsV(npolys, nverts, verts, pl.n, pl.tokens, pl.values));
}

RtVoid RiPointsGeneralPolygons(RtInt npolys, RtInt nloops[], RtInt nverts[], RtInt verts[],
                               ...) {
    GATHERED(verts, "RiPointsGeneralPolygons",
             RiPointsGeneralPolygonsV(npolys, nloops, nverts, verts, pl.n, pl.tokens,
                                      pl.values));
}

RtVoid RiProcedural2(RtProc2SubdivFunc subdivfunc, RtProc2BoundFunc boundfunc, ...) {
    GATHERED(boundfunc, "RiProcedural2",
             RiProcedural2V(subdivfunc, boundfunc, pl.n, (RtToken const *)pl.tokens,
                            (RtPointer const *)pl.values));
}

RtVoid RiReadArchive(RtToken name, RtArchiveCallback callback, ...) {
    GATHERED(callback, "RiReadArchive",
             RiReadArchiveV(name, callback, pl.n, pl.tokens, pl.values));
}

/* C promotes float arguments of a variadic call to double. */
RtVoid RiMotionBegin(RtInt n, ...) {
    RtFloat times[MAX_PAIRS];
    va_list ap;
    va_start(ap, n);
    RtInt k = n < MAX_PAIRS ? n : MAX_PAIRS;
    for (RtInt i = 0; i < k; i++)
        times[i] = (RtFloat)va_arg(ap, double);
    va_end(ap);
    if (k < n)
        streak_param_list_truncated("RiMotionBegin");
    RiMotionBeginV(k < 0 ? 0 : k, times);
}

/* Comments and verbatim records mean nothing inside a plugin; they are accepted and
 * dropped. */
RtVoid RiArchiveRecord(RtToken type, char *format, ...) {
    (void)type;
    (void)format;
}
