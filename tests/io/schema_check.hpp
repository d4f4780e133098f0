#pragma once
// A minimal JSON Schema checker for the keywords docs/design-domain.schema.json uses: type,
// enum, properties, required, additionalProperties (false), items, minItems, maxItems,
// minimum, maximum, exclusiveMinimum, exclusiveMaximum, oneOf, $ref to "#/$defs/...". Returns the
// JSON pointer of the first violation, or "" when the instance conforms.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace hmps::test {

inline std::string schema_violation(const nlohmann::json& schema, const nlohmann::json& root,
                                    const nlohmann::json& v, const std::string& path = "") {
  using nlohmann::json;
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];  // "#/$defs/name"
    return schema_violation(root.at(json::json_pointer(ref.substr(1))), root, v, path);
  }
  if (schema.contains("type")) {
    const std::string t = schema["type"];
    const bool ok =
        (t == "object" && v.is_object()) || (t == "array" && v.is_array()) ||
        (t == "string" && v.is_string()) || (t == "number" && v.is_number()) ||
        // draft 2020-12: an integer is any number with a zero fractional part
        (t == "integer" && v.is_number() && v.get<double>() == std::floor(v.get<double>())) ||
        (t == "boolean" && v.is_boolean());
    if (!ok) return path + " (type " + t + ")";
  }
  if (schema.contains("enum")) {
    bool found = false;
    for (const auto& e : schema["enum"]) found = found || e == v;
    if (!found) return path + " (enum)";
  }
  if (v.is_number()) {
    if (schema.contains("exclusiveMinimum") &&
        !(v.get<double>() > schema["exclusiveMinimum"].get<double>()))
      return path + " (exclusiveMinimum)";
    if (schema.contains("minimum") && !(v.get<double>() >= schema["minimum"].get<double>()))
      return path + " (minimum)";
    if (schema.contains("maximum") && !(v.get<double>() <= schema["maximum"].get<double>()))
      return path + " (maximum)";
    if (schema.contains("exclusiveMaximum") &&
        !(v.get<double>() < schema["exclusiveMaximum"].get<double>()))
      return path + " (exclusiveMaximum)";
  }
  if (v.is_object()) {
    for (const auto& r : schema.value("required", json::array()))
      if (!v.contains(r.get<std::string>()))
        return path + "/" + r.get<std::string>() + " (required)";
    const json props = schema.value("properties", json::object());
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (props.contains(it.key())) {
        const std::string e =
            schema_violation(props[it.key()], root, it.value(), path + "/" + it.key());
        if (!e.empty()) return e;
      } else if (schema.contains("additionalProperties") &&
                 !schema["additionalProperties"].get<bool>()) {
        return path + "/" + it.key() + " (additionalProperties)";
      }
    }
  }
  if (v.is_array()) {
    if (schema.contains("minItems") && v.size() < schema["minItems"].get<size_t>())
      return path + " (minItems)";
    if (schema.contains("maxItems") && v.size() > schema["maxItems"].get<size_t>())
      return path + " (maxItems)";
    if (schema.contains("items"))
      for (size_t k = 0; k < v.size(); ++k) {
        const std::string e =
            schema_violation(schema["items"], root, v[k], path + "/" + std::to_string(k));
        if (!e.empty()) return e;
      }
  }
  if (schema.contains("oneOf")) {
    int matches = 0;
    for (const auto& s : schema["oneOf"])
      matches += schema_violation(s, root, v, path).empty() ? 1 : 0;
    if (matches != 1) return path + " (oneOf: " + std::to_string(matches) + " match)";
  }
  return "";
}

}  // namespace hmps::test
