// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/config.h"

#include <cmath>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace vo {

ConfigNode::ConfigNode(std::shared_ptr<cv::FileStorage> storage, cv::FileNode node,
                       std::string file, std::string path)
    : storage_(std::move(storage)), node_(node), file_(std::move(file)),
      path_(std::move(path)) {}

namespace {

StatusOr<ConfigNode> OpenStorage(const std::string& source, int flags,
                                 const std::string& name, int added_lines) {
  auto storage = std::make_shared<cv::FileStorage>();
  try {
    if (!storage->open(source, flags)) {
      return InvalidArgumentError(name + ": cannot be parsed as YAML");
    }
  } catch (const cv::Exception& e) {
    // OpenCV's parser puts "(<line>): <what>" into the function field; report
    // the line of the user's file (we may have prepended a YAML directive).
    std::string where = e.func;
    std::string message = e.err;
    if (where.size() > 2 && where[0] == '(') {
      const auto close = where.find("): ");
      if (close != std::string::npos) {
        const int line = std::atoi(where.substr(1, close - 1).c_str()) - added_lines;
        return InvalidArgumentError(name + ":" + std::to_string(line) +
                                    ": YAML syntax error: " + where.substr(close + 3));
      }
    }
    return InvalidArgumentError(name + ": YAML syntax error: " + message + " " + where);
  } catch (const std::exception& e) {
    // cv::FileStorage can also throw standard exceptions on malformed input
    // (std::length_error for an empty flow-map key, found by fuzzing).
    return InvalidArgumentError(name + ": YAML syntax error: the parser failed (" + e.what() +
                                "); look for an empty key or an unbalanced bracket");
  }
  cv::FileNode root = storage->root();
  return ConfigNode(storage, root, name, "");
}

}  // namespace

StatusOr<ConfigNode> ConfigNode::LoadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": config file not found or unreadable");
  std::stringstream ss;
  ss << in.rdbuf();
  return LoadString(ss.str(), path);
}

namespace {

// cv::FileStorage (OpenCV 4.6) loops forever on some malformed documents
// found by fuzzing (fuzz/corpus/fuzz_config: an indented first line followed
// by a "-" line; a "..." document-end marker followed by more text; a
// top-level flow map or a tag ('!') followed by more text). vo configs are one block-style
// YAML map whose keys start at column 0, so such inputs are refused here,
// with the line, before OpenCV sees them.
Status PreflightYaml(const std::string& text, const std::string& name) {
  std::size_t pos = 0;
  int line_no = 0;
  bool header_done = false;
  bool seen_content = false;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string line = text.substr(pos, end - pos);
    ++line_no;
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    const bool blank = first == std::string::npos || line[first] == '#';
    if (!header_done && line_no == 1 && line.rfind("%YAML", 0) == 0) continue;
    if (!header_done && line_no == 2 && line.rfind("---", 0) == 0) {
      header_done = true;
      continue;
    }
    header_done = true;
    if (blank) {
      if (end == text.size()) break;
      continue;
    }
    const std::string trimmed = line.substr(first);
    if (trimmed.rfind("...", 0) == 0 || trimmed.rfind("---", 0) == 0 || trimmed[0] == '%') {
      return InvalidArgumentError(name + ":" + std::to_string(line_no) +
                                  ": YAML document markers and directives are not supported "
                                  "(a config is a single map)");
    }
    if (!seen_content) {
      seen_content = true;
      // The first line must be "key: …" with a plain or quoted key at column 0
      // (fuzzing found hangs for first lines starting with '-', '{', '[', '!'
      // and indentation).
      const unsigned char c0 = static_cast<unsigned char>(trimmed[0]);
      const bool key_start = std::isalnum(c0) || c0 == '_' || c0 == '"' || c0 == '\'';
      if (first != 0 || !key_start || trimmed.find(':') == std::string::npos) {
        return InvalidArgumentError(name + ":" + std::to_string(line_no) +
                                    ": the first line of a config must be 'key: value' with the key "
                                    "at column 0 (the top level is a block map)");
      }
    }
    if (end == text.size()) break;
  }
  return OkStatus();
}

}  // namespace

