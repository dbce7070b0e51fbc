// The concrete matchers (each in its own file) and the score.
#pragma once

#include <memory>

#include "match/matcher.hpp"
#include "registration/score.hpp"

namespace mpuface {

// adaptive_cpu.cpp: correspondences y = p - f(p) n from the baked template (Hu & Liu eq. 6),
// sampled with the C++ sampler (gallery/bake): the oracle of the OpenCL kernels.
std::unique_ptr<Matcher> make_adaptive_cpu_matcher();

// adaptive_ocl.cpp: the same algorithm as adaptive-cpu, the whole ICP loop of many (probe,
// template) pairs in one OpenCL launch (kernels/icp_batch.cl), a work-group a pair.
std::unique_ptr<Matcher> make_adaptive_ocl_matcher(const MatcherOptions& options);

// kdtree_matcher.cpp: nearest neighbour on the registered gallery scan (nanoflann via KdTree),
// point-to-plane with the gallery normal (or point-to-point when `point_to_plane` is false).
std::unique_ptr<Matcher> make_kdtree_matcher(bool point_to_plane = true);
// "kdtree-classic": the papers' classic ICP baseline, point-to-point on the whole face
// with no trimming (every point at every iteration); give it whole-face probes and gallery scans
// (matcher_whole_face, the matcher table in matcher.hpp).
std::unique_ptr<Matcher> make_kdtree_classic_matcher();

// embree_matcher.cpp: correspondences on the registered gallery mesh with Embree:
// the closest point (rtcPointQuery) or, when `ray` is true, the intersection of the probe
// normal's line with the mesh (rays cast both ways).
std::unique_ptr<Matcher> make_embree_matcher(bool ray);

}  // namespace mpuface
