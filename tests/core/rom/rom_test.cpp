// The Rom container: evaluation, exact derivatives vs central differences, θ packing, JSON files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "basis_check.h"
#include "romopt/common/error.h"
#include "romopt/io/json_file.h"
#include "romopt/rom/bases.h"
#include "romopt/rom/rom.h"
#include "temp_dir.h"

using namespace romopt::rom;
using romopt::rom::testing::random_vector;
using romopt::rom::testing::rel_err;

namespace {

// Core-only stand-in for the plugin registry (the plugins wrap the same classes).
std::shared_ptr<const Basis> test_factory(const std::string& plugin, const nlohmann::json& o, const std::string& where) {
  if (plugin == "monomial")
    return std::make_shared<MonomialBasis>(o.at("input_size").get<int>(), o.value("order", 2),
                                           o.value("indices", std::vector<int>{}));
  if (plugin == "lip_dynamics") return std::make_shared<LipDynamicsBasis>(o.value("dimension", 3), o.value("gravity", 9.80665));
  if (plugin == "composite") {
    std::vector<CompositeBasis::Part> parts;
    for (const auto& p : o.at("parts"))
      parts.push_back({test_factory(p.at("plugin").get<std::string>(), p.value("options", nlohmann::json::object()), where),
                       p.at("plugin").get<std::string>(), p.value("options", nlohmann::json::object())});
    return std::make_shared<CompositeBasis>(std::move(parts));
  }
  throw romopt::InputError(where, "unknown basis plugin '" + plugin + "'");
}

BasisRef ref(const std::string& plugin, const nlohmann::json& o) { return {plugin, o, test_factory(plugin, o, "")}; }

const nlohmann::json kDynOptions = {
    {"parts", {{{"plugin", "lip_dynamics"}, {"options", {{"dimension", 3}}}},
               {{"plugin", "monomial"}, {"options", {{"input_size", 6}, {"order", 2}}}}}}};

// A 3D ROM over a 7-dof "q": embedding monomials of q up to order 2, dynamics LIP + monomials.
Rom make_lip_rom(int n_tau = 0) {
  Rom rom(3, n_tau, ref("monomial", {{"input_size", 7}, {"order", 2}}), ref("composite", kDynOptions));
  Eigen::MatrixXd te = Eigen::MatrixXd::Zero(3, rom.n_phi_e());
  for (int i = 0; i < 3; ++i) {
    std::string name = "x";
    name += std::to_string(i);  // (not "x" + ...: gcc 12 -Wrestrict false positive)
    te(i, rom.embedding_feature(name)) = 1.0;
  }
  rom.set_theta_e(te);
  Eigen::MatrixXd td = Eigen::MatrixXd::Zero(3, rom.n_phi_d());
  td(0, rom.dynamics_feature("lip_dynamics:g*y1/y3")) = 1.0;
  td(1, rom.dynamics_feature("lip_dynamics:g*y2/y3")) = 1.0;
  rom.set_theta_d(td);
  rom.robot = "test_robot";
  rom.origin = "unit test";
  return rom;
}

std::string temp_path(const std::string& name) {
  return (romopt::test::temp_dir("romopt_rom_test_") / name).string();
}

}  // namespace

TEST(Rom, LipInitializationIsTheLip) {
  const Rom rom = make_lip_rom();
  Eigen::VectorXd q(7);
  q << 0.1, -0.05, 0.85, 0.3, -0.2, 0.7, 0.0;
  const Eigen::VectorXd y = rom.y(q);
  EXPECT_LT((y - q.head(3)).norm(), 1e-15);
  const Eigen::VectorXd ydd = rom.ydd(y, Eigen::Vector3d(0.3, 0.1, 0.0), Eigen::VectorXd(0));
  const double g = 9.80665;
  EXPECT_NEAR(ydd[0], g * 0.1 / 0.85, 1e-14);
  EXPECT_NEAR(ydd[1], g * -0.05 / 0.85, 1e-14);
  EXPECT_EQ(ydd[2], 0.0);
}

