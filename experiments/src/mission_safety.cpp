#include "gs/experiments/mission_safety.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "gs/experiments/path_clearance.h"

namespace gs::experiments {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::optional<std::vector<PathSample>> loadPaths(const fs::path& out, const char* what) {
  std::ifstream in(out / "paths.csv");
  if (!in) return std::nullopt;  // gsd wrote no paths: nothing flown to check
  auto samples = parsePaths(in);
  if (!samples) {
    std::cerr << "mission: " << what << " skipped: " << samples.error().message() << "\n";
    return std::nullopt;
  }
  return std::move(samples).value();
}

json vec(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

std::string fmt(double v, int prec) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

std::string at(const json& where) {
  if (!where.is_object() || !where.contains("position")) return "";
  const json& p = where["position"];
  return " (UAV " + std::to_string(where.value("uav", -1)) +
         " at t=" + fmt(where.value("t_s", 0.0), 1) + " s, (" + fmt(p[0].get<double>(), 2) + ", " +
         fmt(p[1].get<double>(), 2) + ", " + fmt(p[2].get<double>(), 2) + "))";
}

}  // namespace

void recordStarts(json& metrics, std::uint64_t start_set,
                  const std::vector<protocol::UavStartSpec>& starts) {
  metrics["start_set"] = start_set;
  json list = json::array();
  for (const auto& s : starts) {
    list.push_back({s.position.x(), s.position.y(), s.position.z(), s.yaw_deg});
  }
  metrics["starts"] = list;
}

void writeClearance(const sim::RaycastScene& gt, const fs::path& out, double radius,
                    json& metrics) {
  const auto samples = loadPaths(out, "clearance");
  if (!samples) return;
  const PathClearance c = pathClearance(gt, *samples, radius);
  metrics["min_clearance_m"] =
      std::isfinite(c.min_clearance_m) ? json(c.min_clearance_m) : json(nullptr);
  if (c.min_uav >= 0) {
    metrics["min_clearance_at"] = {
        {"uav", c.min_uav}, {"t_s", c.min_t_s}, {"position", vec(c.min_position_W)}};
  }
  metrics["time_within_collision_radius_s"] = c.time_within_radius_s;
  metrics["surface_crossings"] = c.surface_crossings;
  if (c.first_crossing_uav >= 0) {
    metrics["first_crossing_at"] = {{"uav", c.first_crossing_uav},
                                    {"t_s", c.first_crossing_t_s},
                                    {"position", vec(c.first_crossing_W)}};
  }
  metrics["safe"] = c.surface_crossings == 0;
}

void writeSeparation(const fs::path& out, json& metrics) {
  const auto samples = loadPaths(out, "separation");
  if (!samples) return;
  const PathSeparation s = pathSeparation(*samples);
  if (!std::isfinite(s.min_separation_m)) {
    metrics["min_separation_m"] = nullptr;
    return;
  }
  metrics["min_separation_m"] = s.min_separation_m;
  metrics["min_separation_at"] = {{"uavs", {s.uav_a, s.uav_b}},
                                  {"t_s", s.t_s},
                                  {"positions", {vec(s.position_a), vec(s.position_b)}}};
}

std::string startLine(const json& metrics) {
  const std::uint64_t k = metrics.value("start_set", std::uint64_t{0});
  return "  starts               " +
         (k == 0 ? std::string("the scenario's") : "start set " + std::to_string(k)) + "\n";
}

std::string separationLine(const json& metrics, double radius) {
  if (!metrics.contains("min_separation_m")) return "";
  if (!metrics["min_separation_m"].is_number()) return "  UAV separation       - (one UAV)\n";
  const double d = metrics["min_separation_m"].get<double>();
  std::string line = "  UAV separation       " + fmt(d, 2) + " m";
  const json& w = metrics.value("min_separation_at", json());
  if (w.is_object() && w.contains("uavs")) {
    line += " (UAVs " + std::to_string(w["uavs"][0].get<int>()) + " and " +
            std::to_string(w["uavs"][1].get<int>()) + " at t=" + fmt(w.value("t_s", 0.0), 1) +
            " s)";
  }
  if (d < 2.0 * radius) line += ", closer than 2 x collision radius";
  return line + "\n";
}

std::string unsafeLine(const json& metrics) {
  if (metrics.value("safe", true)) return "";
  const int n = metrics.value("surface_crossings", 0);
  std::string line = "UNSAFE: " + std::to_string(n) + " surface crossing" + (n == 1 ? "" : "s");
  if (metrics.contains("min_clearance_m") && metrics["min_clearance_m"].is_number()) {
    line += ", closest approach " + fmt(metrics["min_clearance_m"].get<double>(), 3) + " m" +
            at(metrics.value("min_clearance_at", json()));
  }
  if (metrics.contains("first_crossing_at")) {
    line += "; first crossing" + at(metrics["first_crossing_at"]);
  }
  return line + "\n";
}

int missionExitCode(int rc, const json& metrics) {
  if (rc == 0 && metrics.value("state", "") != "complete") rc = 3;
  if ((rc == 0 || rc == 3) && !metrics.value("safe", true)) rc = kExitUnsafe;
  return rc;
}

}  // namespace gs::experiments