StatusOr<ConfigNode> ConfigNode::LoadString(const std::string& yaml,
                                            const std::string& name) {
  VO_RETURN_IF_ERROR(PreflightYaml(yaml, name));
  std::string text = yaml;
  int added = 0;
  // cv::FileStorage wants the "%YAML:1.0" directive; accept plain YAML too.
  if (text.rfind("%YAML", 0) != 0) {
    text = "%YAML:1.0\n---\n" + text;
    added = 2;
  }
  return OpenStorage(text, cv::FileStorage::READ | cv::FileStorage::MEMORY, name, added);
}

bool ConfigNode::empty() const { return node_.empty() || node_.isNone(); }
bool ConfigNode::IsMap() const { return !empty() && node_.isMap(); }
bool ConfigNode::IsSeq() const { return !empty() && node_.isSeq(); }
bool ConfigNode::IsString() const { return !empty() && node_.isString(); }

bool ConfigNode::Has(const std::string& key) const {
  if (!IsMap()) return false;
  cv::FileNode child = node_[key];
  return !child.empty() && !child.isNone();
}

ConfigNode ConfigNode::operator[](const std::string& key) const {
  std::string child_path = path_.empty() ? key : path_ + "." + key;
  if (!IsMap()) return ConfigNode(storage_, cv::FileNode(), file_, child_path);
  return ConfigNode(storage_, node_[key], file_, child_path);
}

ConfigNode ConfigNode::at(int i) const {
  std::string child_path = path_ + "[" + std::to_string(i) + "]";
  if (!IsSeq() || i < 0 || i >= size()) {
    return ConfigNode(storage_, cv::FileNode(), file_, child_path);
  }
  return ConfigNode(storage_, node_[i], file_, child_path);
}

int ConfigNode::size() const { return IsSeq() ? static_cast<int>(node_.size()) : 0; }

std::vector<std::string> ConfigNode::Keys() const {
  if (!IsMap()) return {};
  return node_.keys();
}

std::string ConfigNode::Where(const std::string& key) const {
  std::string p = path_;
  if (!key.empty()) p = p.empty() ? key : p + "." + key;
  if (p.empty()) return file_;
  return file_ + ": " + p;
}

namespace {

const char* TypeName(const cv::FileNode& n) {
  if (n.isInt()) return "an integer";
  if (n.isReal()) return "a real number";
  if (n.isString()) return "a string";
  if (n.isSeq()) return "a sequence";
  if (n.isMap()) return "a map";
  return "an unknown type";
}

Status WrongType(const ConfigNode& parent, const std::string& key,
                 const cv::FileNode& n, const char* expected) {
  return InvalidArgumentError(parent.Where(key) + ": expected " + expected + ", got " +
                              TypeName(n));
}

template <typename T, typename One>
Status GetSeq(const ConfigNode& self, const std::string& key, std::vector<T>* value,
              One one) {
  if (!self.Has(key)) return OkStatus();
  cv::FileNode n = self.raw()[key];
  if (!n.isSeq()) return WrongType(self, key, n, "a sequence");
  std::vector<T> out;
  for (int i = 0; i < static_cast<int>(n.size()); ++i) {
    T v{};
    VO_RETURN_IF_ERROR(one(n[i], &v, key + "[" + std::to_string(i) + "]"));
    out.push_back(v);
  }
  *value = std::move(out);
  return OkStatus();
}

}  // namespace

Status ConfigNode::Get(const std::string& key, int* value) const {
  if (!Has(key)) return OkStatus();
  cv::FileNode n = node_[key];
  if (!n.isInt()) return WrongType(*this, key, n, "an integer");
  *value = static_cast<int>(n);
  return OkStatus();
}

Status ConfigNode::Get(const std::string& key, double* value) const {
  if (!Has(key)) return OkStatus();
  cv::FileNode n = node_[key];
  if (!n.isInt() && !n.isReal()) return WrongType(*this, key, n, "a number");
  double v = static_cast<double>(n);
  if (!std::isfinite(v)) {
    return InvalidArgumentError(Where(key) + ": expected a finite number");
  }
  *value = v;
  return OkStatus();
}

Status ConfigNode::Get(const std::string& key, float* value) const {
  double v = *value;
  VO_RETURN_IF_ERROR(Get(key, &v));
  *value = static_cast<float>(v);
  return OkStatus();
}

