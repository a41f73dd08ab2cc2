// Pinocchio side of the comparison in scripts/pinocchio (issue 11, item 6). A dev tool, not part
// of the product: nothing in the Cargo workspace builds or runs it.
//
// It reads the plain-text description that `tests/examples/pinocchio_compare.rs` dumps from our
// own `Model::LINKS`, frame arguments, pseudo-inertias and gravity, builds a `pinocchio::Model`
// from it, and then either
//
//   pin_compare check <dir> <Model>...           compares Pinocchio's M, C, G, C q̇ + G, C q̇ and
//                                                q̈ = ABA(q, q̇, τ) with ours at the dumped states
//   pin_compare time <dir> <batches> <Model>...  times each function over the dumped state pool
//
// File formats: see the doc comment of tests/examples/pinocchio_compare.rs.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"

namespace pin = pinocchio;
using Eigen::MatrixXd;
using Eigen::VectorXd;

[[noreturn]] static void fail(const std::string & message)
{
  std::cerr << "pin_compare: " << message << "\n";
  std::exit(1);
}

static std::ifstream open(const std::string & path)
{
  std::ifstream in(path);
  if (!in)
    fail("cannot open " + path);
  return in;
}

static void expect(std::istream & in, const std::string & word)
{
  std::string got;
  if (!(in >> got) || got != word)
    fail("expected `" + word + "`, found `" + got + "`");
}

static double number(std::istream & in)
{
  std::string s;
  if (!(in >> s))
    fail("unexpected end of file");
  return std::strtod(s.c_str(), nullptr);
}

// The elementary transform E(a): rotation by a about, or translation by a along, axis 0/1/2.
static pin::SE3 elementary(char kind, int axis, double a)
{
  Eigen::Vector3d u = Eigen::Vector3d::Unit(axis);
  if (kind == 'R')
    return pin::SE3(Eigen::AngleAxisd(a, u).toRotationMatrix(), Eigen::Vector3d::Zero());
  return pin::SE3(Eigen::Matrix3d::Identity(), a * u);
}

static pin::JointModel joint_model(char kind, int axis)
{
  if (kind == 'R')
  {
    if (axis == 0)
      return pin::JointModelRX();
    if (axis == 1)
      return pin::JointModelRY();
    return pin::JointModelRZ();
  }
  if (axis == 0)
    return pin::JointModelPX();
  if (axis == 1)
    return pin::JointModelPY();
  return pin::JointModelPZ();
}

// One of our models as a Pinocchio model, plus the map from Pinocchio's velocity index to our
// coordinate index (Pinocchio numbers joints in the order they are added).
struct Built
{
  std::string name;
  int dof = 0;
  pin::Model model;
  std::vector<int> coordinate; // coordinate[pinocchio index] = our index
};

// Our link frame is T_i = T_parent · E_1 ⋯ E_k. Constant factors are multiplied into a pending
// placement; each joint factor becomes a Pinocchio joint (RX/RY/RZ or PX/PY/PZ) placed at the
// pending placement times its constant offset (a rotation or translation about the same axis,
// so it commutes with the joint motion), which then starts afresh. The link's inertia goes on
// the last joint with the placement still pending at the end of its factors.
static Built build(const std::string & dir, const std::string & name)
{
  std::ifstream in = open(dir + "/" + name + ".model");
  Built b;
  expect(in, "model");
  in >> b.name;
  expect(in, "dof");
  in >> b.dof;
  expect(in, "gravity");
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i)
    g[i] = number(in);
  b.model.gravity.linear(g);
  b.model.gravity.angular().setZero();
  expect(in, "links");
  int links;
  in >> links;
  std::vector<pin::JointIndex> link_joint(links);
  std::vector<pin::SE3> link_placement(links);
  for (int i = 0; i < links; ++i)
  {
    int index, parent, factors;
    std::string link_name;
    expect(in, "link");
    in >> index >> parent >> factors >> link_name;
    pin::JointIndex joint = parent < 0 ? 0 : link_joint[parent];
    pin::SE3 pending = parent < 0 ? pin::SE3::Identity() : link_placement[parent];
    for (int f = 0; f < factors; ++f)
    {
      std::string kind, role;
      int axis;
      in >> kind >> axis >> role;
      if (role == "const")
        pending = pending * elementary(kind[0], axis, number(in));
      else if (role == "joint")
      {
        int j;
        in >> j;
        double offset = number(in);
        pending = pending * elementary(kind[0], axis, offset);
        std::ostringstream jn;
        jn << link_name << "_" << f << "_q" << j;
        joint = b.model.addJoint(joint, joint_model(kind[0], axis), pending, jn.str());
        b.coordinate.push_back(j);
        pending = pin::SE3::Identity();
      }
      else
        fail("unknown factor role " + role);
    }
    expect(in, "J");
    Eigen::Matrix4d J;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        J(r, c) = number(in);
    // J = ∫ r rᵀ dm: mass J33, first moment h = J[0..3][3], Σ = J[0..3][0..3], inertia about
    // the link origin trace(Σ)·1 − Σ, about the centre of mass by the parallel-axis theorem.
    double mass = J(3, 3);
    Eigen::Vector3d h = J.block<3, 1>(0, 3);
    Eigen::Matrix3d sigma = J.block<3, 3>(0, 0);
    Eigen::Matrix3d about_origin = sigma.trace() * Eigen::Matrix3d::Identity() - sigma;
    Eigen::Vector3d com = mass > 0 ? Eigen::Vector3d(h / mass) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d about_com =
      about_origin - mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
    b.model.appendBodyToJoint(joint, pin::Inertia(mass, com, about_com), pending);
    link_joint[i] = joint;
    link_placement[i] = pending;
  }
  if (b.model.nv != b.dof || (int)b.coordinate.size() != b.dof)
    fail(name + ": " + std::to_string(b.model.nv) + " Pinocchio joints for " +
         std::to_string(b.dof) + " coordinates");
  return b;
}

