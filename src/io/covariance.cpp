// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/covariance.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <utility>

#include "vo/geometry/so3.h"

namespace vo {
namespace {

bool ParseDouble(const std::string& tok, double* v) {
  errno = 0;
  char* end = nullptr;
  *v = std::strtod(tok.c_str(), &end);
  return end != tok.c_str() && *end == '\0' && errno != ERANGE;
}

bool ParseIndex(const std::string& tok, std::int64_t* v) {
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(tok.c_str(), &end, 10);
  if (end == tok.c_str() || *end != '\0' || errno == ERANGE || x < 0) return false;
  *v = static_cast<std::int64_t>(x);
  return true;
}

}  // namespace

std::string FormatCovarianceLine(std::int64_t index, const Matrix6d& covariance) {
  std::string line = std::to_string(index);
  char buf[32];
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      std::snprintf(buf, sizeof(buf), " %.9g", covariance(r, c));
      line += buf;
    }
  }
  line += '\n';
  return line;
}

CovarianceWriter::CovarianceWriter(std::FILE* motion, std::FILE* world, std::string motion_path,
                                   std::string world_path)
    : motion_(motion), world_(world), motion_path_(std::move(motion_path)),
      world_path_(std::move(world_path)) {}

CovarianceWriter::~CovarianceWriter() { (void)Close(); }

StatusOr<std::unique_ptr<CovarianceWriter>> CovarianceWriter::Open(const std::string& motion_path,
                                                                   const std::string& world_path) {
  std::FILE* m = std::fopen(motion_path.c_str(), "w");
  if (!m) return NotFoundError(motion_path + ": cannot open for writing");
  std::FILE* w = std::fopen(world_path.c_str(), "w");
  if (!w) {
    std::fclose(m);
    return NotFoundError(world_path + ": cannot open for writing");
  }
  return std::unique_ptr<CovarianceWriter>(new CovarianceWriter(m, w, motion_path, world_path));
}

Status CovarianceWriter::Append(const Matrix6d& covariance, const Matrix6d& world_covariance) {
  if (!motion_ || !world_) return FailedPreconditionError(motion_path_ + ": writer is closed");
  Matrix6d motion = Matrix6d::Zero();
  if (count_ > 0) {
    motion = covariance.allFinite() ? covariance : Matrix6d::Constant(std::nan(""));
  }
  const std::string m = FormatCovarianceLine(count_, motion);
  const std::string w = FormatCovarianceLine(count_, world_covariance);
  ++count_;
  if (std::fputs(m.c_str(), motion_) < 0 || std::fflush(motion_) != 0) {
    return DataLossError(motion_path_ + ": write failed");
  }
  if (std::fputs(w.c_str(), world_) < 0 || std::fflush(world_) != 0) {
    return DataLossError(world_path_ + ": write failed");
  }
  return OkStatus();
}

Status CovarianceWriter::Close() {
  Status st = OkStatus();
  if (motion_ && std::fclose(motion_) != 0) st = DataLossError(motion_path_ + ": close failed");
  if (world_ && std::fclose(world_) != 0) st = DataLossError(world_path_ + ": close failed");
  motion_ = world_ = nullptr;
  return st;
}

StatusOr<CovarianceFile> ReadCovarianceFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open covariance file");
  CovarianceFile out;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = path + ":" + std::to_string(line_no);
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.size() != 37) {
      return InvalidArgumentError(where + ": expected the frame index and 36 values, found " +
                                  std::to_string(tok.size()) + " fields");
    }
    std::int64_t index = 0;
    if (!ParseIndex(tok[0], &index)) {
      return InvalidArgumentError(where + ": frame index '" + tok[0] +
                                  "' is not a non-negative integer");
    }
    if (!out.index.empty() && index <= out.index.back()) {
      return InvalidArgumentError(where + ": frame index " + std::to_string(index) +
                                  " does not increase (previous " +
                                  std::to_string(out.index.back()) + ")");
    }
    Matrix6d S;
    for (int k = 0; k < 36; ++k) {
      double v = 0.0;
      if (!ParseDouble(tok[static_cast<std::size_t>(k + 1)], &v)) {
        return InvalidArgumentError(where + ": value " + std::to_string(k + 1) + " '" +
                                    tok[static_cast<std::size_t>(k + 1)] + "' is not a number");
      }
      S(k / 6, k % 6) = v;
    }
    out.index.push_back(index);
    out.covariance.push_back(S);
  }
  return out;
}

}  // namespace vo
