#pragma once
// A simulated UAV's own record of where it is and how far it has flown, so that a restarted
// uav-sim resumes from its last pose instead of jumping back to its scenario start, and its
// distance adds up across restarts (issue 22). Written atomically (temporary file + rename)
// after every step (a few hundred bytes, no fsync); read once at start.

#include <cstdint>
#include <filesystem>

#include "gs/protocol/result.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/frames.h"

namespace gs::sim {

struct SavedUavState {
  uint32_t uav_id = 0;
  UavPose pose;                 // world frame, m / rad
  double distance_flown_m = 0;  // before the restart
};

// Reads `path`; checks the id, finite values, the pose inside `bounds` and the distance >= 0.
// The error names the file and field.
protocol::Result<SavedUavState> loadUavState(const std::filesystem::path& path, uint32_t uav_id,
                                             const protocol::BoundsSpec& bounds);
protocol::Status saveUavState(const std::filesystem::path& path, const SavedUavState& state);

}  // namespace gs::sim
