// Staggered (measurement-id order, as the sensor sends it) ↔ image order, by pixel_shift_by_row:
// pixel (row, measurement id m) belongs in image column (m + shift[row]) mod W.
#pragma once

#include <cassert>
#include <cstddef>
#include <span>
#include <vector>

namespace vantage::ouster {

// Image column of the pixel measured at (row, measurement_id).
inline int imageColumn(int measurement_id, int shift, int columns) {
  int c = (measurement_id + shift) % columns;
  return c < 0 ? c + columns : c;
}

// Row-major [rows * columns] → row-major image. `inverse` maps an image back to measurement order.
template <class T>
void destagger(std::span<const T> in, int rows, int columns, const std::vector<int>& shift,
               std::span<T> out, bool inverse = false) {
  assert(in.size() == static_cast<std::size_t>(rows) * columns && out.size() == in.size());
  assert(shift.size() == static_cast<std::size_t>(rows));
  for (int r = 0; r < rows; ++r) {
    const std::size_t base = static_cast<std::size_t>(r) * columns;
    const int s = inverse ? -shift[r] : shift[r];
    for (int c = 0; c < columns; ++c) out[base + imageColumn(c, s, columns)] = in[base + c];
  }
}

template <class T>
std::vector<T> destagger(const std::vector<T>& in, int rows, int columns,
                         const std::vector<int>& shift, bool inverse = false) {
  std::vector<T> out(in.size());
  destagger<T>(std::span<const T>(in), rows, columns, shift, std::span<T>(out), inverse);
  return out;
}

}  // namespace vantage::ouster
