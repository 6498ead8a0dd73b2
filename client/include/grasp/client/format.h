#pragma once
/// Human-readable renderings of graspd responses (the JSON, so remote answers print the same).

#include <iosfwd>
#include <nlohmann/json.hpp>

namespace grasp::client {

/// RESULT: the best grasp in full, then one line per alternative.
void print_plan_text(const nlohmann::json& result, std::ostream& out);
/// {"grasps": [...]}: one block per pose.
void print_evaluate_text(const nlohmann::json& response, std::ostream& out);
/// defaults_json: one "path = value" line per constant.
void print_defaults_text(const nlohmann::json& defaults, std::ostream& out);

}  // namespace grasp::client
