/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_rnea_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_rnea_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};

/* mobile_manipulator_rnea:(q[7],qd[7],qdd[7],p[85])->(tau[7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39, a40, a41, a42, a43, a44, a45, a46, a47;
  casadi_real a48, a49, a50, a51, a52, a53, a54, a55, a56, a57, a58, a59;
  casadi_real a60, a61, a62, a63, a64, a65, a66, a67, a68, a69, a70, a71;
  casadi_real a72, a73, a74, a75, a76, a77, a78, a79, a80, a81, a82;
  a00=arg[3]? arg[3][0] : 0;
  a01=arg[2]? arg[2][0] : 0;
  a02=arg[3]? arg[3][54] : 0;
  a01=(a01-a02);
  a02=arg[0]? arg[0][2] : 0;
  a03=cos(a02);
  a04=(a01*a03);
  a05=arg[2]? arg[2][1] : 0;
  a06=arg[3]? arg[3][55] : 0;
  a05=(a05-a06);
  a02=sin(a02);
  a06=(a05*a02);
  a07=(a04+a06);
  a08=arg[3]? arg[3][1] : 0;
  a09=arg[1]? arg[1][2] : 0;
  a10=casadi_sq(a09);
  a11=(a08*a10);
  a07=(a07-a11);
  a11=arg[3]? arg[3][2] : 0;
  a12=arg[2]? arg[2][2] : 0;
  a13=(a11*a12);
  a07=(a07-a13);
  a13=(a00*a07);
  a14=arg[3]? arg[3][10] : 0;
  a15=-2.0000000000000001e-01;
  a15=(a15*a10);
  a15=(a15+a04);
  a15=(a15+a06);
  a06=arg[3]? arg[3][11] : 0;
  a04=(a06*a10);
  a04=(a15-a04);
  a16=arg[3]? arg[3][12] : 0;
  a17=(a16*a12);
  a04=(a04-a17);
  a17=(a14*a04);
  a13=(a13+a17);
  a17=arg[3]? arg[3][20] : 0;
  a18=2.0000000000000001e-01;
  a19=(a18*a12);
  a05=(a05*a03);
  a20=(a19+a05);
  a01=(a01*a02);
  a20=(a20-a01);
  a21=arg[0]? arg[0][4] : 0;
  a22=sin(a21);
  a23=(a20*a22);
  a21=cos(a21);
  a24=(a15*a21);
  a23=(a23+a24);
  a24=arg[3]? arg[3][21] : 0;
  a25=arg[1]? arg[1][4] : 0;
  a09=(a09+a25);
  a25=casadi_sq(a09);
  a26=(a24*a25);
  a26=(a23-a26);
  a27=arg[3]? arg[3][22] : 0;
  a28=arg[2]? arg[2][4] : 0;
  a28=(a12+a28);
  a29=(a27*a28);
  a26=(a26-a29);
  a29=(a17*a26);
  a30=arg[3]? arg[3][30] : 0;
  a31=arg[2]? arg[2][5] : 0;
  a32=arg[3]? arg[3][33] : 0;
  a33=(a31*a32);
  a34=arg[1]? arg[1][5] : 0;
  a35=arg[3]? arg[3][31] : 0;
  a36=(a34*a35);
  a37=arg[3]? arg[3][32] : 0;
  a38=(a37*a09);
  a39=arg[0]? arg[0][5] : 0;
  a40=sin(a39);
  a41=(a38*a40);
  a36=(a36+a41);
  a41=(a34*a36);
  a33=(a33-a41);
  a39=cos(a39);
  a41=(a23*a39);
  a33=(a33+a41);
  a42=(a28*a39);
  a43=(a34*a09);
  a44=(a43*a40);
  a42=(a42-a44);
  a44=(a37*a42);
  a33=(a33-a44);
  a44=arg[2]? arg[2][3] : 0;
  a45=arg[3]? arg[3][56] : 0;
  a44=(a44-a45);
  a45=(a44*a40);
  a33=(a33-a45);
  a46=(a35*a09);
  a46=(a46*a39);
  a47=(a32*a09);
  a47=(a47*a40);
  a46=(a46+a47);
  a46=(a09*a46);
  a47=(a46*a39);
  a33=(a33-a47);
  a47=(a30*a33);
  a48=arg[3]? arg[3][40] : 0;
  a49=-4.0000000000000002e-01;
  a50=(a49*a31);
  a51=(a44*a39);
  a50=(a50+a51);
  a23=(a23*a40);
  a50=(a50+a23);
  a52=(a49*a25);
  a53=(a52*a39);
  a53=(a53*a40);
  a50=(a50+a53);
  a53=arg[0]? arg[0][6] : 0;
  a54=cos(a53);
  a55=(a50*a54);
  a56=arg[3]? arg[3][42] : 0;
  a57=(a28*a40);
  a43=(a43*a39);
  a57=(a57+a43);
  a43=(a57*a54);
  a58=arg[1]? arg[1][6] : 0;
  a59=(a09*a39);
  a60=(a59*a54);
  a61=(a09*a40);
  a53=sin(a53);
  a61=(a61*a53);
  a60=(a60-a61);
  a61=(a58*a60);
  a43=(a43+a61);
  a61=(a42*a53);
  a43=(a43+a61);
  a61=(a56*a43);
  a62=arg[3]? arg[3][41] : 0;
  a63=(a62*a60);
  a64=arg[3]? arg[3][43] : 0;
  a59=(a59*a53);
  a65=(a09*a54);
  a65=(a65*a40);
  a59=(a59+a65);
  a65=(a64*a59);
  a63=(a63+a65);
  a65=(a63*a59);
  a61=(a61+a65);
  a61=(a55-a61);
  a65=casadi_sq(a34);
  a65=(a49*a65);
  a65=(a65+a41);
  a65=(a65-a45);
  a45=casadi_sq(a39);
  a52=(a52*a45);
  a65=(a65+a52);
  a52=(a65*a53);
  a61=(a61+a52);
  a45=arg[2]? arg[2][6] : 0;
  a45=(a31+a45);
  a41=(a62*a45);
  a61=(a61-a41);
  a41=(a34+a58);
  a66=(a64*a41);
  a67=(a56*a60);
  a66=(a66-a67);
  a67=(a41*a66);
  a61=(a61-a67);
  a67=(a48*a61);
  a68=arg[3]? arg[3][50] : 0;
  a69=arg[3]? arg[3][52] : 0;
  a70=(a69*a43);
  a71=3.4999999999999998e-01;
  a72=arg[3]? arg[3][51] : 0;
  a71=(a71+a72);
  a72=(a71*a60);
  a73=arg[3]? arg[3][53] : 0;
  a74=(a73*a59);
  a72=(a72+a74);
  a74=(a72*a59);
  a70=(a70+a74);
  a55=(a55-a70);
  a55=(a55+a52);
  a52=(a71*a45);
  a55=(a55-a52);
  a52=(a73*a41);
  a70=(a69*a60);
  a52=(a52-a70);
  a70=(a41*a52);
  a55=(a55-a70);
  a70=(a68*a55);
  a67=(a67+a70);
  a70=(a67*a53);
  a47=(a47+a70);
  a70=(a64*a45);
  a74=(a56*a59);
  a75=(a62*a41);
  a74=(a74+a75);
  a75=(a41*a74);
  a70=(a70-a75);
  a65=(a65*a54);
  a70=(a70+a65);
  a75=(a42*a54);
  a58=(a58*a59);
  a75=(a75-a58);
  a58=(a57*a53);
  a75=(a75-a58);
  a58=(a56*a75);
  a70=(a70-a58);
  a63=(a63*a60);
  a70=(a70-a63);
  a50=(a50*a53);
  a70=(a70-a50);
  a63=(a48*a70);
  a58=(a73*a45);
  a76=(a69*a59);
  a77=(a71*a41);
  a76=(a76+a77);
  a77=(a41*a76);
  a58=(a58-a77);
  a58=(a58+a65);
  a65=(a69*a75);
  a58=(a58-a65);
  a72=(a72*a60);
  a58=(a58-a72);
  a58=(a58-a50);
  a50=(a68*a58);
  a63=(a63+a50);
  a50=(a63*a54);
  a47=(a47+a50);
  a50=(a47*a39);
  a29=(a29+a50);
  a50=(a37*a57);
  a51=(a51-a50);
  a51=(a51+a23);
  a23=(a34*a32);
  a38=(a38*a39);
  a23=(a23-a38);
  a38=(a34*a23);
  a51=(a51-a38);
  a38=(a31*a35);
  a51=(a51-a38);
  a46=(a46*a40);
  a51=(a51-a46);
  a46=(a30*a51);
  a38=(a67*a54);
  a46=(a46+a38);
  a38=(a63*a53);
  a46=(a46-a38);
  a38=(a46*a40);
  a29=(a29+a38);
  a38=(a29*a21);
  a13=(a13+a38);
  a38=(a62*a75);
  a66=(a66*a60);
  a38=(a38+a66);
  a20=(a20*a21);
  a38=(a38+a20);
  a66=(a64*a43);
  a38=(a38+a66);
  a74=(a74*a59);
  a38=(a38-a74);
  a15=(a15*a22);
  a38=(a38-a15);
  a74=4.0000000000000002e-01;
  a66=(a74*a28);
  a66=(a66*a39);
  a38=(a38+a66);
  a50=-8.0000000000000004e-01;
  a50=(a50*a34);
  a50=(a50*a09);
  a50=(a50*a40);
  a38=(a38+a50);
  a72=(a48*a38);
  a65=(a71*a75);
  a52=(a52*a60);
  a65=(a65+a52);
  a65=(a65+a20);
  a52=(a73*a43);
  a65=(a65+a52);
  a76=(a76*a59);
  a65=(a65-a76);
  a65=(a65-a15);
  a65=(a65+a66);
  a65=(a65+a50);
  a50=(a68*a65);
  a72=(a72+a50);
  a50=(a24*a28);
  a50=(a50+a20);
  a25=(a27*a25);
  a50=(a50-a25);
  a50=(a50-a15);
  a25=(a17*a50);
  a72=(a72+a25);
  a25=(a35*a42);
  a25=(a25+a20);
  a20=(a32*a57);
  a25=(a25+a20);
  a25=(a25-a15);
  a23=(a09*a23);
  a23=(a23*a39);
  a25=(a25+a23);
  a36=(a09*a36);
  a36=(a36*a40);
  a25=(a25-a36);
  a36=(a30*a25);
  a72=(a72+a36);
  a36=(a72*a22);
  a13=(a13-a36);
  a36=(a13*a03);
  a23=(a08*a12);
  a23=(a23+a05);
  a15=(a11*a10);
  a23=(a23-a15);
  a23=(a23-a01);
  a15=(a00*a23);
  a20=(a06*a12);
  a19=(a19+a20);
  a19=(a19+a05);
  a10=(a16*a10);
  a19=(a19-a10);
  a19=(a19-a01);
  a01=(a14*a19);
  a15=(a15+a01);
  a01=(a29*a22);
  a15=(a15+a01);
  a01=(a72*a21);
  a15=(a15+a01);
  a01=(a15*a02);
  a36=(a36-a01);
  if (res[0]!=0) res[0][0]=a36;
  a15=(a15*a03);
  a13=(a13*a02);
  a15=(a15+a13);
  if (res[0]!=0) res[0][1]=a15;
  a15=arg[3]? arg[3][6] : 0;
  a15=(a15*a12);
  a13=arg[3]? arg[3][16] : 0;
  a13=(a13*a12);
  a15=(a15+a13);
  a13=arg[3]? arg[3][26] : 0;
  a13=(a13*a28);
  a15=(a15+a13);
  a28=arg[3]? arg[3][39] : 0;
  a12=(a31*a28);
  a02=arg[3]? arg[3][38] : 0;
  a03=(a02*a57);
  a12=(a12-a03);
  a03=arg[3]? arg[3][36] : 0;
  a36=(a03*a42);
  a12=(a12+a36);
  a36=arg[3]? arg[3][49] : 0;
  a01=(a36*a45);
  a10=arg[3]? arg[3][48] : 0;
  a05=(a10*a43);
  a01=(a01-a05);
  a05=arg[3]? arg[3][46] : 0;
  a20=(a05*a75);
  a01=(a01+a20);
  a20=arg[3]? arg[3][45] : 0;
  a66=(a20*a41);
  a76=arg[3]? arg[3][47] : 0;
  a52=(a76*a59);
  a66=(a66-a52);
  a52=(a36*a60);
  a66=(a66+a52);
  a52=(a59*a66);
  a01=(a01-a52);
  a52=(a76*a41);
  a77=arg[3]? arg[3][44] : 0;
  a78=(a77*a59);
  a52=(a52-a78);
  a78=(a10*a60);
  a52=(a52+a78);
  a78=(a41*a52);
  a01=(a01-a78);
  a62=(a62*a48);
  a78=(a62*a38);
  a01=(a01+a78);
  a71=(a68*a71);
  a78=(a71*a65);
  a01=(a01+a78);
  a56=(a56*a48);
  a78=(a56*a70);
  a01=(a01-a78);
  a69=(a68*a69);
  a78=(a69*a58);
  a01=(a01-a78);
  a78=(a01*a54);
  a12=(a12+a78);
  a78=arg[3]? arg[3][37] : 0;
  a79=(a34*a78);
  a80=(a02*a09);
  a81=(a80*a39);
  a79=(a79+a81);
  a81=arg[3]? arg[3][34] : 0;
  a82=(a81*a09);
  a82=(a82*a40);
  a79=(a79-a82);
  a82=(a34*a79);
  a12=(a12-a82);
  a82=(a76*a45);
  a77=(a77*a43);
  a82=(a82-a77);
  a77=(a10*a75);
  a82=(a82+a77);
  a77=(a36*a41);
  a10=(a10*a59);
  a77=(a77-a10);
  a05=(a05*a60);
  a77=(a77+a05);
  a41=(a41*a77);
  a82=(a82+a41);
  a66=(a60*a66);
  a82=(a82-a66);
  a56=(a56*a61);
  a82=(a82+a56);
  a69=(a69*a55);
  a82=(a82+a69);
  a64=(a64*a48);
  a69=(a64*a38);
  a82=(a82-a69);
  a73=(a68*a73);
  a69=(a73*a65);
  a82=(a82-a69);
  a69=(a82*a53);
  a12=(a12-a69);
  a48=(a74*a48);
  a48=(a48*a38);
  a12=(a12+a48);
  a68=(a74*a68);
  a68=(a68*a65);
  a12=(a12+a68);
  a35=(a35*a30);
  a68=(a35*a25);
  a12=(a12+a68);
  a37=(a37*a30);
  a68=(a37*a33);
  a12=(a12-a68);
  a68=arg[3]? arg[3][35] : 0;
  a65=(a34*a68);
  a48=(a28*a09);
  a48=(a48*a39);
  a65=(a65+a48);
  a48=(a78*a09);
  a48=(a48*a40);
  a65=(a65-a48);
  a65=(a09*a65);
  a48=(a65*a40);
  a12=(a12-a48);
  a12=(a12*a39);
  a15=(a15+a12);
  a48=(a34*a28);
  a03=(a03*a09);
  a03=(a03*a39);
  a48=(a48+a03);
  a80=(a80*a40);
  a48=(a48-a80);
  a34=(a34*a48);
  a80=(a31*a78);
  a34=(a34+a80);
  a81=(a81*a57);
  a34=(a34-a81);
  a02=(a02*a42);
  a34=(a34+a02);
  a82=(a82*a54);
  a34=(a34+a82);
  a01=(a01*a53);
  a34=(a34+a01);
  a37=(a37*a51);
  a34=(a34+a37);
  a32=(a32*a30);
  a25=(a32*a25);
  a34=(a34-a25);
  a65=(a65*a39);
  a34=(a34-a65);
  a34=(a34*a40);
  a15=(a15-a34);
  a65=(a18*a14);
  a65=(a65*a19);
  a15=(a15+a65);
  a29=(a18*a29);
  a29=(a29*a22);
  a15=(a15+a29);
  a18=(a18*a72);
  a18=(a18*a21);
  a15=(a15+a18);
  a08=(a08*a00);
  a08=(a08*a23);
  a15=(a15+a08);
  a06=(a06*a14);
  a06=(a06*a19);
  a15=(a15+a06);
  a24=(a24*a17);
  a24=(a24*a50);
  a15=(a15+a24);
  a11=(a11*a00);
  a11=(a11*a07);
  a15=(a15-a11);
  a16=(a16*a14);
  a16=(a16*a04);
  a15=(a15-a16);
  a27=(a27*a17);
  a27=(a27*a26);
  a15=(a15-a27);
  if (res[0]!=0) res[0][2]=a15;
  a14=(a14*a44);
  a17=(a17*a44);
  a14=(a14+a17);
  a46=(a46*a39);
  a14=(a14+a46);
  a47=(a47*a40);
  a14=(a14-a47);
  if (res[0]!=0) res[0][3]=a14;
  a13=(a13+a12);
  a13=(a13-a34);
  a13=(a13+a24);
  a13=(a13-a27);
  if (res[0]!=0) res[0][4]=a13;
  a20=(a20*a45);
  a76=(a76*a43);
  a20=(a20-a76);
  a36=(a36*a75);
  a20=(a20+a36);
  a31=(a31*a68);
  a31=(a20+a31);
  a78=(a78*a57);
  a31=(a31-a78);
  a28=(a28*a42);
  a31=(a31+a28);
  a60=(a60*a52);
  a31=(a31+a60);
  a59=(a59*a77);
  a31=(a31+a59);
  a74=(a74*a63);
  a74=(a74*a53);
  a31=(a31+a74);
  a49=(a49*a67);
  a49=(a49*a54);
  a31=(a31+a49);
  a64=(a64*a70);
  a31=(a31+a64);
  a73=(a73*a58);
  a31=(a31+a73);
  a32=(a32*a33);
  a31=(a31+a32);
  a79=(a09*a79);
  a79=(a79*a39);
  a31=(a31+a79);
  a09=(a09*a48);
  a09=(a09*a40);
  a31=(a31+a09);
  a62=(a62*a61);
  a31=(a31-a62);
  a71=(a71*a55);
  a31=(a31-a71);
  a35=(a35*a51);
  a31=(a31-a35);
  if (res[0]!=0) res[0][5]=a31;
  a20=(a20+a60);
  a20=(a20+a59);
  a20=(a20+a64);
  a20=(a20+a73);
  a20=(a20-a62);
  a20=(a20-a71);
  if (res[0]!=0) res[0][6]=a20;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_rnea_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_rnea_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_rnea_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_rnea_n_in(void) { return 4;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_rnea_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_rnea_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_rnea_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "qd";
    case 2: return "qdd";
    case 3: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_rnea_name_out(casadi_int i) {
  switch (i) {
    case 0: return "tau";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_rnea_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s0;
    case 2: return casadi_s0;
    case 3: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_rnea_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_rnea_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 4*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


