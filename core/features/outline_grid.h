// OutlineBuilder's bucket grid (a private helper of outline.cpp and
// outline_triangulate.cpp): edges or vertices binned into square cells so the
// crossing check and the ear test look only at their neighbourhood.
#pragma once

#include <algorithm>
#include <numeric>

#include "core/features/outline.h"

namespace facet::features {

inline void OutlineBuilder::Grid::reset(double x_min, double y_min, double x_max, double y_max, double cell) {
  x0 = x_min, y0 = y_min, inv_cell = 1 / cell;
  nx = int((x_max - x_min) * inv_cell) + 1, ny = int((y_max - y_min) * inv_cell) + 1;
}
inline int OutlineBuilder::Grid::cellX(double x) const { return std::clamp(int((x - x0) * inv_cell), 0, nx - 1); }
inline int OutlineBuilder::Grid::cellY(double y) const { return std::clamp(int((y - y0) * inv_cell), 0, ny - 1); }

template <class CellRange>
void OutlineBuilder::Grid::build(int n, const CellRange& range) {
  start.assign(size_t(nx) * size_t(ny) + 1, 0);
  int cx0, cx1, cy0, cy1;
  for (int pass = 0; pass < 2; ++pass) {  // count, then fill
    for (int i = 0; i < n; ++i) {
      range(i, &cx0, &cx1, &cy0, &cy1);
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx) {
          const size_t c = size_t(cy) * size_t(nx) + size_t(cx);
          if (pass == 0)
            ++start[c + 1];
          else
            items[size_t(fill[c]++)] = i;
        }
    }
    if (pass == 1) break;
    std::partial_sum(start.begin(), start.end(), start.begin());
    items.resize(size_t(start.back()));
    fill.assign(start.begin(), start.end() - 1);
  }
}

}  // namespace facet::features
