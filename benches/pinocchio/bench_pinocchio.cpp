// Times Pinocchio on the states fjm times (`fjm bench ROBOT.urdf --dump-states FILE`):
// rnea, crba, aba, computeCoriolisMatrix, computeGeneralizedGravity, median ns per call.
//
// Same method as fjm's `bench`: one untimed pass over all states, then BATCHES timed
// passes (steady_clock); per batch, time / states; the median over the batches.
// Inputs are pre-built Eigen vectors (no copies in the loop); every result is passed to an
// optimisation barrier. Before timing, results at state 0 are compared with fjm's (same
// model, same joint order, same states); the largest differences go to stderr.
//
// Usage: bench_pinocchio ROBOT.urdf STATES_FILE [BATCHES=51]   (JSON on stdout)
// Built by scripts/bench_peers.sh (compiler flags there).
//
// With -DBENCH_MODEL_FROM_TEXT the first argument is instead a model saved by Pinocchio's
// own URDF parser (Python: `pin.buildModelFromUrdf(urdf).saveToText(file)`), and the binary
// does not link the prebuilt libpinocchio_*: needed for -march=native, where Eigen's
// vectorised layouts differ from the prebuilt libraries' (Model crosses that boundary in
// buildModel and the process crashes).

#ifdef BENCH_MODEL_FROM_TEXT
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>
#else
#include <pinocchio/parsers/urdf.hpp>
#endif
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace pin = pinocchio;

template<typename T>
static inline void escape(const T & x) {
  asm volatile("" : : "g"(&x) : "memory");
}

struct StatesFile {
  int nv = 0;
  std::vector<std::string> joints;
  std::vector<Eigen::VectorXd> q, v, a;  // fjm joint order
  std::map<std::string, std::vector<double>> reference;
};

static StatesFile read_states(const std::string & path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  StatesFile s;
  std::string line, tag;
  int count = 0;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    ls >> tag;
    if (tag == "fjm-states") {
      ls >> s.nv >> count;
    } else if (tag == "joints") {
      std::string n;
      while (ls >> n) s.joints.push_back(n);
    } else {
      std::vector<double> xs;
      double x;
      while (ls >> x) xs.push_back(x);
      if (tag == "state") {
        if ((int)xs.size() != 3 * s.nv) throw std::runtime_error("state line with wrong length");
        s.q.push_back(Eigen::Map<Eigen::VectorXd>(xs.data(), s.nv));
        s.v.push_back(Eigen::Map<Eigen::VectorXd>(xs.data() + s.nv, s.nv));
        s.a.push_back(Eigen::Map<Eigen::VectorXd>(xs.data() + 2 * s.nv, s.nv));
      } else {
        s.reference[tag] = xs;
      }
    }
  }
  if ((int)s.q.size() != count || (int)s.joints.size() != s.nv) throw std::runtime_error("malformed states file");
  return s;
}

template<typename F>
static double median_ns(size_t count, int batches, F && call) {
  for (size_t k = 0; k < count; ++k) call(k);
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    auto t0 = std::chrono::steady_clock::now();
    for (size_t k = 0; k < count; ++k) call(k);
    auto t1 = std::chrono::steady_clock::now();
    per_call.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(count));
  }
  std::sort(per_call.begin(), per_call.end());
  size_t m = per_call.size() / 2;
  return per_call.size() % 2 ? per_call[m] : 0.5 * (per_call[m - 1] + per_call[m]);
}

