// PCD / PLY export of the evaluation samples through PCL, the only place PCL is used.
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <limits>

#include "gs/sim/eval.h"

namespace gs::sim {

protocol::Status writeEvalCloud(const EvalResult& r, const std::filesystem::path& file) {
  if (r.samples.empty()) {
    return protocol::makeError("cloud", "no samples kept (evaluate with keep_samples)");
  }
  pcl::PointCloud<pcl::PointXYZINormal> cloud;
  cloud.reserve(r.samples.size());
  for (const auto& s : r.samples) {
    pcl::PointXYZINormal p;
    p.x = s.position.x();
    p.y = s.position.y();
    p.z = s.position.z();
    p.normal_x = s.normal.x();
    p.normal_y = s.normal.y();
    p.normal_z = s.normal.z();
    // The scalar CloudCompare colours by: signed error in metres, NaN where not covered.
    p.intensity = s.covered ? s.error : std::numeric_limits<float>::quiet_NaN();
    p.curvature = s.covered ? 1.f : 0.f;
    cloud.push_back(p);
  }
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  int rc = -1;
  if (ext == ".pcd") {
    rc = pcl::io::savePCDFileBinary(file.string(), cloud);
  } else if (ext == ".ply") {
    rc = pcl::io::savePLYFileBinary(file.string(), cloud);
  } else {
    return protocol::makeError("cloud", "unknown extension '" + ext + "' (use .pcd or .ply)");
  }
  if (rc != 0) return protocol::makeError("cloud", "cannot write " + file.string());
  return std::nullopt;
}

}  // namespace gs::sim
