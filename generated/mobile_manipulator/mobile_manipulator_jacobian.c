/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_jacobian_ ## ID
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
#define casadi_s2 CASADI_PREFIX(s2)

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
CASADI_SYMBOL_EXPORT void mobile_manipulator_jacobian_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};
static const casadi_int casadi_s2[3] = {3, 7, 1};

/* mobile_manipulator_jacobian:(q[7],p[85])->(J[3x7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20;
  a00=1.;
  if (res[0]!=0) res[0][0]=a00;
  a01=0.;
  if (res[0]!=0) res[0][1]=a01;
  if (res[0]!=0) res[0][2]=a01;
  if (res[0]!=0) res[0][3]=a01;
  if (res[0]!=0) res[0][4]=a00;
  if (res[0]!=0) res[0][5]=a01;
  a02=-2.0000000000000001e-01;
  a03=arg[0]? arg[0][2] : 0;
  a04=sin(a03);
  a02=(a02*a04);
  a05=-4.0000000000000002e-01;
  a03=cos(a03);
  a06=arg[0]? arg[0][4] : 0;
  a07=sin(a06);
  a08=(a03*a07);
  a06=cos(a06);
  a09=(a06*a04);
  a08=(a08+a09);
  a09=(a05*a08);
  a10=arg[0]? arg[0][5] : 0;
  a11=cos(a10);
  a09=(a09*a11);
  a02=(a02+a09);
  a12=3.4999999999999998e-01;
  a13=(a12*a08);
  a10=sin(a10);
  a14=(a13*a10);
  a15=arg[0]? arg[0][6] : 0;
  a16=sin(a15);
  a14=(a14*a16);
  a02=(a02+a14);
  a17=-3.4999999999999998e-01;
  a18=(a17*a08);
  a19=(a18*a11);
  a15=cos(a15);
  a19=(a19*a15);
  a02=(a02+a19);
  if (res[0]!=0) res[0][6]=a02;
  a02=2.0000000000000001e-01;
  a02=(a02*a03);
  a20=4.0000000000000002e-01;
  a03=(a03*a06);
  a04=(a04*a07);
  a03=(a03-a04);
  a04=(a20*a03);
  a04=(a04*a11);
  a02=(a02+a04);
  a12=(a12*a03);
  a12=(a12*a11);
  a12=(a12*a15);
  a02=(a02+a12);
  a07=(a17*a03);
  a07=(a07*a10);
  a07=(a07*a16);
  a02=(a02+a07);
  if (res[0]!=0) res[0][7]=a02;
  if (res[0]!=0) res[0][8]=a01;
  if (res[0]!=0) res[0][9]=a01;
  if (res[0]!=0) res[0][10]=a01;
  if (res[0]!=0) res[0][11]=a00;
  a09=(a09+a14);
  a09=(a09+a19);
  if (res[0]!=0) res[0][12]=a09;
  a04=(a04+a12);
  a04=(a04+a07);
  if (res[0]!=0) res[0][13]=a04;
  if (res[0]!=0) res[0][14]=a01;
  a05=(a05*a10);
  a01=(a17*a11);
  a01=(a01*a16);
  a05=(a05+a01);
  a17=(a17*a15);
  a17=(a17*a10);
  a05=(a05+a17);
  a09=(a03*a05);
  if (res[0]!=0) res[0][15]=a09;
  a05=(a08*a05);
  if (res[0]!=0) res[0][16]=a05;
  a20=(a20*a08);
  a20=(a20*a11);
  a13=(a13*a11);
  a13=(a13*a15);
  a20=(a20+a13);
  a18=(a18*a10);
  a18=(a18*a16);
  a20=(a20+a18);
  a20=(a08*a20);
  a04=(a03*a04);
  a20=(a20+a04);
  a20=(-a20);
  if (res[0]!=0) res[0][17]=a20;
  a01=(a01+a17);
  a17=(a03*a01);
  if (res[0]!=0) res[0][18]=a17;
  a01=(a08*a01);
  if (res[0]!=0) res[0][19]=a01;
  a13=(a13+a18);
  a08=(a08*a13);
  a12=(a12+a07);
  a03=(a03*a12);
  a08=(a08+a03);
  a08=(-a08);
  if (res[0]!=0) res[0][20]=a08;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_jacobian_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_jacobian_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_jacobian_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_jacobian_n_in(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_jacobian_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_jacobian_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_jacobian_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_jacobian_name_out(casadi_int i) {
  switch (i) {
    case 0: return "J";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_jacobian_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_jacobian_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_jacobian_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