Status ConfigNode::Get(const std::string& key, bool* value) const {
  if (!Has(key)) return OkStatus();
  cv::FileNode n = node_[key];
  if (n.isInt()) {
    int v = static_cast<int>(n);
    if (v != 0 && v != 1) {
      return InvalidArgumentError(Where(key) + ": expected a boolean (true/false or 0/1), got " +
                                  std::to_string(v));
    }
    *value = v == 1;
    return OkStatus();
  }
  if (n.isString()) {
    std::string s = static_cast<std::string>(n);
    if (s == "true" || s == "True" || s == "TRUE") { *value = true; return OkStatus(); }
    if (s == "false" || s == "False" || s == "FALSE") { *value = false; return OkStatus(); }
    return InvalidArgumentError(Where(key) + ": expected a boolean (true/false), got \"" + s +
                                "\"");
  }
  return WrongType(*this, key, n, "a boolean");
}

Status ConfigNode::Get(const std::string& key, std::string* value) const {
  if (!Has(key)) return OkStatus();
  cv::FileNode n = node_[key];
  if (!n.isString()) return WrongType(*this, key, n, "a string");
  *value = static_cast<std::string>(n);
  return OkStatus();
}

Status ConfigNode::AsString(std::string* value) const {
  if (!IsString()) {
    return InvalidArgumentError(Where() + ": expected a string, got " + TypeName(node_));
  }
  *value = static_cast<std::string>(node_);
  return OkStatus();
}

Status ConfigNode::Get(const std::string& key, std::vector<int>* value) const {
  return GetSeq<int>(*this, key, value,
                     [this](const cv::FileNode& n, int* v, const std::string& k) {
                       if (!n.isInt()) return WrongType(*this, k, n, "an integer");
                       *v = static_cast<int>(n);
                       return OkStatus();
                     });
}

Status ConfigNode::Get(const std::string& key, std::vector<double>* value) const {
  return GetSeq<double>(*this, key, value,
                        [this](const cv::FileNode& n, double* v, const std::string& k) {
                          if (!n.isInt() && !n.isReal()) return WrongType(*this, k, n, "a number");
                          *v = static_cast<double>(n);
                          if (!std::isfinite(*v)) {
                            return InvalidArgumentError(Where(k) + ": expected a finite number");
                          }
                          return OkStatus();
                        });
}

Status ConfigNode::Get(const std::string& key, std::vector<std::string>* value) const {
  return GetSeq<std::string>(*this, key, value,
                             [this](const cv::FileNode& n, std::string* v, const std::string& k) {
                               if (!n.isString()) return WrongType(*this, k, n, "a string");
                               *v = static_cast<std::string>(n);
                               return OkStatus();
                             });
}

Status OptionsReader::Finish() const {
  VO_RETURN_IF_ERROR(status_);
  for (const std::string& key : node_.Keys()) {
    bool found = false;
    for (const std::string& k : known_) found = found || k == key;
    if (!found) {
      std::string names;
      for (const std::string& k : known_) names += (names.empty() ? "" : ", ") + k;
      return InvalidArgumentError(node_.Where(key) + ": unknown key '" + key +
                                  "' (known keys: " + (names.empty() ? "none" : names) + ")");
    }
  }
  return OkStatus();
}

void OptionsWriter::operator()(const char* key, const std::vector<int>& v) {
  *fs_ << key << "[:";
  for (int x : v) *fs_ << x;
  *fs_ << "]";
}
void OptionsWriter::operator()(const char* key, const std::vector<double>& v) {
  *fs_ << key << "[:";
  for (double x : v) *fs_ << x;
  *fs_ << "]";
}
void OptionsWriter::operator()(const char* key, const std::vector<std::string>& v) {
  *fs_ << key << "[";
  for (const std::string& x : v) *fs_ << x;
  *fs_ << "]";
}

namespace internal {
Status ViolatedConstraint(const std::string& field, const std::string& value,
                          const std::string& rule) {
  return InvalidArgumentError(field + " = " + value + ". Violated constraint: " + rule);
}
}  // namespace internal

}  // namespace vo
