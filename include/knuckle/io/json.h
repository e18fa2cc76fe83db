// JSON out (summaries, traces, bench figures) through nlohmann-json (Debian's nlohmann-json3-dev):
// every string escaped, numbers as they are, keys in the order written.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace knuckle {

using Json = nlohmann::ordered_json;

// A vector of any size (per-knuckle figures) as a JSON array.
template <class V>
Json json_vector(const Eigen::DenseBase<V>& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

// Indented text with a final newline; invalid UTF-8 in a name is replaced, never an exception.
inline std::string json_text(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n"; }

}  // namespace knuckle
