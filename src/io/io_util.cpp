// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "io/io_util.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vo {
namespace io_internal {

std::string Trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

Status ReadFileBytes(const std::string& path, std::vector<unsigned char>* bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return NotFoundError(path + ": file does not exist");
  if (std::filesystem::is_directory(path, ec)) {
    return InvalidArgumentError(path + ": is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return DataLossError(path + ": cannot open for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff n = in.tellg();
  if (n < 0) return DataLossError(path + ": cannot determine the file size");
  in.seekg(0, std::ios::beg);
  bytes->resize(static_cast<std::size_t>(n));
  if (n > 0 && !in.read(reinterpret_cast<char*>(bytes->data()), n)) {
    return DataLossError(path + ": read error");
  }
  return OkStatus();
}

namespace {
bool IsPng(const std::vector<unsigned char>& b) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), kSig, 8) == 0;
}
// A complete PNG ends with the 12-byte IEND chunk (length 0, "IEND", CRC).
bool PngHasIend(const std::vector<unsigned char>& b) {
  if (b.size() < 8 + 12) return false;
  return std::memcmp(b.data() + b.size() - 8, "IEND", 4) == 0;
}
const char* DepthName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit integer";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "unknown depth";
  }
}
}  // namespace

Status LoadGray8(const std::string& path, cv::Mat* image) {
  std::vector<unsigned char> bytes;
  VO_RETURN_IF_ERROR(ReadFileBytes(path, &bytes));
  if (bytes.empty()) return DataLossError(path + ": empty file");
  // Checked before decoding so libpng never sees a truncated stream (it would
  // print its own warning and may return a partly filled image).
  if (IsPng(bytes) && !PngHasIend(bytes)) {
    return DataLossError(path + ": truncated PNG (" + std::to_string(bytes.size()) +
                         " bytes, no IEND chunk at the end)");
  }
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return DataLossError(path + ": cannot decode image: " + e.what());
  }
  if (decoded.empty()) return DataLossError(path + ": not a readable image (decoder failed)");
  if (decoded.depth() != CV_8U) {
    // Refused rather than rescaled: the right 16->8 bit mapping depends on the
    // sensor (10/12-bit data in a 16-bit container), and guessing silently
    // changes the noise model every stage assumes.
    return InvalidArgumentError(path + ": " + DepthName(decoded.depth()) +
                                " image; only 8-bit images are supported (convert it first)");
  }
  try {
    if (decoded.channels() == 1) {
      *image = decoded;
    } else if (decoded.channels() == 3) {
      cv::cvtColor(decoded, *image, cv::COLOR_BGR2GRAY);
    } else if (decoded.channels() == 4) {
      cv::cvtColor(decoded, *image, cv::COLOR_BGRA2GRAY);
    } else {
      return InvalidArgumentError(path + ": image has " + std::to_string(decoded.channels()) +
                                  " channels; expected 1, 3 or 4");
    }
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(path + ": colour conversion failed: " + e.what());
  }
  return OkStatus();
}

Status ParseNumbers(const std::string& line, const std::string& where,
                    std::vector<double>* out) {
  out->clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  while (i < n) {
    while (i < n && (std::isspace(static_cast<unsigned char>(line[i])) || line[i] == ',')) ++i;
    if (i >= n) break;
    std::size_t j = i;
    while (j < n && !std::isspace(static_cast<unsigned char>(line[j])) && line[j] != ',') ++j;
    const std::string token = line.substr(i, j - i);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0') {
      return InvalidArgumentError(where + ": '" + token + "' (value " +
                                  std::to_string(out->size() + 1) + ") is not a number");
    }
    if (!std::isfinite(v)) {
      return InvalidArgumentError(where + ": value " + std::to_string(out->size() + 1) + " ('" +
                                  token + "') is not finite");
    }
    out->push_back(v);
    i = j;
  }
  return OkStatus();
}

}  // namespace io_internal
}  // namespace vo
