#pragma once
// The map a scenario asks for, as the mapping library's config: shared by gsd and by the tools
// that build a station map outside a mission (gs-oracle flying its viewpoints), so that both
// integrate, threshold and mesh exactly alike.

#include "gs/mapping/mapper.h"
#include "gs/protocol/scenario.h"

namespace gs::server {

mapping::Mapper::Config mapperConfig(const protocol::Scenario& scenario, int integration_threads);

}  // namespace gs::server
