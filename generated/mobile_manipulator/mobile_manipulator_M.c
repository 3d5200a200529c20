/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_M_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_M_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_M_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_M_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};
static const casadi_int casadi_s2[3] = {7, 7, 1};

/* mobile_manipulator_M:(q[7],p[85])->(M[7x7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39, a40, a41, a42, a43, a44, a45, a46, a47;
  casadi_real a48, a49, a50, a51, a52, a53, a54, a55, a56, a57, a58, a59;
  casadi_real a60, a61, a62, a63, a64, a65, a66, a67, a68, a69, a70, a71;
  casadi_real a72, a73, a74, a75, a76, a77, a78, a79, a80, a81, a82, a83;
  casadi_real a84;
  a00=arg[1]? arg[1][0] : 0;
  a01=arg[0]? arg[0][2] : 0;
  a02=cos(a01);
  a03=(a00*a02);
  a04=arg[1]? arg[1][10] : 0;
  a05=(a04*a02);
  a03=(a03+a05);
  a05=arg[1]? arg[1][20] : 0;
  a06=arg[0]? arg[0][4] : 0;
  a07=cos(a06);
  a08=(a02*a07);
  a01=sin(a01);
  a06=sin(a06);
  a09=(a01*a06);
  a08=(a08-a09);
  a09=(a05*a08);
  a10=arg[1]? arg[1][40] : 0;
  a11=arg[0]? arg[0][5] : 0;
  a12=cos(a11);
  a13=(a08*a12);
  a14=arg[0]? arg[0][6] : 0;
  a15=cos(a14);
  a16=(a13*a15);
  a11=sin(a11);
  a17=(a08*a11);
  a14=sin(a14);
  a17=(a17*a14);
  a16=(a16-a17);
  a17=(a10*a16);
  a18=arg[1]? arg[1][50] : 0;
  a19=(a18*a16);
  a17=(a17+a19);
  a19=(a17*a15);
  a13=(a13*a14);
  a20=(a08*a15);
  a20=(a20*a11);
  a13=(a13+a20);
  a20=(a10*a13);
  a21=(a18*a13);
  a20=(a20+a21);
  a21=(a20*a14);
  a19=(a19+a21);
  a21=arg[1]? arg[1][30] : 0;
  a22=(a21*a08);
  a23=(a22*a12);
  a19=(a19+a23);
  a23=(a19*a12);
  a23=(a09+a23);
  a24=(a20*a15);
  a25=(a17*a14);
  a24=(a24-a25);
  a25=(a22*a11);
  a24=(a24+a25);
  a25=(a24*a11);
  a23=(a23+a25);
  a25=(a23*a07);
  a25=(a03+a25);
  a26=(a02*a06);
  a27=(a07*a01);
  a26=(a26+a27);
  a27=(a10*a26);
  a28=(a18*a26);
  a27=(a27+a28);
  a28=(a05*a26);
  a27=(a27+a28);
  a29=(a21*a26);
  a27=(a27+a29);
  a30=(a27*a06);
  a25=(a25+a30);
  a30=(a25*a02);
  a31=(a23*a06);
  a32=(a27*a07);
  a31=(a31-a32);
  a32=(a00*a01);
  a31=(a31-a32);
  a33=(a04*a01);
  a31=(a31-a33);
  a34=(a31*a01);
  a30=(a30-a34);
  if (res[0]!=0) res[0][0]=a30;
  a25=(a25*a01);
  a31=(a31*a02);
  a25=(a25+a31);
  if (res[0]!=0) res[0][1]=a25;
  a31=2.0000000000000001e-01;
  a23=(a31*a23);
  a23=(a23*a06);
  a30=arg[1]? arg[1][41] : 0;
  a34=(a30*a10);
  a35=(a34*a26);
  a36=3.4999999999999998e-01;
  a37=arg[1]? arg[1][51] : 0;
  a36=(a36+a37);
  a38=(a18*a36);
  a39=(a38*a26);
  a35=(a35+a39);
  a39=arg[1]? arg[1][42] : 0;
  a40=(a39*a10);
  a41=(a40*a16);
  a35=(a35+a41);
  a41=arg[1]? arg[1][52] : 0;
  a42=(a18*a41);
  a43=(a42*a16);
  a35=(a35+a43);
  a43=(a35*a15);
  a44=(a40*a13);
  a45=(a42*a13);
  a44=(a44+a45);
  a45=arg[1]? arg[1][43] : 0;
  a46=(a45*a10);
  a47=(a46*a26);
  a44=(a44+a47);
  a47=arg[1]? arg[1][53] : 0;
  a48=(a18*a47);
  a49=(a48*a26);
  a44=(a44+a49);
  a49=(a44*a14);
  a43=(a43+a49);
  a49=4.0000000000000002e-01;
  a50=(a49*a10);
  a51=(a50*a26);
  a43=(a43+a51);
  a51=(a49*a18);
  a52=(a51*a26);
  a43=(a43+a52);
  a52=arg[1]? arg[1][31] : 0;
  a53=(a52*a21);
  a54=(a53*a26);
  a43=(a43+a54);
  a55=arg[1]? arg[1][32] : 0;
  a56=(a55*a21);
  a57=(a56*a08);
  a58=(a57*a12);
  a43=(a43+a58);
  a43=(a43*a12);
  a44=(a44*a15);
  a35=(a35*a14);
  a44=(a44-a35);
  a35=arg[1]? arg[1][33] : 0;
  a58=(a35*a21);
  a59=(a58*a26);
  a44=(a44+a59);
  a57=(a57*a11);
  a44=(a44+a57);
  a44=(a44*a11);
  a43=(a43+a44);
  a23=(a23-a43);
  a27=(a31*a27);
  a27=(a27*a07);
  a23=(a23-a27);
  a27=-2.0000000000000001e-01;
  a44=(a27*a04);
  a44=(a44*a01);
  a23=(a23+a44);
  a44=arg[1]? arg[1][21] : 0;
  a57=(a44*a05);
  a60=(a57*a26);
  a23=(a23-a60);
  a61=arg[1]? arg[1][1] : 0;
  a62=(a61*a00);
  a63=(a62*a01);
  a23=(a23-a63);
  a63=arg[1]? arg[1][2] : 0;
  a64=(a63*a00);
  a65=(a64*a02);
  a23=(a23-a65);
  a65=arg[1]? arg[1][11] : 0;
  a66=(a65*a04);
  a67=(a66*a01);
  a23=(a23-a67);
  a67=arg[1]? arg[1][12] : 0;
  a68=(a67*a04);
  a69=(a68*a02);
  a23=(a23-a69);
  a69=arg[1]? arg[1][22] : 0;
  a70=(a69*a05);
  a71=(a70*a08);
  a23=(a23-a71);
  if (res[0]!=0) res[0][2]=a23;
  a24=(a24*a12);
  a19=(a19*a11);
  a24=(a24-a19);
  if (res[0]!=0) res[0][3]=a24;
  a43=(a43+a60);
  a43=(a43+a71);
  a43=(-a43);
  if (res[0]!=0) res[0][4]=a43;
  a17=(a49*a17);
  a17=(a17*a14);
  a71=-4.0000000000000002e-01;
  a20=(a71*a20);
  a20=(a20*a15);
  a17=(a17+a20);
  a20=(a46*a16);
  a17=(a17+a20);
  a16=(a48*a16);
  a17=(a17+a16);
  a60=(a34*a13);
  a17=(a17-a60);
  a13=(a38*a13);
  a17=(a17-a13);
  a19=(a58*a08);
  a72=(a19*a12);
  a17=(a17+a72);
  a72=(a53*a08);
  a73=(a72*a11);
  a17=(a17-a73);
  if (res[0]!=0) res[0][5]=a17;
  a20=(a20+a16);
  a20=(a20-a60);
  a20=(a20-a13);
  if (res[0]!=0) res[0][6]=a20;
  if (res[0]!=0) res[0][7]=a25;
  a25=(a26*a12);
  a13=(a25*a15);
  a60=(a26*a11);
  a60=(a60*a14);
  a13=(a13-a60);
  a60=(a10*a13);
  a16=(a18*a13);
  a60=(a60+a16);
  a16=(a60*a15);
  a25=(a25*a14);
  a73=(a26*a15);
  a73=(a73*a11);
  a25=(a25+a73);
  a73=(a10*a25);
  a74=(a18*a25);
  a73=(a73+a74);
  a74=(a73*a14);
  a16=(a16+a74);
  a74=(a29*a12);
  a16=(a16+a74);
  a74=(a16*a12);
  a28=(a28+a74);
  a74=(a73*a15);
  a75=(a60*a14);
  a74=(a74-a75);
  a29=(a29*a11);
  a74=(a74+a29);
  a29=(a74*a11);
  a28=(a28+a29);
  a29=(a28*a06);
  a03=(a03+a29);
  a29=(a10*a08);
  a75=(a18*a08);
  a29=(a29+a75);
  a29=(a29+a09);
  a29=(a29+a22);
  a22=(a29*a07);
  a03=(a03+a22);
  a03=(a03*a02);
  a32=(a32+a33);
  a33=(a28*a07);
  a32=(a32+a33);
  a33=(a29*a06);
  a32=(a32-a33);
  a32=(a32*a01);
  a03=(a03+a32);
  if (res[0]!=0) res[0][8]=a03;
  a03=(a34*a08);
  a32=(a38*a08);
  a03=(a03+a32);
  a32=(a40*a13);
  a03=(a03-a32);
  a32=(a42*a13);
  a03=(a03-a32);
  a32=(a03*a15);
  a33=(a40*a25);
  a22=(a42*a25);
  a33=(a33+a22);
  a22=(a46*a08);
  a33=(a33-a22);
  a22=(a48*a08);
  a33=(a33-a22);
  a22=(a33*a14);
  a32=(a32-a22);
  a22=(a50*a08);
  a32=(a32+a22);
  a22=(a51*a08);
  a32=(a32+a22);
  a32=(a32+a72);
  a72=(a56*a26);
  a22=(a72*a12);
  a32=(a32-a22);
  a32=(a32*a12);
  a03=(a03*a14);
  a33=(a33*a15);
  a03=(a03+a33);
  a03=(a03-a19);
  a72=(a72*a11);
  a03=(a03+a72);
  a03=(a03*a11);
  a32=(a32-a03);
  a03=(a31*a04);
  a72=(a03*a02);
  a72=(a32+a72);
  a28=(a31*a28);
  a28=(a28*a06);
  a72=(a72+a28);
  a29=(a31*a29);
  a29=(a29*a07);
  a72=(a72+a29);
  a62=(a62*a02);
  a72=(a72+a62);
  a02=(a66*a02);
  a72=(a72+a02);
  a08=(a57*a08);
  a72=(a72+a08);
  a64=(a64*a01);
  a72=(a72-a64);
  a68=(a68*a01);
  a72=(a72-a68);
  a26=(a70*a26);
  a72=(a72-a26);
  if (res[0]!=0) res[0][9]=a72;
  a74=(a74*a12);
  a16=(a16*a11);
  a74=(a74-a16);
  if (res[0]!=0) res[0][10]=a74;
  a32=(a32+a08);
  a32=(a32-a26);
  if (res[0]!=0) res[0][11]=a32;
  a60=(a49*a60);
  a60=(a60*a14);
  a73=(a71*a73);
  a73=(a73*a15);
  a60=(a60+a73);
  a73=(a46*a13);
  a60=(a60+a73);
  a13=(a48*a13);
  a60=(a60+a13);
  a26=(a34*a25);
  a60=(a60-a26);
  a25=(a38*a25);
  a60=(a60-a25);
  a59=(a59*a12);
  a60=(a60+a59);
  a54=(a54*a11);
  a60=(a60-a54);
  if (res[0]!=0) res[0][12]=a60;
  a73=(a73+a13);
  a73=(a73-a26);
  a73=(a73-a25);
  if (res[0]!=0) res[0][13]=a73;
  if (res[0]!=0) res[0][14]=a23;
  if (res[0]!=0) res[0][15]=a72;
  a72=arg[1]? arg[1][6] : 0;
  a23=arg[1]? arg[1][16] : 0;
  a72=(a72+a23);
  a23=arg[1]? arg[1][26] : 0;
  a72=(a72+a23);
  a61=casadi_sq(a61);
  a61=(a00*a61);
  a72=(a72+a61);
  a63=casadi_sq(a63);
  a00=(a00*a63);
  a72=(a72+a00);
  a67=casadi_sq(a67);
  a67=(a04*a67);
  a72=(a72+a67);
  a67=arg[1]? arg[1][36] : 0;
  a67=(a67*a12);
  a00=arg[1]? arg[1][46] : 0;
  a63=(a12*a15);
  a61=(a11*a14);
  a63=(a63-a61);
  a00=(a00*a63);
  a61=arg[1]? arg[1][48] : 0;
  a25=(a12*a14);
  a26=(a15*a11);
  a25=(a25+a26);
  a26=(a61*a25);
  a00=(a00-a26);
  a26=(a31*a07);
  a13=(a49*a12);
  a54=(a26+a13);
  a59=(a30*a63);
  a08=(a54+a59);
  a16=(a45*a25);
  a08=(a08+a16);
  a68=(a34*a08);
  a68=(a00+a68);
  a01=(a36*a63);
  a54=(a54+a01);
  a64=(a47*a25);
  a54=(a54+a64);
  a02=(a38*a54);
  a68=(a68+a02);
  a02=(a31*a12);
  a62=(a02*a15);
  a62=(a62*a06);
  a29=(a39*a63);
  a29=(a62-a29);
  a27=(a27*a06);
  a27=(a27*a11);
  a27=(a27*a14);
  a29=(a29+a27);
  a28=(a40*a29);
  a68=(a68-a28);
  a28=(a41*a63);
  a62=(a62-a28);
  a62=(a62+a27);
  a27=(a42*a62);
  a68=(a68-a27);
  a27=(a68*a15);
  a27=(a67+a27);
  a28=arg[1]? arg[1][38] : 0;
  a19=(a28*a11);
  a27=(a27-a19);
  a61=(a61*a63);
  a33=arg[1]? arg[1][44] : 0;
  a33=(a33*a25);
  a61=(a61-a33);
  a02=(a02*a06);
  a33=(a02*a14);
  a22=(a39*a25);
  a22=(a33-a22);
  a09=(a31*a15);
  a09=(a09*a06);
  a09=(a09*a11);
  a22=(a22+a09);
  a75=(a40*a22);
  a75=(a61+a75);
  a76=(a41*a25);
  a33=(a33-a76);
  a33=(a33+a09);
  a09=(a42*a33);
  a75=(a75+a09);
  a09=(a46*a08);
  a75=(a75-a09);
  a09=(a48*a54);
  a75=(a75-a09);
  a09=(a75*a14);
  a27=(a27-a09);
  a09=(a50*a08);
  a27=(a27+a09);
  a09=(a51*a54);
  a27=(a27+a09);
  a09=(a52*a12);
  a76=(a26+a09);
  a77=(a35*a11);
  a76=(a76+a77);
  a78=(a53*a76);
  a27=(a27+a78);
  a78=(a55*a12);
  a02=(a02-a78);
  a78=(a56*a02);
  a27=(a27-a78);
  a27=(a27*a12);
  a72=(a72+a27);
  a28=(a28*a12);
  a75=(a75*a15);
  a75=(a28+a75);
  a68=(a68*a14);
  a75=(a75+a68);
  a68=arg[1]? arg[1][34] : 0;
  a68=(a68*a11);
  a75=(a75-a68);
  a78=(a31*a06);
  a79=(a78*a11);
  a80=(a55*a11);
  a79=(a79-a80);
  a80=(a56*a79);
  a75=(a75+a80);
  a80=(a58*a76);
  a75=(a75-a80);
  a75=(a75*a11);
  a72=(a72-a75);
  a65=(a31+a65);
  a03=(a03*a65);
  a72=(a72+a03);
  a78=(a78-a69);
  a03=(a05*a78);
  a80=(a21*a02);
  a81=(a10*a22);
  a82=(a18*a33);
  a81=(a81+a82);
  a82=(a81*a14);
  a80=(a80+a82);
  a82=(a10*a29);
  a83=(a18*a62);
  a82=(a82+a83);
  a83=(a82*a15);
  a80=(a80+a83);
  a83=(a80*a12);
  a03=(a03+a83);
  a83=(a21*a79);
  a84=(a81*a15);
  a83=(a83+a84);
  a84=(a82*a14);
  a83=(a83-a84);
  a84=(a83*a11);
  a03=(a03+a84);
  a03=(a31*a03);
  a03=(a03*a06);
  a72=(a72+a03);
  a08=(a10*a08);
  a54=(a18*a54);
  a08=(a08+a54);
  a26=(a44+a26);
  a54=(a05*a26);
  a08=(a08+a54);
  a76=(a21*a76);
  a08=(a08+a76);
  a31=(a31*a08);
  a31=(a31*a07);
  a72=(a72+a31);
  a66=(a66*a65);
  a72=(a72+a66);
  a57=(a57*a26);
  a72=(a72+a57);
  a70=(a70*a78);
  a72=(a72-a70);
  if (res[0]!=0) res[0][16]=a72;
  a83=(a83*a12);
  a80=(a80*a11);
  a83=(a83-a80);
  if (res[0]!=0) res[0][17]=a83;
  a27=(a23+a27);
  a27=(a27-a75);
  a27=(a27+a57);
  a27=(a27-a70);
  if (res[0]!=0) res[0][18]=a27;
  a70=arg[1]? arg[1][49] : 0;
  a70=(a70*a63);
  a57=arg[1]? arg[1][47] : 0;
  a57=(a57*a25);
  a70=(a70-a57);
  a57=arg[1]? arg[1][39] : 0;
  a57=(a57*a12);
  a57=(a70+a57);
  a75=arg[1]? arg[1][37] : 0;
  a75=(a75*a11);
  a57=(a57-a75);
  a82=(a49*a82);
  a82=(a82*a14);
  a82=(a57+a82);
  a81=(a71*a81);
  a81=(a81*a15);
  a82=(a82+a81);
  a29=(a46*a29);
  a82=(a82+a29);
  a62=(a48*a62);
  a82=(a82+a62);
  a02=(a58*a02);
  a82=(a82+a02);
  a22=(a34*a22);
  a82=(a82-a22);
  a33=(a38*a33);
  a82=(a82-a33);
  a79=(a53*a79);
  a82=(a82-a79);
  if (res[0]!=0) res[0][19]=a82;
  a29=(a70+a29);
  a29=(a29+a62);
  a29=(a29-a22);
  a29=(a29-a33);
  if (res[0]!=0) res[0][20]=a29;
  if (res[0]!=0) res[0][21]=a24;
  if (res[0]!=0) res[0][22]=a74;
  if (res[0]!=0) res[0][23]=a83;
  a04=(a04+a05);
  a83=(a21*a12);
  a74=(a10*a63);
  a24=(a18*a63);
  a74=(a74+a24);
  a24=(a74*a15);
  a83=(a83+a24);
  a24=(a10*a25);
  a33=(a18*a25);
  a24=(a24+a33);
  a33=(a24*a14);
  a83=(a83+a33);
  a83=(a83*a12);
  a04=(a04+a83);
  a83=(a74*a14);
  a33=(a24*a15);
  a83=(a83-a33);
  a33=(a21*a11);
  a83=(a83-a33);
  a83=(a83*a11);
  a04=(a04-a83);
  if (res[0]!=0) res[0][24]=a04;
  a04=(a40*a25);
  a83=(a42*a25);
  a04=(a04+a83);
  a83=(a04*a15);
  a40=(a40*a63);
  a33=(a42*a63);
  a40=(a40+a33);
  a33=(a40*a14);
  a83=(a83-a33);
  a33=(a56*a11);
  a83=(a83+a33);
  a83=(a83*a12);
  a33=(a40*a15);
  a22=(a04*a14);
  a33=(a33+a22);
  a56=(a56*a12);
  a33=(a33+a56);
  a33=(a33*a11);
  a83=(a83-a33);
  if (res[0]!=0) res[0][25]=a83;
  a74=(a71*a74);
  a74=(a74*a15);
  a24=(a49*a24);
  a24=(a24*a14);
  a74=(a74-a24);
  a24=(a46*a25);
  a74=(a74-a24);
  a33=(a48*a25);
  a74=(a74-a33);
  a56=(a34*a63);
  a74=(a74-a56);
  a22=(a38*a63);
  a74=(a74-a22);
  a62=(a53*a12);
  a74=(a74-a62);
  a62=(a58*a11);
  a74=(a74-a62);
  if (res[0]!=0) res[0][26]=a74;
  a24=(a24+a33);
  a24=(a24+a56);
  a24=(a24+a22);
  a24=(-a24);
  if (res[0]!=0) res[0][27]=a24;
  if (res[0]!=0) res[0][28]=a43;
  if (res[0]!=0) res[0][29]=a32;
  if (res[0]!=0) res[0][30]=a27;
  if (res[0]!=0) res[0][31]=a83;
  a44=casadi_sq(a44);
  a44=(a05*a44);
  a23=(a23+a44);
  a69=casadi_sq(a69);
  a05=(a05*a69);
  a23=(a23+a05);
  a59=(a13+a59);
  a59=(a59+a16);
  a16=(a34*a59);
  a00=(a00+a16);
  a16=casadi_sq(a39);
  a16=(a10*a16);
  a05=(a16*a63);
  a00=(a00+a05);
  a41=casadi_sq(a41);
  a41=(a18*a41);
  a05=(a41*a63);
  a00=(a00+a05);
  a13=(a13+a01);
  a13=(a13+a64);
  a64=(a38*a13);
  a00=(a00+a64);
  a64=(a00*a15);
  a67=(a67+a64);
  a67=(a67-a19);
  a16=(a16*a25);
  a61=(a61-a16);
  a41=(a41*a25);
  a61=(a61-a41);
  a41=(a46*a59);
  a61=(a61-a41);
  a41=(a48*a13);
  a61=(a61-a41);
  a41=(a61*a14);
  a67=(a67-a41);
  a50=(a50*a59);
  a67=(a67+a50);
  a51=(a51*a13);
  a67=(a67+a51);
  a09=(a09+a77);
  a53=(a53*a09);
  a67=(a67+a53);
  a53=casadi_sq(a55);
  a53=(a21*a53);
  a77=(a53*a12);
  a67=(a67+a77);
  a67=(a67*a12);
  a23=(a23+a67);
  a61=(a61*a15);
  a28=(a28+a61);
  a00=(a00*a14);
  a28=(a28+a00);
  a28=(a28-a68);
  a58=(a58*a09);
  a28=(a28-a58);
  a53=(a53*a11);
  a28=(a28-a53);
  a28=(a28*a11);
  a23=(a23-a28);
  if (res[0]!=0) res[0][32]=a23;
  a40=(a49*a40);
  a40=(a40*a14);
  a57=(a57-a40);
  a04=(a71*a04);
  a04=(a04*a15);
  a57=(a57-a04);
  a04=(a52*a55);
  a04=(a04*a21);
  a04=(a04*a11);
  a57=(a57+a04);
  a04=(a30*a39);
  a04=(a04*a10);
  a04=(a04*a25);
  a57=(a57+a04);
  a39=(a39*a45);
  a39=(a39*a10);
  a39=(a39*a63);
  a57=(a57-a39);
  a11=(a42*a47);
  a11=(a11*a63);
  a57=(a57-a11);
  a42=(a42*a36);
  a42=(a42*a25);
  a57=(a57+a42);
  a55=(a55*a35);
  a55=(a55*a21);
  a55=(a55*a12);
  a57=(a57-a55);
  if (res[0]!=0) res[0][33]=a57;
  a70=(a70+a04);
  a70=(a70-a39);
  a70=(a70-a11);
  a70=(a70+a42);
  if (res[0]!=0) res[0][34]=a70;
  if (res[0]!=0) res[0][35]=a17;
  if (res[0]!=0) res[0][36]=a60;
  if (res[0]!=0) res[0][37]=a82;
  if (res[0]!=0) res[0][38]=a74;
  if (res[0]!=0) res[0][39]=a57;
  a57=arg[1]? arg[1][45] : 0;
  a74=arg[1]? arg[1][35] : 0;
  a74=(a57+a74);
  a52=casadi_sq(a52);
  a52=(a21*a52);
  a74=(a74+a52);
  a35=casadi_sq(a35);
  a21=(a21*a35);
  a74=(a74+a21);
  a21=(a49*a14);
  a35=(a45+a21);
  a52=(a10*a35);
  a21=(a47+a21);
  a82=(a18*a21);
  a52=(a52+a82);
  a49=(a49*a52);
  a49=(a49*a14);
  a74=(a74+a49);
  a49=(a71*a15);
  a14=(a49-a30);
  a52=(a10*a14);
  a82=-3.4999999999999998e-01;
  a82=(a82-a37);
  a49=(a82+a49);
  a37=(a18*a49);
  a52=(a52+a37);
  a71=(a71*a52);
  a71=(a71*a15);
  a74=(a74+a71);
  a46=(a46*a35);
  a74=(a74+a46);
  a48=(a48*a21);
  a74=(a74+a48);
  a34=(a34*a14);
  a74=(a74-a34);
  a49=(a38*a49);
  a74=(a74-a49);
  if (res[0]!=0) res[0][40]=a74;
  a46=(a57+a46);
  a46=(a46+a48);
  a46=(a46-a34);
  a46=(a46-a49);
  if (res[0]!=0) res[0][41]=a46;
  if (res[0]!=0) res[0][42]=a20;
  if (res[0]!=0) res[0][43]=a73;
  if (res[0]!=0) res[0][44]=a29;
  if (res[0]!=0) res[0][45]=a24;
  if (res[0]!=0) res[0][46]=a70;
  if (res[0]!=0) res[0][47]=a46;
  a30=casadi_sq(a30);
  a30=(a10*a30);
  a57=(a57+a30);
  a45=casadi_sq(a45);
  a10=(a10*a45);
  a57=(a57+a10);
  a47=casadi_sq(a47);
  a18=(a18*a47);
  a57=(a57+a18);
  a38=(a38*a82);
  a57=(a57-a38);
  if (res[0]!=0) res[0][48]=a57;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_M(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_M_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_M_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_M_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_M_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_M_n_in(void) { return 2;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_M_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_M_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_M_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "p";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_M_name_out(casadi_int i) {
  switch (i) {
    case 0: return "M";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_M_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s1;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_M_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s2;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_M_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_M_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 2*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


