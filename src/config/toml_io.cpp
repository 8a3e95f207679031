// The configuration in and out of TOML, through toml++ (Debian's libtomlplusplus-dev,
// header-only here: the board needs no runtime library for it).
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <toml++/toml.h>

#include "config/schema.hpp"
#include "core/error.hpp"

namespace sh::config {
namespace {

constexpr std::size_t kMaxFileBytes = 64 * 1024;

std::string where(const toml::source_region& at) {
  return (at.path ? *at.path : std::string("?")) + ":" + std::to_string(at.begin.line) + ":" +
         std::to_string(at.begin.column);
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

[[noreturn]] void wrong_type(std::string_view key, const char* expected, const toml::node& node) {
  fail(where(node.source()), key, std::string("expected ") + expected + ", got " + type_name(node));
}

std::int64_t value_of(const IntKey& key, const toml::node& node) {
  if (const auto* v = node.as_integer()) return v->get();
  wrong_type(key.name, "an integer", node);
}

double value_of(const NumberKey& key, const toml::node& node) {
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
  wrong_type(key.name, "a number", node);
}

std::string text_of(std::string_view key, const toml::node& node) {
  if (const auto* v = node.as_string()) return v->get();
  wrong_type(key, "a string", node);
}
std::string value_of(const ChoiceKey& key, const toml::node& node) {
  return text_of(key.name, node);
}
std::string value_of(const TextKey& key, const toml::node& node) {
  return text_of(key.name, node);
}

bool value_of(const FlagKey& key, const toml::node& node) {
  if (const auto* v = node.as_boolean()) return v->get();
  wrong_type(key.name, "true or false", node);
}

std::vector<std::string> value_of(const ListKey& key, const toml::node& node) {
  const toml::array* items = node.as_array();
  if (!items) wrong_type(key.name, "an array of strings", node);
  std::vector<std::string> list;
  for (const toml::node& item : *items)
    list.push_back(text_of(std::string(key.name) + "[" + std::to_string(list.size()) + "]", item));
  return list;
}

std::vector<std::int64_t> value_of(const IntListKey& key, const toml::node& node) {
  const toml::array* items = node.as_array();
  if (!items) wrong_type(key.name, "an array of integers", node);
  std::vector<std::int64_t> list;
  for (const toml::node& item : *items) {
    const auto* v = item.as_integer();
    if (!v) wrong_type(std::string(key.name) + "[" + std::to_string(list.size()) + "]", "an integer", item);
    list.push_back(v->get());
  }
  return list;
}

// toml++ 3.3 (Debian 12's) has undefined behaviour when it asks whether some non-ASCII
// characters are whitespace (its issue #190: a hole in a generated table). It asks about
// a character outside strings and comments, and after a backslash in a basic string. So
// a copy with every non-ASCII byte masked by '?' is parsed first: that fails wherever
// such a character stands outside a string or comment. A backslash before one (across
// whitespace) is refused outright.
constexpr char kMask = '?';
constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";  // toml++ skips it

bool is_non_ascii(char c) {
  return static_cast<unsigned char>(c) >= 0x80;
}

std::string masked(std::string_view text) {
  std::string copy(text);
  const std::size_t start = text.starts_with(kByteOrderMark) ? kByteOrderMark.size() : 0;
  std::replace_if(copy.begin() + static_cast<std::ptrdiff_t>(start), copy.end(), is_non_ascii, kMask);
  return copy;
}

// "SOURCE:LINE:COLUMN" of a byte of `text`.
std::string where(std::string_view text, std::size_t at, const std::string& source) {
  const std::size_t line_start = text.rfind('\n', at);
  const std::size_t column = at - (line_start == std::string_view::npos ? 0 : line_start + 1) + 1;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
  return source + ":" + std::to_string(line) + ":" + std::to_string(column);
}

void refuse_backslash_before_non_ascii(std::string_view text, const std::string& source) {
  for (std::size_t at = text.find('\\'); at != std::string_view::npos; at = text.find('\\', at + 1))
    if (const std::size_t next = text.find_first_not_of(" \t\r\n", at + 1);
        next < text.size() && is_non_ascii(text[next]))
      throw Error(where(text, next, source) + ": a non-ASCII character after a backslash (write it as \\uXXXX)");
}

// The byte of the masked `text` at toml++'s line and column (which count characters, here
// bytes).
std::size_t byte_at(std::string_view text, const toml::source_position& at) {
  std::size_t line_start = 0;
  for (std::size_t line = 1; line < at.line && line_start != std::string_view::npos; ++line) {
    line_start = text.find('\n', line_start);
    if (line_start != std::string_view::npos) ++line_start;
  }
  return line_start == std::string_view::npos ? text.size() : line_start + at.column - 1;
}

// toml++'s parse of `text`; its error, or a masked byte's, as an sh::Error.
toml::table parsed(std::string_view text, std::string_view original, const std::string& source) {
  try {
    return toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    const std::size_t at = byte_at(text, e.source().begin);
    if (at < original.size() && is_non_ascii(original[at]) && text[at] == kMask)
      throw Error(where(e.source()) + ": a non-ASCII character outside a string or comment");
    throw Error(where(e.source()) + ": TOML syntax error: " + std::string(e.description()));
  }
}

toml::table parsed_safely(std::string_view text, const std::string& source) {
  refuse_backslash_before_non_ascii(text, source);
  parsed(masked(text), text, source);
  return parsed(text, text, source);
}

void read_key(const std::string& key, const toml::key& name, const toml::node& node, Configured& into) {
  bool known = false;
  visit_keys(into.config, [&](const auto& spec, auto& field) {
    if (spec.name != key) return;
    known = true;
    const std::string at = where(node.source());
    field = value_of(spec, node);
    check(spec, field, at);
    into.origins[key] = at;
  });
  if (!known) fail(where(name.source()), key, "unknown key" + nearest_known(key, false));
}

void read_section(const toml::key& section, const toml::node& node, Configured& into) {
  const std::string name(section.str());
  const toml::table* table = node.as_table();
  if (!is_section(name))
    fail(where(section.source()), name, (table ? "unknown section" : "unknown key") + nearest_known(name, table));
  if (!table) fail(where(node.source()), name, "expected a table ([" + name + "]), got " + type_name(node));
  for (auto&& [key, value] : *table) read_key(name + "." + std::string(key.str()), key, value, into);
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": a folder, not a configuration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the configuration file: " + std::strerror(errno));
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes) throw Error(path + ": over 64 KiB, not a configuration file");
  return text;
}

std::string toml_text(std::int64_t v) {
  return std::to_string(v);
}
std::string toml_text(double v) {
  return number_text(v);
}
std::string toml_text(bool v) {
  return v ? "true" : "false";
}
// Always a basic string: toml++ 3.3's own printer writes a string holding a newline and
// ''' as a multi-line literal string, which does not read back.
std::string toml_text(const std::string& v) {
  std::string out = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') {
      out += {'\\', c};
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04X", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}
template <typename T>
std::string toml_text(const std::vector<T>& list) {
  std::string out;
  for (const T& item : list) out += (out.empty() ? "" : ", ") + toml_text(item);
  return "[" + out + "]";
}

}  // namespace

void apply_toml(std::string_view text, const std::string& source, Configured& into) {
  const toml::table root = parsed_safely(text, source);
  for (auto&& [section, node] : root) read_section(section, node, into);
}

void apply_file(const std::string& path, Configured& into) {
  apply_toml(read_file(path), path, into);
}

Configured compiled_defaults() {
  Configured c;
  apply_toml(board_defaults_toml(), "compiled-in defaults (board " + std::string(board_name()) + ")", c);
  return c;
}

std::string to_toml(const Config& c) {
  std::string out;
  std::string section;
  visit_keys(c, [&](const auto& key, const auto& value) {
    const std::size_t dot = key.name.find('.');
    if (key.name.substr(0, dot) != section) {
      section = key.name.substr(0, dot);
      out += (out.empty() ? "[" : "\n[") + section + "]\n";
    }
    out += std::string(key.name.substr(dot + 1)) + " = " + toml_text(value) + "\n";
  });
  return out;
}

}  // namespace sh::config
