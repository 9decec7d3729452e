#pragma once
// Domain <-> generated IDL structs. Internal to gs_protocol (and its tests): the generated
// C header stays out of the public include tree.

#include <vector>

#include "gs/protocol/messages.h"
#include "gs/protocol/result.h"
#include "gs_messages.h"

namespace gs::protocol::idl {

// An IDL sample ready to write. Sequences in `sample` borrow memory (from the domain message
// or from the storage here, _release = false), so DDS never frees it and the domain message
// must outlive the Encoded value.
template <typename Msg>
struct Encoded;

template <>
struct Encoded<UavHello> {
  gs_idl_UavHello sample{};
};
template <>
struct Encoded<DepthFrame> {
  gs_idl_DepthFrame sample{};
};
template <>
struct Encoded<UavState> {
  gs_idl_UavState sample{};
};
template <>
struct Encoded<PathAssignment> {
  gs_idl_PathAssignment sample{};
  std::vector<gs_idl_Waypoint> waypoints;
};
template <>
struct Encoded<MissionState> {
  gs_idl_MissionState sample{};
};
template <>
struct Encoded<ClockTick> {
  gs_idl_ClockTick sample{};
  std::vector<gs_idl_PlanRef> plans;
};
template <>
struct Encoded<StepDone> {
  gs_idl_StepDone sample{};
};

void encode(const UavHello& m, Encoded<UavHello>& out);
void encode(const DepthFrame& m, Encoded<DepthFrame>& out);
void encode(const UavState& m, Encoded<UavState>& out);
void encode(const PathAssignment& m, Encoded<PathAssignment>& out);
void encode(const MissionState& m, Encoded<MissionState>& out);
void encode(const ClockTick& m, Encoded<ClockTick>& out);
void encode(const StepDone& m, Encoded<StepDone>& out);

// Decoding copies everything out of the sample (which may be a DDS loan) and checks what the
// IDL types cannot express (enum ranges, sequence length vs width*height is left to
// validate()). Never throws.
Result<UavHello> decode(const gs_idl_UavHello& s);
Result<DepthFrame> decode(const gs_idl_DepthFrame& s);
Result<UavState> decode(const gs_idl_UavState& s);
Result<PathAssignment> decode(const gs_idl_PathAssignment& s);
Result<MissionState> decode(const gs_idl_MissionState& s);
Result<ClockTick> decode(const gs_idl_ClockTick& s);
Result<StepDone> decode(const gs_idl_StepDone& s);

}  // namespace gs::protocol::idl
