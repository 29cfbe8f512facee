#include "romopt/control/path_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "romopt/common/error.h"

namespace romopt::control {

namespace {
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
double number(const nlohmann::json& j, const std::string& where) {
  if (!j.is_number()) throw InputError(where, "expected a number");
  const double x = j.get<double>();
  if (!std::isfinite(x)) throw InputError(where, "must be finite");
  return x;
}
}  // namespace

Path::Path(Eigen::Vector2d start, double heading, std::vector<PathSegment> segments, const std::string& where)
    : segments_(std::move(segments)) {
  if (!start.allFinite() || !std::isfinite(heading)) throw InputError(where, "the start point and heading must be finite");
  if (segments_.empty()) throw InputError(where + "/segments", "needs at least one segment");
  Eigen::Vector2d p = start;
  double h = heading, s = 0;
  for (size_t i = 0; i < segments_.size(); ++i) {
    auto& g = segments_[i];
    const std::string w = where + "/segments/" + std::to_string(i);
    if (!(g.length > 0) || !std::isfinite(g.length)) throw InputError(w, "the segment's length (or radius) must be positive");
    if (!std::isfinite(g.turn) || std::abs(g.turn) > 2 * M_PI) throw InputError(w + "/turn", "must be finite, within ±2π rad");
    if (!(g.speed >= 0) || !std::isfinite(g.speed)) throw InputError(w + "/speed", "must be a finite speed >= 0 m/s");
    if (g.name.empty()) g.name = "segment " + std::to_string(i);
    g.start = p;
    g.heading = h;
    g.s0 = s;
    p = local_point(g, g.length);
    h += g.turn;
    s += g.length;
  }
}

Eigen::Vector2d Path::local_point(const PathSegment& g, double u) const {
  const Eigen::Vector2d t(std::cos(g.heading), std::sin(g.heading));
  if (g.turn == 0.0) return g.start + u * t;
  const double sg = g.turn > 0 ? 1.0 : -1.0, R = g.radius();
  const Eigen::Vector2d c = g.start + R * sg * Eigen::Vector2d(-t.y(), t.x());
  const double h = g.heading + sg * u / R;
  return c + R * sg * Eigen::Vector2d(std::sin(h), -std::cos(h));
}

double Path::length() const { return segments_.empty() ? 0.0 : segments_.back().s0 + segments_.back().length; }

int Path::segment_at(double s) const {
  for (size_t i = 0; i + 1 < segments_.size(); ++i)
    if (s < segments_[i].s0 + segments_[i].length) return static_cast<int>(i);
  return static_cast<int>(segments_.size()) - 1;
}

Eigen::Vector2d Path::point(double s) const {
  const auto& g = segments_[segment_at(s)];
  if (s > length()) {  // beyond the end: straight on
    const double h = heading(length());
    return local_point(g, g.length) + (s - length()) * Eigen::Vector2d(std::cos(h), std::sin(h));
  }
  return local_point(g, std::clamp(s - g.s0, 0.0, g.length));
}

double Path::heading(double s) const {
  const auto& g = segments_[segment_at(s)];
  const double u = std::clamp(s - g.s0, 0.0, g.length);
  return g.heading + (g.turn == 0.0 ? 0.0 : g.turn * u / g.length);
}

Path::Projection Path::project(const Eigen::Vector2d& p, double s_min, double s_max) const {
  s_min = std::max(0.0, s_min);
  s_max = std::min(length(), s_max);
  Projection best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& g : segments_) {
    const double a = std::max(s_min, g.s0), b = std::min(s_max, g.s0 + g.length);
    if (a > b) continue;
    double u;
    if (g.turn == 0.0) {
      u = (p - g.start).dot(Eigen::Vector2d(std::cos(g.heading), std::sin(g.heading)));
    } else {
      const double sg = g.turn > 0 ? 1.0 : -1.0, R = g.radius();
      const Eigen::Vector2d t(std::cos(g.heading), std::sin(g.heading));
      const Eigen::Vector2d c = g.start + R * sg * Eigen::Vector2d(-t.y(), t.x());
      const Eigen::Vector2d d = p - c;
      const double radial = std::atan2(d.y(), d.x());
      const double h = radial + sg * M_PI / 2;
      const double mid = 0.5 * std::abs(g.turn);
      const double delta = mid + wrap(sg * (h - g.heading) - mid);  // in [mid − π, mid + π]
      u = delta * R;
    }
    u = std::clamp(u, a - g.s0, b - g.s0);
    const Eigen::Vector2d q = local_point(g, u);
    const double dist = (p - q).norm();
    if (dist < best.distance) {
      const double hq = g.heading + (g.turn == 0.0 ? 0.0 : g.turn * u / g.length);
      best.s = g.s0 + u;
      best.distance = dist;
      best.cross_track = cross2(Eigen::Vector2d(std::cos(hq), std::sin(hq)), p - q);
    }
  }
  return best;
}