TEST(Rom, EmbeddingDerivativesAreExact) {
  Rom rom = make_lip_rom();
  std::mt19937 rng(7);
  rom.set_theta_e(Eigen::MatrixXd::Random(3, rom.n_phi_e()));
  const Eigen::VectorXd q = random_vector(7, rng), qd = random_vector(7, rng);
  const RomEmbedding e = rom.embed(q, qd);
  EXPECT_LT(rel_err(e.y, rom.y(q)), 1e-15);
  Eigen::MatrixXd Jfd(3, 7);
  const double h = 1e-6;
  for (int i = 0; i < 7; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    Jfd.col(i) = (rom.y(qp) - rom.y(qm)) / (2 * h);
  }
  EXPECT_LT(rel_err(e.J, Jfd), 1e-6);
  EXPECT_LT(rel_err(e.ydot, e.J * qd), 1e-15);
  const Eigen::VectorXd jdqd_fd = (rom.embed(q + h * qd, qd).ydot - rom.embed(q - h * qd, qd).ydot) / (2 * h);
  EXPECT_LT(rel_err(e.jdot_qdot, jdqd_fd), 1e-6);
}

TEST(Rom, DynamicsDerivativesAreExact) {
  Rom rom = make_lip_rom(2);
  std::mt19937 rng(8);
  rom.set_theta_d(Eigen::MatrixXd::Random(3, rom.n_phi_d()));
  rom.set_B(Eigen::MatrixXd::Random(3, 2));
  Eigen::VectorXd y = random_vector(3, rng), yd = random_vector(3, rng), tau = random_vector(2, rng);
  y[2] = 0.9;
  const auto d = rom.ydd_derivatives(y, yd, tau);
  EXPECT_LT(rel_err(d.ydd, rom.ydd(y, yd, tau)), 1e-15);
  const double h = 1e-6;
  Eigen::MatrixXd dy(3, 3), dyd(3, 3), dtau(3, 2);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d e = Eigen::Vector3d::Unit(i) * h;
    dy.col(i) = (rom.ydd(y + e, yd, tau) - rom.ydd(y - e, yd, tau)) / (2 * h);
    dyd.col(i) = (rom.ydd(y, yd + e, tau) - rom.ydd(y, yd - e, tau)) / (2 * h);
  }
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d e = Eigen::Vector2d::Unit(i) * h;
    dtau.col(i) = (rom.ydd(y, yd, tau + e) - rom.ydd(y, yd, tau - e)) / (2 * h);
  }
  EXPECT_LT(rel_err(d.d_y, dy), 1e-6);
  EXPECT_LT(rel_err(d.d_ydot, dyd), 1e-6);
  EXPECT_LT(rel_err(d.d_tau, dtau), 1e-6);
  // θd: perturb through the packed θ (dynamics_only: θ = vec_r(Θd) exactly).
  rom.set_trainable(Trainable::kDynamicsOnly);
  ASSERT_EQ(rom.n_theta(), 3 * rom.n_phi_d());
  const Eigen::VectorXd th = rom.theta();
  Eigen::MatrixXd dth(3, th.size());
  for (int k = 0; k < th.size(); ++k) {
    Rom r2 = rom;
    Eigen::VectorXd t = th;
    t[k] += h;
    r2.set_theta(t);
    const Eigen::VectorXd fp = r2.ydd(y, yd, tau);
    t[k] -= 2 * h;
    r2.set_theta(t);
    dth.col(k) = (fp - r2.ydd(y, yd, tau)) / (2 * h);
  }
  EXPECT_LT(rel_err(d.d_theta_d, dth), 1e-6);
}

TEST(Rom, ThetaPackingIsRowMajorEmbeddingFirst) {
  Rom rom = make_lip_rom();
  const int ne = rom.n_phi_e(), nd = rom.n_phi_d();
  EXPECT_EQ(rom.n_theta(), 3 * (ne + nd));
  Eigen::MatrixXd te = Eigen::MatrixXd::Random(3, ne), td = Eigen::MatrixXd::Random(3, nd);
  rom.set_theta_e(te);
  rom.set_theta_d(td);
  const Eigen::VectorXd th = rom.theta();
  EXPECT_EQ(th[rom.theta_e_index(1, 2)], te(1, 2));
  EXPECT_EQ(rom.theta_e_index(1, 2), ne + 2);
  EXPECT_EQ(rom.theta_d_index(2, 5), 3 * ne + 2 * nd + 5);
  EXPECT_EQ(th[rom.theta_d_index(2, 5)], td(2, 5));
  Rom r2 = make_lip_rom();
  r2.set_theta(th);
  EXPECT_EQ(r2.theta_e(), te);
  EXPECT_EQ(r2.theta_d(), td);
  rom.set_trainable(Trainable::kDynamicsOnly);
  EXPECT_EQ(rom.theta_e_index(0, 0), -1);
  EXPECT_EQ(rom.theta_d_index(0, 1), 1);
  EXPECT_EQ(rom.theta(), th.tail(3 * nd));
}

