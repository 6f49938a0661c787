// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The CAHV-family text format (include/vo/io/cahv_file.h, docs/cahv.md). The
// key set and the CAHVORE linearity conventions follow what mrcal
// (cahvor.py: `Model = CAHVORE3,L = general`) and Vision Workbench
// (CAHVOREModel: `T = 1|2|3`, `P = L`) read and write.
#include "vo/io/cahv_file.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "io/io_util.h"

namespace vo {
namespace {
using io_internal::ParseNumbers;
using io_internal::Trim;

struct Entry {
  int line = 0;
  std::vector<double> numbers;  // numeric keys
  std::string text;             // Model
};

const char* const kVectorKeys[] = {"C", "A", "H", "V", "O", "R", "E"};

bool IsKnownKey(const std::string& k) {
  for (const char* v : kVectorKeys) {
    if (k == v) return true;
  }
  return k == "Dimensions" || k == "T" || k == "P" || k == "Model";
}

bool IsKeyText(const std::string& k) {
  if (k.empty() || !std::isalpha(static_cast<unsigned char>(k[0]))) return false;
  for (char c : k) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != ' ') return false;
  }
  return true;
}

std::string At(const std::string& name, int line) { return name + ":" + std::to_string(line); }

// Lines of `text` split on '\n' (a final line without '\n' counts).
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) {
      if (start < text.size()) lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return lines;
}

// Pass 1: the known keys with their line and values.
Status CollectEntries(const std::string& text, const std::string& name,
                      std::map<std::string, Entry>* entries, int* last_line) {
  const std::vector<std::string> lines = Lines(text);
  bool in_block = false;  // after an ignored "Key =" with no value
  *last_line = static_cast<int>(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int n = static_cast<int>(i) + 1;
    const std::string t = Trim(lines[i]);
    if (t.find('\0') != std::string::npos) return InvalidArgumentError(At(name, n) + ": NUL byte");
    if (t.empty()) {
      in_block = false;
      continue;
    }
    if (t[0] == '#') continue;
    const std::size_t eq = t.find('=');
    if (eq == std::string::npos) {
      std::vector<double> v;
      if (in_block && ParseNumbers(t, At(name, n), &v).ok()) continue;
      return InvalidArgumentError(At(name, n) + ": expected 'Key = values', got '" +
                                  t.substr(0, 40) + "'");
    }
    const std::string key = Trim(t.substr(0, eq));
    const std::string value = Trim(t.substr(eq + 1));
    if (!IsKeyText(key)) {
      return InvalidArgumentError(At(name, n) + ": '" + key.substr(0, 40) +
                                  "' is not a key (letters, digits, '_' and blanks)");
    }
    in_block = false;
    if (!IsKnownKey(key)) {
      in_block = value.empty();
      continue;
    }
    if (entries->count(key)) {
      return InvalidArgumentError(At(name, n) + ": " + key + " given twice (first on line " +
                                  std::to_string((*entries)[key].line) + ")");
    }
    if (value.empty()) return InvalidArgumentError(At(name, n) + ": " + key + " has no value");
    Entry e;
    e.line = n;
    if (key == "Model") {
      e.text = value;
    } else {
      VO_RETURN_IF_ERROR(ParseNumbers(value, At(name, n) + ": " + key, &e.numbers));
      const std::size_t want = key == "Dimensions" ? 2 : (key == "T" || key == "P") ? 1 : 3;
      if (e.numbers.size() != want) {
        return InvalidArgumentError(At(name, n) + ": " + key + " has " +
                                    std::to_string(e.numbers.size()) + " numbers, expected " +
                                    std::to_string(want));
      }
    }
    (*entries)[key] = e;
  }
  return OkStatus();
}

bool IsWholeNumber(double v, double lo, double hi) {
  return v == std::floor(v) && v >= lo && v <= hi;
}

Eigen::Vector3d Vec3(const Entry& e) { return {e.numbers[0], e.numbers[1], e.numbers[2]}; }

