// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/refiner/none.h"

namespace vo {
namespace internal {
namespace {

class NoRefinerImpl final : public Refiner {
 public:
  std::string name() const override { return "none"; }
  int window_frames() const override { return 0; }

 private:
  Status DoRefine(const RefinerInput& input, RefinerOutput* out) override {
    (void)input;
    out->failure_reason = "refiner none refines nothing";
    return OkStatus();
  }
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<Refiner>> MakeNoRefiner(const NoRefinerOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<Refiner>(new internal::NoRefinerImpl());
}

}  // namespace vo