TEST(Rom, DynamicsBasisMustTakeYAndYdot) {
  EXPECT_THROW(Rom(2, 0, ref("monomial", {{"input_size", 7}}), ref("monomial", {{"input_size", 6}})),
               romopt::InputError);
}

TEST(RomFile, RoundTrip) {
  Rom rom = make_lip_rom(1);
  rom.set_theta_e(Eigen::MatrixXd::Random(3, rom.n_phi_e()));
  rom.set_theta_d(Eigen::MatrixXd::Random(3, rom.n_phi_d()));
  rom.set_B(Eigen::MatrixXd::Random(3, 1));
  rom.set_trainable(Trainable::kDynamicsOnly);
  rom.metadata = {{"iteration", 12}};
  const std::string path = temp_path("rom.json");
  rom.save(path);
  const Rom back = Rom::load(path, test_factory);
  EXPECT_EQ(back.n_y(), 3);
  EXPECT_EQ(back.n_tau(), 1);
  EXPECT_EQ(back.theta_e(), rom.theta_e());  // exact: doubles round-trip through JSON
  EXPECT_EQ(back.theta_d(), rom.theta_d());
  EXPECT_EQ(back.B(), rom.B());
  EXPECT_EQ(back.trainable(), Trainable::kDynamicsOnly);
  EXPECT_EQ(back.robot, "test_robot");
  EXPECT_EQ(back.origin, "unit test");
  EXPECT_EQ(back.metadata["iteration"], 12);
  EXPECT_EQ(back.to_json(), rom.to_json());
  const auto j = romopt::io::read_json_file(path);
  EXPECT_EQ(j["schema"], "romopt.rom/1");
  EXPECT_EQ(j["embedding"]["description"]["exponents"].size(), 36u);
  EXPECT_EQ(j["dynamics"]["plugin"], "composite");
  // No temporary files left behind by the atomic write.
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) n += f.path().filename().string().find("rom.json") != std::string::npos;
  EXPECT_EQ(n, 1);
}

namespace {
// Loads `j` written to a file and returns the InputError message ("" if it loaded).
std::string load_error(const nlohmann::json& j) {
  const std::string path = temp_path("bad.json");
  std::ofstream(path) << j.dump(1);
  try {
    Rom::load(path, test_factory);
  } catch (const romopt::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << "message must name the file: " << m;
    return m;
  }
  return "";
}
}  // namespace

TEST(RomFile, BadFilesNameFileAndPointer) {
  const nlohmann::json good = make_lip_rom().to_json();
  EXPECT_EQ(load_error(good), "");
  auto expect_at = [&](nlohmann::json j, const std::string& ptr) {
    const std::string m = load_error(j);
    EXPECT_NE(m.find(":" + ptr), std::string::npos) << "want " << ptr << " in: " << m;
  };
  { auto j = good; j["schema"] = "romopt.rom/0"; expect_at(j, "/schema"); }
  { auto j = good; j.erase("n_y"); expect_at(j, "/n_y"); }
  { auto j = good; j["n_y"] = "3"; expect_at(j, "/n_y"); }
  { auto j = good; j["theta_e"][1].erase(0); expect_at(j, "/theta_e/1"); }
  { auto j = good; j["theta_d"][2][4] = "x"; expect_at(j, "/theta_d/2/4"); }
  { auto j = good; j["theta_d"].erase(0); expect_at(j, "/theta_d"); }
  { auto j = good; j["trainable"] = "all"; expect_at(j, "/trainable"); }
  { auto j = good; j["embedding"]["plugin"] = "nope"; expect_at(j, "/embedding"); }
  { auto j = good; j["embedding"]["options"]["order"] = 3; expect_at(j, "/embedding/size"); }
  { auto j = good; j["embedding"]["description"]["exponents"][3] = {0, 0, 0, 0, 0, 0, 1}; expect_at(j, "/embedding/description"); }
  { auto j = good; j["n_y"] = 2; expect_at(j, "/dynamics"); }
  { auto j = good; j["metadata"] = 3; expect_at(j, "/metadata"); }
  // Malformed JSON and missing files name the file.
  const std::string path = temp_path("broken.json");
  std::ofstream(path) << "{\"schema\": ";
  EXPECT_THROW(Rom::load(path, test_factory), romopt::InputError);
  EXPECT_THROW(Rom::load(temp_path("missing.json"), test_factory), romopt::InputError);
}

