// Conformance suite over every basis plugin the registry finds: sizes, exact Jacobian and
// second-order term vs central differences, motion derivatives (φ̇, φ̈ and their derivatives, for
// use as a trajectory-optimization embedding) vs central differences, description, JSON round trip
// (basis and ROM file), bad options.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "basis_check.h"
#include "romopt/common/error.h"
#include "romopt/plugin/registry.h"
#include "romopt/rom/rom.h"
#include "temp_dir.h"

using romopt::plugin::Registry;
using romopt::rom::Basis;
using romopt::rom::testing::check_basis_at;
using romopt::rom::testing::check_motion_at;
using romopt::rom::testing::random_vector;
using romopt::rom::BasisMotion;

namespace {

struct Config {
  std::string plugin;
  nlohmann::json options;
  bool positive_inputs = false;  // singular at 0 (LIP heights): sample inputs in [0.5, 1.5]
};

// Every basis plugin needs at least one configuration here (checked below).
const std::vector<Config>& configs() {
  static const std::vector<Config> c = {
      {"monomial", {{"input_size", 5}, {"order", 3}, {"indices", {0, 2, 4}}}},
      {"monomial", {{"input_size", 6}, {"order", 2}}},
      {"monomial", {{"input_size", 3}, {"order", 0}}},
      {"monomial", {{"input_size", 7}, {"order", 2}, {"indices", {5, 1, 3}}}},
      {"monomial", {{"input_size", 6}, {"order", 4}, {"indices", {4, 0, 2, 5}}}},
      {"trigonometric", {{"input_size", 4}, {"order", 2}}},
      {"trigonometric", {{"input_size", 3}, {"order", 3}, {"independent", false}, {"indices", {2, 0}}}},
      {"lip_dynamics", nlohmann::json::object(), true},
      {"lip_dynamics", {{"dimension", 2}, {"gravity", 9.81}}, true},
      {"composite",
       {{"parts", {{{"plugin", "lip_dynamics"}}, {{"plugin", "monomial"}, {"options", {{"input_size", 6}, {"order", 2}}}}}}},
       true},
      {"composite",
       {{"parts", {{{"plugin", "trigonometric"}, {"options", {{"input_size", 4}, {"order", 1}}}},
                   {{"plugin", "monomial"}, {"options", {{"input_size", 4}, {"order", 2}, {"indices", {1, 3}}}}}}}}},
  };
  return c;
}

std::string config_name(const ::testing::TestParamInfo<int>& info) {
  return configs()[info.param].plugin + "_" + std::to_string(info.param);
}

class BasisConformance : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    cfg = configs()[GetParam()];
    basis = Registry::global().create<Basis>(cfg.plugin, cfg.options);
  }
  Eigen::VectorXd sample(std::mt19937& rng) const {
    return cfg.positive_inputs ? random_vector(basis->input_size(), rng, 0.5, 1.5)
                               : random_vector(basis->input_size(), rng, -1.5, 1.5);
  }
  Config cfg;
  std::shared_ptr<Basis> basis;
};

}  // namespace

TEST(BasisRegistry, EveryBasisPluginIsCovered) {
  const auto names = Registry::global().names(Basis::kKind);
  std::set<std::string> covered;
  for (const auto& c : configs()) covered.insert(c.plugin);
  for (const auto& n : names) EXPECT_TRUE(covered.count(n)) << "basis plugin '" << n << "' has no configuration in this suite";
  for (const auto& n : covered) EXPECT_TRUE(Registry::global().has(Basis::kKind, n)) << n << " not found";
}

TEST_P(BasisConformance, DerivativesMatchCentralDifferences) {
  std::mt19937 rng(100 + GetParam());
  for (int t = 0; t < 6; ++t) check_basis_at(*basis, sample(rng), random_vector(basis->input_size(), rng, -2, 2));
}

