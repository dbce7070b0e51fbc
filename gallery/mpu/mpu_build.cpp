// Octree construction of MPU implicits (Ohtake et al. 2003, adaptive octree subdivision; spec
// docs/design/mpu-implicits.md 1.1, 1.2, 1.4, 2): level by level, the cells of a level in
// parallel (OpenMP), each fitted independently, so the tree does not depend on the thread
// count. Every fit is kept, also of split cells (spec 2), and the tree is flattened breadth
// first with the 8 children of a cell consecutive.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include <omp.h>

#include "mpu/mpu_support.hpp"
#include "mpuface/error.hpp"

namespace mpuface {

namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw Error(ErrorKind::kUsage, "MPU fit: " + what);
}

// Z-order code of a point given in [0, 1023]^3.
std::uint32_t morton(const Eigen::Vector3d& q) {
  auto spread = [](double c) {
    auto v = static_cast<std::uint32_t>(std::clamp(c, 0.0, 1023.0));
    v = (v | (v << 16)) & 0x030000FFu;
    v = (v | (v << 8)) & 0x0300F00Fu;
    v = (v | (v << 4)) & 0x030C30C3u;
    return (v | (v << 2)) & 0x09249249u;
  };
  return spread(q.x()) | (spread(q.y()) << 1) | (spread(q.z()) << 2);
}

struct Work {
  Eigen::Vector3d center;
  std::int32_t parent;  // index within the previous level, -1 for the root
};

// A cell while the tree is built (the public MpuCell, without the rare sharp pieces).
struct Built {
  Eigen::Vector3d center;
  double error;
  mpu::Quadric q;
  std::int32_t first_child = -1;
  int level = 0;
  FitKind kind;
};
struct Sharp {
  std::size_t cell;
  std::uint8_t pieces;
  bool piece_max;
  std::array<mpu::Quadric, 3> piece_q;
};

// The input's checks; the bounding box of the points.
struct Bounds {
  Eigen::Vector3d lo, hi;
  double extent = 0;  // the largest side
};

Bounds check_input(const std::vector<Eigen::Vector3f>& points,
                   const std::vector<Eigen::Vector3f>& normals, const MpuSettings& s) {
  check(normals.size() == points.size(), std::to_string(normals.size()) + " normals for " +
                                             std::to_string(points.size()) +
                                             " points (one unit normal per point needed)");
  check(points.size() >= std::max<std::size_t>(s.min_points, 1),
        "too few points (" + std::to_string(points.size()) + ", need at least " +
            std::to_string(std::max<std::size_t>(s.min_points, 1)) + ")");
  check(s.max_level >= 0 && s.max_level <= 30, "max_level must be in [0, 30]");
  check(s.alpha > 0 && s.lambda > 0 && s.n_min >= 0 && s.max_growth_steps >= 0 &&
            s.root_scale >= 1 && s.epsilon_mm >= 0 && std::isfinite(s.epsilon_mm),
        "invalid settings (alpha, lambda > 0; n_min, max_growth_steps, epsilon >= 0; "
        "root_scale >= 1)");
  Bounds b;
  b.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  b.hi = -b.lo;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) check(false, "point " + std::to_string(i) + " is not finite");
    if (!normals[i].allFinite()) check(false, "normal " + std::to_string(i) + " is not finite");
    if (!(normals[i].norm() > 1e-12f))
      check(false, "normal " + std::to_string(i) + " has zero length");
    b.lo = b.lo.cwiseMin(points[i].cast<double>());
    b.hi = b.hi.cwiseMax(points[i].cast<double>());
  }
  b.extent = (b.hi - b.lo).maxCoeff();
  check(b.extent > 1e-9 * std::max(1.0, b.hi.cwiseAbs().maxCoeff()),
        "all points are equal (degenerate bounding box)");
  return b;
}

