/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_Cqd_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_Cqd_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};

/* mobile_manipulator_Cqd:(q[7],qd[7],p[85])->(Cqd[7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39, a40, a41, a42, a43, a44, a45, a46, a47;
  casadi_real a48, a49, a50, a51, a52, a53, a54, a55, a56, a57, a58, a59;
  casadi_real a60, a61, a62, a63, a64, a65, a66, a67, a68, a69;
  a00=arg[2]? arg[2][10] : 0;
  a01=-2.0000000000000001e-01;
  a02=arg[1]? arg[1][2] : 0;
  a03=casadi_sq(a02);
  a04=(a01*a03);
  a05=arg[2]? arg[2][11] : 0;
  a06=(a05*a03);
  a06=(a04-a06);
  a07=(a00*a06);
  a08=arg[2]? arg[2][20] : 0;
  a09=arg[0]? arg[0][4] : 0;
  a10=cos(a09);
  a04=(a04*a10);
  a11=arg[2]? arg[2][21] : 0;
  a12=arg[1]? arg[1][4] : 0;
  a02=(a02+a12);
  a12=casadi_sq(a02);
  a13=(a11*a12);
  a13=(a04-a13);
  a14=(a08*a13);
  a15=arg[2]? arg[2][30] : 0;
  a16=arg[0]? arg[0][5] : 0;
  a17=cos(a16);
  a18=(a04*a17);
  a19=arg[1]? arg[1][5] : 0;
  a20=arg[2]? arg[2][31] : 0;
  a21=(a19*a20);
  a22=arg[2]? arg[2][32] : 0;
  a23=(a22*a02);
  a16=sin(a16);
  a24=(a23*a16);
  a24=(a21+a24);
  a25=(a19*a24);
  a26=(a20*a02);
  a26=(a26*a17);
  a27=arg[2]? arg[2][33] : 0;
  a28=(a27*a02);
  a28=(a28*a16);
  a26=(a26+a28);
  a26=(a02*a26);
  a28=(a26*a17);
  a25=(a25+a28);
  a25=(a18-a25);
  a28=(a19*a22);
  a28=(a28*a02);
  a29=(a28*a16);
  a25=(a25+a29);
  a29=(a15*a25);
  a30=arg[2]? arg[2][40] : 0;
  a31=arg[2]? arg[2][42] : 0;
  a32=(a19*a02);
  a33=(a32*a16);
  a34=arg[0]? arg[0][6] : 0;
  a35=sin(a34);
  a33=(a33*a35);
  a36=arg[1]? arg[1][6] : 0;
  a37=(a02*a17);
  a34=cos(a34);
  a38=(a37*a34);
  a39=(a02*a16);
  a39=(a39*a35);
  a38=(a38-a39);
  a39=(a36*a38);
  a33=(a33-a39);
  a39=(a32*a17);
  a40=(a39*a34);
  a33=(a33-a40);
  a40=(a31*a33);
  a41=arg[2]? arg[2][41] : 0;
  a42=(a41*a38);
  a43=arg[2]? arg[2][43] : 0;
  a37=(a37*a35);
  a44=(a02*a34);
  a44=(a44*a16);
  a37=(a37+a44);
  a44=(a43*a37);
  a42=(a42+a44);
  a44=(a42*a37);
  a40=(a40-a44);
  a04=(a04*a16);
  a44=-4.0000000000000002e-01;
  a45=(a44*a12);
  a46=(a45*a17);
  a46=(a46*a16);
  a46=(a04+a46);
  a47=(a46*a34);
  a40=(a40+a47);
  a48=casadi_sq(a19);
  a48=(a44*a48);
  a49=casadi_sq(a17);
  a45=(a45*a49);
  a48=(a48+a45);
  a48=(a48+a18);
  a18=(a48*a35);
  a40=(a40+a18);
  a45=(a19+a36);
  a49=(a43*a45);
  a50=(a31*a38);
  a49=(a49-a50);
  a50=(a45*a49);
  a40=(a40-a50);
  a50=(a30*a40);
  a51=arg[2]? arg[2][50] : 0;
  a52=arg[2]? arg[2][52] : 0;
  a53=(a52*a33);
  a54=3.4999999999999998e-01;
  a55=arg[2]? arg[2][51] : 0;
  a54=(a54+a55);
  a55=(a54*a38);
  a56=arg[2]? arg[2][53] : 0;
  a57=(a56*a37);
  a55=(a55+a57);
  a57=(a55*a37);
  a53=(a53-a57);
  a53=(a53+a47);
  a53=(a53+a18);
  a18=(a56*a45);
  a47=(a52*a38);
  a18=(a18-a47);
  a47=(a45*a18);
  a53=(a53-a47);
  a47=(a51*a53);
  a50=(a50+a47);
  a47=(a50*a35);
  a29=(a29+a47);
  a48=(a48*a34);
  a47=(a31*a37);
  a57=(a41*a45);
  a47=(a47+a57);
  a57=(a45*a47);
  a57=(a48-a57);
  a36=(a36*a37);
  a39=(a39*a35);
  a36=(a36+a39);
  a32=(a32*a34);
  a32=(a32*a16);
  a36=(a36+a32);
  a32=(a31*a36);
  a57=(a57+a32);
  a42=(a42*a38);
  a57=(a57-a42);
  a46=(a46*a35);
  a57=(a57-a46);
  a42=(a30*a57);
  a32=(a52*a37);
  a39=(a54*a45);
  a32=(a32+a39);
  a39=(a45*a32);
  a48=(a48-a39);
  a39=(a52*a36);
  a48=(a48+a39);
  a55=(a55*a38);
  a48=(a48-a55);
  a48=(a48-a46);
  a46=(a51*a48);
  a42=(a42+a46);
  a46=(a42*a34);
  a29=(a29+a46);
  a46=(a29*a17);
  a14=(a14+a46);
  a46=(a19*a27);
  a23=(a23*a17);
  a23=(a46-a23);
  a55=(a19*a23);
  a26=(a26*a16);
  a55=(a55+a26);
  a04=(a04-a55);
  a28=(a28*a17);
  a04=(a04-a28);
  a28=(a15*a04);
  a55=(a50*a34);
  a28=(a28+a55);
  a55=(a42*a35);
  a28=(a28-a55);
  a55=(a28*a16);
  a14=(a14+a55);
  a55=(a14*a10);
  a07=(a07+a55);
  a49=(a49*a38);
  a55=(a41*a36);
  a49=(a49-a55);
  a55=(a43*a33);
  a49=(a49-a55);
  a47=(a47*a37);
  a49=(a49-a47);
  a47=2.0000000000000001e-01;
  a55=(a47*a03);
  a09=sin(a09);
  a55=(a55*a09);
  a49=(a49+a55);
  a26=-8.0000000000000004e-01;
  a26=(a26*a19);
  a26=(a26*a02);
  a26=(a26*a16);
  a49=(a49+a26);
  a39=(a30*a49);
  a18=(a18*a38);
  a58=(a54*a36);
  a18=(a18-a58);
  a58=(a56*a33);
  a18=(a18-a58);
  a32=(a32*a37);
  a18=(a18-a32);
  a18=(a18+a55);
  a18=(a18+a26);
  a26=(a51*a18);
  a39=(a39+a26);
  a26=arg[2]? arg[2][22] : 0;
  a12=(a26*a12);
  a12=(a55-a12);
  a32=(a08*a12);
  a39=(a39+a32);
  a23=(a02*a23);
  a23=(a23*a17);
  a55=(a55+a23);
  a24=(a02*a24);
  a24=(a24*a16);
  a55=(a55-a24);
  a46=(a46*a02);
  a46=(a46*a17);
  a55=(a55+a46);
  a21=(a21*a02);
  a21=(a21*a16);
  a55=(a55-a21);
  a21=(a15*a55);
  a39=(a39+a21);
  a21=(a39*a09);
  a07=(a07-a21);
  a21=arg[2]? arg[2][1] : 0;
  a46=arg[2]? arg[2][0] : 0;
  a21=(a21*a46);
  a21=(a21*a03);
  a07=(a07-a21);
  a21=arg[0]? arg[0][2] : 0;
  a24=cos(a21);
  a23=(a07*a24);
  a32=(a14*a09);
  a58=(a39*a10);
  a32=(a32+a58);
  a58=arg[2]? arg[2][2] : 0;
  a58=(a58*a46);
  a58=(a58*a03);
  a32=(a32-a58);
  a58=arg[2]? arg[2][12] : 0;
  a46=(a58*a00);
  a59=(a46*a03);
  a32=(a32-a59);
  a21=sin(a21);
  a59=(a32*a21);
  a23=(a23-a59);
  if (res[0]!=0) res[0][0]=a23;
  a07=(a07*a21);
  a32=(a32*a24);
  a07=(a07+a32);
  if (res[0]!=0) res[0][1]=a07;
  a07=arg[2]? arg[2][48] : 0;
  a32=(a07*a33);
  a24=arg[2]? arg[2][46] : 0;
  a21=(a24*a36);
  a32=(a32-a21);
  a21=arg[2]? arg[2][45] : 0;
  a21=(a21*a45);
  a23=arg[2]? arg[2][47] : 0;
  a59=(a23*a37);
  a21=(a21-a59);
  a59=arg[2]? arg[2][49] : 0;
  a60=(a59*a38);
  a21=(a21+a60);
  a60=(a37*a21);
  a32=(a32-a60);
  a60=(a23*a45);
  a61=arg[2]? arg[2][44] : 0;
  a62=(a61*a37);
  a60=(a60-a62);
  a62=(a07*a38);
  a60=(a60+a62);
  a62=(a45*a60);
  a32=(a32-a62);
  a41=(a41*a30);
  a62=(a41*a49);
  a32=(a32+a62);
  a54=(a51*a54);
  a62=(a54*a18);
  a32=(a32+a62);
  a31=(a31*a30);
  a62=(a31*a57);
  a32=(a32-a62);
  a52=(a51*a52);
  a62=(a52*a48);
  a32=(a32-a62);
  a62=(a32*a34);
  a63=arg[2]? arg[2][37] : 0;
  a64=(a19*a63);
  a65=arg[2]? arg[2][38] : 0;
  a66=(a65*a02);
  a67=(a66*a17);
  a67=(a64+a67);
  a68=arg[2]? arg[2][34] : 0;
  a69=(a68*a02);
  a69=(a69*a16);
  a67=(a67-a69);
  a69=(a19*a67);
  a62=(a62-a69);
  a61=(a61*a33);
  a69=(a07*a36);
  a61=(a61-a69);
  a69=(a59*a45);
  a07=(a07*a37);
  a69=(a69-a07);
  a24=(a24*a38);
  a69=(a69+a24);
  a45=(a45*a69);
  a61=(a61+a45);
  a21=(a38*a21);
  a61=(a61-a21);
  a31=(a31*a40);
  a61=(a61+a31);
  a52=(a52*a53);
  a61=(a61+a52);
  a43=(a43*a30);
  a52=(a43*a49);
  a61=(a61-a52);
  a56=(a51*a56);
  a52=(a56*a18);
  a61=(a61-a52);
  a52=(a61*a35);
  a62=(a62-a52);
  a52=4.0000000000000002e-01;
  a30=(a52*a30);
  a30=(a30*a49);
  a62=(a62+a30);
  a51=(a52*a51);
  a51=(a51*a18);
  a62=(a62+a51);
  a20=(a20*a15);
  a51=(a20*a55);
  a62=(a62+a51);
  a22=(a22*a15);
  a51=(a22*a25);
  a62=(a62-a51);
  a51=arg[2]? arg[2][35] : 0;
  a51=(a19*a51);
  a18=arg[2]? arg[2][39] : 0;
  a30=(a18*a02);
  a30=(a30*a17);
  a51=(a51+a30);
  a63=(a63*a02);
  a63=(a63*a16);
  a51=(a51-a63);
  a51=(a02*a51);
  a63=(a51*a16);
  a62=(a62-a63);
  a65=(a19*a65);
  a65=(a65*a02);
  a63=(a65*a17);
  a62=(a62-a63);
  a63=arg[2]? arg[2][36] : 0;
  a30=(a19*a63);
  a30=(a30*a02);
  a30=(a30*a16);
  a62=(a62-a30);
  a62=(a62*a17);
  a18=(a19*a18);
  a63=(a63*a02);
  a63=(a63*a17);
  a63=(a18+a63);
  a66=(a66*a16);
  a63=(a63-a66);
  a66=(a19*a63);
  a61=(a61*a34);
  a66=(a66+a61);
  a32=(a32*a35);
  a66=(a66+a32);
  a22=(a22*a04);
  a66=(a66+a22);
  a27=(a27*a15);
  a55=(a27*a55);
  a66=(a66-a55);
  a51=(a51*a17);
  a66=(a66-a51);
  a19=(a19*a68);
  a19=(a19*a02);
  a19=(a19*a17);
  a66=(a66-a19);
  a65=(a65*a16);
  a66=(a66-a65);
  a66=(a66*a16);
  a62=(a62-a66);
  a14=(a47*a14);
  a14=(a14*a09);
  a14=(a62+a14);
  a47=(a47*a39);
  a47=(a47*a10);
  a14=(a14+a47);
  a11=(a11*a08);
  a11=(a11*a12);
  a14=(a14+a11);
  a46=(a46*a06);
  a14=(a14-a46);
  a26=(a26*a08);
  a26=(a26*a13);
  a14=(a14-a26);
  a01=(a01*a58);
  a01=(a01*a00);
  a01=(a01*a03);
  a14=(a14+a01);
  a05=(a05*a58);
  a05=(a05*a00);
  a05=(a05*a03);
  a14=(a14-a05);
  if (res[0]!=0) res[0][2]=a14;
  a28=(a28*a17);
  a29=(a29*a16);
  a28=(a28-a29);
  if (res[0]!=0) res[0][3]=a28;
  a62=(a62+a11);
  a62=(a62-a26);
  if (res[0]!=0) res[0][4]=a62;
  a23=(a23*a33);
  a59=(a59*a36);
  a23=(a23-a59);
  a38=(a38*a60);
  a23=(a23+a38);
  a37=(a37*a69);
  a23=(a23+a37);
  a52=(a52*a42);
  a52=(a52*a35);
  a52=(a23+a52);
  a44=(a44*a50);
  a44=(a44*a34);
  a52=(a52+a44);
  a43=(a43*a57);
  a52=(a52+a43);
  a56=(a56*a48);
  a52=(a52+a56);
  a27=(a27*a25);
  a52=(a52+a27);
  a67=(a02*a67);
  a67=(a67*a17);
  a52=(a52+a67);
  a63=(a02*a63);
  a63=(a63*a16);
  a52=(a52+a63);
  a41=(a41*a40);
  a52=(a52-a41);
  a54=(a54*a53);
  a52=(a52-a54);
  a20=(a20*a04);
  a52=(a52-a20);
  a64=(a64*a02);
  a64=(a64*a17);
  a52=(a52-a64);
  a18=(a18*a02);
  a18=(a18*a16);
  a52=(a52-a18);
  if (res[0]!=0) res[0][5]=a52;
  a23=(a23+a43);
  a23=(a23+a56);
  a23=(a23-a41);
  a23=(a23-a54);
  if (res[0]!=0) res[0][6]=a23;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_Cqd_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_Cqd_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_Cqd_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_Cqd_n_in(void) { return 3;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_Cqd_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_Cqd_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_Cqd_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "qd";
    case 2: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_Cqd_name_out(casadi_int i) {
  switch (i) {
    case 0: return "Cqd";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_Cqd_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s0;
    case 2: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_Cqd_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 3;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_Cqd_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 3*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


