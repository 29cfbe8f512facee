#include "romopt/trajopt/lip_rom.h"

#include "romopt/common/error.h"
#include "romopt/trajopt/embedding_signals.h"

namespace romopt::trajopt {

LipRomConfig LipRomConfig::from_json(const nlohmann::json& lc, const std::string& at) {
  LipRomConfig cfg;
  if (lc.is_null()) return cfg;
  if (!lc.is_object()) throw InputError(at, "must be an object {\"embedding_order\", \"dynamics_order\", \"trainable\"}");
  for (auto it = lc.begin(); it != lc.end(); ++it) {
    const std::string& k = it.key();
    if (k == "embedding_order" || k == "dynamics_order") {
      if (!it->is_number_integer() || it->get<int>() < 0) throw InputError(at + "/" + k, "must be an integer >= 0");
      (k == "embedding_order" ? cfg.embedding_order : cfg.dynamics_order) = it->get<int>();
    } else if (k == "trainable") {
      const std::string t = it->is_string() ? it->get<std::string>() : "";
      if (t == "both") cfg.trainable = rom::Trainable::kBoth;
      else if (t == "dynamics_only") cfg.trainable = rom::Trainable::kDynamicsOnly;
      else throw InputError(at + "/trainable", "must be \"both\" or \"dynamics_only\"");
    } else {
      throw InputError(at + "/" + k, "unknown (known: embedding_order, dynamics_order, trainable)");
    }
  }
  return cfg;
}

rom::Rom lip_rom(const robot::Robot& robot, const LipRomConfig& config) {
  const bool planar = robot.spec().base_type != robot::BaseType::kFloating;
  const int d = planar ? 2 : 3;  // n_y
  const std::vector<std::string> signals = EmbeddingSignals::paper_signals(robot);
  const EmbeddingSignals sig(robot, signals, 0);
  const int k = sig.size();
  std::vector<int> lip_idx, rest_idx;
  std::vector<std::string> lip_names, rest_names;
  for (int i = 0; i < k; ++i) {
    (i < d ? lip_idx : rest_idx).push_back(i);
    (i < d ? lip_names : rest_names).push_back(sig.names()[i]);
  }
  const nlohmann::json lip_part = {{"plugin", "monomial"},
                                   {"options", {{"input_size", k}, {"order", 1}, {"indices", lip_idx}, {"names", lip_names}}}};
  nlohmann::json emb_parts = nlohmann::json::array({lip_part});
  if (config.embedding_order > 0)
    emb_parts.push_back({{"plugin", "monomial"},
                         {"options",
                          {{"input_size", k}, {"order", config.embedding_order}, {"indices", rest_idx}, {"names", rest_names}}}});
  nlohmann::json dyn_parts = nlohmann::json::array({{{"plugin", "lip_dynamics"}, {"options", {{"dimension", d}}}}});
  if (config.dynamics_order > 0) {
    std::vector<std::string> zn;
    for (const char* prefix : {"y", "yd"})
      for (int i = 0; i < d; ++i) {
        std::string name = prefix;
        name += std::to_string(i + 1);
        zn.push_back(name);
      }
    dyn_parts.push_back({{"plugin", "monomial"},
                         {"options", {{"input_size", 2 * d}, {"order", config.dynamics_order}, {"names", zn}}}});
  }
  rom::Rom r(d, 0, rom::make_basis("composite", {{"parts", emb_parts}}, "lip_rom/embedding"),
             rom::make_basis("composite", {{"parts", dyn_parts}}, "lip_rom/dynamics"), config.trainable);
  Eigen::MatrixXd Te = Eigen::MatrixXd::Zero(d, r.n_phi_e());
  for (int i = 0; i < d; ++i) Te(i, 1 + i) = 1.0;  // the first part's features: 1, y1, y2(, y3)
  Eigen::MatrixXd Td = Eigen::MatrixXd::Zero(d, r.n_phi_d());
  for (int i = 0; i + 1 < d; ++i) Td(i, i) = 1.0;  // g·y_i / y_d
  r.set_theta_e(Te);
  r.set_theta_d(Td);
  r.embedding_signals = signals;
  r.robot = robot.spec().name;
  r.origin = "lip_rom: the LIP (paper Eq. 14), embedding order " + std::to_string(config.embedding_order) +
             ", dynamics order " + std::to_string(config.dynamics_order);
  return r;
}

}  // namespace romopt::trajopt
