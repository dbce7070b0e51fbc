// Cleaning a scan before fitting: normals where the scan has none, spike and statistical
// outlier removal, and optional resampling to a uniform spacing. Each step keeps points,
// normals, colours and the triangles that only use surviving points.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "mpuface/scan.hpp"

namespace mpuface {

struct NormalSettings {
  int k = 16;                                 // neighbours for the PCA
  Eigen::Vector3f towards{0.0f, 0.0f, 1.0f};  // the scanner's direction (+z)
  bool make_consistent = true;                // propagate orientation over the kNN graph (MST-like)
};
// PCA normals over k nearest neighbours, oriented towards `towards` and then made consistent
// (so normals on a profile's far side don't flip one by one). Overwrites scan.normals.
// Error(kUsage) for fewer than 3 points, k < 3 or a zero `towards`.
void estimate_normals(Scan& scan, const NormalSettings& settings = {});

struct SpikeSettings {
  int k = 8;                // neighbours compared with
  float max_offset_mm = 3;  // a point further than this from its neighbours' plane is a spike
};
// The plane is fitted robustly (MSAC over triples of the nearest neighbours), so a second spike
// among the neighbours does not hide the first; spikes dense enough to be each other's nearest
// neighbours are left to remove_statistical_outliers. Scans of under 4 points are left alone.
std::size_t remove_spikes(Scan& scan, const SpikeSettings& settings = {});  // returns removed

struct OutlierSettings {
  int k = 16;              // mean distance to the k nearest neighbours ...
  float std_ratio = 2.5f;  // ... above mean + std_ratio * sd over the scan is an outlier
};
std::size_t remove_statistical_outliers(Scan& scan, const OutlierSettings& settings = {});

struct SmoothSettings {
  int k = 24;      // neighbours of the local plane
  int passes = 1;  // projections in a row
};
// Moves every point onto the weighted least-squares plane of its k nearest neighbours (MLS
// projection, smooth.cpp); normals and triangles are left as they are (re-estimate normals after).
// Error(kUsage) for k < 3 or passes < 0; scans of fewer than k points are left alone.
void smooth_to_local_planes(Scan& scan, const SmoothSettings& settings = {});

// One representative point a cell of a grid with edge `spacing_mm` (the point nearest the cell's
// centroid, with its normal): a uniform spacing for fitting. Drops triangles. Cells are ordered
// by their (x, y, z) index from the bounding box's corner. Error(kUsage) for spacing <= 0.
Scan resample_uniform(const Scan& scan, float spacing_mm);

// Every k-th point (with its normal), k = max(1, size / target): about `target` points in the
// scan's own order (spread over the whole scan when that order is spatial, as
// resample_uniform's is). Drops triangles; returns the scan itself when k is 1.
Scan subsample_stride(const Scan& scan, std::size_t target);

// Keeps the points with keep[i] != 0, remapping triangles; returns the number removed.
std::size_t keep_points(Scan& scan, const std::vector<char>& keep);

}  // namespace mpuface
