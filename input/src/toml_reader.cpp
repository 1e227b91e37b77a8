#include "egm/toml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "egm/text_input.hpp"

namespace egm {

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

static std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string Range::describe() const {
  const bool has_lo = lo > -1e299, has_hi = hi < 1e299;
  if (has_lo && !has_hi) {
    if (lo == 0) return lo_open ? "a positive number" : "a number >= 0";
    return std::string("a number ") + (lo_open ? "> " : ">= ") + fmt(lo);
  }
  if (!has_lo && has_hi) return std::string("a number ") + (hi_open ? "< " : "<= ") + fmt(hi);
  if (!has_lo && !has_hi) return "a finite number";
  return std::string("a number in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
         (hi_open ? ")" : "]");
}

toml::table parse_toml_file(const std::string& path) {
  return parse_toml_text(read_text_file(path, "TOML file"), path);
}

toml::table parse_toml_text(std::string_view text, const std::string& path) {
  try {
    return toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    std::ostringstream os;
    os << path;
    if (src.begin.line) os << ':' << src.begin.line;
    os << ": TOML syntax error: " << e.description();
    throw InputError(os.str());
  }
}

TomlReader::TomlReader(const toml::table& t, std::string file, std::string prefix)
    : t_(&t), file_(std::move(file)), prefix_(std::move(prefix)) {}

std::string TomlReader::full_key(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

std::string TomlReader::where(std::string_view key) const {
  std::ostringstream os;
  os << file_;
  const toml::node* n = key.empty() ? nullptr : t_->get(key);
  const auto line = n ? n->source().begin.line : t_->source().begin.line;
  if (line) os << ':' << line;
  const std::string k = key.empty() ? prefix_ : full_key(key);
  if (!k.empty()) os << ": " << k;
  return os.str();
}

void TomlReader::fail(std::string_view key, const std::string& msg) const {
  throw InputError(where(key) + ": " + msg);
}

const toml::node* TomlReader::get(std::string_view key) const {
  used_.insert(std::string(key));
  return t_->get(key);
}

bool TomlReader::has(std::string_view key) const { return t_->contains(key); }

static std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

static std::optional<double> as_number(const toml::node& n) {
  if (auto v = n.value_exact<double>()) return *v;
  if (auto v = n.value_exact<int64_t>()) return static_cast<double>(*v);
  return std::nullopt;
}

double TomlReader::number(std::string_view key, Range r, std::string_view what) const {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key: expected " + r.describe() + " (" + std::string(what) + ")");
  auto v = as_number(*n);
  if (!v) fail(key, "expected " + r.describe() + " (" + std::string(what) + "), got " + type_name(*n));
  if (!r.contains(*v))
    fail(key, "expected " + r.describe() + " (" + std::string(what) + "), got " + fmt(*v));
  return *v;
}

double TomlReader::number_or(std::string_view key, double fallback, Range r, std::string_view what) const {
  if (!t_->contains(key)) { used_.insert(std::string(key)); return fallback; }
  return number(key, r, what);
}

int TomlReader::integer(std::string_view key, int lo, int hi, std::string_view what) const {
  const toml::node* n = get(key);
  const std::string expect = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (" +
                             std::string(what) + ")";
  if (!n) fail(key, "missing required key: expected " + expect);
  auto v = n->value_exact<int64_t>();
  if (!v) fail(key, "expected " + expect + ", got " + type_name(*n));
  if (*v < lo || *v > hi) fail(key, "expected " + expect + ", got " + std::to_string(*v));
  return static_cast<int>(*v);
}

int TomlReader::integer_or(std::string_view key, int fallback, int lo, int hi, std::string_view what) const {
  if (!t_->contains(key)) { used_.insert(std::string(key)); return fallback; }
  return integer(key, lo, hi, what);
}

bool TomlReader::boolean_or(std::string_view key, bool fallback) const {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto v = n->value_exact<bool>();
  if (!v) fail(key, "expected a boolean (true/false), got " + type_name(*n));
  return *v;
}

std::string TomlReader::string(std::string_view key, std::string_view what) const {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key: expected a string (" + std::string(what) + ")");
  auto v = n->value_exact<std::string>();
  if (!v) fail(key, "expected a string (" + std::string(what) + "), got " + type_name(*n));
  return *v;
}

std::string TomlReader::string_or(std::string_view key, std::string fallback, std::string_view what) const {
  if (!t_->contains(key)) { used_.insert(std::string(key)); return fallback; }
  return string(key, what);
}

static std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ("\"" + v[i] + "\"");
  return s;
}

std::string TomlReader::choice(std::string_view key, const std::vector<std::string>& choices) const {
  const std::string v = string(key, "one of " + join(choices));
  for (const auto& c : choices)
    if (c == v) return v;
  fail(key, "unknown value \"" + v + "\": valid choices are " + join(choices));
}

std::string TomlReader::choice_or(std::string_view key, std::string fallback,
                                  const std::vector<std::string>& choices) const {
  if (!t_->contains(key)) { used_.insert(std::string(key)); return fallback; }
  return choice(key, choices);
}

std::vector<double> TomlReader::numbers(std::string_view key, std::string_view what) const {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required key: expected an array of numbers (" + std::string(what) + ")");
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of numbers (" + std::string(what) + "), got " + type_name(*n));
  std::vector<double> out;
  for (const auto& e : *a) {
    auto v = as_number(e);
    if (!v || !std::isfinite(*v))
      fail(key, "expected an array of numbers (" + std::string(what) + "), element " +
                    std::to_string(out.size() + 1) + " is " + type_name(e));
    out.push_back(*v);
  }
  return out;
}

std::vector<std::string> TomlReader::strings(std::string_view key, const std::vector<std::string>& choices) const {
  const toml::node* n = get(key);
  const std::string expect = "an array of strings, each one of " + join(choices);
  if (!n) fail(key, "missing required key: expected " + expect);
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected " + expect + ", got " + type_name(*n));
  std::vector<std::string> out;
  for (const auto& e : *a) {
    auto v = e.value_exact<std::string>();
    if (!v || std::find(choices.begin(), choices.end(), *v) == choices.end())
      fail(key, "expected " + expect + ", element " + std::to_string(out.size() + 1) + " is not");
    out.push_back(*v);
  }
  return out;
}

Vec2 TomlReader::pair(std::string_view key, std::string_view what) const {
  const auto v = numbers(key, what);
  if (v.size() != 2)
    fail(key, "expected [x, y] (" + std::string(what) + "), got " + std::to_string(v.size()) + " numbers");
  return {v[0], v[1]};
}

std::vector<Vec2> TomlReader::points(std::string_view key, std::string_view what) const {
  const toml::node* n = get(key);
  const std::string expect = "an array of [x, y] points (" + std::string(what) + ")";
  if (!n) fail(key, "missing required key: expected " + expect);
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected " + expect + ", got " + type_name(*n));
  std::vector<Vec2> out;
  for (const auto& e : *a) {
    const toml::array* p = e.as_array();
    std::optional<double> x, y;
    if (p && p->size() == 2) { x = as_number((*p)[0]); y = as_number((*p)[1]); }
    if (!x || !y)
      fail(key, "expected " + expect + ", point " + std::to_string(out.size() + 1) + " is not [x, y]");
    out.push_back({*x, *y});
  }
  return out;
}

TomlReader TomlReader::table(std::string_view key) const {
  const toml::node* n = get(key);
  if (!n) fail(key, "missing required table [" + full_key(key) + "]");
  const toml::table* t = n->as_table();
  if (!t) fail(key, "expected a table, got " + type_name(*n));
  return TomlReader(*t, file_, full_key(key));
}

std::optional<TomlReader> TomlReader::table_opt(std::string_view key) const {
  if (!t_->contains(key)) { used_.insert(std::string(key)); return std::nullopt; }
  return table(key);
}

std::vector<TomlReader> TomlReader::tables(std::string_view key) const {
  const toml::node* n = get(key);
  std::vector<TomlReader> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of tables [[" + full_key(key) + "]], got " + type_name(*n));
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    if (!t) fail(key, "expected an array of tables [[" + full_key(key) + "]]");
    out.emplace_back(*t, file_, full_key(key) + "[" + std::to_string(i + 1) + "]");
  }
  return out;
}

void TomlReader::finish() const {
  for (const auto& [k, v] : *t_) {
    if (used_.count(k.str())) continue;
    std::string valid;
    for (const auto& u : used_) valid += (valid.empty() ? "" : ", ") + u;
    std::ostringstream os;
    os << file_;
    if (k.source().begin.line) os << ':' << k.source().begin.line;
    os << ": " << full_key(k.str()) << ": unknown key; valid keys here are: " << valid;
    throw InputError(os.str());
  }
}

}  // namespace egm
