// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Arbitrary bytes as a .cahv/.cahvor/.cahvore file -> ParseCahvModel (the
// string entry point). An accepted model must validate, and projecting and
// unprojecting through it must return (true or false), never crash or hang.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "vo/io/cahv_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto m = vo::ParseCahvModel(text, "fuzz.cahvore");
  if (!m.ok()) {
    if (m.status().message().rfind("fuzz.cahvore:", 0) != 0) std::abort();  // no line number
    return 0;
  }
  if (!m->Validate("fuzz").ok()) std::abort();
  const vo::CahvModel& c = m->cahv();
  const double w = c.width > 0 ? c.width : 1000, h = c.height > 0 ? c.height : 1000;
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w / 2, h / 2),
                                    Eigen::Vector2d(w - 1, h - 1), Eigen::Vector2d(c.hc(), c.vc())}) {
    vo::CameraRay ray;
    if (m->Unproject(px, &ray)) {
      Eigen::Vector2d back;
      vo::ProjectJacobian J;
      (void)m->Project(ray.origin + 10.0 * ray.direction, &back, &J);
    }
  }
  Eigen::Vector2d x;
  (void)m->Project(c.C + c.A, &x);
  (void)m->Project(c.C, &x);
  (void)m->Project(c.C - c.A, &x);
  return 0;
}
