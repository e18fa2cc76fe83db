// JSON out (summaries, traces, bench figures) through nlohmann-json (Debian's nlohmann-json3-dev):
// every string escaped, numbers as they are, keys in the order written.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace knuckle {

using Json = nlohmann::ordered_json;

inline Json json_vec3(const Eigen::Vector3d& v) { return Json::array({v[0], v[1], v[2]}); }

// Indented text with a final newline; invalid UTF-8 in a name is replaced, never an exception.
inline std::string json_text(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

}  // namespace knuckle