// mrcal's "CAHVORE3,0.34 = general" (also CAHVORE1 / CAHVORE2 without a
// number): true and the linearity when the Model text has that form.
bool LinearityFromModelText(const std::string& text, double* linearity, std::string* error) {
  if (text.rfind("CAHVORE", 0) != 0 || text.size() < 8) return false;
  const char t = text[7];
  if (t == '1') {
    *linearity = 1.0;
    return true;
  }
  if (t == '2') {
    *linearity = 0.0;
    return true;
  }
  if (t != '3') return false;
  std::string rest = text.substr(8);
  const std::size_t eq = rest.find('=');
  if (eq != std::string::npos) rest = rest.substr(0, eq);
  rest = Trim(rest);
  if (rest.empty() || rest[0] != ',') {
    *error = "Model CAHVORE3 needs its linearity: 'CAHVORE3,L = general'";
    return true;
  }
  rest = Trim(rest.substr(1));
  char* end = nullptr;
  const double v = std::strtod(rest.c_str(), &end);
  if (rest.empty() || *end != '\0' || !std::isfinite(v)) {
    *error = "Model CAHVORE3 linearity '" + rest.substr(0, 20) + "' is not a number";
    return true;
  }
  *linearity = v;
  return true;
}

// The CAHVORE linearity from T/P (Vision Workbench) or Model (mrcal).
Status ReadLinearity(const std::map<std::string, Entry>& e, const std::string& name,
                     int last_line, double* linearity) {
  const auto t = e.find("T"), p = e.find("P"), model = e.find("Model");
  if (t != e.end()) {
    const double type = t->second.numbers[0];
    const std::string where = At(name, t->second.line);
    if (!IsWholeNumber(type, 1, 3)) {
      return InvalidArgumentError(where + ": T = " + std::to_string(type) +
                                  " is not a CAHVORE type (1 perspective, 2 fisheye, 3 general)");
    }
    if (type == 3 && p == e.end()) return InvalidArgumentError(where + ": T = 3 (general) needs P = L");
    const double implied = type == 1 ? 1.0 : 0.0;
    if (type != 3 && p != e.end() && p->second.numbers[0] != implied) {
      return InvalidArgumentError(At(name, p->second.line) + ": P = " +
                                  std::to_string(p->second.numbers[0]) + " contradicts T = " +
                                  std::to_string(static_cast<int>(type)));
    }
    *linearity = type == 3 ? p->second.numbers[0] : implied;
    return OkStatus();
  }
  if (p != e.end()) {
    return InvalidArgumentError(At(name, p->second.line) + ": P without T (give T = 3 for a general linearity)");
  }
  if (model != e.end()) {
    std::string error;
    if (LinearityFromModelText(model->second.text, linearity, &error)) {
      if (!error.empty()) return InvalidArgumentError(At(name, model->second.line) + ": " + error);
      return OkStatus();
    }
  }
  return InvalidArgumentError(At(name, e.at("E").line) +
                              ": E (CAHVORE) without a linearity: give 'T = 1|2|3' (and 'P = L' "
                              "for 3) or 'Model = CAHVORE3,L = general'");
}

// Validate() with the line of the key its message names ("<which>.A = ...").
Status ValidateWithLine(const CahvFamilyModel& m, const std::map<std::string, Entry>& e,
                        const std::string& name, int last_line) {
  const Status s = m.Validate("@");
  if (s.ok()) return s;
  std::string msg = s.message();
  int line = last_line;
  std::string field;
  if (msg.rfind("@.", 0) == 0) {
    const std::size_t sp = msg.find_first_of(" .", 2);
    field = msg.substr(2, sp == std::string::npos ? std::string::npos : sp - 2);
    msg = msg.substr(2);
  } else if (msg.rfind("@: ", 0) == 0) {
    msg = msg.substr(3);
  }
  if (field == "linearity") field = e.count("T") ? "T" : "Model";
  const auto it = e.find(field);
  if (it != e.end()) line = it->second.line;
  return InvalidArgumentError(At(name, line) + ": " + msg);
}

}  // namespace

