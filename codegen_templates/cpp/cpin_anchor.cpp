// The "cpin" anchor: Pinocchio's own algorithms evaluated on casadi::SX.
//
// Built on demand by mmgen.bench.cpin (headers of the `pin`, `casadi` and
// `cmeel-eigen` wheels); not part of any generated robot code. It reads a
// model description that Python wrote from Pinocchio's reading of a URDF
// (one joint per line: parent, joint model, placement, inertia), rebuilds the
// model with Pinocchio's own joint models, casts it to SX with every inertia
// (mass, centre of mass, rotational inertia about it), gravity and a point-mass
// payload as inputs (mmgen's `inputs` mode), runs crba, rnea, aba, nonLinearEffects,
// computeGeneralizedGravity, computeCoriolisMatrix, computeRNEADerivatives and
// computeABADerivatives on symbols, and saves each as a serialized
// casadi::Function that Python loads.
//
// Joint models: the 1-DOF ones (RX..PU), and the multi-DOF FF (free-flyer,
// q = x y z qx qy qz qw, v = linear angular in the joint frame), SPH
// (spherical, q = qx qy qz qw) and PLANAR (q = x y cos sin), whose q is always
// Pinocchio's. A 1-DOF unbounded joint takes its angle in q (as mmgen computes
// (cos, sin)) unless the model has the line "configuration pinocchio", where
// q is Pinocchio's own configuration vector (nq entries) for every joint.
// The "payload" line is optional: without it `p` has no payload entries.
//
// With a third argument "baked", inertias, gravity and payload stay the
// model's numbers (mmgen's `baked` mode) and `p` is empty.
//
// usage: cpin_anchor MODEL.txt OUTDIR [baked]
#include <pinocchio/autodiff/casadi.hpp>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <casadi/casadi.hpp>

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace pin = pinocchio;
typedef casadi::SX SX;
typedef pin::ModelTpl<SX> ModelSX;
typedef pin::DataTpl<SX> DataSX;
typedef Eigen::Matrix<SX, Eigen::Dynamic, 1> VecSX;
typedef Eigen::Matrix<SX, Eigen::Dynamic, Eigen::Dynamic> MatSX;

static SX to_sx(const VecSX& v) {
  std::vector<SX> e(v.data(), v.data() + v.size());
  return SX::vertcat(e);
}

