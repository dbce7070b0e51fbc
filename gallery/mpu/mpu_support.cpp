// Cell supports for the MPU octree (Ohtake et al. 2003, ball growth; spec
// docs/design/mpu-implicits.md 1.2 step 1 and 1.4 "infinite loop").
#include "mpu/mpu_support.hpp"

#include <algorithm>
#include <cmath>

#include <nanoflann.hpp>

namespace mpuface::mpu {

namespace {

struct Cloud {
  const std::vector<Eigen::Vector3d>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*pts)[i][static_cast<Eigen::Index>(d)];
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, Cloud, double, std::uint32_t>, Cloud, 3, std::uint32_t>;

// Appends the indices within a squared radius to a caller's vector: no pairs, no sorting.
class Collector {
 public:
  Collector(double r2, std::vector<std::uint32_t>& out) : r2_(r2), out_(out) {}
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  bool addPoint(double d2, std::uint32_t i) {
    if (d2 <= r2_) out_.push_back(i);
    return true;
  }
  double worstDist() const { return r2_; }

 private:
  double r2_;
  std::vector<std::uint32_t>& out_;
};

// The number k of additive steps lambda R after which B(c, R + k lambda R) holds the point at
// distance d (the (N_min+1)-th nearest): the reference loop in closed form, so that it cannot
// run forever on tiny inputs (spec 1.4).
double growth_steps(double r, double d, double lambda) {
  if (d <= r) return 0;
  double k = std::ceil((d - r) / (lambda * r));
  while (r + k * lambda * r < d) k += 1;
  return k;
}

constexpr float kInflate = 1 + 1e-5f;  // float distances: keep the (N_min+1)-th point

// At least n elements in v (growing only, so that reuse never refills), as a pointer.
template <class T>
T* room(std::vector<T>& v, std::size_t n) {
  if (v.size() < n) v.resize(std::max(n, 2 * v.size()));
  return v.data();
}

// The points (idx, squared distance d2) within R1 first (sp.count of them), then those out to
// the kept radius g, in one branch-free pass (the tests are unpredictable).
void fill_list(const std::uint32_t* idx, const float* d2, std::size_t n, double r1, double g,
               SupportScratch& sc, CellSupport& sp) {
  const float r1sq = static_cast<float>(r1 * r1) * kInflate;
  const float gsq = static_cast<float>(g * g) * kInflate;
  std::uint32_t* list = room(sc.list, n + 1);  // + 1: each output is written one past its end
  std::uint32_t* ring = room(sc.ring, n + 1);
  std::size_t a = 0, b = 0;
  for (std::size_t j = 0; j < n; ++j) {
    list[a] = ring[b] = idx[j];
    a += d2[j] <= r1sq;
    b += (d2[j] > r1sq) & (d2[j] <= gsq);
  }
  std::copy(ring, ring + b, list + a);
  sp.count = a;
  sc.nlist = a + b;
  sp.idx = list;
  sp.radius1 = r1;
}

}  // namespace

struct SupportFinder::Tree final : NeighbourIndex {
  explicit Tree(const std::vector<Eigen::Vector3d>& pts)
      : cloud{&pts}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
  int knn(const Eigen::Vector3d& q, int k, std::uint32_t* idx, double* d2) const {
    nanoflann::KNNResultSet<double, std::uint32_t, std::uint32_t> rs(static_cast<std::uint32_t>(k));
    rs.init(idx, d2);
    tree.findNeighbors(rs, q.data(), nanoflann::SearchParams());
    return static_cast<int>(rs.size());
  }
  int nearest(const Eigen::Vector3d& q, int k, std::uint32_t* idx) const override {
    double d2[8];
    return knn(q, std::min(k, 8), idx, d2);
  }
  Cloud cloud;
  KdTree tree;
};

SupportFinder::SupportFinder(const std::vector<Eigen::Vector3d>& points,
                             const MpuSettings& settings)
    : points_(points), settings_(settings), tree_(std::make_unique<Tree>(points)) {}
SupportFinder::~SupportFinder() = default;

const NeighbourIndex& SupportFinder::index() const {
  return *tree_;
}

void SupportFinder::gather(const KeptSupport* parent, double keep, SupportScratch& sc,
                           CellSupport& sp) const {
  sp.capped = false;
  if (parent == nullptr || !from_parent(*parent, keep, sc, sp)) from_tree(keep, sc, sp);
}

// From the parent's kept support: every point within keep_p - |c - c_p| of c is in it. False
// when the grown ball (or the kept radius) would leave that region.
bool SupportFinder::from_parent(const KeptSupport& parent, double keep, SupportScratch& sc,
                                CellSupport& sp) const {
  const auto n_min = static_cast<std::size_t>(settings_.n_min);
  const std::size_t n = parent.count;
  const double r = sp.radius;
  const Eigen::Vector3d offset = sp.center - parent.center;
  const double avail = parent.radius - offset.norm();
  if (avail < std::max(1.0, keep) * r || n <= n_min) return false;
  // Squared distances to the centre over the parent's coordinates, and how many are within R.
  const float ox = static_cast<float>(offset.x()), oy = static_cast<float>(offset.y()),
              oz = static_cast<float>(offset.z());
  const float* xyz = parent.arena->xyz.data() + 3 * parent.offset;
  const std::uint32_t* idx = parent.arena->idx.data() + parent.offset;
  float* d2 = room(sc.tmp, n);
  for (std::size_t j = 0; j < n; ++j) {
    const float dx = xyz[3 * j] - ox, dy = xyz[3 * j + 1] - oy, dz = xyz[3 * j + 2] - oz;
    d2[j] = dx * dx + dy * dy + dz * dz;
  }
  const float r2 = static_cast<float>(r * r) * kInflate;
  std::size_t within_r = 0;
  for (std::size_t j = 0; j < n; ++j) within_r += d2[j] <= r2;
  if (within_r > n_min) {  // no growth: R1 = R, straight from the parent's list
    fill_list(idx, d2, n, r, std::max(r, keep * r), sc, sp);
    return true;
  }
  // Growth: the candidates within `avail` (branch-free compaction) ...
  const float avail2 = static_cast<float>(avail * avail) * kInflate;
  std::uint32_t* cand = room(sc.cand, n);
  float* cand_d2 = room(sc.cand_d2, n);
  std::size_t m = 0;
  for (std::size_t j = 0; j < n; ++j) cand[m] = idx[j], cand_d2[m] = d2[j], m += d2[j] <= avail2;
  if (m <= n_min) return false;
  // ... and the growth step of each, max(0, ceil((d - R) / lambda R)), clamped to kmax + 1
  // (beyond `avail`), in a histogram: the first step whose cumulative count exceeds N_min is k.
  const double step = settings_.lambda * r;
  const auto kmax = static_cast<int>(std::min((avail - r) / step, 4096.0));
  const float fr = static_cast<float>(r), finv = static_cast<float>(1 / step);
  const auto fcap = static_cast<float>(kmax + 1);
  int* bins = room(sc.bins, m);
  for (std::size_t j = 0; j < m; ++j) {
    const float x = std::min(std::max((std::sqrt(cand_d2[j]) - fr) * finv, 0.0f), fcap);
    const auto t = static_cast<int>(x);
    bins[j] = t + (static_cast<float>(t) < x);  // ceil without SSE4.1
  }
  sc.hist.assign(static_cast<std::size_t>(kmax) + 2, 0);
  for (std::size_t j = 0; j < m; ++j) ++sc.hist[static_cast<std::size_t>(bins[j])];
  int k = 0;
  for (std::size_t total = 0; k <= kmax; ++k)
    if ((total += sc.hist[static_cast<std::size_t>(k)]) > n_min) break;
  if (k > kmax) return false;
  const double r1 = r + k * step;
  if (k > settings_.max_growth_steps || std::max(r1, keep * r) > avail) return false;
  fill_list(cand, cand_d2, m, r1, std::max(r1, keep * r), sc, sp);
  return true;
}

// From the kd-tree: the (N_min+1)-th nearest sample sets R1, then one radius query.
void SupportFinder::from_tree(double keep, SupportScratch& sc, CellSupport& sp) const {
  const int n_min = settings_.n_min;
  const double r = sp.radius, lambda = settings_.lambda;
  sc.knn_idx.resize(static_cast<std::size_t>(n_min) + 1);
  sc.knn_d2.resize(static_cast<std::size_t>(n_min) + 1);
  const int found = tree_->knn(sp.center, n_min + 1, sc.knn_idx.data(), sc.knn_d2.data());
  double k = settings_.max_growth_steps + 1.0;
  if (found == n_min + 1)
    k = growth_steps(r, std::sqrt(sc.knn_d2[static_cast<std::size_t>(n_min)]), lambda);
  sp.capped = k > settings_.max_growth_steps;  // spec 1.4: bounded growth, then a plane fit
  if (sp.capped) k = settings_.max_growth_steps;
  const double r1 = r + k * lambda * r, g = std::max(r1, keep * r);
  sc.cand.clear();
  Collector collect(g * g * (1 + 1e-9), sc.cand);
  tree_->tree.findNeighbors(collect, sp.center.data(), nanoflann::SearchParams());
  float* d2 = room(sc.tmp, sc.cand.size());
  for (std::size_t j = 0; j < sc.cand.size(); ++j)
    d2[j] = static_cast<float>((points_[sc.cand[j]] - sp.center).squaredNorm());
  fill_list(sc.cand.data(), d2, sc.cand.size(), r1, g, sc, sp);
}

void SupportFinder::keep(const SupportScratch& sc, const CellSupport& sp, double keep,
                         SupportArena& arena, KeptSupport& out) const {
  out.center = sp.center;
  out.radius = std::max(sp.radius1, keep * sp.radius);
  out.arena = &arena;
  out.offset = arena.idx.size();
  out.count = sc.nlist;
  arena.idx.insert(arena.idx.end(), sc.list.begin(), sc.list.begin() + sc.nlist);
  // Appended, not resized and overwritten: no zero-filling of what is written next.
  for (std::size_t i = 0; i < sc.nlist; ++i) {
    const Eigen::Vector3d d = points_[sc.list[i]] - sp.center;
    arena.xyz.push_back(static_cast<float>(d.x()));
    arena.xyz.push_back(static_cast<float>(d.y()));
    arena.xyz.push_back(static_cast<float>(d.z()));
  }
}

}  // namespace mpuface::mpu
