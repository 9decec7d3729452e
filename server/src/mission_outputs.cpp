// MissionView: the files a finished mission leaves in --out.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>

#include "gs/mapping/serialization.h"
#include "gs/server/mission_view.h"

namespace gs::server {

void MissionView::maybeWriteMeshSnapshot(double sim_time_s) {
  if (!(config_.mesh_every_s > 0.0) || config_.out_dir.empty()) return;
  {
    std::lock_guard lock(history_mutex_);
    if (sim_time_s < next_mesh_snapshot_s_) return;
    while (next_mesh_snapshot_s_ <= sim_time_s) next_mesh_snapshot_s_ += config_.mesh_every_s;
  }
  const auto dir = config_.out_dir / "meshes";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  char name[32];
  std::snprintf(name, sizeof name, "mesh_t%06ld.ply", std::lround(sim_time_s));
  const auto mesh = map_->read([](const mapping::Mapper& m) { return m.mesh().extract(); });
  if (auto s = mapping::writePly(mesh, (dir / name).string()); !s.ok()) {
    spdlog::warn("mesh snapshot {}: {}", name, s.message);
  }
}

protocol::Status MissionView::writeOutputs(const std::filesystem::path& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return protocol::makeError("out", "cannot create " + dir.string() + ": " + ec.message());
  auto map_files = map_->read([&](const mapping::Mapper& m) -> protocol::Status {
    if (auto s = mapping::writePly(m.mesh().extract(), (dir / "mesh.ply").string()); !s.ok()) {
      return protocol::makeError("mesh.ply", s.message);
    }
    if (auto s = mapping::saveLayer(m.layer(), (dir / "map.gsmap").string()); !s.ok()) {
      return protocol::makeError("map.gsmap", s.message);
    }
    if (auto s = mapping::exportOctomap(m.layer(), (dir / "map.bt").string()); !s.ok()) {
      return protocol::makeError("map.bt", s.message);
    }
    return std::nullopt;
  });
  if (map_files) return map_files;
  {
    std::ofstream out(dir / "metrics.json");
    out << std::setw(2) << metrics() << '\n';
    if (!out) return protocol::makeError("metrics.json", "write failed");
  }
  std::lock_guard lock(history_mutex_);
  {
    std::ofstream out(dir / "timeline.csv");
    out << "t,ises,ises_unreachable,frames,replans,path_length_m\n"
        << std::fixed << std::setprecision(3);
    for (const auto& s : timeline_) {
      out << s.t << ',' << s.ises << ',' << s.ises_unreachable << ',' << s.frames << ','
          << s.replans << ',' << s.path_length_m << '\n';
    }
    if (!out) return protocol::makeError("timeline.csv", "write failed");
  }
  {
    std::ofstream out(dir / "paths.csv");
    out << "uav,t,x,y,z,yaw\n" << std::fixed << std::setprecision(4);
    for (const auto& s : samples_) {
      out << s.uav << ',' << s.t << ',' << s.x << ',' << s.y << ',' << s.z << ',' << s.yaw << '\n';
    }
    if (!out) return protocol::makeError("paths.csv", "write failed");
  }
  return std::nullopt;
}

}  // namespace gs::server