struct State
{
  VectorXd q, v, tau;
};

// States in Pinocchio's coordinate order.
static std::vector<State> read_states(const std::string & dir, const Built & b)
{
  std::ifstream in = open(dir + "/" + b.name + ".states");
  expect(in, "states");
  int count, n;
  in >> count >> n;
  if (n != b.dof)
    fail("state dimension");
  std::vector<State> states(count);
  for (State & s : states)
  {
    VectorXd raw(3 * n);
    for (int i = 0; i < 3 * n; ++i)
      raw[i] = number(in);
    s.q.resize(n), s.v.resize(n), s.tau.resize(n);
    for (int k = 0; k < n; ++k)
    {
      int j = b.coordinate[k];
      s.q[k] = raw[j], s.v[k] = raw[n + j], s.tau[k] = raw[2 * n + j];
    }
  }
  return states;
}

static void symmetrize(MatrixXd & m)
{
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
}

// max |a − b| / max |b|, the norm-wise relative difference.
static double relative(const MatrixXd & a, const MatrixXd & b)
{
  double scale = b.cwiseAbs().maxCoeff();
  return (a - b).cwiseAbs().maxCoeff() / (scale > 0 ? scale : 1.0);
}

static void check(const std::string & dir, const std::string & name)
{
  Built b = build(dir, name);
  pin::Model no_gravity = b.model;
  no_gravity.gravity.setZero();
  pin::Data data(b.model), data0(no_gravity);
  std::vector<State> states = read_states(dir, b);
  std::ifstream in = open(dir + "/" + name + ".wip");
  expect(in, "check");
  int count, n;
  in >> count >> n;
  const char * labels[] = {"M", "C", "G", "nle", "cv", "fd"};
  double worst[6] = {0, 0, 0, 0, 0, 0};
  // Ours in Pinocchio's coordinate order.
  auto read = [&](const char * label, int rows, int cols) {
    expect(in, label);
    MatrixXd raw(rows, cols), out(rows, cols);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        raw(r, c) = number(in);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        out(r, c) = raw(b.coordinate[r], cols == 1 ? 0 : b.coordinate[c]);
    return out;
  };
  for (int s = 0; s < count; ++s)
  {
    const State & x = states[s];
    MatrixXd ours[6] = {read("M", n, n), read("C", n, n), read("G", n, 1),
                        read("nle", n, 1), read("cv", n, 1), read("fd", n, 1)};
    pin::crba(b.model, data, x.q);
    symmetrize(data.M);
    MatrixXd theirs[6];
    theirs[0] = data.M;
    theirs[1] = pin::computeCoriolisMatrix(b.model, data, x.q, x.v);
    theirs[2] = pin::computeGeneralizedGravity(b.model, data, x.q);
    theirs[3] = pin::nonLinearEffects(b.model, data, x.q, x.v);
    theirs[4] = pin::nonLinearEffects(no_gravity, data0, x.q, x.v);
    theirs[5] = pin::aba(b.model, data, x.q, x.v, x.tau);
    for (int k = 0; k < 6; ++k)
      worst[k] = std::max(worst[k], relative(ours[k], theirs[k]));
  }
  for (int k = 0; k < 6; ++k)
    std::printf("check\t%s\t%s\t%.3e\t%d\n", name.c_str(), labels[k], worst[k], count);
}

static volatile double sink;

