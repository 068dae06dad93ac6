/* The estimator core's scalar type: double by default, float with GRIPD_REAL=float. */
#ifndef GRIPD_REAL_H
#define GRIPD_REAL_H

#include <float.h>
#include <math.h>

#ifdef GRIPD_REAL_FLOAT
typedef float gd_real;
#define GD_EPS FLT_EPSILON
#define GD_REAL_MAX FLT_MAX
#define GD_SQRT sqrtf
#define GD_FABS fabsf
#define GD_EXP expf
#define GD_LOG logf
#define GD_FLOOR floorf
#define GD_LDEXP ldexpf
#define GD_FREXP frexpf
#define GD_POW powf
#define GD_SIN sinf
#define GD_COS cosf
#define GD_TAN tanf
#define GD_ATAN atanf
#define GD_ATAN2 atan2f
#define GD_FMIN fminf
#define GD_FMAX fmaxf
#define GD_REAL_NAME "float"
#else
typedef double gd_real;
#define GD_EPS DBL_EPSILON
#define GD_REAL_MAX DBL_MAX
#define GD_SQRT sqrt
#define GD_FABS fabs
#define GD_EXP exp
#define GD_LOG log
#define GD_FLOOR floor
#define GD_LDEXP ldexp
#define GD_FREXP frexp
#define GD_POW pow
#define GD_SIN sin
#define GD_COS cos
#define GD_TAN tan
#define GD_ATAN atan
#define GD_ATAN2 atan2
#define GD_FMIN fmin
#define GD_FMAX fmax
#define GD_REAL_NAME "double"
#endif

/* A literal in the core's type: GD_R(0.5) is 0.5f in the float build, so no
 * silent promotion to double (-Wdouble-promotion) and no narrowing warning. */
#define GD_R(x) ((gd_real)(x))

#endif