int main(int argc, char ** argv) {
  if (argc < 3) {
    std::cerr << "usage: bench_pinocchio ROBOT.urdf STATES_FILE [BATCHES]\n";
    return 2;
  }
  const int batches = argc > 3 ? std::atoi(argv[3]) : 51;
  StatesFile s = read_states(argv[2]);
  pin::Model model;
#ifdef BENCH_MODEL_FROM_TEXT
  model.loadFromText(argv[1]);
#else
  pin::urdf::buildModel(argv[1], model);
#endif
  pin::Data data(model);
  if (model.nv != s.nv || model.nq != s.nv) throw std::runtime_error("nv differs from fjm's");

  // fjm joint k -> Pinocchio index into q/v.
  std::vector<int> idx(s.nv);
  for (int k = 0; k < s.nv; ++k) {
    if (!model.existJointName(s.joints[k])) throw std::runtime_error("no joint " + s.joints[k]);
    idx[k] = model.idx_vs[model.getJointId(s.joints[k])];
  }
  auto permute = [&](const Eigen::VectorXd & x) {
    Eigen::VectorXd y(s.nv);
    for (int k = 0; k < s.nv; ++k) y[idx[k]] = x[k];
    return y;
  };
  std::vector<Eigen::VectorXd> q, v, a;
  for (size_t k = 0; k < s.q.size(); ++k) {
    q.push_back(permute(s.q[k]));
    v.push_back(permute(s.v[k]));
    a.push_back(permute(s.a[k]));
  }

  // Cross-check at state 0.
  auto diff = [&](const char * tag, const Eigen::VectorXd & got) {
    const auto & ref = s.reference.at(tag);
    double e = 0.0;
    for (int k = 0; k < s.nv; ++k) e = std::max(e, std::abs(got[idx[k]] - ref[k]));
    return e;
  };
  pin::rnea(model, data, q[0], v[0], a[0]);
  double e_rnea = diff("rnea", data.tau);
  pin::aba(model, data, q[0], v[0], a[0]);
  double e_aba = diff("aba", data.ddq);
  pin::computeGeneralizedGravity(model, data, q[0]);
  double e_g = diff("gravity", data.g);
  pin::crba(model, data, q[0]);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
  double e_m = 0.0;
  const auto & mref = s.reference.at("crba");
  for (int i = 0; i < s.nv; ++i)
    for (int j = 0; j < s.nv; ++j)
      e_m = std::max(e_m, std::abs(data.M(idx[i], idx[j]) - mref[i * s.nv + j]));
  std::fprintf(stderr, "pinocchio vs fjm at state 0: max |Δτ| %.2e, |Δq̈| %.2e, |Δg| %.2e, |ΔM| %.2e\n", e_rnea, e_aba, e_g, e_m);

  const size_t n = q.size();
  // BENCH_ONLY=<name>: run that one call only (1 + BATCHES passes, no timing output), for
  // instruction counts with callgrind (scripts/count_peers.sh): rnea, crba_local,
  // crba_world, aba_local, aba_world.
  if (const char * only = std::getenv("BENCH_ONLY")) {
    const std::string o = only;
    for (int b = 0; b <= batches; ++b)
      for (size_t k = 0; k < n; ++k) {
        if (o == "rnea") escape(pin::rnea(model, data, q[k], v[k], a[k]));
        else if (o == "crba_local") escape(pin::crba(model, data, q[k], pin::Convention::LOCAL));
        else if (o == "crba_world") escape(pin::crba(model, data, q[k], pin::Convention::WORLD));
        else if (o == "aba_local") escape(pin::aba(model, data, q[k], v[k], a[k], pin::Convention::LOCAL));
        else if (o == "aba_world") escape(pin::aba(model, data, q[k], v[k], a[k], pin::Convention::WORLD));
        else throw std::runtime_error("BENCH_ONLY: unknown call " + o);
      }
    std::printf("{\"only\": \"%s\"}\n", only);
    return 0;
  }
  double t_rnea = median_ns(n, batches, [&](size_t k) { escape(pin::rnea(model, data, q[k], v[k], a[k])); });
  double t_crba_local = median_ns(n, batches, [&](size_t k) { escape(pin::crba(model, data, q[k], pin::Convention::LOCAL)); });
  double t_crba_world = median_ns(n, batches, [&](size_t k) { escape(pin::crba(model, data, q[k], pin::Convention::WORLD)); });
  double t_aba_local = median_ns(n, batches, [&](size_t k) { escape(pin::aba(model, data, q[k], v[k], a[k], pin::Convention::LOCAL)); });
  double t_aba_world = median_ns(n, batches, [&](size_t k) { escape(pin::aba(model, data, q[k], v[k], a[k], pin::Convention::WORLD)); });
  double t_c = median_ns(n, batches, [&](size_t k) { escape(pin::computeCoriolisMatrix(model, data, q[k], v[k])); });
  double t_g = median_ns(n, batches, [&](size_t k) { escape(pin::computeGeneralizedGravity(model, data, q[k])); });

  std::printf(
    "{\"library\": \"pinocchio\", \"version\": \"%s\", \"nv\": %d, \"states\": %zu, \"batches\": %d, "
    "\"rnea\": %.2f, \"crba\": %.2f, \"crba_local\": %.2f, \"crba_world\": %.2f, "
    "\"aba\": %.2f, \"aba_local\": %.2f, \"aba_world\": %.2f, \"coriolis_matrix\": %.2f, \"gravity\": %.2f, "
    "\"max_abs_diff_vs_fjm\": {\"rnea\": %.3e, \"aba\": %.3e, \"gravity\": %.3e, \"crba\": %.3e}}\n",
    PINOCCHIO_VERSION, s.nv, n, batches, t_rnea, std::min(t_crba_local, t_crba_world), t_crba_local, t_crba_world,
    std::min(t_aba_local, t_aba_world), t_aba_local, t_aba_world, t_c, t_g, e_rnea, e_aba, e_g, e_m);
  return 0;
}
