#include "json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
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

namespace {

/// Builds the DOM from SAX events as nlohmann's own DOM parser does, and also names the JSON
/// path of a duplicate key and refuses nesting beyond kMaxJsonDepth. (nlohmann's callback parser
/// would do the same checks, but it scans the enclosing container after every closed object: a
/// quadratic cost that took 4 s on an array of 10^5 objects.)
class DomBuilder : public nlohmann::json_sax<json> {
 public:
  DomBuilder(json& root, const std::string& file) : root_(root), file_(file) {}

  bool null() override { return put(nullptr); }
  bool boolean(bool v) override { return put(v); }
  bool number_integer(number_integer_t v) override { return put(v); }
  bool number_unsigned(number_unsigned_t v) override { return put(v); }
  bool number_float(number_float_t v, const string_t&) override { return put(v); }
  bool string(string_t& v) override { return put(std::move(v)); }
  bool binary(binary_t& v) override { return put(json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Frame& f = stack_.back();
    if (f.value->contains(k))
      throw InputError(f.path + "/" + k,
                       "duplicate key in " + file_ + " (JSON keeps only one of them)");
    key_ = std::move(k);
    return true;
  }
  bool parse_error(std::size_t byte, const std::string&,
                   const nlohmann::detail::exception& e) override {
    throw InputError(
        "", "malformed JSON in " + file_ + " (byte " + std::to_string(byte) + "): " + e.what());
  }

 private:
  struct Frame {
    json* value;       // the open object or array
    std::string path;  // its JSON path
  };

  // the slot of the next value and its JSON path: the root, the next array entry or the key
  json& slot(std::string* path) {
    if (stack_.empty()) {
      if (path) path->clear();
      return root_;
    }
    Frame& f = stack_.back();
    if (f.value->is_array()) {
      if (path) *path = f.path + "/" + std::to_string(f.value->size());
      f.value->push_back(nullptr);
      return f.value->back();
    }
    if (path) *path = f.path + "/" + key_;
    return (*f.value)[key_];
  }
  template <class T>
  bool put(T&& v) {
    slot(nullptr) = std::forward<T>(v);
    return true;
  }
  bool open(json empty) {
    std::string path;
    json& s = slot(&path);
    if (stack_.size() >= kMaxJsonDepth)
      throw InputError(
          path.substr(0, 60) + "...",
          "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels in " + file_);
    s = std::move(empty);
    stack_.push_back({&s, std::move(path)});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  json& root_;
  const std::string& file_;
  std::vector<Frame> stack_;
  std::string key_;
};

}  // namespace

json parse_json_text(const std::string& text, const std::string& file) {
  if (text.size() > kMaxJsonBytes)
    throw InputError("", file + " is larger than " + std::to_string(kMaxJsonBytes >> 20) +
                             " MiB, the limit of a JSON input");
  // comments allowed; a number beyond the range of a double is a parse error of the lexer
  json root;
  DomBuilder builder(root, file);
  json::sax_parse(text, &builder, json::input_format_t::json, true, true);
  return root;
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
