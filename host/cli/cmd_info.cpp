// mpuface info SCAN [--json]: counts, bounding box, spacing, boundary edges of a scan file.
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/scan_options_cli.hpp"
#include "geometry/scan_stats.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface::cli {

namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
  ScanOptionsCli read;
};

int run_info(const InfoOptions& o) {
  const Scan scan = read_scan(o.path, scan_read_options(o.read));
  const ScanStats s = compute_stats(scan);
  const auto vec = [](const Eigen::Vector3f& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  if (o.json) {
    const nlohmann::json out = {{"points", s.points},
                                {"triangles", s.triangles},
                                {"normals", s.normals},
                                {"colors", s.colors},
                                {"bbox", {{"min", vec(s.bbox_min)}, {"max", vec(s.bbox_max)}}},
                                {"spacing_mm", s.spacing_mm},
                                {"boundary_edges", s.boundary_edges},
                                {"boundary_loops", s.boundary_loops},
                                {"non_manifold_edges", s.non_manifold_edges},
                                {"unreferenced_points", s.unreferenced_points}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  const Eigen::Vector3f size = s.bbox_max - s.bbox_min;
  std::printf("%s\n", o.path.c_str());
  std::printf("  points      %zu%s%s\n", s.points, s.normals ? ", with normals" : "",
              s.colors ? ", with colours" : "");
  std::printf("  triangles   %zu\n", s.triangles);
  std::printf("  bbox min    %.3f %.3f %.3f mm\n", s.bbox_min.x(), s.bbox_min.y(), s.bbox_min.z());
  std::printf("  bbox max    %.3f %.3f %.3f mm\n", s.bbox_max.x(), s.bbox_max.y(), s.bbox_max.z());
  std::printf("  size        %.1f x %.1f x %.1f mm\n", size.x(), size.y(), size.z());
  std::printf("  spacing     %.3f mm (%s)\n", s.spacing_mm,
              s.triangles ? "mean edge length" : "mean nearest-neighbour distance");
  if (s.triangles) {
    std::printf("  boundary    %zu edges in %zu loops (rim and holes)\n", s.boundary_edges,
                s.boundary_loops);
    std::printf("  non-manifold edges %zu, unreferenced points %zu\n", s.non_manifold_edges,
                s.unreferenced_points);
  }
  return 0;
}

}  // namespace

void add_info_command(CLI::App& app, const GlobalOptions&, Handler& handler) {
  auto* cmd = app.add_subcommand("info", "Describe a scan or mesh file");
  auto o = std::make_shared<InfoOptions>();
  cmd->add_option("SCAN", o->path,
                  "Scan file (.ply .obj .off .wrl .abs .bnt .xyz .pcd, depth .png)")
      ->required();
  cmd->add_flag("--json", o->json, "Machine-readable output");
  add_scan_read_options(cmd, o->read);
  cmd->callback([&handler, o] { handler = [o] { return run_info(*o); }; });
}

}  // namespace mpuface::cli
