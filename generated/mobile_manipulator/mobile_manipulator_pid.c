/* How to prefix internal symbols */
#ifdef CASADI_CODEGEN_PREFIX
  #define CASADI_NAMESPACE_CONCAT(NS, ID) _CASADI_NAMESPACE_CONCAT(NS, ID)
  #define _CASADI_NAMESPACE_CONCAT(NS, ID) NS ## ID
  #define CASADI_PREFIX(ID) CASADI_NAMESPACE_CONCAT(CODEGEN_PREFIX, ID)
#else
  #define CASADI_PREFIX(ID) mobile_manipulator_pid_ ## ID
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
CASADI_SYMBOL_EXPORT void mobile_manipulator_pid_casadi_version(int* major, int* minor, int* patch) {
  *major = 3;
  *minor = 8;
  *patch = 2;
}
CASADI_SYMBOL_EXPORT int mobile_manipulator_pid_casadi_int_size(void) { return (int) sizeof(casadi_int); }
CASADI_SYMBOL_EXPORT int mobile_manipulator_pid_casadi_real_size(void) { return (int) sizeof(casadi_real); }

static const casadi_int casadi_s0[3] = {7, 1, 1};
static const casadi_int casadi_s1[3] = {85, 1, 1};
static const casadi_int casadi_s2[3] = {22, 1, 1};

