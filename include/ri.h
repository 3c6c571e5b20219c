/*
 * ri.h: the RenderMan Interface C binding as Streak implements it, for procedural
 * plugins (DynamicLoad). Written for Streak; the types, names and signatures are the
 * standard ones so that plugins written against other renderers compile unchanged.
 *
 * A plugin needs no link against the renderer: build it with
 *     cc -shared -fPIC -I"$(streak config --include-dir)" plugin.c -o plugin.so
 * and the Ri calls resolve against the running streak binary when it loads the plugin.
 * Ri calls are valid only inside a Subdivide, Subdivide2, ConvertParameters or Bound call
 * the renderer made, on the thread it made it on.
 */
#ifndef STREAK_RI_H
#define STREAK_RI_H

#ifdef __cplusplus
extern "C" {
#endif

typedef short RtBoolean;
typedef int RtInt;
typedef float RtFloat;
typedef char *RtToken;
typedef char *RtString;
typedef void *RtPointer;
typedef void RtVoid;

typedef RtFloat RtColor[3];
typedef RtFloat RtPoint[3];
typedef RtFloat RtVector[3];
typedef RtFloat RtNormal[3];
typedef RtFloat RtHpoint[4];
typedef RtFloat RtMatrix[4][4];
typedef RtFloat RtBasis[4][4];
typedef RtFloat RtBound[6];

typedef RtPointer RtObjectHandle;
typedef RtPointer RtLightHandle;
typedef RtPointer RtContextHandle;
typedef RtPointer RtArchiveHandle;

typedef RtVoid (*RtProcSubdivFunc)(RtPointer data, RtFloat detail);
typedef RtVoid (*RtProcFreeFunc)(RtPointer data);
typedef RtVoid (*RtProc2SubdivFunc)(RtContextHandle ctx, RtFloat detail, RtInt n,
                                    RtToken const toks[], RtPointer const vals[]);
typedef RtVoid (*RtProc2BoundFunc)(RtInt n, RtToken const toks[], RtPointer const vals[],
                                   RtBound result[2]);
typedef RtVoid (*RtArchiveCallback)(RtToken type, char *format, ...);

#define RI_FALSE 0
#define RI_TRUE 1
#define RI_NULL ((RtToken)0)
#define RI_INFINITY 1.0e38f
#define RI_EPSILON 1.0e-10f

/* Standard tokens. */
extern RtToken RI_P, RI_PW, RI_PZ, RI_N, RI_NP, RI_CS, RI_OS, RI_S, RI_T, RI_ST;
extern RtToken RI_BOUND, RI_FILENAME, RI_NAME, RI_IDENTIFIER;
extern RtToken RI_KA, RI_KD, RI_KS, RI_ROUGHNESS, RI_SPECULARCOLOR, RI_INTENSITY;
extern RtToken RI_LIGHTCOLOR, RI_FROM, RI_TO, RI_CONEANGLE, RI_CONEDELTAANGLE;
extern RtToken RI_BEAMDISTRIBUTION, RI_FOV, RI_PERSPECTIVE, RI_ORTHOGRAPHIC;
extern RtToken RI_LH, RI_RH, RI_INSIDE, RI_OUTSIDE, RI_COMMENT, RI_STRUCTURE;
extern RtToken RI_VERBATIM, RI_CONSTANT, RI_SMOOTH;

/* Graphics state and transforms. */
RtVoid RiAttributeBegin(void);
RtVoid RiAttributeEnd(void);
RtVoid RiTransformBegin(void);
RtVoid RiTransformEnd(void);
RtVoid RiAttribute(RtToken name, ...);
RtVoid RiAttributeV(RtToken name, RtInt n, RtToken tokens[], RtPointer parms[]);
RtVoid RiColor(RtColor color);
RtVoid RiOpacity(RtColor color);
RtVoid RiSurface(RtToken name, ...);
RtVoid RiSurfaceV(RtToken name, RtInt n, RtToken tokens[], RtPointer parms[]);
RtVoid RiShadingRate(RtFloat size);
RtVoid RiSides(RtInt sides);
RtVoid RiOrientation(RtToken orientation);
RtVoid RiReverseOrientation(void);
RtVoid RiMatte(RtBoolean onoff);
RtVoid RiRelativeDetail(RtFloat relativedetail);
RtVoid RiIlluminate(RtLightHandle light, RtBoolean onoff);
RtVoid RiIdentity(void);
RtVoid RiTransform(RtMatrix transform);
RtVoid RiConcatTransform(RtMatrix transform);
RtVoid RiTranslate(RtFloat dx, RtFloat dy, RtFloat dz);
RtVoid RiRotate(RtFloat angle, RtFloat dx, RtFloat dy, RtFloat dz);
RtVoid RiScale(RtFloat sx, RtFloat sy, RtFloat sz);
RtVoid RiSkew(RtFloat angle, RtFloat dx1, RtFloat dy1, RtFloat dz1, RtFloat dx2,
              RtFloat dy2, RtFloat dz2);
RtVoid RiCoordinateSystem(RtToken space);
RtVoid RiCoordSysTransform(RtToken space);
RtToken RiDeclare(char *name, char *declaration);

/* Motion: RiMotionBegin takes the count, then that many times (promoted to double). */
RtVoid RiMotionBegin(RtInt n, ...);
RtVoid RiMotionBeginV(RtInt n, RtFloat times[]);
RtVoid RiMotionEnd(void);

/* Primitives. */
RtVoid RiSphere(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...);
RtVoid RiSphereV(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, RtInt n,
                 RtToken tokens[], RtPointer parms[]);
RtVoid RiCylinder(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...);
RtVoid RiCylinderV(RtFloat radius, RtFloat zmin, RtFloat zmax, RtFloat thetamax, RtInt n,
                   RtToken tokens[], RtPointer parms[]);
RtVoid RiCone(RtFloat height, RtFloat radius, RtFloat thetamax, ...);
RtVoid RiConeV(RtFloat height, RtFloat radius, RtFloat thetamax, RtInt n, RtToken tokens[],
               RtPointer parms[]);
RtVoid RiDisk(RtFloat height, RtFloat radius, RtFloat thetamax, ...);
RtVoid RiDiskV(RtFloat height, RtFloat radius, RtFloat thetamax, RtInt n, RtToken tokens[],
               RtPointer parms[]);
RtVoid RiParaboloid(RtFloat rmax, RtFloat zmin, RtFloat zmax, RtFloat thetamax, ...);
RtVoid RiParaboloidV(RtFloat rmax, RtFloat zmin, RtFloat zmax, RtFloat thetamax, RtInt n,
                     RtToken tokens[], RtPointer parms[]);
RtVoid RiHyperboloid(RtPoint point1, RtPoint point2, RtFloat thetamax, ...);
RtVoid RiHyperboloidV(RtPoint point1, RtPoint point2, RtFloat thetamax, RtInt n,
                      RtToken tokens[], RtPointer parms[]);
RtVoid RiTorus(RtFloat majorradius, RtFloat minorradius, RtFloat phimin, RtFloat phimax,
               RtFloat thetamax, ...);
RtVoid RiTorusV(RtFloat majorradius, RtFloat minorradius, RtFloat phimin, RtFloat phimax,
                RtFloat thetamax, RtInt n, RtToken tokens[], RtPointer parms[]);
RtVoid RiPolygon(RtInt nvertices, ...);
RtVoid RiPolygonV(RtInt nvertices, RtInt n, RtToken tokens[], RtPointer parms[]);
RtVoid RiGeneralPolygon(RtInt nloops, RtInt nverts[], ...);
RtVoid RiGeneralPolygonV(RtInt nloops, RtInt nverts[], RtInt n, RtToken tokens[],
                         RtPointer parms[]);
RtVoid RiPointsPolygons(RtInt npolys, RtInt nverts[], RtInt verts[], ...);
RtVoid RiPointsPolygonsV(RtInt npolys, RtInt nverts[], RtInt verts[], RtInt n,
                         RtToken tokens[], RtPointer parms[]);
RtVoid RiPointsGeneralPolygons(RtInt npolys, RtInt nloops[], RtInt nverts[], RtInt verts[],
                               ...);
RtVoid RiPointsGeneralPolygonsV(RtInt npolys, RtInt nloops[], RtInt nverts[], RtInt verts[],
                                RtInt n, RtToken tokens[], RtPointer parms[]);

/* Procedurals, archives and instances. */
RtVoid RiProcedural(RtPointer data, RtBound bound, RtProcSubdivFunc subdivfunc,
                    RtProcFreeFunc freefunc);
RtVoid RiProcedural2(RtProc2SubdivFunc subdivfunc, RtProc2BoundFunc boundfunc, ...);
RtVoid RiProcedural2V(RtProc2SubdivFunc subdivfunc, RtProc2BoundFunc boundfunc, RtInt n,
                      RtToken const tokens[], RtPointer const parms[]);
RtVoid RiProcDelayedReadArchive(RtPointer data, RtFloat detail);
RtVoid RiProcRunProgram(RtPointer data, RtFloat detail);
RtVoid RiProcDynamicLoad(RtPointer data, RtFloat detail);
RtVoid RiProcFree(RtPointer data);
RtVoid RiProc2DelayedReadArchive(RtContextHandle ctx, RtFloat detail, RtInt n,
                                 RtToken const toks[], RtPointer const vals[]);
RtVoid RiProc2DynamicLoad(RtContextHandle ctx, RtFloat detail, RtInt n,
                          RtToken const toks[], RtPointer const vals[]);
RtVoid RiSimpleBound(RtInt n, RtToken const toks[], RtPointer const vals[],
                     RtBound result[2]);
RtVoid RiDSOBound(RtInt n, RtToken const toks[], RtPointer const vals[], RtBound result[2]);
RtVoid RiReadArchive(RtToken name, RtArchiveCallback callback, ...);
RtVoid RiReadArchiveV(RtToken name, RtArchiveCallback callback, RtInt n, RtToken tokens[],
                      RtPointer parms[]);
RtVoid RiObjectInstance(RtObjectHandle handle);
RtVoid RiArchiveRecord(RtToken type, char *format, ...);

/* Queries. Names are "identifier:name", "Ri:ShadingRate", "Ri:Sides", "Ri:Matte",
 * "Ri:RelativeDetail" for RxAttribute and "Ri:Format", "Ri:Shutter" for RxOption. The
 * value is copied to result (at most resultlen bytes); returns 0 on success. */
typedef enum {
    RxInfoFloat,
    RxInfoInteger,
    RxInfoStringV,
    RxInfoColor,
    RxInfoNormal,
    RxInfoVector,
    RxInfoPoint,
    RxInfoHPoint,
    RxInfoMPoint,
    RxInfoMatrix
} RxInfoType_t;
int RxAttribute(const char *name, RtPointer result, int resultlen, RxInfoType_t *resulttype,
                int *resultcount);
int RxOption(const char *name, RtPointer result, int resultlen, RxInfoType_t *resulttype,
             int *resultcount);

#ifdef __cplusplus
}
#endif

#endif
