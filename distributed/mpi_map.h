#pragma once

#include <optional>

#include "mapper/map_stage.h"

namespace uwsfm {

// `mpirun -n K uwsfm map --workspace WS --mpi`: RunMap on rank 0 with its cluster jobs handed
// to the other ranks, which serve them until rank 0 is done (however it ends). Rank 0 returns
// the map's summary; the workers return nothing.
std::optional<MapSummary> RunMapOnMpiRanks(const MapOptions& options);

}  // namespace uwsfm