// Per-call nanoseconds of `f(state)` over the pool, once per batch; prints the median and the
// quartiles over the batches.
template<typename F>
static void time_one(
  const std::string & model, const char * quantity, const std::vector<State> & pool, int batches,
  F f)
{
  double acc = 0;
  for (const State & s : pool)
    acc += f(s);
  std::vector<double> ns(batches);
  for (int k = 0; k < batches; ++k)
  {
    auto t0 = std::chrono::steady_clock::now();
    for (const State & s : pool)
      acc += f(s);
    auto t1 = std::chrono::steady_clock::now();
    ns[k] = std::chrono::duration<double, std::nano>(t1 - t0).count() / pool.size();
  }
  sink = acc;
  std::sort(ns.begin(), ns.end());
  auto at = [&](double p) { return ns[(size_t)std::lround(p * (batches - 1))]; };
  std::printf(
    "time\tpinocchio\t%s\t%s\t%.2f\t%.2f\t%.2f\n", model.c_str(), quantity, at(0.5), at(0.25),
    at(0.75));
  std::fflush(stdout);
}

static pin::Model without_gravity(pin::Model m)
{
  m.gravity.setZero();
  return m;
}

// One model's Pinocchio side: the model, a copy without gravity (for C q̇), their data, the pool.
struct Setup
{
  Built b;
  pin::Model no_gravity;
  pin::Data data, data0;
  std::vector<State> pool;

  Setup(const std::string & dir, const std::string & name)
  : b(build(dir, name))
  , no_gravity(without_gravity(b.model))
  , data(b.model)
  , data0(no_gravity)
  , pool(read_states(dir, b))
  {
  }
};

static const char * const QUANTITIES[] = {"M", "nle", "C", "G", "cv", "fd"};

// Calls `visit(f)` with the function that computes `quantity` at a state (its first entry, so
// that nothing is optimised away); false for an unknown quantity.
template<typename V>
static bool with_quantity(Setup & u, const std::string & quantity, V visit)
{
  const pin::Model & m = u.b.model;
  if (quantity == "M")
    visit([&](const State & s) {
      pin::crba(m, u.data, s.q);
      symmetrize(u.data.M);
      return u.data.M(0, 0);
    });
  else if (quantity == "nle")
    visit([&](const State & s) { return pin::nonLinearEffects(m, u.data, s.q, s.v)[0]; });
  else if (quantity == "C")
    visit([&](const State & s) { return pin::computeCoriolisMatrix(m, u.data, s.q, s.v)(0, 0); });
  else if (quantity == "G")
    visit([&](const State & s) { return pin::computeGeneralizedGravity(m, u.data, s.q)[0]; });
  else if (quantity == "cv")
    visit([&](const State & s) {
      return pin::nonLinearEffects(u.no_gravity, u.data0, s.q, s.v)[0];
    });
  else if (quantity == "fd")
    visit([&](const State & s) { return pin::aba(m, u.data, s.q, s.v, s.tau)[0]; });
  else
    return false;
  return true;
}

static void time(const std::string & dir, int batches, const std::string & name)
{
  Setup u(dir, name);
  for (const char * q : QUANTITIES)
    with_quantity(u, q, [&](auto f) { time_one(name, q, u.pool, batches, f); });
}

// Calls one quantity `calls` times over the pool and nothing else: cachegrind.sh counts the
// instructions and cache misses of `repeat … 0` and `repeat … calls` and takes the difference.
static void repeat(
  const std::string & dir, const std::string & name, const std::string & quantity, long calls)
{
  Setup u(dir, name);
  bool known = with_quantity(u, quantity, [&](auto f) {
    double acc = 0;
    for (long i = 0; i < calls; ++i)
      acc += f(u.pool[(size_t)i % u.pool.size()]);
    sink = acc;
  });
  if (!known)
  {
    std::cerr << "quantity: one of M, nle, C, G, cv, fd\n";
    std::exit(2);
  }
}

int main(int argc, char ** argv)
{
  if (argc == 6 && std::string(argv[1]) == "repeat")
  {
    repeat(argv[2], argv[3], argv[4], std::atol(argv[5]));
    return 0;
  }
  if (argc >= 4 && std::string(argv[1]) == "check")
  {
    for (int i = 3; i < argc; ++i)
      check(argv[2], argv[i]);
    return 0;
  }
  if (argc >= 5 && std::string(argv[1]) == "time")
  {
    int batches = std::atoi(argv[3]);
    for (int i = 4; i < argc; ++i)
      time(argv[2], batches, argv[i]);
    return 0;
  }
  std::cerr << "usage: pin_compare check <dir> <Model>... | time <dir> <batches> <Model>... | "
               "repeat <dir> <Model> <quantity> <calls>\n";
  return 2;
}