TEST(Rom, MirroredRomUsesMirroredConfiguration) {
  Rom rom = make_lip_rom();
  std::mt19937 rng(9);
  rom.set_theta_e(Eigen::MatrixXd::Random(3, rom.n_phi_e()));
  // Swap coordinates 1 <-> 2, flip 0 and 5.
  SignedPermutation M{{0, 2, 1, 3, 4, 5, 6}, {-1, 1, 1, 1, 1, -1, 1}};
  const Rom mr = rom.mirrored(M);
  const Eigen::VectorXd q = random_vector(7, rng), qd = random_vector(7, rng);
  const Eigen::VectorXd qm = M.apply(q), qdm = M.apply(qd);
  EXPECT_EQ(qm[0], -q[0]);
  EXPECT_EQ(qm[1], q[2]);
  const RomEmbedding e = mr.embed(q, qd), eo = rom.embed(qm, qdm);
  EXPECT_LT(rel_err(e.y, eo.y), 1e-15);
  EXPECT_LT(rel_err(e.J, eo.J * M.matrix()), 1e-15);  // J_m = J(q_m) ∂M/∂q
  EXPECT_LT(rel_err(e.ydot, eo.ydot), 1e-14);
  EXPECT_LT(rel_err(e.jdot_qdot, eo.jdot_qdot), 1e-14);
  romopt::rom::testing::check_basis_at(*mr.embedding_basis().basis, q, qd);
  EXPECT_EQ(mr.theta(), rom.theta());
  EXPECT_THROW(rom.mirrored(SignedPermutation{{0, 0, 1, 3, 4, 5, 6}, {1, 1, 1, 1, 1, 1, 1}}), romopt::InputError);
  EXPECT_THROW(rom.mirrored(SignedPermutation{{0, 1}, {1, 1}}), romopt::InputError);
  EXPECT_THROW(rom.mirrored(SignedPermutation{{1, 0, 2, 3, 4, 5, 6}, {1, 2, 1, 1, 1, 1, 1}}), romopt::InputError);
}

TEST(Rom, EmbedMotionWithASparseThetaEUsesOnlyItsFeatures) {
  // Θe with a few nonzero columns (as the LIP's): embed_motion evaluates only those features
  // and equals Θe times the full basis motion; setting Θe, θ or loading keeps the list current.
  Rom rom(3, 0, ref("monomial", {{"input_size", 7}, {"order", 4}, {"indices", {6, 1, 3, 4}}}), ref("composite", kDynOptions));
  EXPECT_TRUE(rom.active_embedding_features().empty());
  std::mt19937 rng(23);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(3, rom.n_phi_e());
  T(0, 2) = 0.7;
  T(1, 5) = -1.3;
  T(2, 5) = 0.4;
  T(2, 40) = 2.1;
  rom.set_theta_e(T);
  EXPECT_EQ(rom.active_embedding_features(), (std::vector<int>{2, 5, 40}));
  const Eigen::VectorXd s = random_vector(7, rng), sd = random_vector(7, rng), sdd = random_vector(7, rng);
  RomEmbeddingMotion m;
  rom.embed_motion(s, sd, sdd, m);
  EXPECT_EQ(m.phi.phi.size(), 3);
  const BasisMotion b = rom.embedding_basis().basis->motion_at(s, sd, sdd);
  EXPECT_LT(rel_err(m.y, T * b.phi), 1e-15);
  EXPECT_LT(rel_err(m.yddot, T * b.phiddot), 1e-15);
  EXPECT_LT(rel_err(m.J, T * b.J), 1e-15);
  EXPECT_LT(rel_err(m.dydot_ds, T * b.dphidot_dx), 1e-15);
  EXPECT_LT(rel_err(m.dyddot_ds, T * b.dphiddot_dx), 1e-15);
  EXPECT_LT(rel_err(m.dyddot_dsdot, T * b.dphiddot_dxdot), 1e-15);
  rom.set_trainable(romopt::rom::Trainable::kBoth);
  Eigen::VectorXd th = rom.theta();
  th(rom.theta_e_index(1, 7)) = 0.5;
  rom.set_theta(th);
  EXPECT_EQ(rom.active_embedding_features(), (std::vector<int>{2, 5, 7, 40}));
  const Rom back = Rom::from_json(rom.to_json());
  EXPECT_EQ(back.active_embedding_features(), rom.active_embedding_features());
}