Path Path::from_json(const nlohmann::json& j, const std::string& where, const std::vector<std::string>& extra_keys) {
  if (!j.is_object()) throw InputError(where, "expected {\"start\": [x, y], \"heading\": rad, \"segments\": [...]}");
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  double heading = 0;
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "start" && it.key() != "heading" && it.key() != "segments")
      throw InputError(where + "/" + it.key(), "unknown key (known: start, heading, segments)");
  if (j.contains("start")) {
    const auto& s = j["start"];
    if (!s.is_array() || s.size() != 2) throw InputError(where + "/start", "expected [x, y]");
    start = Eigen::Vector2d(number(s[0], where + "/start/0"), number(s[1], where + "/start/1"));
  }
  if (j.contains("heading")) heading = number(j["heading"], where + "/heading");
  if (!j.contains("segments") || !j["segments"].is_array())
    throw InputError(where + "/segments", "expected an array of segments ({\"straight\": m, \"speed\": m/s} or {\"turn\": rad, \"radius\": m, \"speed\": m/s})");
  std::vector<PathSegment> segs;
  const auto& js = j["segments"];
  for (size_t i = 0; i < js.size(); ++i) {
    const std::string w = where + "/segments/" + std::to_string(i);
    const auto& g = js[i];
    if (!g.is_object()) throw InputError(w, "expected an object");
    for (auto it = g.begin(); it != g.end(); ++it) {
      const auto& k = it.key();
      if (k != "name" && k != "straight" && k != "turn" && k != "radius" && k != "speed" &&
          std::find(extra_keys.begin(), extra_keys.end(), k) == extra_keys.end())
        throw InputError(w + "/" + k, "unknown key (known: name, straight, turn, radius, speed)");
    }
    PathSegment s;
    if (g.contains("name")) {
      if (!g["name"].is_string()) throw InputError(w + "/name", "expected a string");
      s.name = g["name"].get<std::string>();
    }
    if (g.contains("straight") == g.contains("turn"))
      throw InputError(w, "give exactly one of \"straight\" (m) and \"turn\" (rad, with \"radius\")");
    if (g.contains("straight")) {
      s.length = number(g["straight"], w + "/straight");
      if (g.contains("radius")) throw InputError(w + "/radius", "only for a turn");
    } else {
      s.turn = number(g["turn"], w + "/turn");
      if (s.turn == 0.0) throw InputError(w + "/turn", "must be nonzero (use \"straight\")");
      if (!g.contains("radius")) throw InputError(w + "/radius", "a turn needs a radius (m)");
      const double r = number(g["radius"], w + "/radius");
      if (!(r > 0)) throw InputError(w + "/radius", "must be positive");
      s.length = r * std::abs(s.turn);
    }
    if (!g.contains("speed")) throw InputError(w + "/speed", "each segment needs a target speed (m/s)");
    s.speed = number(g["speed"], w + "/speed");
    segs.push_back(std::move(s));
  }
  return Path(start, heading, std::move(segs), where);
}

nlohmann::json Path::to_json() const {
  nlohmann::json segs = nlohmann::json::array();
  for (const auto& g : segments_) {
    nlohmann::json o = {{"name", g.name}, {"speed", g.speed}};
    if (g.turn == 0.0) o["straight"] = g.length;
    else o["turn"] = g.turn, o["radius"] = g.radius();
    segs.push_back(std::move(o));
  }
  const Eigen::Vector2d s = segments_.empty() ? Eigen::Vector2d::Zero() : segments_.front().start;
  return {{"start", {s.x(), s.y()}}, {"heading", segments_.empty() ? 0.0 : segments_.front().heading}, {"segments", segs}};
}

