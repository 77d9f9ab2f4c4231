#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/simulation.h"

namespace uwsfm::sim {

// Every simulation parameter as JSON (sim.json), and back: what `--set section.key=value`
// overrides are applied to.
nlohmann::json ToJson(const SimulationOptions& options);
SimulationOptions FromJson(const nlohmann::json& json);

// The parameters a preset sets, as "section.key=value" against the defaults, for --help.
std::vector<std::string> PresetParameters(const std::string& preset);

// Applies "section.key=value" (value parsed as JSON, else taken as a string); throws
// InputError naming the key where it does not exist or the value does not fit.
void ApplyOverride(const std::string& assignment, SimulationOptions* options);

}  // namespace uwsfm::sim
