#include "mechsearch/base/json_fields.h"

#include <set>
#include <string>

namespace mechsearch {
namespace {

// the path below a and b of their first difference; "" when they differ as a whole
std::string Below(const nlohmann::json& a, const nlohmann::json& b, nlohmann::json& a_value,
                  nlohmann::json& b_value) {
  a_value = a;
  b_value = b;
  // objects: the first key, in sorted order, whose values differ
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const std::string& k : keys) {
      if (!a.contains(k) || !b.contains(k)) {
        a_value = a.contains(k) ? a[k] : nlohmann::json();
        b_value = b.contains(k) ? b[k] : nlohmann::json();
        return k;
      }
      if (a[k] == b[k]) continue;
      const std::string inner = Below(a[k], b[k], a_value, b_value);
      return json_fields::JoinPath(k, inner);
    }
    return "";
  }
  // arrays of equal length: the first element that differs
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i] == b[i]) continue;
      std::string index = std::to_string(i);
      index.insert(index.begin(), '[');
      index.push_back(']');
      const std::string inner = Below(a[i], b[i], a_value, b_value);
      return json_fields::JoinPath(index, inner);
    }
  }
  return "";
}

}  // namespace

std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b,
                            nlohmann::json* a_value, nlohmann::json* b_value) {
  if (a == b) return "";
  nlohmann::json av, bv;
  const std::string path = Below(a, b, av, bv);
  if (a_value) *a_value = av;
  if (b_value) *b_value = bv;
  return path.empty() ? "(the whole value)" : path;
}

std::string DescribeDifference(const nlohmann::json& a, const nlohmann::json& now,
                               const std::string& where_a) {
  nlohmann::json was, is;
  const std::string path = FirstDifference(a, now, &was, &is);
  if (path.empty()) return "";
  auto show = [](const nlohmann::json& v) {
    return v.is_null() ? std::string("absent") : v.dump();
  };
  return "'" + path + "' (" + show(was) + " " + where_a + ", " + show(is) + " now)";
}

}  // namespace mechsearch