PathFollowerOptions PathFollowerOptions::from_json(const nlohmann::json& j, const std::string& where) {
  PathFollowerOptions o;
  if (j.is_null()) return o;
  if (!j.is_object()) throw InputError(where, "expected an object of path-follower options");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string k = it.key(), w = where + "/" + k;
    if (k == "limits") {
      if (!it->is_object()) throw InputError(w, "expected {forward_velocity, lateral_velocity, turning_rate}");
      for (auto l = it->begin(); l != it->end(); ++l) {
        const double x = number(*l, w + "/" + l.key());
        if (!(x >= 0)) throw InputError(w + "/" + l.key(), "must be >= 0");
        if (l.key() == "forward_velocity") o.limits.forward_velocity = x;
        else if (l.key() == "lateral_velocity") o.limits.lateral_velocity = x;
        else if (l.key() == "turning_rate") o.limits.turning_rate = x;
        else throw InputError(w + "/" + l.key(), "unknown limit (known: forward_velocity, lateral_velocity, turning_rate)");
      }
      continue;
    }
    double* f = k == "period" ? &o.period : k == "lookahead" ? &o.lookahead : k == "heading_gain" ? &o.heading_gain
              : k == "turning_acceleration" ? &o.turning_acceleration : k == "acceleration" ? &o.acceleration
              : k == "deceleration" ? &o.deceleration : k == "preview" ? &o.preview
              : k == "stop_heading_error" ? &o.stop_heading_error : k == "min_speed_fraction" ? &o.min_speed_fraction
              : k == "lateral_gain" ? &o.lateral_gain : k == "search_back" ? &o.search_back
              : k == "search_ahead" ? &o.search_ahead : k == "pelvis_height" ? &o.pelvis_height : nullptr;
    if (!f)
      throw InputError(w, "unknown option (known: period, lookahead, heading_gain, turning_acceleration, acceleration, "
                          "deceleration, preview, stop_heading_error, min_speed_fraction, lateral_gain, search_back, "
                          "search_ahead, pelvis_height, limits)");
    *f = number(*it, w);
    if (*f < 0) throw InputError(w, "must be >= 0");
  }
  if (!(o.period > 0)) throw InputError(where + "/period", "must be positive");
  if (!(o.lookahead > 0)) throw InputError(where + "/lookahead", "must be positive");
  if (!(o.stop_heading_error > 0)) throw InputError(where + "/stop_heading_error", "must be positive");
  if (o.min_speed_fraction > 1) throw InputError(where + "/min_speed_fraction", "must be within [0, 1]");
  if (o.pelvis_height != 0 && o.pelvis_height < 0.3)
    throw InputError(where + "/pelvis_height", "must be 0 (the controller's default) or a pelvis height in m");
  return o;
}

PathFollower::PathFollower(Path path, PathFollowerOptions options) : path_(std::move(path)), o_(options) {
  end_times_.assign(path_.segments().size(), std::numeric_limits<double>::quiet_NaN());
}

WalkingCommand PathFollower::update(double t, double x, double y, double yaw) {
  const Eigen::Vector2d p(x, y);
  const auto pr = started_ ? path_.project(p, s_ - o_.search_back, s_ + o_.search_ahead)
                           : path_.project(p, 0.0, std::min(path_.length(), o_.search_ahead));
  s_ = std::max(s_, pr.s);  // progress does not go back
  cross_ = pr.cross_track;
  for (size_t i = 0; i < end_times_.size(); ++i)
    if (std::isnan(end_times_[i]) && s_ >= path_.segment_end(static_cast<int>(i)) - 1e-6) end_times_[i] = t;
  const double dt = started_ ? std::max(t - last_t_, 0.0) : 0.0;

  WalkingCommand c;
  const auto& lim = o_.limits;
  if (o_.pelvis_height > 0) c.pelvis_height = o_.pelvis_height;
  if (finished()) {
    heading_error_ = wrap(path_.heading(path_.length()) - yaw);
  } else {
    // heading toward the look-ahead point (beyond the end: straight on)
    const Eigen::Vector2d a = path_.point(pr.s + o_.lookahead) - p;
    heading_error_ = wrap(std::atan2(a.y(), a.x()) - yaw);
    c.turning_rate = std::clamp(o_.heading_gain * heading_error_, -lim.turning_rate, lim.turning_rate);
    // speed: the slowest segment within the preview, scaled with the heading error, stopping at the end
    double v = std::numeric_limits<double>::infinity();
    for (int i = path_.segment_at(s_); i < static_cast<int>(path_.segments().size()); ++i) {
      if (path_.segments()[i].s0 > s_ + o_.preview) break;
      v = std::min(v, path_.segments()[i].speed);
    }
    const double scale = std::clamp(1.0 - (1.0 - o_.min_speed_fraction) * std::abs(heading_error_) / o_.stop_heading_error,
                                    o_.min_speed_fraction, 1.0);
    v *= scale;
    v = std::min(v, std::sqrt(2.0 * o_.deceleration * std::max(path_.length() - s_, 0.0)));
    c.forward_velocity = std::clamp(v, -lim.forward_velocity, lim.forward_velocity);
    // sideways against the cross-track error, in the pelvis frame
    const double vy = -o_.lateral_gain * cross_ * std::cos(yaw - path_.heading(s_));
    c.lateral_velocity = std::clamp(vy, -lim.lateral_velocity, lim.lateral_velocity);
  }
  if (started_) {  // rate limits
    c.forward_velocity = std::clamp(c.forward_velocity, last_.forward_velocity - o_.deceleration * dt,
                                    last_.forward_velocity + o_.acceleration * dt);
    c.turning_rate = std::clamp(c.turning_rate, last_.turning_rate - o_.turning_acceleration * dt,
                                last_.turning_rate + o_.turning_acceleration * dt);
  } else {
    c.forward_velocity = std::min(c.forward_velocity, 0.0);
    c.turning_rate = 0.0;
  }
  started_ = true;
  last_t_ = t;
  last_ = c;
  return c;
}

}  // namespace romopt::control
