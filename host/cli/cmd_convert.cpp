// mpuface convert IN OUT: any readable format to PLY or VRML, chosen by OUT's extension.
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/scan_options_cli.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"

namespace mpuface::cli {

namespace {

struct ConvertOptions {
  std::string in, out;
  bool ascii = false;
  bool json = false;
  ScanOptionsCli read;
};

int run_convert(const ConvertOptions& o) {
  const ScanFormat format = format_from_extension(o.out);
  if (format != ScanFormat::kPly && format != ScanFormat::kVrml) {
    throw Error(ErrorKind::kUsage, o.out + ": can only write .ply or .wrl files");
  }
  const Scan scan = read_scan(o.in, scan_read_options(o.read));
  if (o.ascii && std::filesystem::path(o.out).extension() != ".ply") {
    std::fprintf(stderr, "note: --ascii has no effect on %s: only PLY has a binary form\n",
                 o.out.c_str());
  }
  write_scan(scan, o.out, WriteOptions{.binary = !o.ascii});
  if (o.json) {
    const nlohmann::json out = {{"in", o.in},
                                {"out", o.out},
                                {"points", scan.points.size()},
                                {"triangles", scan.triangles.size()},
                                {"normals", scan.has_normals()},
                                {"binary", format == ScanFormat::kPly && !o.ascii}};
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s -> %s: %zu points, %zu triangles%s\n", o.in.c_str(), o.out.c_str(),
              scan.points.size(), scan.triangles.size(), scan.has_normals() ? ", normals" : "");
  return 0;
}

}  // namespace

void add_convert_command(CLI::App& app, const GlobalOptions&, Handler& handler) {
  auto* cmd = app.add_subcommand("convert", "Convert a scan between formats (by extension)");
  auto o = std::make_shared<ConvertOptions>();
  cmd->add_option("IN", o->in, "Input scan (.ply .obj .off .wrl .abs .bnt .xyz .pcd, depth .png)")
      ->required();
  cmd->add_option("OUT", o->out, "Output scan (.ply or .wrl)")->required();
  cmd->add_flag("--ascii", o->ascii, "Write ascii PLY instead of binary little-endian");
  cmd->add_flag("--json", o->json, "Machine-readable summary");
  add_scan_read_options(cmd, o->read);
  cmd->callback([&handler, o] { handler = [o] { return run_convert(*o); }; });
}

}  // namespace mpuface::cli
