/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_fk_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_fk_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_fk_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_fk_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};
static const casadi_int casadi_s2[3] = {3, 1, 1};

/* mobile_manipulator_fk:(q[7],p[85])->(pos[3]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13;
  a00=arg[0]? arg[0][0] : 0;
  a01=2.0000000000000001e-01;
  a02=arg[0]? arg[0][2] : 0;
  a03=cos(a02);
  a04=(a01*a03);
  a00=(a00+a04);
  a04=4.0000000000000002e-01;
  a05=arg[0]? arg[0][4] : 0;
  a06=cos(a05);
  a07=(a03*a06);
  a02=sin(a02);
  a05=sin(a05);
  a08=(a02*a05);
  a07=(a07-a08);
  a08=(a04*a07);
  a09=arg[0]? arg[0][5] : 0;
  a10=cos(a09);
  a08=(a08*a10);
  a00=(a00+a08);
  a08=3.4999999999999998e-01;
  a11=(a08*a07);
  a11=(a11*a10);
  a12=arg[0]? arg[0][6] : 0;
  a13=cos(a12);
  a11=(a11*a13);
  a00=(a00+a11);
  a11=-3.4999999999999998e-01;
  a07=(a11*a07);
  a09=sin(a09);
  a07=(a07*a09);
  a12=sin(a12);
  a07=(a07*a12);
  a00=(a00+a07);
  if (res[0]!=0) res[0][0]=a00;
  a00=arg[0]? arg[0][1] : 0;
  a01=(a01*a02);
  a00=(a00+a01);
  a03=(a03*a05);
  a06=(a06*a02);
  a03=(a03+a06);
  a04=(a04*a03);
  a04=(a04*a10);
  a00=(a00+a04);
  a08=(a08*a03);
  a08=(a08*a10);
  a08=(a08*a13);
  a00=(a00+a08);
  a03=(a11*a03);
  a03=(a03*a09);
  a03=(a03*a12);
  a00=(a00+a03);
  if (res[0]!=0) res[0][1]=a00;
  a00=7.7000000000000002e-01;
  a03=arg[0]? arg[0][3] : 0;
  a00=(a00+a03);
  a03=-4.0000000000000002e-01;
  a03=(a03*a09);
  a00=(a00+a03);
  a10=(a11*a10);
  a10=(a10*a12);
  a00=(a00+a10);
  a11=(a11*a13);
  a11=(a11*a09);
  a00=(a00+a11);
  if (res[0]!=0) res[0][2]=a00;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_fk(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_fk_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_fk_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_fk_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_fk_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_fk_n_in(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_fk_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_fk_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_fk_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_fk_name_out(casadi_int i) {
  switch (i) {
    case 0: return "pos";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_fk_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_fk_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_fk_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_fk_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


