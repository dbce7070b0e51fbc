// mpuface gallery shard --gallery G.db --parts R --out DIR [--json] and
// mpuface gallery merge --out G.db (--shards DIR | SHARD...) [--json]: a gallery split by
// subject into R normal gallery files, and the files put back (store/gallery_shard.hpp).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "mpuface/error.hpp"
#include "store/gallery_shard.hpp"

namespace mpuface::cli {

namespace {

struct ShardOptions {
  std::string gallery, out, shards_dir;
  std::size_t parts = 2;
  std::vector<std::string> shards;
  bool json = false;
};

nlohmann::json summary_json(const ShardSummary& s) {
  return {{"path", s.path.string()},
          {"part", s.part},
          {"subjects", s.subjects},
          {"templates", s.templates}};
}

int run_shard(const ShardOptions& o) {
  const std::vector<ShardSummary> shards = shard_gallery(o.gallery, o.parts, o.out);
  if (o.json) {
    nlohmann::json j = {
        {"gallery", o.gallery}, {"parts", o.parts}, {"shards", nlohmann::json::array()}};
    for (const ShardSummary& s : shards) j["shards"].push_back(summary_json(s));
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    for (const ShardSummary& s : shards) {
      std::printf("%s: part %zu of %zu, %zu subjects, %zu templates\n", s.path.string().c_str(),
                  s.part, o.parts, s.subjects, s.templates);
    }
  }
  return 0;
}

// The shards of DIR: its .db files that are shards, in name order.
std::vector<std::filesystem::path> shards_in(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) {
    throw Error(ErrorKind::kIo, dir + ": no such folder of shards");
  }
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".db") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw Error(ErrorKind::kUsage, dir + ": no .db files (shards) in it");
  return out;
}

int run_merge(const ShardOptions& o) {
  if (o.shards_dir.empty() == o.shards.empty()) {
    throw Error(ErrorKind::kUsage,
                "gallery merge: give the shards either as --shards DIR or as files");
  }
  std::vector<std::filesystem::path> files =
      o.shards.empty() ? shards_in(o.shards_dir)
                       : std::vector<std::filesystem::path>(o.shards.begin(), o.shards.end());
  const ShardSummary s = merge_shards(files, o.out);
  if (o.json) {
    nlohmann::json j = summary_json(s);
    j["shards"] = files.size();
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("%s: %zu shards merged, %zu subjects, %zu templates\n", s.path.string().c_str(),
                files.size(), s.subjects, s.templates);
  }
  return 0;
}

}  // namespace

void add_gallery_shard_commands(CLI::App* gallery, Handler& handler) {
  auto o = std::make_shared<ShardOptions>();
  auto* shard = gallery->add_subcommand(
      "shard",
      "Split a gallery by subject into --parts normal gallery files in --out (GALLERY.P-of-R.db): "
      "a subject's templates stay together; ids, cohort statistics and calibration are kept");
  shard->add_option("--gallery", o->gallery, "Gallery database")->required();
  shard->add_option("--parts", o->parts, "Shards")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  shard->add_option("--out", o->out, "Folder for the shards (created if missing)")->required();
  shard->add_flag("--json", o->json, "Machine-readable output");
  shard->callback([&handler, o] { handler = [o] { return run_shard(*o); }; });

  auto* merge = gallery->add_subcommand(
      "merge", "Put every shard of one split back into one gallery (checked first)");
  merge->add_option("--out", o->out, "The merged gallery (must not exist)")->required();
  merge->add_option("--shards", o->shards_dir, "A folder of shards (its .db files)");
  merge->add_option("SHARD", o->shards, "Shard files");
  merge->add_flag("--json", o->json, "Machine-readable output");
  merge->callback([&handler, o] { handler = [o] { return run_merge(*o); }; });
}

}  // namespace mpuface::cli