TEST_P(BasisConformance, MotionDerivativesMatchCentralDifferences) {
  std::mt19937 rng(600 + GetParam());
  for (int t = 0; t < 4; ++t) {
    SCOPED_TRACE("trial " + std::to_string(t));
    const int n = basis->input_size();
    check_motion_at(*basis, sample(rng), random_vector(n, rng, -2, 2), random_vector(n, rng, -2, 2));
  }
}

TEST_P(BasisConformance, MirroredMotionDerivativesMatchCentralDifferences) {
  // Reverse the inputs, flipping every other sign; keep the signs of inputs that must stay
  // positive (the LIP heights are sampled in [0.5, 1.5]).
  const int n = basis->input_size();
  romopt::rom::SignedPermutation M;
  for (int i = 0; i < n; ++i) {
    M.index.push_back(cfg.positive_inputs ? i : n - 1 - i);
    M.sign.push_back(cfg.positive_inputs || i % 2 == 0 ? 1.0 : -1.0);
  }
  if (cfg.positive_inputs && n >= 2) std::swap(M.index[0], M.index[1]);  // still a permutation
  const romopt::rom::MirroredBasis mb(basis, M);
  std::mt19937 rng(700 + GetParam());
  for (int t = 0; t < 2; ++t)
    check_motion_at(mb, sample(rng), random_vector(n, rng, -2, 2), random_vector(n, rng, -2, 2));
}

TEST_P(BasisConformance, MotionSubsetIsTheListedRowsOfMotion) {
  // Random ascending subsets (empty, one, about half, all), plain and mirrored: every member of
  // motion_subset() equals motion()'s rows, bit for bit.
  const int n = basis->input_size(), m = basis->size();
  std::mt19937 rng(800 + GetParam());
  std::vector<std::vector<int>> subsets = {{}, {m - 1}, {}};
  for (int k = 0; k < m; ++k)
    if (rng() % 2) subsets[2].push_back(k);
  subsets.emplace_back();
  for (int k = 0; k < m; ++k) subsets.back().push_back(k);
  romopt::rom::SignedPermutation M;
  for (int i = 0; i < n; ++i) {
    M.index.push_back(i);
    M.sign.push_back(cfg.positive_inputs || i % 2 == 0 ? 1.0 : -1.0);
  }
  const romopt::rom::MirroredBasis mb(basis, M);
  for (const Basis* b : {static_cast<const Basis*>(basis.get()), static_cast<const Basis*>(&mb)}) {
    const Eigen::VectorXd x = sample(rng), xd = random_vector(n, rng, -2, 2), xdd = random_vector(n, rng, -2, 2);
    const BasisMotion all = b->motion_at(x, xd, xdd);
    for (const auto& f : subsets) {
      BasisMotion sub;
      b->motion_subset(x, xd, xdd, f, sub);
      ASSERT_EQ(sub.phi.size(), static_cast<Eigen::Index>(f.size()));
      ASSERT_EQ(sub.J.rows(), static_cast<Eigen::Index>(f.size()));
      ASSERT_EQ(sub.J.cols(), n);
      for (std::size_t r = 0; r < f.size(); ++r) {
        const int k = f[r];
        EXPECT_EQ(sub.phi[r], all.phi[k]) << "feature " << k;
        EXPECT_EQ(sub.phidot[r], all.phidot[k]) << "feature " << k;
        EXPECT_EQ(sub.phiddot[r], all.phiddot[k]) << "feature " << k;
        EXPECT_EQ(sub.J.row(r), all.J.row(k)) << "feature " << k;
        EXPECT_EQ(sub.dphidot_dx.row(r), all.dphidot_dx.row(k)) << "feature " << k;
        EXPECT_EQ(sub.dphiddot_dx.row(r), all.dphiddot_dx.row(k)) << "feature " << k;
        EXPECT_EQ(sub.dphiddot_dxdot.row(r), all.dphiddot_dxdot.row(k)) << "feature " << k;
      }
    }
  }
}