// A private copy in double and in Morton order (normals normalised): neighbours in space are
// neighbours in memory for the support scans and the kd-tree.
void morton_copy(const std::vector<Eigen::Vector3f>& points,
                 const std::vector<Eigen::Vector3f>& normals, const Bounds& b,
                 std::vector<Eigen::Vector3d>& p, std::vector<Eigen::Vector3d>& n) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    order[i] = {morton((points[i].cast<double>() - b.lo) * (1023.0 / b.extent)),
                static_cast<std::uint32_t>(i)};
  std::sort(order.begin(), order.end());
  p.resize(points.size());
  n.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    p[i] = points[order[i].second].cast<double>();
    n[i] = normals[order[i].second].cast<double>().normalized();
  }
}

// The octree as it is grown: every cell breadth first, the sharp cells' pieces per thread.
struct Octree {
  std::vector<Built> built;
  std::vector<std::vector<Sharp>> sharp;
  int depth = 0;
};

// One level's cells fitted in parallel (spec 1.2); split[i] when cell i gets children, whose
// supports are kept in next_kept[i].
void fit_level(const mpu::SupportFinder& finder, const mpu::PointSet& set, const MpuSettings& s,
               const std::vector<Work>& work, const std::vector<mpu::KeptSupport>& kept, int level,
               double half, Octree& tree, std::vector<mpu::SupportArena>& arena,
               std::vector<char>& split, std::vector<mpu::KeptSupport>& next_kept) {
  const std::size_t count = work.size(), offset = tree.built.size();
  const double r = s.alpha * 2 * std::sqrt(3.0) * half;        // R = alpha x cell diagonal
  const double keep = level < s.max_level ? mpu::kKeep : 0.0;  // L_max: no children
  const double eps = s.epsilon_mm;
  for (auto& a : arena) a.clear();
  tree.built.resize(offset + count);
  split.assign(count, 0);
  next_kept.assign(count, {});
#pragma omp parallel
  {
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    mpu::SupportScratch sc;
    mpu::FitScratch fs;
    MpuCell cell;
    cell.half_edge = half, cell.radius = r, cell.level = level;
#pragma omp for schedule(dynamic, 8)
    for (std::size_t i = 0; i < count; ++i) {
      mpu::CellSupport sp;
      sp.center = cell.center = work[i].center;
      sp.half_edge = half;
      sp.radius = r;
      const int pi = work[i].parent;
      finder.gather(pi < 0 ? nullptr : &kept[static_cast<std::size_t>(pi)], keep, sc, sp);
      mpu::fit_cell(set, sp, s, fs, cell);
      cell.error = mpu::cell_error(set, sp, cell);
      Built& b = tree.built[offset + i];
      b.center = cell.center, b.error = cell.error, b.q = cell.q, b.kind = cell.kind;
      b.level = level;
      if (cell.pieces > 1)
        tree.sharp[t].push_back({offset + i, cell.pieces, cell.piece_max, cell.piece_q});
      // Spec 1.2 step 5: split while eps_c > epsilon and level < L_max (the fit is kept).
      split[i] = cell.error > eps && level < s.max_level;
      if (split[i]) finder.keep(sc, sp, keep, arena[t], next_kept[i]);
    }
  }
}

// The children of the split cells: 8 consecutive cells each, in split order.
void children_of(const std::vector<Work>& work, const std::vector<char>& split, double half,
                 std::size_t offset, Octree& tree, std::vector<Work>& next) {
  const std::size_t count = work.size();
  next.clear();
  const auto splits = static_cast<std::size_t>(std::count(split.begin(), split.end(), 1));
  check(offset + count + 8 * splits < 0x7fffffff, "octree too large");
  for (std::size_t i = 0; i < count; ++i) {
    if (!split[i]) continue;
    tree.built[offset + i].first_child = static_cast<std::int32_t>(offset + count + next.size());
    for (int o = 0; o < 8; ++o) {
      const Eigen::Vector3d sign((o & 1) ? 1 : -1, (o & 2) ? 1 : -1, (o & 4) ? 1 : -1);
      next.push_back({work[i].center + 0.5 * half * sign, static_cast<std::int32_t>(i)});
    }
  }
}