static SX to_sx(const MatSX& m) {
  SX out = SX::zeros(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) out(i, j) = m(i, j);
  return out;
}

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 4 && std::string(argv[3]) == "baked")) {
    std::cerr << "usage: cpin_anchor MODEL.txt OUTDIR [baked]\n";
    return 2;
  }
  const bool baked = argc == 4;
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "cannot read " << argv[1] << "\n";
    return 2;
  }
  const std::string out = argv[2];
  pin::Model model;
  std::string line;
  int payload_joint = -1;  // none unless a "payload" line names one
  bool native_q = false;
  double payload[4] = {0.0, 0.0, 0.0, 0.0};
  Eigen::Vector3d gravity(0.0, 0.0, -9.81);
  // Each line: parent kind ax ay az  R(9, row-major) p(3)  m cx cy cz ixx ixy iyy ixz iyz izz
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    if (line.rfind("payload ", 0) == 0) {  // "payload <joint index> m cx cy cz": the joint that carries it
      std::string word;
      s >> word >> payload_joint >> payload[0] >> payload[1] >> payload[2] >> payload[3];
      continue;
    }
    if (line == "configuration pinocchio") {
      native_q = true;
      continue;
    }
    if (line.rfind("gravity ", 0) == 0) {
      std::string word;
      s >> word >> gravity(0) >> gravity(1) >> gravity(2);
      continue;
    }
    int parent;
    std::string kind;
    double ax, ay, az;
    s >> parent >> kind >> ax >> ay >> az;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s >> R(i, j);
    s >> p(0) >> p(1) >> p(2);
    double m, cx, cy, cz, ixx, ixy, iyy, ixz, iyz, izz;
    s >> m >> cx >> cy >> cz >> ixx >> ixy >> iyy >> ixz >> iyz >> izz;
    if (!s) {
      std::cerr << "malformed line: " << line << "\n";
      return 2;
    }
    const pin::SE3 placement(R, p);
    const Eigen::Vector3d axis(ax, ay, az);
    const std::string name = "j" + std::to_string(model.njoints);
    pin::JointIndex id;
    if (kind == "RX") id = model.addJoint(parent, pin::JointModelRX(), placement, name);
    else if (kind == "RY") id = model.addJoint(parent, pin::JointModelRY(), placement, name);
    else if (kind == "RZ") id = model.addJoint(parent, pin::JointModelRZ(), placement, name);
    else if (kind == "RUBX") id = model.addJoint(parent, pin::JointModelRUBX(), placement, name);
    else if (kind == "RUBY") id = model.addJoint(parent, pin::JointModelRUBY(), placement, name);
    else if (kind == "RUBZ") id = model.addJoint(parent, pin::JointModelRUBZ(), placement, name);
    else if (kind == "RU") id = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, name);
    else if (kind == "RUBU") id = model.addJoint(parent, pin::JointModelRevoluteUnboundedUnaligned(axis), placement, name);
    else if (kind == "PX") id = model.addJoint(parent, pin::JointModelPX(), placement, name);
    else if (kind == "PY") id = model.addJoint(parent, pin::JointModelPY(), placement, name);
    else if (kind == "PZ") id = model.addJoint(parent, pin::JointModelPZ(), placement, name);
    else if (kind == "PU") id = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, name);
    else if (kind == "FF") id = model.addJoint(parent, pin::JointModelFreeFlyer(), placement, name);
    else if (kind == "SPH") id = model.addJoint(parent, pin::JointModelSpherical(), placement, name);
    else if (kind == "PLANAR") id = model.addJoint(parent, pin::JointModelPlanar(), placement, name);
    else {
      std::cerr << "unknown joint model " << kind << "\n";
      return 2;
    }
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    model.appendBodyToJoint(id, pin::Inertia(m, Eigen::Vector3d(cx, cy, cz), I), pin::SE3::Identity());
  }
  ModelSX ms = model.cast<SX>();
  const int nv = model.nv;
  const int nb = model.njoints - 1;
  // Entries of q: Pinocchio's nq, less one per 1-DOF unbounded joint that takes its angle.
  int nq_in = 0;
  for (int k = 1; k <= nb; ++k) nq_in += (!native_q && model.nqs[k] == 2 && model.nvs[k] == 1) ? 1 : model.nqs[k];
  SX q = SX::sym("q", nq_in), v = SX::sym("qd", nv), a = SX::sym("a", nv), tau = SX::sym("tau", nv);
  const bool has_payload = payload_joint != -1;
  if (has_payload && (payload_joint < 1 || payload_joint > nb)) {
    std::cerr << "payload joint " << payload_joint << " is not a joint of the model (1.." << nb << ")\n";
    return 2;
  }
  // p: 10 per body, gravity (3), payload mass and position in its joint's frame (4, where the model has one);
  // empty when baked.
  SX pi = SX::sym("p", baked ? 0 : 10 * nb + 3 + (has_payload ? 4 : 0));
  if (baked) {
    model.gravity.linear() = gravity;
    if (has_payload)
      model.inertias[payload_joint] += pin::Inertia(payload[0], Eigen::Vector3d(payload[1], payload[2], payload[3]),
                                                     Eigen::Matrix3d::Zero());
    ms = model.cast<SX>();
  } else {
    // Inertias and gravity as inputs: mass, com (3), inertia about the com (xx xy yy xz yz zz).
    for (int k = 0; k < nb; ++k) {
      Eigen::Matrix<SX, 3, 1> c(pi(10 * k + 1), pi(10 * k + 2), pi(10 * k + 3));
      Eigen::Matrix<SX, 3, 3> I;
      I << pi(10 * k + 4), pi(10 * k + 5), pi(10 * k + 7), pi(10 * k + 5), pi(10 * k + 6), pi(10 * k + 8),
          pi(10 * k + 7), pi(10 * k + 8), pi(10 * k + 9);
      ms.inertias[k + 1] = pin::InertiaTpl<SX>(pi(10 * k), c, I);
    }
    ms.gravity.linear() << pi(10 * nb), pi(10 * nb + 1), pi(10 * nb + 2);
    if (has_payload) {
      // The payload as a Pinocchio user adds one: a point inertia added to its joint's body.
      Eigen::Matrix<SX, 3, 1> cp(pi(10 * nb + 4), pi(10 * nb + 5), pi(10 * nb + 6));
      Eigen::Matrix<SX, 3, 3> zero3 = Eigen::Matrix<SX, 3, 3>::Zero();
      ms.inertias[payload_joint] = ms.inertias[payload_joint] + pin::InertiaTpl<SX>(pi(10 * nb + 3), cp, zero3);
    }
  }
  // Pinocchio's configuration from q: 1-DOF unbounded joints take (cos, sin) of an angle, like mmgen computes
  // them, unless q is Pinocchio's own; multi-DOF joints (free-flyer, spherical, planar) copy their nq entries.
  VecSX qc(model.nq), vv(nv), av(nv), tv(nv);
  for (int k = 1, j = 0; k <= nb; ++k) {
    const int iq = model.idx_qs[k];
    if (!native_q && model.nqs[k] == 2 && model.nvs[k] == 1) {
      qc(iq) = SX::cos(q(j));
      qc(iq + 1) = SX::sin(q(j));
      ++j;
    } else {
      for (int i = 0; i < model.nqs[k]; ++i) qc(iq + i) = q(j++);
    }
  }
  for (int k = 0; k < nv; ++k) {
    vv(k) = v(k);
    av(k) = a(k);
    tv(k) = tau(k);
  }
  DataSX d(ms);
  auto save = [&](const std::string& name, const std::vector<SX>& ins, const std::vector<std::string>& names,
                  const SX& res) {
    casadi::Function f(name, ins, {res}, names, {"out"});
    f.save(out + "/" + name + ".casadi");
  };
  // Both conventions of crba and aba: the anchor is whichever Pinocchio evaluates in fewer operations.
  for (int world = 0; world < 2; ++world) {
    const pin::Convention conv = world ? pin::Convention::WORLD : pin::Convention::LOCAL;
    const std::string tag = world ? "_world" : "_local";
    DataSX dc(ms);
    pin::crba(ms, dc, qc, conv);
    MatSX M = dc.M;
    M.triangularView<Eigen::StrictlyLower>() = M.transpose().triangularView<Eigen::StrictlyLower>();
    save("crba" + tag, {q, pi}, {"q", "p"}, to_sx(M));
    DataSX da(ms);
    save("aba" + tag, {q, v, tau, pi}, {"q", "qd", "tau", "p"}, to_sx(VecSX(pin::aba(ms, da, qc, vv, tv, conv))));
  }
  save("rnea", {q, v, a, pi}, {"q", "qd", "qdd", "p"}, to_sx(VecSX(pin::rnea(ms, d, qc, vv, av))));
  save("nle", {q, v, pi}, {"q", "qd", "p"}, to_sx(VecSX(pin::nonLinearEffects(ms, d, qc, vv))));
  save("g", {q, pi}, {"q", "p"}, to_sx(VecSX(pin::computeGeneralizedGravity(ms, d, qc))));
  save("coriolis", {q, v, pi}, {"q", "qd", "p"}, to_sx(MatSX(pin::computeCoriolisMatrix(ms, d, qc, vv))));
  // The analytic derivatives (Carpentier and Mansard 2018); the symmetric third output is filled in its upper
  // triangle only (copying it down costs no operation).
  auto save3 = [&](const std::string& name, const std::vector<SX>& ins, const std::vector<std::string>& names,
                   MatSX d1, MatSX d2, MatSX d3) {
    d3.triangularView<Eigen::StrictlyLower>() = d3.transpose().triangularView<Eigen::StrictlyLower>();
    casadi::Function f(name, ins, {to_sx(d1), to_sx(d2), to_sx(d3)}, names, {"d_dq", "d_dv", "d_dlast"});
    f.save(out + "/" + name + ".casadi");
  };
  {
    DataSX dr(ms);
    MatSX dq = MatSX::Zero(nv, nv), dv = MatSX::Zero(nv, nv), da = MatSX::Zero(nv, nv);
    pin::computeRNEADerivatives(ms, dr, qc, vv, av, dq, dv, da);
    save3("rnea_derivatives", {q, v, a, pi}, {"q", "qd", "qdd", "p"}, dq, dv, da);
  }
  {
    DataSX db(ms);
    MatSX dq = MatSX::Zero(nv, nv), dv = MatSX::Zero(nv, nv), dt = MatSX::Zero(nv, nv);
    pin::computeABADerivatives(ms, db, qc, vv, tv, dq, dv, dt);
    save3("aba_derivatives", {q, v, tau, pi}, {"q", "qd", "tau", "p"}, dq, dv, dt);
  }
  std::cout << "cpin: " << nq_in << " configurations, " << nv << " velocities, 10 functions in " << out << "\n";
  return 0;
}
