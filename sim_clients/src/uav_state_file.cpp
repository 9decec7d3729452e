#include "gs/sim/uav_state_file.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace gs::sim {

using protocol::makeError;

protocol::Result<SavedUavState> loadUavState(const std::filesystem::path& path, uint32_t uav_id,
                                             const protocol::BoundsSpec& bounds) {
  const std::string where = path.string() + ": ";
  std::ifstream in(path);
  if (!in) return makeError("state_file", where + "cannot be read");
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return makeError("state_file", where + "not a JSON object");
  auto number = [&](const char* key, double* out) -> protocol::Status {
    if (!j.contains(key) || !j[key].is_number()) {
      return makeError(std::string("state_file.") + key, where + "missing or not a number");
    }
    *out = j[key].get<double>();
    if (!std::isfinite(*out))
      return makeError(std::string("state_file.") + key, where + "not finite");
    return std::nullopt;
  };
  double id = 0, x = 0, y = 0, z = 0, yaw = 0, dist = 0;
  for (auto [key, out] : {std::pair{"uav_id", &id},
                          {"x", &x},
                          {"y", &y},
                          {"z", &z},
                          {"yaw", &yaw},
                          {"distance_flown_m", &dist}}) {
    if (auto e = number(key, out)) return *e;
  }
  if (id != uav_id) {
    return makeError("state_file.uav_id", where + "is UAV " + std::to_string(int64_t(id)) +
                                              "'s, not UAV " + std::to_string(uav_id) + "'s");
  }
  const Eigen::Vector3d p(x, y, z);
  if ((p.array() < bounds.min.array()).any() || (p.array() > bounds.max.array()).any()) {
    return makeError("state_file.x", where + "pose outside the scenario bounds");
  }
  if (dist < 0) return makeError("state_file.distance_flown_m", where + "negative");
  SavedUavState s;
  s.uav_id = uav_id;
  s.pose.position = p;
  s.pose.yaw = yaw;
  s.distance_flown_m = dist;
  return s;
}

protocol::Status saveUavState(const std::filesystem::path& path, const SavedUavState& s) {
  const nlohmann::json j = {{"uav_id", s.uav_id},       {"x", s.pose.position.x()},
                            {"y", s.pose.position.y()}, {"z", s.pose.position.z()},
                            {"yaw", s.pose.yaw},        {"distance_flown_m", s.distance_flown_m}};
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << j.dump() << '\n';
    if (!out) return makeError("state_file", tmp + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError("state_file", path.string() + ": " + ec.message());
  return std::nullopt;
}

}  // namespace gs::sim
