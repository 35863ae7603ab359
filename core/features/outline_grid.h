// OutlineBuilder's bucket grid (a private helper of outline.cpp and
// outline_triangulate.cpp): edges or vertices binned into square cells so the
// crossing check and the ear test look only at their neighbourhood. Cells
// are 2^shift lattice units wide, so that a cell index is a subtraction and
// a shift; the grid decides only which pairs are looked at, never a result.
#pragma once

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/features/outline.h"

namespace facet::features {

// Cells about `cell` units wide (the nearest power of two) over [x_min, x_max] x [y_min, y_max].
inline void OutlineBuilder::Grid::reset(int x_min, int y_min, int x_max, int y_max, double cell) {
  x0 = x_min, y0 = y_min;
  shift = std::clamp(int(std::lround(std::log2(std::max(cell, 1.0)))), 0, 30);
  nx = ((x_max - x_min) >> shift) + 1, ny = ((y_max - y_min) >> shift) + 1;
}

template <class CellRange>
void OutlineBuilder::Grid::build(int n, const CellRange& range) {
  start.assign(size_t(nx) * size_t(ny) + 1, 0);
  int cx0, cx1, cy0, cy1;
  for (int i = 0; i < n; ++i) {  // count
    range(i, &cx0, &cx1, &cy0, &cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) ++start[size_t(cy) * size_t(nx) + size_t(cx) + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  items.resize(size_t(start.back()));
  fill.assign(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i) {  // fill, in item order within each cell
    range(i, &cx0, &cx1, &cy0, &cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) items[size_t(fill[size_t(cy) * size_t(nx) + size_t(cx)]++)] = i;
  }
}

}  // namespace facet::features
