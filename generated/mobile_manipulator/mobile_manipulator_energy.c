/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_energy_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_energy_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_energy_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_energy_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};
static const casadi_int casadi_s2[3] = {1, 1, 1};

/* mobile_manipulator_energy:(q[7],qd[7],p[85])->(T,V) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39, a40, a41, a42, a43, a44, a45, a46, a47;
  casadi_real a48;
  a00=5.0000000000000000e-01;
  a01=arg[2]? arg[2][6] : 0;
  a01=(a00*a01);
  a02=arg[1]? arg[1][2] : 0;
  a03=casadi_sq(a02);
  a01=(a01*a03);
  a04=arg[2]? arg[2][0] : 0;
  a05=(a00*a04);
  a06=arg[2]? arg[2][1] : 0;
  a07=(a06*a02);
  a08=arg[1]? arg[1][1] : 0;
  a09=arg[0]? arg[0][2] : 0;
  a10=cos(a09);
  a11=(a08*a10);
  a07=(a07+a11);
  a12=arg[1]? arg[1][0] : 0;
  a09=sin(a09);
  a13=(a12*a09);
  a07=(a07-a13);
  a07=casadi_sq(a07);
  a12=(a12*a10);
  a08=(a08*a09);
  a12=(a12+a08);
  a08=arg[2]? arg[2][2] : 0;
  a14=(a08*a02);
  a14=(a12-a14);
  a14=casadi_sq(a14);
  a07=(a07+a14);
  a05=(a05*a07);
  a01=(a01+a05);
  a05=arg[2]? arg[2][40] : 0;
  a07=(a00*a05);
  a14=arg[0]? arg[0][4] : 0;
  a15=cos(a14);
  a16=(a12*a15);
  a17=2.0000000000000001e-01;
  a18=(a17*a02);
  a19=(a18+a11);
  a19=(a19-a13);
  a14=sin(a14);
  a20=(a19*a14);
  a16=(a16+a20);
  a20=arg[0]? arg[0][5] : 0;
  a21=cos(a20);
  a22=(a16*a21);
  a23=arg[1]? arg[1][3] : 0;
  a20=sin(a20);
  a24=(a23*a20);
  a25=(a22-a24);
  a26=arg[0]? arg[0][6] : 0;
  a27=sin(a26);
  a28=(a25*a27);
  a29=arg[2]? arg[2][42] : 0;
  a30=arg[1]? arg[1][4] : 0;
  a30=(a02+a30);
  a31=(a30*a21);
  a32=(a31*a27);
  a26=cos(a26);
  a33=(a30*a26);
  a33=(a33*a20);
  a32=(a32+a33);
  a33=(a29*a32);
  a33=(a28-a33);
  a34=-4.0000000000000002e-01;
  a35=arg[1]? arg[1][5] : 0;
  a36=(a34*a35);
  a37=(a23*a21);
  a36=(a36+a37);
  a38=(a16*a20);
  a36=(a36+a38);
  a39=(a36*a26);
  a33=(a33+a39);
  a40=arg[2]? arg[2][41] : 0;
  a41=arg[1]? arg[1][6] : 0;
  a41=(a35+a41);
  a42=(a40*a41);
  a33=(a33-a42);
  a33=casadi_sq(a33);
  a42=arg[2]? arg[2][43] : 0;
  a43=(a42*a41);
  a25=(a25*a26);
  a43=(a43+a25);
  a31=(a31*a26);
  a44=(a30*a20);
  a44=(a44*a27);
  a31=(a31-a44);
  a44=(a29*a31);
  a43=(a43-a44);
  a36=(a36*a27);
  a43=(a43-a36);
  a43=casadi_sq(a43);
  a33=(a33+a43);
  a43=(a40*a31);
  a19=(a19*a15);
  a43=(a43+a19);
  a44=(a42*a32);
  a43=(a43+a44);
  a44=(a12*a14);
  a43=(a43-a44);
  a45=4.0000000000000002e-01;
  a46=(a45*a30);
  a46=(a46*a21);
  a43=(a43+a46);
  a43=casadi_sq(a43);
  a33=(a33+a43);
  a07=(a07*a33);
  a01=(a01+a07);
  a07=arg[2]? arg[2][16] : 0;
  a07=(a00*a07);
  a07=(a07*a03);
  a01=(a01+a07);
  a07=arg[2]? arg[2][10] : 0;
  a03=(a00*a07);
  a23=casadi_sq(a23);
  a33=arg[2]? arg[2][12] : 0;
  a43=(a33*a02);
  a12=(a12-a43);
  a12=casadi_sq(a12);
  a12=(a23+a12);
  a43=arg[2]? arg[2][11] : 0;
  a02=(a43*a02);
  a18=(a18+a02);
  a18=(a18+a11);
  a18=(a18-a13);
  a18=casadi_sq(a18);
  a12=(a12+a18);
  a03=(a03*a12);
  a01=(a01+a03);
  a03=arg[2]? arg[2][50] : 0;
  a12=(a00*a03);
  a18=arg[2]? arg[2][52] : 0;
  a13=(a18*a32);
  a28=(a28-a13);
  a28=(a28+a39);
  a39=3.4999999999999998e-01;
  a13=arg[2]? arg[2][51] : 0;
  a39=(a39+a13);
  a13=(a39*a41);
  a28=(a28-a13);
  a28=casadi_sq(a28);
  a13=arg[2]? arg[2][53] : 0;
  a11=(a13*a41);
  a11=(a11+a25);
  a25=(a18*a31);
  a11=(a11-a25);
  a11=(a11-a36);
  a11=casadi_sq(a11);
  a28=(a28+a11);
  a11=(a39*a31);
  a11=(a11+a19);
  a36=(a13*a32);
  a11=(a11+a36);
  a11=(a11-a44);
  a11=(a11+a46);
  a11=casadi_sq(a11);
  a28=(a28+a11);
  a12=(a12*a28);
  a01=(a01+a12);
  a12=(a00*a35);
  a28=arg[2]? arg[2][35] : 0;
  a28=(a35*a28);
  a11=arg[2]? arg[2][39] : 0;
  a46=(a11*a30);
  a46=(a46*a21);
  a28=(a28+a46);
  a46=arg[2]? arg[2][37] : 0;
  a36=(a46*a30);
  a36=(a36*a20);
  a28=(a28-a36);
  a12=(a12*a28);
  a01=(a01+a12);
  a12=arg[2]? arg[2][26] : 0;
  a12=(a00*a12);
  a28=casadi_sq(a30);
  a12=(a12*a28);
  a01=(a01+a12);
  a12=arg[2]? arg[2][20] : 0;
  a28=(a00*a12);
  a36=arg[2]? arg[2][21] : 0;
  a25=(a36*a30);
  a25=(a25+a19);
  a25=(a25-a44);
  a25=casadi_sq(a25);
  a23=(a23+a25);
  a25=arg[2]? arg[2][22] : 0;
  a02=(a25*a30);
  a16=(a16-a02);
  a16=casadi_sq(a16);
  a23=(a23+a16);
  a28=(a28*a23);
  a01=(a01+a28);
  a28=arg[2]? arg[2][30] : 0;
  a23=(a00*a28);
  a37=(a37+a38);
  a38=arg[2]? arg[2][31] : 0;
  a16=(a35*a38);
  a37=(a37-a16);
  a16=arg[2]? arg[2][32] : 0;
  a02=(a16*a30);
  a47=(a02*a20);
  a37=(a37-a47);
  a37=casadi_sq(a37);
  a47=arg[2]? arg[2][33] : 0;
  a48=(a35*a47);
  a48=(a48+a22);
  a48=(a48-a24);
  a02=(a02*a21);
  a48=(a48-a02);
  a48=casadi_sq(a48);
  a37=(a37+a48);
  a19=(a19-a44);
  a44=(a38*a30);
  a44=(a44*a21);
  a19=(a19+a44);
  a44=(a47*a30);
  a44=(a44*a20);
  a19=(a19+a44);
  a19=casadi_sq(a19);
  a37=(a37+a19);
  a23=(a23*a37);
  a01=(a01+a23);
  a23=(a00*a41);
  a37=arg[2]? arg[2][45] : 0;
  a37=(a37*a41);
  a19=arg[2]? arg[2][47] : 0;
  a44=(a19*a32);
  a37=(a37-a44);
  a44=arg[2]? arg[2][49] : 0;
  a48=(a44*a31);
  a37=(a37+a48);
  a23=(a23*a37);
  a01=(a01+a23);
  a23=(a00*a31);
  a44=(a44*a41);
  a37=arg[2]? arg[2][48] : 0;
  a48=(a37*a32);
  a44=(a44-a48);
  a48=arg[2]? arg[2][46] : 0;
  a48=(a48*a31);
  a44=(a44+a48);
  a23=(a23*a44);
  a01=(a01+a23);
  a23=(a00*a32);
  a19=(a19*a41);
  a41=arg[2]? arg[2][44] : 0;
  a41=(a41*a32);
  a19=(a19-a41);
  a37=(a37*a31);
  a19=(a19+a37);
  a23=(a23*a19);
  a01=(a01-a23);
  a00=(a00*a30);
  a11=(a35*a11);
  a23=arg[2]? arg[2][36] : 0;
  a23=(a23*a30);
  a23=(a23*a21);
  a11=(a11+a23);
  a23=arg[2]? arg[2][38] : 0;
  a23=(a23*a30);
  a19=(a23*a20);
  a11=(a11-a19);
  a00=(a00*a11);
  a00=(a00*a21);
  a01=(a01+a00);
  a00=-5.0000000000000000e-01;
  a00=(a00*a30);
  a35=(a35*a46);
  a23=(a23*a21);
  a35=(a35+a23);
  a23=arg[2]? arg[2][34] : 0;
  a23=(a23*a30);
  a23=(a23*a20);
  a35=(a35-a23);
  a00=(a00*a35);
  a00=(a00*a20);
  a01=(a01+a00);
  if (res[0]!=0) res[0][0]=a01;
  a01=arg[2]? arg[2][3] : 0;
  a00=arg[2]? arg[2][56] : 0;
  a01=(a01*a00);
  a35=arg[2]? arg[2][54] : 0;
  a23=arg[0]? arg[0][0] : 0;
  a30=(a06*a10);
  a30=(a23+a30);
  a46=(a08*a09);
  a30=(a30-a46);
  a30=(a35*a30);
  a01=(a01+a30);
  a30=arg[2]? arg[2][55] : 0;
  a46=arg[0]? arg[0][1] : 0;
  a06=(a06*a09);
  a06=(a46+a06);
  a08=(a08*a10);
  a06=(a06+a08);
  a06=(a30*a06);
  a01=(a01+a06);
  a04=(a04*a01);
  a01=(a17*a10);
  a23=(a23+a01);
  a01=(a10*a15);
  a06=(a09*a14);
  a01=(a01-a06);
  a06=(a01*a21);
  a08=(a06*a26);
  a11=(a01*a20);
  a11=(a11*a27);
  a08=(a08-a11);
  a11=(a40*a08);
  a11=(a23+a11);
  a14=(a10*a14);
  a15=(a15*a09);
  a14=(a14+a15);
  a15=(a29*a14);
  a11=(a11-a15);
  a06=(a06*a27);
  a15=(a01*a26);
  a15=(a15*a20);
  a06=(a06+a15);
  a15=(a42*a06);
  a11=(a11+a15);
  a15=(a45*a01);
  a15=(a15*a21);
  a11=(a11+a15);
  a11=(a35*a11);
  a17=(a17*a09);
  a46=(a46+a17);
  a17=(a14*a21);
  a19=(a17*a26);
  a37=(a14*a20);
  a37=(a37*a27);
  a19=(a19-a37);
  a37=(a40*a19);
  a37=(a46+a37);
  a29=(a29*a01);
  a37=(a37+a29);
  a17=(a17*a27);
  a29=(a14*a26);
  a29=(a29*a20);
  a17=(a17+a29);
  a29=(a42*a17);
  a37=(a37+a29);
  a29=(a45*a14);
  a29=(a29*a21);
  a37=(a37+a29);
  a37=(a30*a37);
  a11=(a11+a37);
  a37=7.7000000000000002e-01;
  a31=arg[0]? arg[0][3] : 0;
  a37=(a37+a31);
  a34=(a34*a20);
  a34=(a37+a34);
  a41=(a21*a27);
  a32=(a26*a20);
  a41=(a41+a32);
  a40=(a40*a41);
  a40=(a34-a40);
  a26=(a21*a26);
  a27=(a20*a27);
  a26=(a26-a27);
  a42=(a42*a26);
  a40=(a40+a42);
  a40=(a00*a40);
  a11=(a11+a40);
  a05=(a05*a11);
  a04=(a04+a05);
  a05=(a43*a10);
  a05=(a23+a05);
  a11=(a33*a09);
  a05=(a05-a11);
  a05=(a35*a05);
  a43=(a43*a09);
  a43=(a46+a43);
  a33=(a33*a10);
  a43=(a43+a33);
  a43=(a30*a43);
  a05=(a05+a43);
  a43=arg[2]? arg[2][13] : 0;
  a45=(a45+a43);
  a45=(a45+a31);
  a45=(a00*a45);
  a05=(a05+a45);
  a07=(a07*a05);
  a04=(a04+a07);
  a07=(a18*a14);
  a07=(a23-a07);
  a06=(a13*a06);
  a07=(a07+a06);
  a08=(a39*a08);
  a07=(a07+a08);
  a07=(a07+a15);
  a07=(a35*a07);
  a18=(a18*a01);
  a18=(a46+a18);
  a17=(a13*a17);
  a18=(a18+a17);
  a19=(a39*a19);
  a18=(a18+a19);
  a18=(a18+a29);
  a18=(a30*a18);
  a07=(a07+a18);
  a13=(a13*a26);
  a34=(a34+a13);
  a39=(a39*a41);
  a34=(a34-a39);
  a34=(a00*a34);
  a07=(a07+a34);
  a03=(a03*a07);
  a04=(a04+a03);
  a03=(a36*a01);
  a03=(a23+a03);
  a07=(a25*a14);
  a03=(a03-a07);
  a03=(a35*a03);
  a36=(a36*a14);
  a36=(a46+a36);
  a25=(a25*a01);
  a36=(a36+a25);
  a36=(a30*a36);
  a03=(a03+a36);
  a36=6.5000000000000002e-01;
  a36=(a36+a31);
  a31=arg[2]? arg[2][23] : 0;
  a36=(a36+a31);
  a36=(a00*a36);
  a03=(a03+a36);
  a12=(a12*a03);
  a04=(a04+a12);
  a12=(a16*a14);
  a23=(a23-a12);
  a12=(a38*a01);
  a12=(a12*a21);
  a23=(a23+a12);
  a12=(a47*a01);
  a12=(a12*a20);
  a23=(a23+a12);
  a35=(a35*a23);
  a16=(a16*a01);
  a46=(a46+a16);
  a16=(a38*a14);
  a16=(a16*a21);
  a46=(a46+a16);
  a14=(a47*a14);
  a14=(a14*a20);
  a46=(a46+a14);
  a30=(a30*a46);
  a35=(a35+a30);
  a47=(a47*a21);
  a37=(a37+a47);
  a38=(a38*a20);
  a37=(a37-a38);
  a00=(a00*a37);
  a35=(a35+a00);
  a28=(a28*a35);
  a04=(a04+a28);
  a04=(-a04);
  if (res[1]!=0) res[1][0]=a04;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_energy(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_energy_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_energy_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_energy_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_energy_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_energy_n_in(void) { return 3;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_energy_n_out(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_energy_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_energy_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "qd";
    case 2: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_energy_name_out(casadi_int i) {
  switch (i) {
    case 0: return "T";
    case 1: return "V";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_energy_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s0;
    case 2: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_energy_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    case 1: return casadi_s2;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_energy_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 3;
  if (sz_res) *sz_res = 2;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_energy_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 3*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 2*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


