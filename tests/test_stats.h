// Small statistics for the accuracy tests (medians, percentiles, NEES tails).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace facet::test {

constexpr double kRadToDeg = 180.0 / M_PI;

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}
inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / double(v.size());
}
// Share of NEES values above the chi-square 99 % bound of their DoF (1-3).
inline double beyond99(const std::vector<double>& nees, int dof) {
  const double bound = dof == 1 ? 6.635 : dof == 2 ? 9.210 : 11.345;
  return nees.empty() ? 0
                      : double(std::count_if(nees.begin(), nees.end(), [&](double x) { return x > bound; })) /
                            double(nees.size());
}
// Angle between undirected lines, degrees.
inline double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) * kRadToDeg;
}

}  // namespace facet::test
