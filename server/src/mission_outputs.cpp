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

namespace {

// Each output goes to NAME.tmp, then is renamed over NAME: outputs refreshed during the mission
// (at every map checkpoint) are whole files even if the station is killed while writing.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path)
      : path_(std::move(path)), tmp_(path_.string() + ".tmp") {}
  std::string tmp() const { return tmp_.string(); }
  protocol::Status commit(const std::string& field) const {
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec)
      return protocol::makeError(field, "cannot rename " + tmp_.string() + ": " + ec.message());
    return std::nullopt;
  }

 private:
  std::filesystem::path path_, tmp_;
};

}  // namespace

protocol::Status MissionView::writeOutputs(const std::filesystem::path& dir, bool with_octomap,
                                           const std::filesystem::path& map_file) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return protocol::makeError("out", "cannot create " + dir.string() + ": " + ec.message());
  const AtomicFile mesh(dir / "mesh.ply"), map(dir / "map.gsmap"), bt(dir / "map.bt");
  auto map_files = map_->read([&](const mapping::Mapper& m) -> protocol::Status {
    if (auto s = mapping::writePly(m.mesh().extract(), mesh.tmp()); !s.ok()) {
      return protocol::makeError("mesh.ply", s.message);
    }
    // Unlinked first: a .tmp left by a crash may be a link to a checkpoint's file, which
    // writing through it would change.
    std::error_code link_error;
    std::filesystem::remove(map.tmp(), link_error);
    bool linked = false;
    if (!map_file.empty()) {
      std::filesystem::create_hard_link(map_file, map.tmp(), link_error);
      linked = !link_error;  // else (a file system without hard links) written again
    }
    if (!linked) {
      if (auto s = mapping::saveLayer(m.layer(), map.tmp()); !s.ok()) {
        return protocol::makeError("map.gsmap", s.message);
      }
    }
    if (!with_octomap) return std::nullopt;
    if (auto s = mapping::exportOctomap(m.layer(), bt.tmp()); !s.ok()) {
      return protocol::makeError("map.bt", s.message);
    }
    return std::nullopt;
  });
  if (map_files) return map_files;
  for (const auto& [file, field] :
       {std::pair{&mesh, "mesh.ply"}, {&map, "map.gsmap"}, {&bt, "map.bt"}}) {
    if (file == &bt && !with_octomap) continue;
    if (auto e = file->commit(field)) return e;
  }
  const AtomicFile metrics_file(dir / "metrics.json"), timeline(dir / "timeline.csv"),
      paths(dir / "paths.csv");
  {
    std::ofstream out(metrics_file.tmp());
    out << std::setw(2) << metrics() << '\n';
    if (!out) return protocol::makeError("metrics.json", "write failed");
  }
  if (auto e = metrics_file.commit("metrics.json")) return e;
  std::lock_guard lock(history_mutex_);
  {
    std::ofstream out(timeline.tmp());
    out << "t,ises,ises_unreachable,frames,replans,path_length_m\n"
        << std::fixed << std::setprecision(3);
    for (const auto& s : timeline_) {
      out << s.t << ',' << s.ises << ',' << s.ises_unreachable << ',' << s.frames << ','
          << s.replans << ',' << s.path_length_m << '\n';
    }
    if (!out) return protocol::makeError("timeline.csv", "write failed");
  }
  if (auto e = timeline.commit("timeline.csv")) return e;
  {
    std::ofstream out(paths.tmp());
    out << "uav,t,x,y,z,yaw\n" << std::fixed << std::setprecision(4);
    for (const auto& s : samples_) {
      out << s.uav << ',' << s.t << ',' << s.x << ',' << s.y << ',' << s.z << ',' << s.yaw << '\n';
    }
    if (!out) return protocol::makeError("paths.csv", "write failed");
  }
  return paths.commit("paths.csv");
}

}  // namespace gs::server
