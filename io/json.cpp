#include "json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace hmps::io {

using nlohmann::json;

ObjectReader::ObjectReader(const json& value, std::string path)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) throw InputError(path_, "expected an object");
}

bool ObjectReader::has(const std::string& key) {
  known_.insert(key);
  return value_.contains(key);
}

const json* ObjectReader::get(const std::string& key) {
  known_.insert(key);
  auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

namespace {
double as_number(const json& v, const std::string& path) {
  if (!v.is_number()) throw InputError(path, "expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(path, "expected a finite number");
  return d;
}
}  // namespace

double ObjectReader::number(const std::string& key) {
  const json* v = get(key);
  if (!v) throw InputError(at(key), "missing required number");
  return as_number(*v, at(key));
}

double ObjectReader::number(const std::string& key, double fallback) {
  const json* v = get(key);
  return v ? as_number(*v, at(key)) : fallback;
}

std::optional<double> ObjectReader::optional_number(const std::string& key) {
  const json* v = get(key);
  if (!v || v->is_null()) return std::nullopt;
  return as_number(*v, at(key));
}

long ObjectReader::integer(const std::string& key, long fallback) {
  const json* v = get(key);
  if (!v) return fallback;
  // every integer key fits an int: larger values would be truncated by the settings; a number
  // with a zero fractional part (5.0) is an integer, as JSON Schema counts it
  constexpr std::int64_t kMax = 2147483647;
  if (v->is_number_float()) {
    const double d = v->get<double>();
    if (d >= 0 && d <= double(kMax) && d == std::floor(d)) return static_cast<long>(d);
    throw InputError(at(key), "expected a non-negative integer (at most 2147483647)");
  }
  const bool in_range = v->is_number_unsigned() ? v->get<std::uint64_t>() <= std::uint64_t(kMax)
                        : v->is_number_integer()
                            ? v->get<std::int64_t>() >= 0 && v->get<std::int64_t>() <= kMax
                            : false;
  if (!in_range) throw InputError(at(key), "expected a non-negative integer (at most 2147483647)");
  return v->get<long>();
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback,
                                 const std::vector<std::string>& choices) {
  const json* v = get(key);
  if (!v) return fallback;
  if (!v->is_string()) throw InputError(at(key), "expected a string");
  const std::string s = v->get<std::string>();
  if (!choices.empty() && std::find(choices.begin(), choices.end(), s) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
    throw InputError(at(key), "unknown value \"" + s + "\" (expected one of " + list + ")");
  }
  return s;
}

Eigen::Vector3d ObjectReader::vector3(const std::string& key) {
  const json* v = get(key);
  if (!v) throw InputError(at(key), "missing required array of 3 numbers");
  if (!v->is_array() || v->size() != 3) throw InputError(at(key), "expected 3 numbers");
  Eigen::Vector3d out;
  for (int a = 0; a < 3; ++a) out[a] = as_number((*v)[a], at(key) + "/" + std::to_string(a));
  return out;
}

const json& ObjectReader::array(const std::string& key) {
  const json* v = get(key);
  if (!v) throw InputError(at(key), "missing required array");
  if (!v->is_array()) throw InputError(at(key), "expected an array");
  return *v;
}

void ObjectReader::finish() const {
  for (auto it = value_.begin(); it != value_.end(); ++it)
    if (!known_.count(it.key())) {
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw InputError(at(it.key()), "unknown key (known keys here: " + list + ")");
    }
}

json read_json_file(const std::string& file) {
  // a bounded read of a regular file (not a device or a pipe that never ends)
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(
        "", "cannot read " + file + ": " +
                (std::filesystem::exists(file, ec) ? "not a regular file" : "no such file"));
  const auto size = std::filesystem::file_size(file, ec);
  if (ec || size > kMaxJsonBytes)
    throw InputError("", file + " is larger than " + std::to_string(kMaxJsonBytes >> 20) +
                             " MiB, the limit of a JSON input");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError("", "cannot read file " + file);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_json_text(ss.str(), file);
}

json parse_json_text(const std::string& text, const std::string& file) {
  if (text.size() > kMaxJsonBytes)
    throw InputError("", file + " is larger than " + std::to_string(kMaxJsonBytes >> 20) +
                             " MiB, the limit of a JSON input");
  // duplicate keys: nlohmann keeps the last silently; a stack of the open containers (their
  // keys seen, or the next array index) names the JSON path of the second occurrence
  struct Frame {
    bool array = false;
    long index = 0;
    std::set<std::string> keys;
    std::string name;  // this container's path
  };
  std::vector<Frame> stack;
  std::string pending_key, duplicate;
  auto child_path = [&]() -> std::string {
    if (stack.empty()) return "";
    Frame& f = stack.back();
    return f.name + "/" + (f.array ? std::to_string(f.index++) : pending_key);
  };
  const json::parser_callback_t cb = [&](int, json::parse_event_t ev, json& parsed) {
    switch (ev) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        Frame f;
        f.array = ev == json::parse_event_t::array_start;
        f.name = child_path();
        if (stack.size() >= kMaxJsonDepth)
          throw InputError(
              f.name.substr(0, 60) + "...",
              "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels in " + file);
        stack.push_back(std::move(f));
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key:
        pending_key = parsed.get<std::string>();
        if (!stack.back().keys.insert(pending_key).second && duplicate.empty())
          duplicate = stack.back().name + "/" + pending_key;
        break;
      case json::parse_event_t::value:
        if (!stack.empty() && stack.back().array) ++stack.back().index;
        break;
    }
    return true;
  };
  try {
    json j = json::parse(text, cb, true, true);
    if (!duplicate.empty())
      throw InputError(duplicate, "duplicate key in " + file + " (JSON keeps only one of them)");
    return j;
  } catch (const json::parse_error& e) {
    throw InputError(
        "", "malformed JSON in " + file + " (byte " + std::to_string(e.byte) + "): " + e.what());
  } catch (const json::exception& e) {  // e.g. a number beyond the range of a double
    throw InputError("", "malformed JSON in " + file + ": " + e.what());
  }
}

void check_count(const nlohmann::json& value, std::size_t most, const std::string& path) {
  if (value.is_array() && value.size() > most)
    throw InputError(path, "has " + std::to_string(value.size()) + " entries, more than the " +
                               std::to_string(most) + " a run handles");
}

std::string json_text(const nlohmann::json& value, int indent) {
  return value.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {
bool refused_in_name(unsigned char c) {
  return c < 0x20 || c == 0x7f || c == '"' || c == '<' || c == '>' || c == '&' || c == '\\' ||
         c == '/';
}
}  // namespace

void check_name(const std::string& name, const std::string& path) {
  if (name.empty() || name.size() > 100)
    throw InputError(path, "a name must have 1 to 100 characters");
  for (unsigned char c : name)
    if (refused_in_name(c))
      throw InputError(path, "a name may not contain control characters or \" < > & \\ /");
}

std::string safe_name(const std::string& text) {
  std::string out;
  for (unsigned char c : text) out += (c >= 0x80 || refused_in_name(c)) ? '_' : char(c);
  if (out.empty()) out = "unnamed";
  return out.substr(0, 100);
}

}  // namespace hmps::io