TEST_P(BasisConformance, ZeroVelocityGivesZeroSecondOrderTerm) {
  std::mt19937 rng(200 + GetParam());
  const Eigen::VectorXd s = basis->second_order_term(sample(rng), Eigen::VectorXd::Zero(basis->input_size()));
  EXPECT_EQ(s.norm(), 0.0);
}

TEST_P(BasisConformance, SecondOrderTermIsQuadraticInVelocity) {
  std::mt19937 rng(300 + GetParam());
  const Eigen::VectorXd x = sample(rng), xd = random_vector(basis->input_size(), rng);
  const Eigen::VectorXd s1 = basis->second_order_term(x, xd), s3 = basis->second_order_term(x, -3.0 * xd);
  EXPECT_LT(romopt::rom::testing::rel_err(s3, 9.0 * s1), 1e-12);
}

TEST_P(BasisConformance, DescriptionRoundTripsThroughJson) {
  const auto d = basis->description();
  EXPECT_EQ(nlohmann::json::parse(d.dump()), d);
  // Recreating from the same options gives the same basis.
  const auto again = Registry::global().create<Basis>(cfg.plugin, cfg.options);
  EXPECT_EQ(again->description(), d);
  std::mt19937 rng(400 + GetParam());
  const Eigen::VectorXd x = sample(rng);
  EXPECT_EQ(again->values(x), basis->values(x));
}

TEST_P(BasisConformance, RomFileRoundTrip) {
  // Use the basis as embedding (any input), and as dynamics when its input is (y, ẏ).
  const int n_in = basis->input_size();
  romopt::rom::BasisRef emb = romopt::rom::make_basis(cfg.plugin, cfg.options);
  romopt::rom::BasisRef dyn = (n_in % 2 == 0) ? romopt::rom::make_basis(cfg.plugin, cfg.options)
                                              : romopt::rom::make_basis("monomial", {{"input_size", 4}, {"order", 1}});
  const int n_y = (n_in % 2 == 0) ? n_in / 2 : 2;
  romopt::rom::Rom rom(n_y, 1, emb, dyn);
  std::mt19937 rng(500 + GetParam());
  rom.set_theta(random_vector(rom.n_theta(), rng));
  rom.set_B(Eigen::MatrixXd::Ones(n_y, 1));
  rom.robot = "none";
  const auto dir = romopt::test::temp_dir("romopt_basis_conformance_test_");
  const std::string path = (dir / (cfg.plugin + std::to_string(GetParam()) + ".json")).string();
  rom.save(path);
  const auto back = romopt::rom::Rom::load(path);
  EXPECT_EQ(back.to_json(), rom.to_json());
  const Eigen::VectorXd q = sample(rng);
  EXPECT_EQ(back.y(q), rom.y(q));
}

INSTANTIATE_TEST_SUITE_P(All, BasisConformance, ::testing::Range(0, static_cast<int>(configs().size())), config_name);

TEST(BasisOptions, BadOptionsAreInputErrors) {
  auto& reg = Registry::global();
  EXPECT_THROW(reg.create<Basis>("monomial", nlohmann::json::object()), romopt::InputError);  // input_size required
  EXPECT_THROW(reg.create<Basis>("monomial", {{"input_size", 3}, {"order", "2"}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("monomial", {{"input_size", 3}, {"indices", {0, 7}}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("monomial", {{"input_size", 3}, {"degree", 2}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("trigonometric", {{"input_size", 2}, {"order", -1}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("lip_dynamics", {{"dimension", 1}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("composite", {{"parts", nlohmann::json::array()}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("composite", {{"parts", {{{"plugin", "no_such_basis"}}}}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("composite", {{"parts", {{{"plugin", "lip_dynamics"}, {"opts", 1}}}}}), romopt::InputError);
  EXPECT_THROW(reg.create<Basis>("composite", {{"parts", {{{"plugin", "lip_dynamics"}},
                                                          {{"plugin", "monomial"}, {"options", {{"input_size", 5}}}}}}}),
               romopt::InputError);
}
