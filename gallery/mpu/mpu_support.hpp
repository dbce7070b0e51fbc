// Internal to gallery/mpu: the support of a cell (Ohtake et al. 2003, ball growth; spec
// docs/design/mpu-implicits.md 1.2 step 1), the points within the grown radius R1, found
// from the parent's kept support where that is known to contain it, else from a kd-tree.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "mpu/mpu_fits.hpp"

namespace mpuface::mpu {

// Per-thread storage of the kept supports of one level, reused level after level.
struct SupportArena {
  std::vector<std::uint32_t> idx;
  std::vector<float> xyz;  // per point x, y, z relative to its cell's centre
  void clear() { idx.clear(), xyz.clear(); }
};

// A split cell's points out to its kept radius, for its children: indices and coordinates
// relative to its centre, at [offset, offset + count) of an arena (valid once the level is done).
struct KeptSupport {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
  const SupportArena* arena = nullptr;
  std::size_t offset = 0, count = 0;
};

// Per-thread buffers, sized up only; the counts say how much of them is in use.
struct SupportScratch {
  std::vector<std::uint32_t> cand, list, ring, knn_idx;
  std::vector<float> cand_d2, tmp;
  std::vector<int> bins, hist;
  std::vector<double> knn_d2;
  std::size_t nlist = 0;
};

// Lists reach kKeep R so that the children can gather from them: a child's centre is 2R/3 of
// its own R from the parent's, so the parent's kKeep R_p - 2R/3 = (2 kKeep - 2/3) R covers a
// child's R1 up to 2.33 R (most cells of a 0.8 mm scan at level 8) and its own kept radius.
constexpr double kKeep = 1.5;

class SupportFinder {
 public:
  SupportFinder(const std::vector<Eigen::Vector3d>& points, const MpuSettings& settings);
  ~SupportFinder();
  SupportFinder(const SupportFinder&) = delete;
  SupportFinder& operator=(const SupportFinder&) = delete;

  const NeighbourIndex& index() const;

  // Spec 1.2 step 1 for the cell (sp.center, sp.radius): R1 = R + k lambda R, the smallest k
  // (<= max_growth_steps, else sp.capped) whose ball holds more than N_min points. Fills
  // sc.list[0, sc.nlist) with the points within R1 (sp.count of them, also sp.idx) followed by
  // those out to keep x R (keep = 0: none), and sp.radius1.
  void gather(const KeptSupport* parent, double keep, SupportScratch& sc, CellSupport& sp) const;

  // Keeps sc.list (out to max(R1, keep R)) for the children.
  void keep(const SupportScratch& sc, const CellSupport& sp, double keep, SupportArena& arena,
            KeptSupport& out) const;

 private:
  bool from_parent(const KeptSupport& parent, double keep, SupportScratch& sc,
                   CellSupport& sp) const;
  void from_tree(double keep, SupportScratch& sc, CellSupport& sp) const;

  struct Tree;
  const std::vector<Eigen::Vector3d>& points_;
  const MpuSettings& settings_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace mpuface::mpu
