#include "server/autonomy/slam/precomputation_grid_2d.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace youbot::autonomy::slam {
namespace {

// out[k] = max(in[j * in_stride] for j in [k - w + 1, k] and [0, n)), k in [0, n + w - 1).
void SlidingWindowMax(const uint8_t* in, int n, int in_stride, int w, uint8_t* out, int out_stride,
                      std::vector<int>* deque_storage) {
  std::vector<int>& dq = *deque_storage;  // indices, values decreasing; [head, dq.size())
  dq.clear();
  size_t head = 0;
  for (int k = 0; k < n + w - 1; ++k) {
    if (k < n) {
      const uint8_t v = in[static_cast<size_t>(k) * in_stride];
      while (dq.size() > head && in[static_cast<size_t>(dq.back()) * in_stride] <= v) dq.pop_back();
      dq.push_back(k);
    }
    while (head < dq.size() && dq[head] < k - w + 1) ++head;
    out[static_cast<size_t>(k) * out_stride] = head < dq.size() ? in[static_cast<size_t>(dq[head]) * in_stride] : 0;
  }
}

}  // namespace

uint8_t PrecomputationGrid2D::ToValue(float probability) {
  const float scaled = (probability - kMinProbability) / (kMaxProbability - kMinProbability) * 255.0f;
  return static_cast<uint8_t>(std::clamp<long>(std::lround(scaled), 0, 255));
}

PrecomputationGrid2D::PrecomputationGrid2D(const ProbabilityGrid& grid, int width)
    : width_(width),
      offset_(-(width - 1)),
      wide_width_(grid.limits().width + width - 1),
      wide_height_(grid.limits().height + width - 1) {
  const int w0 = grid.limits().width;
  const int h0 = grid.limits().height;
  std::vector<uint8_t> base(static_cast<size_t>(w0) * h0);
  const std::vector<float>& table = ValueToProbabilityTable();
  for (size_t i = 0; i < base.size(); ++i) base[i] = ToValue(table[grid.cells()[i] & 0x7fff]);
  if (width == 1) {
    cells_ = std::move(base);
    return;
  }
  std::vector<int> dq;
  dq.reserve(std::max(wide_width_, wide_height_));
  // Along x: rows of the original height, wide width.
  std::vector<uint8_t> intermediate(static_cast<size_t>(wide_width_) * h0);
  for (int y = 0; y < h0; ++y) {
    SlidingWindowMax(base.data() + static_cast<size_t>(y) * w0, w0, 1, width,
                     intermediate.data() + static_cast<size_t>(y) * wide_width_, 1, &dq);
  }
  // Along y.
  cells_.assign(static_cast<size_t>(wide_width_) * wide_height_, 0);
  for (int x = 0; x < wide_width_; ++x) {
    SlidingWindowMax(intermediate.data() + x, h0, wide_width_, width, cells_.data() + x, wide_width_, &dq);
  }
}

PrecomputationGridStack2D::PrecomputationGridStack2D(const ProbabilityGrid& grid, int depth) {
  grids_.reserve(depth);
  for (int i = 0; i < depth; ++i) grids_.emplace_back(grid, 1 << i);
}

size_t PrecomputationGridStack2D::memory_bytes() const {
  size_t total = 0;
  for (const auto& g : grids_) total += g.memory_bytes();
  return total;
}

}  // namespace youbot::autonomy::slam
