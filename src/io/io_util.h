// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Private helpers shared by the dataset readers (not installed).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vo/status.h"

namespace vo {
namespace io_internal {

/// Reads a whole file into `bytes`. NotFound / DataLoss naming the path.
Status ReadFileBytes(const std::string& path, std::vector<unsigned char>* bytes);

/// Loads an image as CV_8UC1. Colour is converted to gray; 16-bit or float
/// images are refused (the message names the file and the depth); a PNG
/// without its IEND chunk is reported as truncated.
Status LoadGray8(const std::string& path, cv::Mat* image);

/// Splits `line` into numbers separated by blanks or commas. On failure the
/// message is "<where>: <reason>" and names the offending token.
Status ParseNumbers(const std::string& line, const std::string& where,
                    std::vector<double>* out);

/// Strips a trailing '\r' and surrounding blanks.
std::string Trim(const std::string& s);

}  // namespace io_internal
}  // namespace vo