StatusOr<CahvFamilyModel> ParseCahvModel(const std::string& text, const std::string& name) {
  std::map<std::string, Entry> e;
  int last_line = 0;
  VO_RETURN_IF_ERROR(CollectEntries(text, name, &e, &last_line));
  for (const char* k : {"C", "A", "H", "V"}) {
    if (!e.count(k)) {
      return InvalidArgumentError(At(name, last_line) + ": end of file without '" + std::string(k) +
                                  " = x y z' (C, A, H and V are required)");
    }
  }
  CahvModel cahv;
  cahv.C = Vec3(e["C"]);
  cahv.A = Vec3(e["A"]);
  cahv.H = Vec3(e["H"]);
  cahv.V = Vec3(e["V"]);
  if (e.count("Dimensions")) {
    const Entry& d = e["Dimensions"];
    if (!IsWholeNumber(d.numbers[0], 1, 1e5) || !IsWholeNumber(d.numbers[1], 1, 1e5)) {
      return InvalidArgumentError(At(name, d.line) +
                                  ": Dimensions must be two whole numbers in [1, 100000] "
                                  "(width height)");
    }
    cahv.width = static_cast<int>(d.numbers[0]);
    cahv.height = static_cast<int>(d.numbers[1]);
  }
  const bool has_o = e.count("O"), has_r = e.count("R"), has_e = e.count("E");
  CahvFamilyModel out;
  if (has_e) {
    if (!has_o || !has_r) {
      return InvalidArgumentError(At(name, e["E"].line) + ": E (CAHVORE) needs O and R too");
    }
    CahvoreModel m;
    m.cahv = cahv;
    m.O = Vec3(e["O"]);
    m.R = Vec3(e["R"]);
    m.E = Vec3(e["E"]);
    VO_RETURN_IF_ERROR(ReadLinearity(e, name, last_line, &m.linearity));
    out.model = m;
  } else {
    for (const char* k : {"T", "P"}) {
      if (e.count(k)) {
        return InvalidArgumentError(At(name, e[k].line) + ": " + k +
                                    " (CAHVORE linearity) without E");
      }
    }
    if (has_r) {
      if (!has_o) return InvalidArgumentError(At(name, e["R"].line) + ": R (CAHVOR) needs O too");
      CahvorModel m;
      m.cahv = cahv;
      m.O = Vec3(e["O"]);
      m.R = Vec3(e["R"]);
      out.model = m;
    } else {
      if (has_o) return InvalidArgumentError(At(name, e["O"].line) + ": O without R (CAHVOR needs both)");
      out.model = cahv;
    }
  }
  VO_RETURN_IF_ERROR(ValidateWithLine(out, e, name, last_line));
  return out;
}

StatusOr<CahvFamilyModel> ReadCahvModelFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open camera model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return DataLossError(path + ": read failed");
  return ParseCahvModel(ss.str(), path);
}

Status WriteCahvModelFile(const std::string& path, const CahvFamilyModel& model) {
  VO_RETURN_IF_ERROR(model.Validate(path));
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return NotFoundError(path + ": cannot open for writing");
  auto vec = [f](const char* key, const Eigen::Vector3d& v) {
    std::fprintf(f, "%s = %.17g %.17g %.17g\n", key, v.x(), v.y(), v.z());
  };
  const CahvModel& c = model.cahv();
  const CahvKind kind = model.kind();
  std::fprintf(f, "# %s camera model written by vo\n", CahvKindName(kind));
  if (kind == CahvKind::kCahvore) {
    std::fprintf(f, "Model = CAHVORE3,%.17g = general\n", std::get<CahvoreModel>(model.model).linearity);
  }
  if (c.width > 0 && c.height > 0) std::fprintf(f, "Dimensions = %d %d\n", c.width, c.height);
  vec("C", c.C);
  vec("A", c.A);
  vec("H", c.H);
  vec("V", c.V);
  if (const auto* m = std::get_if<CahvorModel>(&model.model)) {
    vec("O", m->O);
    vec("R", m->R);
  }
  if (const auto* m = std::get_if<CahvoreModel>(&model.model)) {
    vec("O", m->O);
    vec("R", m->R);
    vec("E", m->E);
    std::fprintf(f, "T = 3\nP = %.17g\n", m->linearity);
  }
  if (std::fclose(f) != 0) return DataLossError(path + ": write failed");
  return OkStatus();
}

}  // namespace vo