/* mobile_manipulator_pid:(q[7],qd[7],q_d[7],qd_d[7],z[7],p[85],gains[22])->(tau[7]) */
static int casadi_f0(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {
  (void)arg; (void)res; (void)iw; (void)w; (void)mem;
  casadi_real a00, a01, a02, a03, a04, a05, a06, a07, a08, a09, a10, a11;
  casadi_real a12, a13, a14, a15, a16, a17, a18, a19, a20, a21, a22, a23;
  casadi_real a24, a25, a26, a27, a28, a29, a30, a31, a32, a33, a34, a35;
  casadi_real a36, a37, a38, a39, a40, a41, a42, a43, a44, a45, a46, a47;
  casadi_real a48, a49, a50, a51, a52, a53, a54, a55, a56, a57, a58, a59;
  casadi_real a60, a61, a62, a63, a64, a65, a66, a67, a68, a69, a70, a71;
  casadi_real a72, a73, a74, a75, a76, a77, a78, a79, a80, a81, a82, a83;
  casadi_real a84, a85, a86, a87, a88, a89, a90, a91, a92, a93;
  a00=arg[6]? arg[6][21] : 0;
  a01=arg[5]? arg[5][0] : 0;
  a02=arg[0]? arg[0][2] : 0;
  a03=cos(a02);
  a04=(a01*a03);
  a05=arg[5]? arg[5][10] : 0;
  a06=(a05*a03);
  a04=(a04+a06);
  a06=arg[5]? arg[5][20] : 0;
  a07=arg[0]? arg[0][4] : 0;
  a08=cos(a07);
  a09=(a03*a08);
  a10=sin(a02);
  a11=sin(a07);
  a12=(a10*a11);
  a09=(a09-a12);
  a12=(a06*a09);
  a13=arg[5]? arg[5][40] : 0;
  a14=arg[0]? arg[0][5] : 0;
  a15=cos(a14);
  a16=(a09*a15);
  a17=arg[0]? arg[0][6] : 0;
  a18=cos(a17);
  a19=(a16*a18);
  a20=sin(a14);
  a21=(a09*a20);
  a22=sin(a17);
  a21=(a21*a22);
  a19=(a19-a21);
  a21=(a13*a19);
  a23=arg[5]? arg[5][50] : 0;
  a19=(a23*a19);
  a21=(a21+a19);
  a19=(a21*a18);
  a16=(a16*a22);
  a24=(a09*a18);
  a24=(a24*a20);
  a16=(a16+a24);
  a24=(a13*a16);
  a16=(a23*a16);
  a24=(a24+a16);
  a16=(a24*a22);
  a19=(a19+a16);
  a16=arg[5]? arg[5][30] : 0;
  a25=(a16*a09);
  a26=(a25*a15);
  a19=(a19+a26);
  a19=(a19*a15);
  a19=(a12+a19);
  a24=(a24*a18);
  a21=(a21*a22);
  a24=(a24-a21);
  a21=(a25*a20);
  a24=(a24+a21);
  a24=(a24*a20);
  a19=(a19+a24);
  a24=(a19*a08);
  a24=(a04+a24);
  a21=(a03*a11);
  a26=(a08*a10);
  a21=(a21+a26);
  a26=(a13*a21);
  a27=(a23*a21);
  a26=(a26+a27);
  a27=(a06*a21);
  a26=(a26+a27);
  a28=(a16*a21);
  a26=(a26+a28);
  a29=(a26*a11);
  a24=(a24+a29);
  a24=(a24*a03);
  a19=(a19*a11);
  a26=(a26*a08);
  a19=(a19-a26);
  a26=(a01*a10);
  a19=(a19-a26);
  a29=(a05*a10);
  a19=(a19-a29);
  a19=(a19*a10);
  a24=(a24-a19);
  a24=(a00*a24);
  a19=1.;
  a19=(a19-a00);
  a24=(a24+a19);
  a30=arg[6]? arg[6][0] : 0;
  a31=arg[2]? arg[2][0] : 0;
  a32=arg[0]? arg[0][0] : 0;
  a31=(a31-a32);
  a30=(a30*a31);
  a31=arg[6]? arg[6][7] : 0;
  a32=arg[4]? arg[4][0] : 0;
  a31=(a31*a32);
  a30=(a30+a31);
  a31=arg[6]? arg[6][14] : 0;
  a32=arg[3]? arg[3][0] : 0;
  a33=arg[1]? arg[1][0] : 0;
  a32=(a32-a33);
  a31=(a31*a32);
  a30=(a30+a31);
  a24=(a24*a30);
  a30=arg[5]? arg[5][54] : 0;
  a31=sin(a02);
  a32=(a30*a31);
  a33=arg[5]? arg[5][55] : 0;
  a34=cos(a02);
  a35=(a33*a34);
  a32=(a32-a35);
  a35=sin(a07);
  a36=(a32*a35);
  a30=(a30*a34);
  a33=(a33*a31);
  a30=(a30+a33);
  a33=cos(a07);
  a37=(a30*a33);
  a36=(a36-a37);
  a37=(a06*a36);
  a38=arg[5]? arg[5][56] : 0;
  a39=sin(a14);
  a40=(a38*a39);
  a41=cos(a14);
  a42=(a36*a41);
  a40=(a40+a42);
  a42=(a16*a40);
  a43=cos(a17);
  a44=(a40*a43);
  a45=(a36*a39);
  a46=(a38*a41);
  a45=(a45-a46);
  a46=sin(a17);
  a47=(a45*a46);
  a44=(a44-a47);
  a47=(a13*a44);
  a48=(a23*a44);
  a47=(a47+a48);
  a48=(a47*a43);
  a42=(a42+a48);
  a48=(a40*a46);
  a49=(a45*a43);
  a48=(a48+a49);
  a49=(a13*a48);
  a50=(a23*a48);
  a49=(a49+a50);
  a50=(a49*a46);
  a42=(a42+a50);
  a50=(a42*a41);
  a37=(a37+a50);
  a50=(a16*a45);
  a51=(a49*a43);
  a50=(a50+a51);
  a51=(a47*a46);
  a50=(a50-a51);
  a51=(a50*a39);
  a37=(a37+a51);
  a51=(a37*a33);
  a52=(a01*a30);
  a53=(a05*a30);
  a52=(a52+a53);
  a51=(a51-a52);
  a52=(a32*a33);
  a53=(a30*a35);
  a52=(a52+a53);
  a53=(a13*a52);
  a54=(a23*a52);
  a53=(a53+a54);
  a54=(a06*a52);
  a53=(a53+a54);
  a54=(a16*a52);
  a53=(a53+a54);
  a54=(a53*a35);
  a51=(a51-a54);
  a54=(a51*a34);
  a55=(a01*a32);
  a56=(a05*a32);
  a55=(a55+a56);
  a56=(a37*a35);
  a55=(a55+a56);
  a56=(a53*a33);
  a55=(a55+a56);
  a56=(a55*a31);
  a54=(a54-a56);
  a54=(a00*a54);
  a24=(a24+a54);
  if (res[0]!=0) res[0][0]=a24;
  a24=(a21*a15);
  a54=(a24*a18);
  a56=(a21*a20);
  a56=(a56*a22);
  a54=(a54-a56);
  a56=(a13*a54);
  a54=(a23*a54);
  a56=(a56+a54);
  a54=(a56*a18);
  a24=(a24*a22);
  a21=(a21*a18);
  a21=(a21*a20);
  a24=(a24+a21);
  a21=(a13*a24);
  a24=(a23*a24);
  a21=(a21+a24);
  a24=(a21*a22);
  a54=(a54+a24);
  a24=(a28*a15);
  a54=(a54+a24);
  a54=(a54*a15);
  a27=(a27+a54);
  a21=(a21*a18);
  a56=(a56*a22);
  a21=(a21-a56);
  a28=(a28*a20);
  a21=(a21+a28);
  a21=(a21*a20);
  a27=(a27+a21);
  a21=(a27*a11);
  a04=(a04+a21);
  a21=(a13*a09);
  a09=(a23*a09);
  a21=(a21+a09);
  a21=(a21+a12);
  a21=(a21+a25);
  a25=(a21*a08);
  a04=(a04+a25);
  a04=(a04*a03);
  a26=(a26+a29);
  a27=(a27*a08);
  a26=(a26+a27);
  a21=(a21*a11);
  a26=(a26-a21);
  a26=(a26*a10);
  a04=(a04+a26);
  a04=(a00*a04);
  a04=(a04+a19);
  a26=arg[6]? arg[6][1] : 0;
  a10=arg[2]? arg[2][1] : 0;
  a21=arg[0]? arg[0][1] : 0;
  a10=(a10-a21);
  a26=(a26*a10);
  a10=arg[6]? arg[6][8] : 0;
  a21=arg[4]? arg[4][1] : 0;
  a10=(a10*a21);
  a26=(a26+a10);
  a10=arg[6]? arg[6][15] : 0;
  a21=arg[3]? arg[3][1] : 0;
  a27=arg[1]? arg[1][1] : 0;
  a21=(a21-a27);
  a10=(a10*a21);
  a26=(a26+a10);
  a04=(a04*a26);
  a55=(a55*a34);
  a51=(a51*a31);
  a55=(a55+a51);
  a55=(a00*a55);
  a04=(a04+a55);
  if (res[0]!=0) res[0][1]=a04;
  a04=arg[5]? arg[5][6] : 0;
  a55=arg[5]? arg[5][16] : 0;
  a04=(a04+a55);
  a55=arg[5]? arg[5][26] : 0;
  a04=(a04+a55);
  a51=arg[5]? arg[5][1] : 0;
  a31=casadi_sq(a51);
  a31=(a01*a31);
  a04=(a04+a31);
  a31=arg[5]? arg[5][2] : 0;
  a34=casadi_sq(a31);
  a34=(a01*a34);
  a04=(a04+a34);
  a34=arg[5]? arg[5][12] : 0;
  a26=casadi_sq(a34);
  a26=(a05*a26);
  a04=(a04+a26);
  a26=arg[5]? arg[5][36] : 0;
  a26=(a26*a15);
  a10=arg[5]? arg[5][46] : 0;
  a21=(a15*a18);
  a27=(a20*a22);
  a21=(a21-a27);
  a10=(a10*a21);
  a27=arg[5]? arg[5][48] : 0;
  a29=(a15*a22);
  a03=(a18*a20);
  a29=(a29+a03);
  a03=(a27*a29);
  a10=(a10-a03);
  a03=arg[5]? arg[5][41] : 0;
  a25=(a03*a13);
  a12=2.0000000000000001e-01;
  a09=(a12*a08);
  a28=4.0000000000000002e-01;
  a56=(a28*a15);
  a54=(a09+a56);
  a24=(a03*a21);
  a57=(a54+a24);
  a58=arg[5]? arg[5][43] : 0;
  a59=(a58*a29);
  a57=(a57+a59);
  a60=(a25*a57);
  a60=(a10+a60);
  a61=3.4999999999999998e-01;
  a62=arg[5]? arg[5][51] : 0;
  a63=(a61+a62);
  a64=(a23*a63);
  a63=(a63*a21);
  a54=(a54+a63);
  a65=arg[5]? arg[5][53] : 0;
  a66=(a65*a29);
  a54=(a54+a66);
  a67=(a64*a54);
  a60=(a60+a67);
  a67=arg[5]? arg[5][42] : 0;
  a68=(a67*a13);
  a69=(a12*a15);
  a70=(a69*a18);
  a70=(a70*a11);
  a71=(a67*a21);
  a71=(a70-a71);
  a72=-2.0000000000000001e-01;
  a72=(a72*a11);
  a72=(a72*a20);
  a72=(a72*a22);
  a71=(a71+a72);
  a73=(a68*a71);
  a60=(a60-a73);
  a73=arg[5]? arg[5][52] : 0;
  a74=(a23*a73);
  a75=(a73*a21);
  a70=(a70-a75);
  a70=(a70+a72);
  a72=(a74*a70);
  a60=(a60-a72);
  a72=(a60*a18);
  a72=(a26+a72);
  a75=arg[5]? arg[5][38] : 0;
  a76=(a75*a20);
  a72=(a72-a76);
  a27=(a27*a21);
  a77=arg[5]? arg[5][44] : 0;
  a77=(a77*a29);
  a27=(a27-a77);
  a69=(a69*a11);
  a77=(a69*a22);
  a78=(a67*a29);
  a78=(a77-a78);
  a79=(a12*a18);
  a79=(a79*a11);
  a79=(a79*a20);
  a78=(a78+a79);
  a68=(a68*a78);
  a68=(a27+a68);
  a80=(a73*a29);
  a77=(a77-a80);
  a77=(a77+a79);
  a74=(a74*a77);
  a68=(a68+a74);
  a74=(a58*a13);
  a79=(a74*a57);
  a68=(a68-a79);
  a79=(a23*a65);
  a80=(a79*a54);
  a68=(a68-a80);
  a80=(a68*a22);
  a72=(a72-a80);
  a80=(a28*a13);
  a81=(a80*a57);
  a72=(a72+a81);
  a81=(a28*a23);
  a82=(a81*a54);
  a72=(a72+a82);
  a82=arg[5]? arg[5][31] : 0;
  a83=(a82*a16);
  a84=(a82*a15);
  a85=(a09+a84);
  a86=arg[5]? arg[5][33] : 0;
  a87=(a86*a20);
  a85=(a85+a87);
  a88=(a83*a85);
  a72=(a72+a88);
  a88=arg[5]? arg[5][32] : 0;
  a89=(a88*a16);
  a90=(a88*a15);
  a69=(a69-a90);
  a90=(a89*a69);
  a72=(a72-a90);
  a72=(a72*a15);
  a04=(a04+a72);
  a75=(a75*a15);
  a68=(a68*a18);
  a68=(a75+a68);
  a60=(a60*a22);
  a68=(a68+a60);
  a60=arg[5]? arg[5][34] : 0;
  a60=(a60*a20);
  a68=(a68-a60);
  a72=(a12*a11);
  a90=(a72*a20);
  a91=(a88*a20);
  a90=(a90-a91);
  a89=(a89*a90);
  a68=(a68+a89);
  a89=(a86*a16);
  a91=(a89*a85);
  a68=(a68-a91);
  a68=(a68*a20);
  a04=(a04-a68);
  a68=(a12*a05);
  a91=arg[5]? arg[5][11] : 0;
  a92=(a12+a91);
  a68=(a68*a92);
  a04=(a04+a68);
  a68=arg[5]? arg[5][22] : 0;
  a72=(a72-a68);
  a93=(a06*a72);
  a69=(a16*a69);
  a78=(a13*a78);
  a77=(a23*a77);
  a78=(a78+a77);
  a77=(a78*a22);
  a69=(a69+a77);
  a71=(a13*a71);
  a70=(a23*a70);
  a71=(a71+a70);
  a70=(a71*a18);
  a69=(a69+a70);
  a69=(a69*a15);
  a93=(a93+a69);
  a90=(a16*a90);
  a78=(a78*a18);
  a90=(a90+a78);
  a71=(a71*a22);
  a90=(a90-a71);
  a90=(a90*a20);
  a93=(a93+a90);
  a93=(a12*a93);
  a93=(a93*a11);
  a04=(a04+a93);
  a57=(a13*a57);
  a54=(a23*a54);
  a57=(a57+a54);
  a54=arg[5]? arg[5][21] : 0;
  a09=(a54+a09);
  a93=(a06*a09);
  a57=(a57+a93);
  a85=(a16*a85);
  a57=(a57+a85);
  a57=(a12*a57);
  a57=(a57*a08);
  a04=(a04+a57);
  a57=(a91*a05);
  a57=(a57*a92);
  a04=(a04+a57);
  a57=(a54*a06);
  a57=(a57*a09);
  a04=(a04+a57);
  a57=(a68*a06);
  a57=(a57*a72);
  a04=(a04-a57);
  a04=(a00*a04);
  a04=(a04+a19);
  a57=arg[6]? arg[6][2] : 0;
  a72=arg[2]? arg[2][2] : 0;
  a72=(a72-a02);
  a57=(a57*a72);
  a72=arg[6]? arg[6][9] : 0;
  a02=arg[4]? arg[4][2] : 0;
  a72=(a72*a02);
  a57=(a57+a72);
  a72=arg[6]? arg[6][16] : 0;
  a02=arg[3]? arg[3][2] : 0;
  a09=arg[1]? arg[1][2] : 0;
  a02=(a02-a09);
  a72=(a72*a02);
  a57=(a57+a72);
  a04=(a04*a57);
  a57=(a03*a13);
  a72=(a57*a52);
  a61=(a61+a62);
  a61=(a23*a61);
  a02=(a61*a52);
  a72=(a72+a02);
  a02=(a67*a13);
  a09=(a02*a44);
  a72=(a72-a09);
  a09=(a23*a73);
  a92=(a09*a44);
  a72=(a72-a92);
  a92=(a72*a43);
  a02=(a02*a48);
  a09=(a09*a48);
  a02=(a02+a09);
  a09=(a58*a13);
  a08=(a09*a52);
  a02=(a02-a08);
  a08=(a23*a65);
  a85=(a08*a52);
  a02=(a02-a85);
  a85=(a02*a46);
  a92=(a92-a85);
  a85=(a28*a13);
  a85=(a85*a52);
  a92=(a92+a85);
  a85=(a28*a23);
  a85=(a85*a52);
  a92=(a92+a85);
  a85=(a82*a16);
  a93=(a85*a52);
  a92=(a92+a93);
  a93=(a88*a16);
  a11=(a93*a40);
  a92=(a92-a11);
  a92=(a92*a41);
  a72=(a72*a46);
  a02=(a02*a43);
  a72=(a72+a02);
  a93=(a93*a45);
  a72=(a72+a93);
  a93=(a86*a16);
  a02=(a93*a52);
  a72=(a72-a02);
  a72=(a72*a39);
  a92=(a92-a72);
  a72=(a12*a05);
  a72=(a72*a32);
  a72=(a92+a72);
  a37=(a12*a37);
  a37=(a37*a35);
  a72=(a72+a37);
  a12=(a12*a53);
  a12=(a12*a33);
  a72=(a72+a12);
  a51=(a51*a01);
  a51=(a51*a32);
  a72=(a72+a51);
  a91=(a91*a05);
  a91=(a91*a32);
  a72=(a72+a91);
  a91=(a54*a06);
  a91=(a91*a52);
  a72=(a72+a91);
  a31=(a31*a01);
  a31=(a31*a30);
  a72=(a72+a31);
  a34=(a34*a05);
  a34=(a34*a30);
  a72=(a72+a34);
  a34=(a68*a06);
  a34=(a34*a36);
  a72=(a72-a34);
  a72=(a00*a72);
  a04=(a04+a72);
  if (res[0]!=0) res[0][2]=a04;
  a04=(a05+a06);
  a72=(a16*a15);
  a36=(a13*a21);
  a30=(a23*a21);
  a36=(a36+a30);
  a30=(a36*a18);
  a72=(a72+a30);
  a30=(a13*a29);
  a31=(a23*a29);
  a30=(a30+a31);
  a31=(a30*a22);
  a72=(a72+a31);
  a72=(a72*a15);
  a04=(a04+a72);
  a36=(a36*a22);
  a30=(a30*a18);
  a36=(a36-a30);
  a30=(a16*a20);
  a36=(a36-a30);
  a36=(a36*a20);
  a04=(a04-a36);
  a04=(a00*a04);
  a04=(a04+a19);
  a36=arg[6]? arg[6][3] : 0;
  a30=arg[2]? arg[2][3] : 0;
  a72=arg[0]? arg[0][3] : 0;
  a30=(a30-a72);
  a36=(a36*a30);
  a30=arg[6]? arg[6][10] : 0;
  a72=arg[4]? arg[4][3] : 0;
  a30=(a30*a72);
  a36=(a36+a30);
  a30=arg[6]? arg[6][17] : 0;
  a72=arg[3]? arg[3][3] : 0;
  a31=arg[1]? arg[1][3] : 0;
  a72=(a72-a31);
  a30=(a30*a72);
  a36=(a36+a30);
  a04=(a04*a36);
  a50=(a50*a41);
  a05=(a38*a05);
  a50=(a50-a05);
  a38=(a38*a06);
  a50=(a50-a38);
  a42=(a42*a39);
  a50=(a50-a42);
  a50=(a00*a50);
  a04=(a04+a50);
  if (res[0]!=0) res[0][3]=a04;
  a54=casadi_sq(a54);
  a54=(a06*a54);
  a55=(a55+a54);
  a68=casadi_sq(a68);
  a06=(a06*a68);
  a55=(a55+a06);
  a24=(a56+a24);
  a24=(a24+a59);
  a59=(a25*a24);
  a10=(a10+a59);
  a67=casadi_sq(a67);
  a67=(a13*a67);
  a59=(a67*a21);
  a10=(a10+a59);
  a73=casadi_sq(a73);
  a73=(a23*a73);
  a21=(a73*a21);
  a10=(a10+a21);
  a56=(a56+a63);
  a56=(a56+a66);
  a66=(a64*a56);
  a10=(a10+a66);
  a66=(a10*a18);
  a26=(a26+a66);
  a26=(a26-a76);
  a67=(a67*a29);
  a27=(a27-a67);
  a73=(a73*a29);
  a27=(a27-a73);
  a73=(a74*a24);
  a27=(a27-a73);
  a73=(a79*a56);
  a27=(a27-a73);
  a73=(a27*a22);
  a26=(a26-a73);
  a80=(a80*a24);
  a26=(a26+a80);
  a81=(a81*a56);
  a26=(a26+a81);
  a84=(a84+a87);
  a83=(a83*a84);
  a26=(a26+a83);
  a88=casadi_sq(a88);
  a88=(a16*a88);
  a83=(a88*a15);
  a26=(a26+a83);
  a26=(a26*a15);
  a55=(a55+a26);
  a27=(a27*a18);
  a75=(a75+a27);
  a10=(a10*a22);
  a75=(a75+a10);
  a75=(a75-a60);
  a89=(a89*a84);
  a75=(a75-a89);
  a88=(a88*a20);
  a75=(a75-a88);
  a75=(a75*a20);
  a55=(a55-a75);
  a55=(a00*a55);
  a55=(a55+a19);
  a75=arg[6]? arg[6][4] : 0;
  a20=arg[2]? arg[2][4] : 0;
  a20=(a20-a07);
  a75=(a75*a20);
  a20=arg[6]? arg[6][11] : 0;
  a07=arg[4]? arg[4][4] : 0;
  a20=(a20*a07);
  a75=(a75+a20);
  a20=arg[6]? arg[6][18] : 0;
  a07=arg[3]? arg[3][4] : 0;
  a88=arg[1]? arg[1][4] : 0;
  a07=(a07-a88);
  a20=(a20*a07);
  a75=(a75+a20);
  a55=(a55*a75);
  a92=(a92+a91);
  a92=(a92-a34);
  a92=(a00*a92);
  a55=(a55+a92);
  if (res[0]!=0) res[0][4]=a55;
  a55=arg[5]? arg[5][45] : 0;
  a92=arg[5]? arg[5][35] : 0;
  a92=(a55+a92);
  a82=casadi_sq(a82);
  a82=(a16*a82);
  a92=(a92+a82);
  a86=casadi_sq(a86);
  a16=(a16*a86);
  a92=(a92+a16);
  a16=(a28*a22);
  a86=(a58+a16);
  a82=(a13*a86);
  a16=(a65+a16);
  a34=(a23*a16);
  a82=(a82+a34);
  a82=(a28*a82);
  a82=(a82*a22);
  a92=(a92+a82);
  a82=-4.0000000000000002e-01;
  a22=(a82*a18);
  a34=(a22-a03);
  a91=(a13*a34);
  a75=-3.4999999999999998e-01;
  a75=(a75-a62);
  a22=(a75+a22);
  a62=(a23*a22);
  a91=(a91+a62);
  a91=(a82*a91);
  a91=(a91*a18);
  a92=(a92+a91);
  a74=(a74*a86);
  a92=(a92+a74);
  a79=(a79*a16);
  a92=(a92+a79);
  a25=(a25*a34);
  a92=(a92-a25);
  a22=(a64*a22);
  a92=(a92-a22);
  a92=(a00*a92);
  a92=(a92+a19);
  a22=arg[6]? arg[6][5] : 0;
  a25=arg[2]? arg[2][5] : 0;
  a25=(a25-a14);
  a22=(a22*a25);
  a25=arg[6]? arg[6][12] : 0;
  a14=arg[4]? arg[4][5] : 0;
  a25=(a25*a14);
  a22=(a22+a25);
  a25=arg[6]? arg[6][19] : 0;
  a14=arg[3]? arg[3][5] : 0;
  a34=arg[1]? arg[1][5] : 0;
  a14=(a14-a34);
  a25=(a25*a14);
  a22=(a22+a25);
  a92=(a92*a22);
  a28=(a28*a47);
  a28=(a28*a46);
  a82=(a82*a49);
  a82=(a82*a43);
  a28=(a28+a82);
  a09=(a09*a44);
  a28=(a28+a09);
  a08=(a08*a44);
  a28=(a28+a08);
  a93=(a93*a40);
  a28=(a28+a93);
  a57=(a57*a48);
  a28=(a28-a57);
  a61=(a61*a48);
  a28=(a28-a61);
  a85=(a85*a45);
  a28=(a28-a85);
  a28=(a00*a28);
  a92=(a92+a28);
  if (res[0]!=0) res[0][5]=a92;
  a03=casadi_sq(a03);
  a03=(a13*a03);
  a55=(a55+a03);
  a58=casadi_sq(a58);
  a13=(a13*a58);
  a55=(a55+a13);
  a65=casadi_sq(a65);
  a23=(a23*a65);
  a55=(a55+a23);
  a64=(a64*a75);
  a55=(a55-a64);
  a55=(a00*a55);
  a55=(a55+a19);
  a19=arg[6]? arg[6][6] : 0;
  a64=arg[2]? arg[2][6] : 0;
  a64=(a64-a17);
  a19=(a19*a64);
  a64=arg[6]? arg[6][13] : 0;
  a17=arg[4]? arg[4][6] : 0;
  a64=(a64*a17);
  a19=(a19+a64);
  a64=arg[6]? arg[6][20] : 0;
  a17=arg[3]? arg[3][6] : 0;
  a75=arg[1]? arg[1][6] : 0;
  a17=(a17-a75);
  a64=(a64*a17);
  a19=(a19+a64);
  a55=(a55*a19);
  a09=(a09+a08);
  a09=(a09-a57);
  a09=(a09-a61);
  a00=(a00*a09);
  a55=(a55+a00);
  if (res[0]!=0) res[0][6]=a55;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_pid(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem){
  return casadi_f0(arg, res, iw, w, mem);
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_pid_checkout(void) {
  return 0;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_pid_release(int mem) {
  (void)mem;
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_pid_incref(void) {
}

CASADI_SYMBOL_EXPORT void mobile_manipulator_pid_decref(void) {
}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_pid_n_in(void) { return 7;}

CASADI_SYMBOL_EXPORT casadi_int mobile_manipulator_pid_n_out(void) { return 1;}

CASADI_SYMBOL_EXPORT casadi_real mobile_manipulator_pid_default_in(casadi_int i) {
  switch (i) {
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_pid_name_in(casadi_int i) {
  switch (i) {
    case 0: return "q";
    case 1: return "qd";
    case 2: return "q_d";
    case 3: return "qd_d";
    case 4: return "z";
    case 5: return "p";
    case 6: return "gains";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const char* mobile_manipulator_pid_name_out(casadi_int i) {
  switch (i) {
    case 0: return "tau";
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_pid_sparsity_in(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    case 1: return casadi_s0;
    case 2: return casadi_s0;
    case 3: return casadi_s0;
    case 4: return casadi_s0;
    case 5: return casadi_s1;
    case 6: return casadi_s2;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT const casadi_int* mobile_manipulator_pid_sparsity_out(casadi_int i) {
  switch (i) {
    case 0: return casadi_s0;
    default: return 0;
  }
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_pid_work(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 7;
  if (sz_res) *sz_res = 1;
  if (sz_iw) *sz_iw = 0;
  if (sz_w) *sz_w = 0;
  return 0;
}

CASADI_SYMBOL_EXPORT int mobile_manipulator_pid_work_bytes(casadi_int *sz_arg, casadi_int* sz_res, casadi_int *sz_iw, casadi_int *sz_w) {
  if (sz_arg) *sz_arg = 7*sizeof(const casadi_real*);
  if (sz_res) *sz_res = 1*sizeof(casadi_real*);
  if (sz_iw) *sz_iw = 0*sizeof(casadi_int);
  if (sz_w) *sz_w = 0*sizeof(casadi_real);
  return 0;
}


