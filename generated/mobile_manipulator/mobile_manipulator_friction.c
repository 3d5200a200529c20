/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_friction_ ## ID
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
#define casadi_sq CASADI_PREFIX(sq)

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

casadi_real casadi_sq(casadi_real x) { return x*x;}

/* Configuration this file was compiled with */
CASADI_SYMBOL_EXPORT void mobile_manipulator_friction_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_friction_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_friction_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};

/* mobile_manipulator_friction:(qd[7],p[85])->(tau_f[7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a0, a1, a2, a3, a4, a5, a6;
  a0=arg[0]? arg[0][0] : 0;
  a1=arg[1]? arg[1][57] : 0;
  a1=(a0*a1);
  a2=arg[1]? arg[1][58] : 0;
  a3=arg[1]? arg[1][59] : 0;
  a3=(a3-a2);
  a4=casadi_sq(a0);
  a5=arg[1]? arg[1][60] : 0;
  a5=casadi_sq(a5);
  a4=(a4/a5);
  a4=(-a4);
  a4=exp(a4);
  a3=(a3*a4);
  a2=(a2+a3);
  a3=100.;
  a0=(a3*a0);
  a0=tanh(a0);
  a2=(a2*a0);
  a1=(a1+a2);
  if (res[0]!=0) res[0][0]=a1;
  a1=arg[0]? arg[0][1] : 0;
  a2=arg[1]? arg[1][61] : 0;
  a2=(a1*a2);
  a0=arg[1]? arg[1][62] : 0;
  a4=arg[1]? arg[1][63] : 0;
  a4=(a4-a0);
  a5=casadi_sq(a1);
  a6=arg[1]? arg[1][64] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a0=(a0+a4);
  a1=(a3*a1);
  a1=tanh(a1);
  a0=(a0*a1);
  a2=(a2+a0);
  if (res[0]!=0) res[0][1]=a2;
  a2=arg[1]? arg[1][65] : 0;
  a0=arg[0]? arg[0][2] : 0;
  a2=(a2*a0);
  a1=arg[1]? arg[1][66] : 0;
  a4=arg[1]? arg[1][67] : 0;
  a4=(a4-a1);
  a5=casadi_sq(a0);
  a6=arg[1]? arg[1][68] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a1=(a1+a4);
  a0=(a3*a0);
  a0=tanh(a0);
  a1=(a1*a0);
  a2=(a2+a1);
  if (res[0]!=0) res[0][2]=a2;
  a2=arg[1]? arg[1][69] : 0;
  a1=arg[0]? arg[0][3] : 0;
  a2=(a2*a1);
  a0=arg[1]? arg[1][70] : 0;
  a4=arg[1]? arg[1][71] : 0;
  a4=(a4-a0);
  a5=casadi_sq(a1);
  a6=arg[1]? arg[1][72] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a0=(a0+a4);
  a1=(a3*a1);
  a1=tanh(a1);
  a0=(a0*a1);
  a2=(a2+a0);
  if (res[0]!=0) res[0][3]=a2;
  a2=arg[0]? arg[0][4] : 0;
  a0=arg[1]? arg[1][73] : 0;
  a0=(a2*a0);
  a1=arg[1]? arg[1][74] : 0;
  a4=arg[1]? arg[1][75] : 0;
  a4=(a4-a1);
  a5=casadi_sq(a2);
  a6=arg[1]? arg[1][76] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a1=(a1+a4);
  a2=(a3*a2);
  a2=tanh(a2);
  a1=(a1*a2);
  a0=(a0+a1);
  if (res[0]!=0) res[0][4]=a0;
  a0=arg[0]? arg[0][5] : 0;
  a1=arg[1]? arg[1][77] : 0;
  a1=(a0*a1);
  a2=arg[1]? arg[1][78] : 0;
  a4=arg[1]? arg[1][79] : 0;
  a4=(a4-a2);
  a5=casadi_sq(a0);
  a6=arg[1]? arg[1][80] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a2=(a2+a4);
  a0=(a3*a0);
  a0=tanh(a0);
  a2=(a2*a0);
  a1=(a1+a2);
  if (res[0]!=0) res[0][5]=a1;
  a1=arg[0]? arg[0][6] : 0;
  a2=arg[1]? arg[1][81] : 0;
  a2=(a1*a2);
  a0=arg[1]? arg[1][82] : 0;
  a4=arg[1]? arg[1][83] : 0;
  a4=(a4-a0);
  a5=casadi_sq(a1);
  a6=arg[1]? arg[1][84] : 0;
  a6=casadi_sq(a6);
  a5=(a5/a6);
  a5=(-a5);
  a5=exp(a5);
  a4=(a4*a5);
  a0=(a0+a4);
  a3=(a3*a1);
  a3=tanh(a3);
  a0=(a0*a3);
  a2=(a2+a0);
  if (res[0]!=0) res[0][6]=a2;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_friction(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_friction_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_friction_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_friction_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_friction_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_friction_n_in(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_friction_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_friction_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_friction_name_in(casadi_int i) {
  switch (i) {
    case 0: return "qd";
    case 1: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_friction_name_out(casadi_int i) {
  switch (i) {
    case 0: return "tau_f";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_friction_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_friction_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_friction_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_friction_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