// Level by level from the root cube (spec 1.1: edge = root_scale x the largest extent, centred
// on the bounding box) until no cell splits.
Octree grow_octree(const mpu::SupportFinder& finder, const mpu::PointSet& set, const MpuSettings& s,
                   const Bounds& b, double root_half) {
  const int threads = std::max(1, omp_get_max_threads());
  Octree tree;
  tree.sharp.resize(static_cast<std::size_t>(threads));
  std::vector<mpu::SupportArena> arenas[2] = {std::vector<mpu::SupportArena>(threads),
                                              std::vector<mpu::SupportArena>(threads)};
  std::vector<Work> work{{0.5 * (b.lo + b.hi), -1}}, next;
  std::vector<mpu::KeptSupport> kept, next_kept;  // per cell of a level (split cells only)
  std::vector<char> split;
  for (int level = 0; !work.empty(); ++level) {
    tree.depth = level;
    const std::size_t offset = tree.built.size();
    const double half = root_half / std::ldexp(1.0, level);
    fit_level(finder, set, s, work, kept, level, half, tree, arenas[level % 2], split, next_kept);
    children_of(work, split, half, offset, tree, next);
    std::swap(work, next);
    std::swap(kept, next_kept);
  }
  return tree;
}

}  // namespace

class MpuBuilder {
 public:
  static MpuImplicit build(const std::vector<Eigen::Vector3f>& points,
                           const std::vector<Eigen::Vector3f>& normals, const MpuSettings& s);

 private:
  // Flatten into the public cells and the evaluator's compact nodes.
  static void flatten(const Octree& tree, const MpuSettings& s, double root_half, MpuImplicit& out);
};

void MpuBuilder::flatten(const Octree& tree, const MpuSettings& s, double root_half,
                         MpuImplicit& out) {
  const double eps = s.epsilon_mm;
  out.settings_ = s;
  MpuStats& st = out.stats_;
  out.cells_.reserve(tree.built.size());
  out.nodes_.resize(tree.built.size());
  for (std::size_t i = 0; i < tree.built.size(); ++i) {
    const Built& b = tree.built[i];
    MpuCell c;
    c.center = b.center, c.error = b.error, c.q = b.q, c.kind = b.kind;
    c.first_child = b.first_child;
    c.level = b.level;
    c.half_edge = root_half / std::ldexp(1.0, b.level);
    c.radius = s.alpha * 2 * std::sqrt(3.0) * c.half_edge;
    out.cells_.push_back(c);
    MpuImplicit::EvalNode& e = out.nodes_[i];
    e.center = c.center;
    e.radius = c.radius;
    e.first_child = c.first_child;
    e.level = static_cast<std::int16_t>(b.level);
    e.fine = c.error <= eps || c.first_child < 0;
    st.leaves += c.first_child < 0;
    ++st.fits[static_cast<std::size_t>(c.kind)];
  }
  for (const auto& list : tree.sharp)
    for (const Sharp& f : list) {
      MpuCell& c = out.cells_[f.cell];
      c.pieces = f.pieces, c.piece_max = f.piece_max, c.piece_q = f.piece_q;
      out.nodes_[f.cell].piecewise = 1;
    }
  st.cells = tree.built.size();
  st.depth = tree.depth;
}

MpuImplicit MpuBuilder::build(const std::vector<Eigen::Vector3f>& points,
                              const std::vector<Eigen::Vector3f>& normals, const MpuSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const Bounds bounds = check_input(points, normals, s);
  std::vector<Eigen::Vector3d> p, n;
  morton_copy(points, normals, bounds, p, n);
  const mpu::SupportFinder finder(p, s);
  const mpu::PointSet set{p, n, finder.index()};
  const double root_half = 0.5 * s.root_scale * bounds.extent;
  const Octree tree = grow_octree(finder, set, s, bounds, root_half);
  MpuImplicit out;
  flatten(tree, s, root_half, out);
  out.stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MpuImplicit MpuImplicit::fit(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<Eigen::Vector3f>& normals,
                             const MpuSettings& settings) {
  return MpuBuilder::build(points, normals, settings);
}

}  // namespace mpuface