TEST(Rom, EmbedMotionIsThetaTimesBasisMotionAndExact) {
  // Order-4 monomial embedding of chosen inputs (the paper's Cassie family, smaller).
  Rom rom(3, 0, ref("monomial", {{"input_size", 7}, {"order", 4}, {"indices", {6, 1, 3, 4}}}), ref("composite", kDynOptions));
  std::mt19937 rng(21);
  rom.set_theta_e(Eigen::MatrixXd::Random(3, rom.n_phi_e()));
  const Eigen::VectorXd s = random_vector(7, rng), sd = random_vector(7, rng), sdd = random_vector(7, rng);
  RomEmbeddingMotion m;
  rom.embed_motion(s, sd, sdd, m);
  const BasisMotion b = rom.embedding_basis().basis->motion_at(s, sd, sdd);
  const Eigen::MatrixXd& T = rom.theta_e();
  EXPECT_LT(rel_err(m.y, T * b.phi), 1e-15);
  EXPECT_LT(rel_err(m.ydot, T * b.phidot), 1e-15);
  EXPECT_LT(rel_err(m.yddot, T * b.phiddot), 1e-15);
  EXPECT_LT(rel_err(m.J, T * b.J), 1e-15);
  EXPECT_LT(rel_err(m.dydot_ds, T * b.dphidot_dx), 1e-15);
  EXPECT_LT(rel_err(m.dyddot_ds, T * b.dphiddot_dx), 1e-15);
  EXPECT_LT(rel_err(m.dyddot_dsdot, T * b.dphiddot_dxdot), 1e-15);
  // Against embed(): ẏ = J ṡ, ÿ_kin = J s̈ + J̇ ṡ.
  const RomEmbedding e = rom.embed(s, sd);
  EXPECT_LT(rel_err(m.y, e.y), 1e-14);
  EXPECT_LT(rel_err(m.J, e.J), 1e-14);
  EXPECT_LT(rel_err(m.ydot, e.ydot), 1e-14);
  EXPECT_LT(rel_err(m.yddot, e.J * sdd + e.jdot_qdot), 1e-13);
  // Derivatives vs central differences.
  using romopt::rom::testing::fd_matrix;
  auto f = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& ad, const Eigen::VectorXd& add) -> RomEmbeddingMotion {
    return rom.embed_motion(a, ad, add);
  };
  EXPECT_LT(rel_err(m.J, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return rom.y(v); }, s)), 1e-6);
  EXPECT_LT(rel_err(m.dydot_ds, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return f(v, sd, sdd).ydot; }, s)), 1e-6);
  EXPECT_LT(rel_err(m.dyddot_ds, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return f(v, sd, sdd).yddot; }, s)), 1e-6);
  EXPECT_LT(rel_err(m.dyddot_dsdot, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return f(s, v, sdd).yddot; }, sd)), 1e-6);
  EXPECT_LT(rel_err(m.J, fd_matrix([&](const Eigen::VectorXd& v) -> Eigen::VectorXd { return f(s, sd, v).yddot; }, sdd)), 1e-6);
  // The mirrored ROM's embedding motion.
  SignedPermutation M{{0, 2, 1, 3, 4, 5, 6}, {-1, 1, 1, 1, 1, -1, 1}};
  const Rom mr = rom.mirrored(M);
  const RomEmbeddingMotion mm = mr.embed_motion(s, sd, sdd), mo = rom.embed_motion(M.apply(s), M.apply(sd), M.apply(sdd));
  EXPECT_LT(rel_err(mm.yddot, mo.yddot), 1e-15);
  EXPECT_LT(rel_err(mm.dyddot_ds, mo.dyddot_ds * M.matrix()), 1e-15);
}
