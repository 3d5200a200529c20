/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_g_ ## ID
#endif

#include <math.h>

#ifndef casadi_real
#define casadi_real double
#endif

#ifndef casadi_int
#define casadi_int int
#endif

/* Add prefix to internal symbols */
#define casadi_f0 CASADI_PREFIX(f0)
#define casadi_s0 CASADI_PREFIX(s0)
#define casadi_s1 CASADI_PREFIX(s1)

/* Symbol visibility in DLLs */
#ifndef CASADI_SYMBOL_EXPORT
  #if defined(_WIN32) || defined(__WIN32__) || defined(__CYGWIN__)
    #if defined(STATIC_LINKED)
      #define CASADI_SYMBOL_EXPORT
    #else
      #define CASADI_SYMBOL_EXPORT __declspec(dllexport)
    #endif
  #elif defined(__GNUC__) && defined(GCC_HASCLASSVISIBILITY)
    #define CASADI_SYMBOL_EXPORT __attribute__ ((visibility ("default")))
  #else
    #define CASADI_SYMBOL_EXPORT
  #endif
#endif

/* Configuration this file was compiled with */
CASADI_SYMBOL_EXPORT void mobile_manipulator_g_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_g_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_g_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};

/* mobile_manipulator_g:(q[7],p[85])->(g[7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  a00=arg[1]? arg[1][20] : 0;
  a01=arg[1]? arg[1][54] : 0;
  a02=arg[0]? arg[0][2] : 0;
  a03=sin(a02);
  a04=(a01*a03);
  a05=arg[1]? arg[1][55] : 0;
  a02=cos(a02);
  a06=(a05*a02);
  a04=(a04-a06);
  a06=arg[0]? arg[0][4] : 0;
  a07=sin(a06);
  a08=(a04*a07);
  a01=(a01*a02);
  a05=(a05*a03);
  a01=(a01+a05);
  a06=cos(a06);
  a05=(a01*a06);
  a08=(a08-a05);
  a05=(a00*a08);
  a09=arg[1]? arg[1][30] : 0;
  a10=arg[1]? arg[1][56] : 0;
  a11=arg[0]? arg[0][5] : 0;
  a12=sin(a11);
  a13=(a10*a12);
  a11=cos(a11);
  a14=(a08*a11);
  a13=(a13+a14);
  a14=(a09*a13);
  a15=arg[1]? arg[1][40] : 0;
  a16=arg[0]? arg[0][6] : 0;
  a17=cos(a16);
  a18=(a13*a17);
  a19=(a08*a12);
  a20=(a10*a11);
  a19=(a19-a20);
  a16=sin(a16);
  a20=(a19*a16);
  a18=(a18-a20);
  a20=(a15*a18);
  a21=arg[1]? arg[1][50] : 0;
  a22=(a21*a18);
  a20=(a20+a22);
  a22=(a20*a17);
  a14=(a14+a22);
  a22=(a13*a16);
  a23=(a19*a17);
  a22=(a22+a23);
  a23=(a15*a22);
  a24=(a21*a22);
  a23=(a23+a24);
  a24=(a23*a16);
  a14=(a14+a24);
  a24=(a14*a11);
  a05=(a05+a24);
  a24=(a09*a19);
  a25=(a23*a17);
  a24=(a24+a25);
  a25=(a20*a16);
  a24=(a24-a25);
  a25=(a24*a12);
  a05=(a05+a25);
  a25=(a05*a06);
  a26=arg[1]? arg[1][0] : 0;
  a27=(a26*a01);
  a28=arg[1]? arg[1][10] : 0;
  a29=(a28*a01);
  a27=(a27+a29);
  a25=(a25-a27);
  a27=(a04*a06);
  a29=(a01*a07);
  a27=(a27+a29);
  a29=(a15*a27);
  a30=(a21*a27);
  a29=(a29+a30);
  a30=(a00*a27);
  a29=(a29+a30);
  a30=(a09*a27);
  a29=(a29+a30);
  a30=(a29*a07);
  a25=(a25-a30);
  a30=(a25*a02);
  a31=(a26*a04);
  a32=(a28*a04);
  a31=(a31+a32);
  a32=(a05*a07);
  a31=(a31+a32);
  a32=(a29*a06);
  a31=(a31+a32);
  a32=(a31*a03);
  a30=(a30-a32);
  if (res[0]!=0) res[0][0]=a30;
  a31=(a31*a02);
  a25=(a25*a03);
  a31=(a31+a25);
  if (res[0]!=0) res[0][1]=a31;
  a31=arg[1]? arg[1][41] : 0;
  a31=(a31*a15);
  a25=(a31*a27);
  a03=3.4999999999999998e-01;
  a02=arg[1]? arg[1][51] : 0;
  a03=(a03+a02);
  a03=(a21*a03);
  a02=(a03*a27);
  a25=(a25+a02);
  a02=arg[1]? arg[1][42] : 0;
  a02=(a02*a15);
  a30=(a02*a18);
  a25=(a25-a30);
  a30=arg[1]? arg[1][52] : 0;
  a30=(a21*a30);
  a32=(a30*a18);
  a25=(a25-a32);
  a32=(a25*a17);
  a02=(a02*a22);
  a30=(a30*a22);
  a02=(a02+a30);
  a30=arg[1]? arg[1][43] : 0;
  a30=(a30*a15);
  a33=(a30*a27);
  a02=(a02-a33);
  a33=arg[1]? arg[1][53] : 0;
  a33=(a21*a33);
  a34=(a33*a27);
  a02=(a02-a34);
  a34=(a02*a16);
  a32=(a32-a34);
  a34=4.0000000000000002e-01;
  a15=(a34*a15);
  a15=(a15*a27);
  a32=(a32+a15);
  a21=(a34*a21);
  a21=(a21*a27);
  a32=(a32+a21);
  a21=arg[1]? arg[1][31] : 0;
  a21=(a21*a09);
  a15=(a21*a27);
  a32=(a32+a15);
  a15=arg[1]? arg[1][32] : 0;
  a15=(a15*a09);
  a35=(a15*a13);
  a32=(a32-a35);
  a32=(a32*a11);
  a25=(a25*a16);
  a02=(a02*a17);
  a25=(a25+a02);
  a15=(a15*a19);
  a25=(a25+a15);
  a15=arg[1]? arg[1][33] : 0;
  a15=(a15*a09);
  a09=(a15*a27);
  a25=(a25-a09);
  a25=(a25*a12);
  a32=(a32-a25);
  a25=2.0000000000000001e-01;
  a09=(a25*a28);
  a09=(a09*a04);
  a09=(a32+a09);
  a05=(a25*a05);
  a05=(a05*a07);
  a09=(a09+a05);
  a25=(a25*a29);
  a25=(a25*a06);
  a09=(a09+a25);
  a25=arg[1]? arg[1][1] : 0;
  a25=(a25*a26);
  a25=(a25*a04);
  a09=(a09+a25);
  a25=arg[1]? arg[1][11] : 0;
  a25=(a25*a28);
  a25=(a25*a04);
  a09=(a09+a25);
  a25=arg[1]? arg[1][21] : 0;
  a25=(a25*a00);
  a25=(a25*a27);
  a09=(a09+a25);
  a27=arg[1]? arg[1][2] : 0;
  a27=(a27*a26);
  a27=(a27*a01);
  a09=(a09+a27);
  a27=arg[1]? arg[1][12] : 0;
  a27=(a27*a28);
  a27=(a27*a01);
  a09=(a09+a27);
  a27=arg[1]? arg[1][22] : 0;
  a27=(a27*a00);
  a27=(a27*a08);
  a09=(a09-a27);
  if (res[0]!=0) res[0][2]=a09;
  a24=(a24*a11);
  a28=(a10*a28);
  a24=(a24-a28);
  a10=(a10*a00);
  a24=(a24-a10);
  a14=(a14*a12);
  a24=(a24-a14);
  if (res[0]!=0) res[0][3]=a24;
  a32=(a32+a25);
  a32=(a32-a27);
  if (res[0]!=0) res[0][4]=a32;
  a34=(a34*a20);
  a34=(a34*a16);
  a16=-4.0000000000000002e-01;
  a16=(a16*a23);
  a16=(a16*a17);
  a34=(a34+a16);
  a30=(a30*a18);
  a34=(a34+a30);
  a33=(a33*a18);
  a34=(a34+a33);
  a15=(a15*a13);
  a34=(a34+a15);
  a31=(a31*a22);
  a34=(a34-a31);
  a03=(a03*a22);
  a34=(a34-a03);
  a21=(a21*a19);
  a34=(a34-a21);
  if (res[0]!=0) res[0][5]=a34;
  a30=(a30+a33);
  a30=(a30-a31);
  a30=(a30-a03);
  if (res[0]!=0) res[0][6]=a30;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_g(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_g_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_g_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_g_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_g_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_g_n_in(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_g_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_g_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_g_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_g_name_out(casadi_int i) {
  switch (i) {
    case 0: return "g";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_g_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_g_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_g_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_g_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


