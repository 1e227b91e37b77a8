#pragma once
// Strict reading of TOML input files (designs, studies): every key must be
// known, typed and in range; each failure is an InputError whose one-line
// message names the file, the line, the full key and what was expected.
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "egm/input_error.hpp"
#include "egm/names.hpp"
#include "egm/types.hpp"

namespace egm {

// Numeric range for a key; the text says what is expected in words.
struct Range {
  double lo = -1e300, hi = 1e300;
  bool lo_open = false, hi_open = false;
  static Range positive() { return {0, 1e300, true, false}; }
  static Range non_negative() { return {0, 1e300, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  bool contains(double v) const;
  std::string describe() const;
};

// Parse a whole file; throws InputError (with line) on a syntax error or a
// file that cannot be read.
toml::table parse_toml_file(const std::string& path);
// Same from the file's text (path names it in messages); parse_toml_file reads
// the file (at most kMaxInputFileBytes, egm/text_input.hpp) and calls this.
toml::table parse_toml_text(std::string_view text, const std::string& path);

class TomlReader {
 public:
  // prefix: dotted path of this table in the file ("" for the root).
  TomlReader(const toml::table& t, std::string file, std::string prefix);

  double number(std::string_view key, Range r, std::string_view what) const;
  double number_or(std::string_view key, double fallback, Range r, std::string_view what) const;
  int integer(std::string_view key, int lo, int hi, std::string_view what) const;
  int integer_or(std::string_view key, int fallback, int lo, int hi, std::string_view what) const;
  bool boolean_or(std::string_view key, bool fallback) const;
  std::string string(std::string_view key, std::string_view what) const;
  std::string string_or(std::string_view key, std::string fallback, std::string_view what) const;
  // A string that must be one of choices.
  std::string choice(std::string_view key, const std::vector<std::string>& choices) const;
  std::string choice_or(std::string_view key, std::string fallback,
                        const std::vector<std::string>& choices) const;
  // The same for an enum, by its name table (egm/names.hpp).
  template <class E, std::size_t N>
  E choice_of(std::string_view key, const std::array<Named<E>, N>& table) const {
    return *from_name(table, choice(key, names(table)));
  }
  template <class E, std::size_t N>
  E choice_or_of(std::string_view key, E fallback, const std::array<Named<E>, N>& table) const {
    return *from_name(table, choice_or(key, std::string(name_of(table, fallback)), names(table)));
  }
  Vec2 pair(std::string_view key, std::string_view what) const;            // [x, y]
  std::vector<Vec2> points(std::string_view key, std::string_view what) const;  // [[x,y], ...]
  std::vector<double> numbers(std::string_view key, std::string_view what) const;  // [a, b, ...]
  // ["a", "b"], each one of choices
  std::vector<std::string> strings(std::string_view key, const std::vector<std::string>& choices) const;
  bool has(std::string_view key) const;

  TomlReader table(std::string_view key) const;
  std::optional<TomlReader> table_opt(std::string_view key) const;
  std::vector<TomlReader> tables(std::string_view key) const;  // array of tables, may be empty

  // Throws on any key of this table that no accessor asked for.
  void finish() const;

  // "file:line: prefix.key: msg" as an InputError.
  [[noreturn]] void fail(std::string_view key, const std::string& msg) const;
  std::string where(std::string_view key) const;  // "file:line: prefix.key"
  std::string full_key(std::string_view key) const;
  const std::string& file() const { return file_; }

 private:
  const toml::node* get(std::string_view key) const;
  const toml::table* t_;
  std::string file_, prefix_;
  mutable std::set<std::string, std::less<>> used_;
};

}  // namespace egm
