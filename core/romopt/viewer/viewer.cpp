#include "romopt/viewer/viewer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "romopt/common/error.h"
#include "romopt/control/path_follower.h"
#include "romopt/io/atomic_file.h"
#include "romopt/multibody/multibody.h"
#include "romopt/robot/robot.h"
#include "romopt/rom/rom.h"
#include "romopt/trajopt/configuration_map.h"
#include "romopt/trajopt/embedding_signals.h"
#include "romopt/trajopt/walking_problem.h"
#include "romopt/viewer/viewer_page.h"  // generated: romopt_embedded::kViewerPage

namespace romopt::viewer {

namespace mb = romopt::multibody;
using nlohmann::json;

namespace {

constexpr const char* kDataOpen = "<script type=\"application/json\" id=\"romopt-scene\">";
constexpr const char* kSchema = "romopt.viewer/1";

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

/// Rounds to 6 significant digits (link transforms and overlays: drawing only, q stays exact).
double r6(double x) {
  if (x == 0 || !std::isfinite(x)) return 0.0;
  const double scale = std::pow(10.0, 5 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  return std::round(x * scale) / scale;
}
json vec3r(const Eigen::Vector3d& v) { return json::array({r6(v.x()), r6(v.y()), r6(v.z())}); }
/// An overlay's point at one frame: null where it has none (NaN: e.g. a controller before its first plan).
json point_or_null(const Eigen::Vector3d& v) { return v.allFinite() ? vec3r(v) : json(nullptr); }

/// Capsules along each body: from its origin to every child's joint, to its contact points and,
/// for a body without children, to twice its CoM (the far end of a limb); radius from the mass.
json skeleton(const robot::Robot& robot) {
  const auto& model = robot.model();
  const auto& spec = robot.spec();
  std::vector<std::vector<Eigen::Vector3d>> ends(model.nbodies());
  for (int b = 0; b < model.nbodies(); ++b)
    if (model.bodies[b].parent >= 0) ends[model.bodies[b].parent].push_back(model.bodies[b].p_parent);
  for (const auto& f : spec.feet)
    for (const auto& pt : f.points) {
      const auto& fr = model.frames[model.frameId(pt.frame)];
      if (fr.body >= 0) ends[fr.body].push_back(fr.R * pt.point + fr.p);
    }
  const int base = model.frames[model.frameId(model.root_link)].body;
  json bodies = json::array();
  for (int b = 0; b < model.nbodies(); ++b) {
    const auto& body = model.bodies[b];
    std::vector<Eigen::Vector3d> e = ends[b];
    if (body.mass > 0 && (e.empty() || b == base) && body.com.norm() > 0.02) e.push_back(2.0 * body.com);
    const double r = body.mass > 0 ? std::clamp(0.018 * std::cbrt(body.mass), 0.012, 0.05) : 0.0;
    json segs = json::array();
    for (const auto& p : e)
      if (p.norm() > 1e-4 && r > 0) segs.push_back({0.0, 0.0, 0.0, r6(p.x()), r6(p.y()), r6(p.z()), r6(r)});
    json j = {{"name", body.name}, {"segments", segs}};
    if (b == base) {  // the base as a box around its joints and CoM
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(-0.04), hi = Eigen::Vector3d::Constant(0.04);
      for (const auto& p : e) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      j["box"] = {vec3r(lo), vec3r(hi)};
    }
    bodies.push_back(std::move(j));
  }
  const char* base_type = model.base == mb::BaseType::kFloating ? "floating"
                          : model.base == mb::BaseType::kPlanar ? "planar"
                                                                : "fixed";
  json feet = json::array();
  for (const auto& f : spec.feet) feet.push_back(f.name);
  return {{"name", spec.name}, {"base_type", base_type}, {"base_body", base},
          {"q_names", spec.q_names}, {"feet", feet}, {"bodies", bodies},
          {"weight", model.totalMass() * std::abs(model.gravity.z())}};
}

json motion_json(const robot::Robot& robot, const Motion& m, const std::string& where) {
  const auto& model = robot.model();
  const size_t n = m.t.size();
  if (m.q.size() != n) throw InputError(where, "viewer motion '" + m.name + "': as many configurations as times needed");
  for (size_t k = 0; k < n; ++k) {
    if (m.q[k].size() != model.nq)
      throw InputError(where, "viewer motion '" + m.name + "': configuration " + std::to_string(k) + " has " +
                                  std::to_string(m.q[k].size()) + " entries, the robot's q " + std::to_string(model.nq));
    if (k > 0 && !(m.t[k] > m.t[k - 1]))
      throw InputError(where, "viewer motion '" + m.name + "': times must increase (frame " + std::to_string(k) + ")");
  }
  auto per_frame = [&](size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InputError(where, "viewer motion '" + m.name + "': " + what + " needs one entry per frame");
  };
  per_frame(m.rom_y.size(), "rom_y");
  per_frame(m.forces.size(), "forces");
  per_frame(m.swing_target.size(), "swing_target");
  mb::Data<double> d(model);
  const int base = model.frames[model.frameId(model.root_link)].body;
  json t = json::array(), q = json::array(), com = json::array(), links = json::array();
  for (size_t k = 0; k < n; ++k) {
    Eigen::VectorXd qk = m.q[k];
    if (model.base == mb::BaseType::kFloating) qk.segment<4>(3).normalize();
    mb::forwardKinematics<double>(model, d, qk);
    t.push_back(m.t[k]);
    q.push_back(std::vector<double>(m.q[k].data(), m.q[k].data() + m.q[k].size()));
    com.push_back(vec3r(mb::centerOfMass<double>(model, d)));
    json l = json::array();
    for (int b = 0; b < model.nbodies(); ++b) {
      const Eigen::Quaterniond r(d.oR[b]);
      // the base exact (the page's test hook reports it), the other bodies for drawing only
      const bool exact = b == base;
      for (double x : {d.op[b].x(), d.op[b].y(), d.op[b].z(), r.x(), r.y(), r.z(), r.w()}) l.push_back(exact ? x : r6(x));
    }
    links.push_back(std::move(l));
  }
  json j = {{"name", m.name}, {"info", m.info}, {"t", t}, {"q", q}, {"com", com}, {"links", links}};
  if (!m.rom_y.empty()) {
    json y = json::array();
    for (const auto& p : m.rom_y) y.push_back(point_or_null(p));
    j["rom_y"] = y;
  }
  if (!m.forces.empty()) {
    json f = json::array();
    for (const auto& fk : m.forces) {
      json a = json::array();
      for (const auto& x : fk)
        a.push_back({r6(x.point.x()), r6(x.point.y()), r6(x.point.z()), r6(x.force.x()), r6(x.force.y()), r6(x.force.z())});
      f.push_back(std::move(a));
    }
    j["forces"] = f;
  }
  if (!m.swing_target.empty()) {
    json s = json::array();
    for (const auto& p : m.swing_target) s.push_back(point_or_null(p));
    j["swing_target"] = s;
  }
  json steps = json::array();
  for (const auto& s : m.footsteps) steps.push_back({{"t", s.t}, {"foot", s.foot}, {"position", vec3r(s.position)}});
  j["footsteps"] = steps;
  return j;
}

/// `</` inside a <script> element would end it: JSON allows the escaped `<\/`.
std::string script_safe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string replace_once(std::string text, const std::string& key, const std::string& value) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return text;
  return text.replace(at, key.size(), value);
}

}  // namespace

json motion_data(const robot::Robot& robot, const Motion& motion) {
  return motion_json(robot, motion, "viewer motion");
}

json scene_json(const robot::Robot& robot, const Scene& scene) {
  json motions = json::array();
  for (size_t i = 0; i < scene.motions.size(); ++i)
    motions.push_back(motion_json(robot, scene.motions[i], "viewer scene '" + scene.title + "'"));
  return scene_data(robot, scene, motions);
}

json scene_data(const robot::Robot& robot, const Scene& scene, const json& motions) {
  json path = json::array();
  for (const auto& p : scene.path) path.push_back({r6(p.x()), r6(p.y())});
  return {{"schema", kSchema}, {"title", scene.title}, {"robot", skeleton(robot)},
          {"terrain", scene.terrain}, {"path", path}, {"motions", motions}};
}

std::string page_html(const json& data, const std::string& three, const std::string& three_src) {
  std::string page = romopt_embedded::kViewerPage;
  const std::string lib = three.empty() ? "<script src=\"" + three_src + "\"></script>"
                                        : "<script>\n" + script_safe(three) + "\n</script>";
  page = replace_once(page, "<!--ROMOPT_THREE-->", lib);
  page = replace_once(page, "ROMOPT_TITLE", data.value("title", std::string("romopt viewer")));
  page = replace_once(page, "<!--ROMOPT_DATA-->", std::string(kDataOpen) + script_safe(data.dump()) + "</script>");
  return page;
}

std::optional<std::string> three_js(std::string* why) {
  std::string path;
  if (const char* env = std::getenv("ROMOPT_THREE_JS")) path = env;
#ifdef ROMOPT_THREE_JS
  if (path.empty()) path = ROMOPT_THREE_JS;
#endif
  if (path.empty()) path = "/usr/share/javascript/three/three.min.js";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (why) *why = path + " not found (apt-get install libjs-three, or set ROMOPT_THREE_JS)";
    return std::nullopt;
  }
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool write_viewer_data(const std::string& path, const json& data, const ThreeJs& where) {
  std::string why;
  const auto three = three_js(&why);
  if (!three) {
    std::cerr << "warning: no viewer written to " << path << ": " << why << "\n";
    return false;
  }
  if (where.src.empty()) {
    io::write_file_atomic(path, page_html(data, *three));
  } else {
    if (where.src == "three.min.js") {
      const auto lib = std::filesystem::path(path).parent_path() / "three.min.js";
      if (!std::filesystem::exists(lib)) io::write_file_atomic(lib.string(), *three);
    }
    io::write_file_atomic(path, page_html(data, "", where.src));
  }
  return true;
}

bool write_viewer(const std::string& path, const robot::Robot& robot, const Scene& scene, const ThreeJs& three) {
  return write_viewer_data(path, scene_json(robot, scene), three);
}

json read_page_data(const std::string& html, const std::string& where) {
  const size_t a = html.find(kDataOpen);
  if (a == std::string::npos) throw InputError(where, "not a romopt viewer page (no romopt-scene data)");
  const size_t b = a + std::string(kDataOpen).size();
  const size_t e = html.find("</script>", b);
  if (e == std::string::npos) throw InputError(where, "the viewer page's data is cut off");
  json j;
  try {
    j = json::parse(html.substr(b, e - b));
  } catch (const std::exception& ex) {
    throw InputError(where, std::string("the viewer page's data is not JSON: ") + ex.what());
  }
  if (!j.is_object() || j.value("schema", "") != kSchema)
    throw InputError(where, std::string("the viewer page's data is not ") + kSchema);
  return j;
}

json merge_pages(const std::vector<json>& pages, const std::vector<std::string>& labels) {
  if (pages.empty()) throw InputError("viewer", "no pages to merge");
  json out = pages.front();
  out["motions"] = json::array();
  std::string title;
  for (size_t i = 0; i < pages.size(); ++i) {
    const std::string label = i < labels.size() ? labels[i] : "";
    if (pages[i]["robot"]["name"] != out["robot"]["name"])
      throw InputError(label.empty() ? "viewer" : label,
                       "robot '" + pages[i]["robot"]["name"].get<std::string>() + "' differs from the first page's '" +
                           out["robot"]["name"].get<std::string>() + "': one page draws one robot");
    for (auto m : pages[i]["motions"]) {
      if (!label.empty()) m["name"] = label + ": " + m["name"].get<std::string>();
      out["motions"].push_back(std::move(m));
    }
    title += (i ? " + " : "") + (label.empty() ? pages[i].value("title", std::string()) : label);
  }
  out["title"] = title;
  return out;
}

Motion stride_motion(const trajopt::WalkingProblem& p, const Eigen::VectorXd& x, const std::string& name) {
  const auto& robot = p.robot();
  const auto& model = robot.model();
  const auto& spec = robot.spec();
  const auto& geo = p.geometry();
  const trajopt::ConfigurationMap cm(model);
  const bool planar = model.base == mb::BaseType::kPlanar;
  const int rows_per_point = planar ? 2 : 3;
  const int stance = p.options().stance_foot;
  const int swing = p.swing_foot();
  Motion m;
  m.name = name;
  auto mean = [](const std::vector<Eigen::Vector3d>& v) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& a : v) c += a / static_cast<double>(v.size());
    return c;
  };
  const Eigen::Vector3d stance_point = mean(geo.stance_anchors), landing = mean(geo.landing_anchors);
  m.footsteps.push_back({0.0, spec.feet[stance].name, stance_point});
  m.footsteps.push_back({(p.knots() - 1) * p.time_step(), spec.feet[swing].name, landing});
  const rom::Rom* rom = p.rom();
  const bool draw_y = rom && p.signals() && rom->n_y() == (planar ? 2 : 3);
  mb::Data<double> d(model);
  trajopt::SignalMotion sm;
  const auto stance_frames = [&] {
    std::vector<std::pair<int, Eigen::Vector3d>> f;
    for (const auto& pt : spec.feet[stance].points) f.emplace_back(model.frameId(pt.frame), pt.point);
    return f;
  }();
  for (int k = 0; k < p.knots(); ++k) {
    const auto& kn = p.layout().knots[k];
    const Eigen::VectorXd q = cm.normalized(kn.q.of(x));
    m.t.push_back(k * p.time_step());
    m.q.push_back(kn.q.of(x));  // as result.json has it (the drawing normalizes the quaternion)
    mb::forwardKinematics<double>(model, d, q);
    if (draw_y) {
      p.signals()->motion(q, kn.v.of(x), kn.vd.of(x), sm);
      const Eigen::VectorXd y = rom->embed_motion(sm.s, sm.sd, sm.sdd).y;
      m.rom_y.push_back(stance_point + (planar ? Eigen::Vector3d(y[0], 0.0, y[1]) : Eigen::Vector3d(y[0], y[1], y[2])));
    }
    const Eigen::VectorXd lam = kn.lambda.of(x);
    std::vector<Motion::Force> f;
    for (size_t i = 0; i < stance_frames.size(); ++i) {
      const int r = static_cast<int>(i) * rows_per_point;
      if (r + rows_per_point > lam.size()) break;
      const Eigen::Vector3d force = planar ? Eigen::Vector3d(lam[r], 0.0, lam[r + 1]) : Eigen::Vector3d(lam.segment<3>(r));
      f.push_back({mb::pointPosition<double>(model, d, stance_frames[i].first, stance_frames[i].second), force});
    }
    m.forces.push_back(std::move(f));
    m.swing_target.push_back(landing);
  }
  return m;
}

json stride_terrain(const trajopt::WalkingProblem& p) {
  const auto& geo = p.geometry();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& a : geo.stance_anchors) c += a / static_cast<double>(geo.stance_anchors.size());
  return {{"planes", json::array({{{"point", vec3(c)}, {"normal", vec3(geo.normal())}}})}};
}

std::vector<Eigen::Vector2d> sample_path(const control::Path& path, double ds) {
  std::vector<Eigen::Vector2d> out;
  const double L = path.length();
  for (double s = 0; s < L; s += ds) out.push_back(path.point(s));
  out.push_back(path.point(L));
  return out;
}

}  // namespace romopt::viewer
