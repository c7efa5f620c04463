#pragma once
// A small JSON reader (numbers, strings, arrays, objects, true/false/null): config.json and
// checkpoint configurations, and test fixtures.
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mini_json {

struct Value {
  enum class Kind { Null, Bool, Number, String, Array, Object } kind = Kind::Null;
  double number = 0;
  bool boolean = false;
  std::string string;
  std::vector<Value> array;
  std::map<std::string, Value> object;
  std::string key;  // the member name this value was read under (for error messages)

  const Value& operator[](const std::string& k) const {
    const auto it = object.find(k);
    if (it == object.end()) throw std::runtime_error("json: missing key " + k);
    return it->second;
  }
  const Value& operator[](std::size_t i) const { return array.at(i); }
  // The number; a string, array or object where a number belongs is an error naming the key.
  double num() const {
    if (kind != Kind::Number) throw std::runtime_error("json: key '" + key + "' is not a number");
    return number;
  }
  std::size_t size() const { return kind == Kind::Array ? array.size() : object.size(); }
};

class Parser {
 public:
  explicit Parser(std::string text) : s_(std::move(text)) {}
  Value parse() {
    Value v = value();
    ws();
    if (i_ != s_.size()) throw std::runtime_error("json: trailing characters");
    return v;
  }

 private:
  void ws() { while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_; }
  char peek() { ws(); return i_ < s_.size() ? s_[i_] : '\0'; }
  void expect(char c) {
    if (peek() != c) throw std::runtime_error(std::string("json: expected ") + c);
    ++i_;
  }
  // Nesting deeper than this is refused: recursion on "[[[[…" would overflow the stack.
  static constexpr int kMaxDepth = 64;
  struct Depth {
    explicit Depth(int& d) : d_(d) {
      if (++d_ > kMaxDepth) { --d_; throw std::runtime_error("json: nested deeper than 64 levels"); }
    }
    ~Depth() { --d_; }
    int& d_;
  };
  Value value() {
    const Depth depth(depth_);
    const char c = peek();
    Value v;
    if (c == '{') {
      v.kind = Value::Kind::Object;
      ++i_;
      if (peek() == '}') { ++i_; return v; }
      for (;;) {
        std::string k = str();
        expect(':');
        Value& member = v.object[k] = value();
        member.key = k;
        if (peek() == ',') { ++i_; continue; }
        expect('}');
        return v;
      }
    }
    if (c == '[') {
      v.kind = Value::Kind::Array;
      ++i_;
      if (peek() == ']') { ++i_; return v; }
      for (;;) {
        v.array.push_back(value());
        if (peek() == ',') { ++i_; continue; }
        expect(']');
        return v;
      }
    }
    if (c == '"') { v.kind = Value::Kind::String; v.string = str(); return v; }
    if (s_.compare(i_, 4, "true") == 0) { i_ += 4; v.kind = Value::Kind::Bool; v.boolean = true; return v; }
    if (s_.compare(i_, 5, "false") == 0) { i_ += 5; v.kind = Value::Kind::Bool; return v; }
    if (s_.compare(i_, 4, "null") == 0) { i_ += 4; return v; }
    char* end = nullptr;
    v.number = std::strtod(s_.c_str() + i_, &end);
    if (end == s_.c_str() + i_) throw std::runtime_error("json: bad value");
    i_ = static_cast<std::size_t>(end - s_.c_str());
    v.kind = Value::Kind::Number;
    return v;
  }
  std::string str() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        ++i_;
        if (i_ >= s_.size()) throw std::runtime_error("json: unterminated string");
        const char e = s_[i_];
        if (e == 'u') { utf8(out, hex4()); continue; }
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
        ++i_;
      } else {
        out += s_[i_++];
      }
    }
    if (i_ >= s_.size()) throw std::runtime_error("json: unterminated string");
    ++i_;
    return out;
  }
  // The four hex digits after "\\u" (i_ on the 'u'); leaves i_ after them.
  unsigned hex4() {
    if (i_ + 5 > s_.size()) throw std::runtime_error("json: truncated \\u escape");
    unsigned v = 0;
    for (std::size_t k = i_ + 1; k < i_ + 5; ++k) {
      const char c = s_[k];
      if (!std::isxdigit(static_cast<unsigned char>(c))) throw std::runtime_error("json: bad \\u escape");
      v = 16 * v + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(c)) ? c - '0' : std::tolower(c) - 'a' + 10);
    }
    i_ += 5;
    return v;
  }
  // A code point of the Basic Multilingual Plane as UTF-8 (surrogate pairs are not joined).
  static void utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xc0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3f));
    } else {
      out += static_cast<char>(0xe0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
      out += static_cast<char>(0x80 | (cp & 0x3f));
    }
  }
  std::string s_;
  std::size_t i_ = 0;
  int depth_ = 0;
};

inline Value read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return Parser(ss.str()).parse();
}

}  // namespace mini_json
