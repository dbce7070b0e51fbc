// mpuface gallery list|check|remove --gallery G.db [--subject ID] [--json]: inspect and edit a
// gallery database. --subject takes a label, or else a subject id as `gallery list` prints it.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bake/template_mesh.hpp"
#include "cli/commands.hpp"
#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "service/quality_json.hpp"
#include "store/gallery_store.hpp"

namespace mpuface::cli {

namespace {

struct GalleryOptions {
  std::string gallery;
  std::string subject;
  bool json = false;
  std::string out;   // export: mesh file; backup: the copy
  std::string from;  // restore: the backup
};

enum class SubjectOption { kNone, kOptional, kRequired };

void add_common(CLI::App* cmd, GalleryOptions& o, SubjectOption subject) {
  cmd->add_option("--gallery", o.gallery, "Gallery database (.db)")->required();
  if (subject != SubjectOption::kNone) {
    auto* opt = cmd->add_option("--subject", o.subject, "Subject label (or id)");
    if (subject == SubjectOption::kRequired) opt->required();
  }
  cmd->add_flag("--json", o.json, "Machine-readable output");
}

// The subject whose label is `key`, else whose id is `key`; Error(kUsage) when none is.
SubjectRow find_subject(const GalleryStore& store, const std::string& key) {
  const std::vector<SubjectRow> subjects = store.subjects();
  for (const SubjectRow& s : subjects) {
    if (s.label == key) return s;
  }
  for (const SubjectRow& s : subjects) {
    if (std::to_string(s.id) == key) return s;
  }
  throw Error(ErrorKind::kUsage, store.path().string() + ": no subject '" + key +
                                     "' (mpuface gallery list shows the enrolled subjects)");
}

int run_list(const GalleryOptions& o) {
  const GalleryStore store = GalleryStore::open(o.gallery, false);
  std::vector<SubjectRow> subjects = store.subjects();
  std::vector<TemplateRow> templates = store.templates();
  if (!o.subject.empty()) {
    const SubjectRow only = find_subject(store, o.subject);
    subjects = {only};
    std::erase_if(templates, [&](const TemplateRow& t) { return t.subject_id != only.id; });
  }
  std::size_t bytes = 0;
  for (const TemplateRow& t : templates) bytes += t.bytes;
  const auto subject_bytes = [&](std::int64_t id) {
    std::size_t n = 0;
    for (const TemplateRow& t : templates) n += t.subject_id == id ? t.bytes : 0;
    return n;
  };

  if (o.json) {
    nlohmann::json out = {
        {"subjects", nlohmann::json::array()}, {"templates", templates.size()}, {"bytes", bytes}};
    for (const SubjectRow& s : subjects) {
      out["subjects"].push_back({{"id", s.id},
                                 {"label", s.label},
                                 {"templates", s.templates},
                                 {"bytes", subject_bytes(s.id)},
                                 {"created", s.created}});
    }
    // Every template listed (--subject: that subject's), with its scan's quality (null for one
    // enrolled before the gallery kept it).
    out["template_rows"] = nlohmann::json::array();
    for (const TemplateRow& t : templates) {
      out["template_rows"].push_back({{"id", t.id},
                                      {"subject", t.subject},
                                      {"source_name", t.source_name},
                                      {"created", t.created},
                                      {"bytes", t.bytes},
                                      {"checksum", t.checksum},
                                      {"quality", service::quality_json(t.quality)}});
    }
    std::printf("%s\n", out.dump(2).c_str());
    return 0;
  }
  std::printf("%s: %zu subjects, %zu templates, %zu bytes\n", o.gallery.c_str(), subjects.size(),
              templates.size(), bytes);
  if (!subjects.empty()) {
    std::printf("  %6s  %-24s %9s %12s  %s\n", "id", "label", "templates", "bytes", "created");
  }
  for (const SubjectRow& s : subjects) {
    std::printf("  %6lld  %-24s %9zu %12zu  %s\n", static_cast<long long>(s.id), s.label.c_str(),
                s.templates, subject_bytes(s.id), s.created.c_str());
  }
  if (!o.subject.empty()) {
    for (const TemplateRow& t : templates) {
      std::printf("    template %lld: %zu bytes, crc32 %08x, %s, from %s\n",
                  static_cast<long long>(t.id), t.bytes, static_cast<unsigned>(t.checksum),
                  t.created.c_str(), t.source_name.empty() ? "-" : t.source_name.c_str());
    }
  }
  return 0;
}

int run_check(const GalleryOptions& o) {
  const GalleryStore store = GalleryStore::open(o.gallery, false);
  const CheckReport report = store.check();
  const int rc = report.ok() ? 0 : exit_code(ErrorKind::kParse);
  if (o.json) {
    const nlohmann::json out = {{"ok", report.ok()},
                                {"templates", report.templates},
                                {"scans", report.scans},
                                {"problems", report.problems}};
    std::printf("%s\n", out.dump(2).c_str());
    return rc;
  }
  for (const std::string& p : report.problems) std::printf("%s\n", p.c_str());
  if (report.ok()) {
    std::printf("%s: OK (%zu templates, %zu scans)\n", o.gallery.c_str(), report.templates,
                report.scans);
  } else {
    std::printf("%s: %zu problems (%zu templates, %zu scans checked)\n", o.gallery.c_str(),
                report.problems.size(), report.templates, report.scans);
  }
  return rc;
}

// What a backup or a restore leaves in `store`, reported: {KEY: file, "gallery", "contents"} as
// JSON, else "WHAT (N subjects, M templates)".
int report_contents(const GalleryOptions& o, const GalleryStore& store, const char* key,
                    const std::string& file, const std::string& what) {
  const std::size_t subjects = store.subjects().size(), templates = store.templates().size();
  if (o.json) {
    const nlohmann::json out = {{key, file},
                                {"gallery", o.gallery},
                                {"contents", {{"subjects", subjects}, {"templates", templates}}}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%s (%zu subjects, %zu templates)\n", what.c_str(), subjects, templates);
  }
  return 0;
}

int run_backup(const GalleryOptions& o) {
  GalleryStore::open(o.gallery, false).backup(o.out);
  return report_contents(o, GalleryStore::open(o.out, false), "backup", o.out,
                         o.out + ": backup of " + o.gallery + ", checked");
}

int run_restore(const GalleryOptions& o) {
  GalleryStore store = GalleryStore::open(o.gallery, true);
  store.restore_from(o.from);
  return report_contents(o, store, "restored", o.from, o.gallery + ": restored from " + o.from);
}

int run_remove(const GalleryOptions& o) {
  GalleryStore store = GalleryStore::open(o.gallery, false);
  const SubjectRow subject = find_subject(store, o.subject);
  const std::size_t removed = store.remove_subject(subject.label);
  if (o.json) {
    const nlohmann::json out = {
        {"removed", {{"id", subject.id}, {"label", subject.label}, {"templates", removed}}}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("%s: removed subject %lld '%s' and %zu templates\n", o.gallery.c_str(),
                static_cast<long long>(subject.id), subject.label.c_str(), removed);
  }
  return 0;
}

// Rewrites the templates of an older template format in the current one (an exact conversion:
// every sample and score stays the same).
int run_upgrade(const GalleryOptions& o) {
  GalleryStore store = GalleryStore::open(o.gallery, false);
  const std::size_t total = store.templates().size();
  const std::size_t upgraded = store.upgrade_templates();
  if (o.json) {
    const nlohmann::json out = {
        {"upgraded", upgraded}, {"templates", total}, {"format", kTemplateFormatVersion}};
    std::printf("%s\n", out.dump(2).c_str());
  } else if (upgraded == 0) {
    std::printf("%s: all %zu templates already in template format %u\n", o.gallery.c_str(), total,
                kTemplateFormatVersion);
  } else {
    std::printf("%s: %zu of %zu templates rewritten in template format %u\n", o.gallery.c_str(),
                upgraded, total, kTemplateFormatVersion);
  }
  return 0;
}

// The zero set of each of the subject's templates as a mesh, and its registered scan beside it
// (OUT with "_scan" before the extension), so the two can be rendered side by side. With several
// templates each file also carries the template id: OUT_ID.ext and OUT_ID_scan.ext.
int run_export(const GalleryOptions& o) {
  GalleryStore store = GalleryStore::open(o.gallery, false);
  const SubjectRow subject = find_subject(store, o.subject);
  std::vector<GalleryStore::Loaded> mine;
  for (GalleryStore::Loaded& t : store.load_templates()) {
    if (t.row.subject_id == subject.id) mine.push_back(std::move(t));
  }
  if (mine.empty())
    throw Error(ErrorKind::kUsage, "subject '" + subject.label + "' has no template");
  const std::filesystem::path out = o.out;
  const auto named = [&out](const std::string& suffix) {
    std::filesystem::path p = out;
    return p.replace_filename(out.stem().string() + suffix + out.extension().string());
  };
  nlohmann::json files = nlohmann::json::array();
  for (const GalleryStore::Loaded& t : mine) {
    const std::string id = mine.size() > 1 ? "_" + std::to_string(t.row.id) : "";
    const std::filesystem::path mesh_out = named(id), scan_out = named(id + "_scan");
    const Scan mesh = template_mesh(t.tmpl.grid);
    write_scan(mesh, mesh_out);
    write_scan(store.load_scan(t.row.id), scan_out);
    files.push_back({{"id", t.row.id},
                     {"mesh", mesh_out.string()},
                     {"vertices", mesh.points.size()},
                     {"triangles", mesh.triangles.size()},
                     {"scan", scan_out.string()}});
    if (!o.json) {
      std::printf("%s: template %lld of '%s' as %zu vertices, %zu triangles; its scan in %s\n",
                  mesh_out.string().c_str(), static_cast<long long>(t.row.id),
                  subject.label.c_str(), mesh.points.size(), mesh.triangles.size(),
                  scan_out.string().c_str());
    }
  }
  if (o.json) {
    const nlohmann::json j = {{"subject", subject.label}, {"templates", std::move(files)}};
    std::printf("%s\n", j.dump(2).c_str());
  }
  return 0;
}

}  // namespace

void add_gallery_command(CLI::App& app, const GlobalOptions& global, Handler& handler) {
  auto* cmd = app.add_subcommand("gallery", "List, check or edit a gallery database");
  cmd->require_subcommand(1);
  auto options = std::make_shared<GalleryOptions>();

  auto* list = cmd->add_subcommand("list", "Subjects with their template counts and sizes");
  add_common(list, *options, SubjectOption::kOptional);
  list->callback([&handler, options] { handler = [options] { return run_list(*options); }; });

  auto* check = cmd->add_subcommand("check", "Verify every checksum and that every blob decodes");
  add_common(check, *options, SubjectOption::kNone);
  check->callback([&handler, options] { handler = [options] { return run_check(*options); }; });

  auto* remove = cmd->add_subcommand("remove", "Remove a subject with its templates and scans");
  add_common(remove, *options, SubjectOption::kRequired);
  remove->callback([&handler, options] { handler = [options] { return run_remove(*options); }; });

  auto* backup = cmd->add_subcommand(
      "backup", "Copy the gallery to a new file, consistently, while others may use it");
  add_common(backup, *options, SubjectOption::kNone);
  backup->add_option("--out", options->out, "The backup file (must not exist)")->required();
  backup->callback([&handler, options] { handler = [options] { return run_backup(*options); }; });

  auto* restore =
      cmd->add_subcommand("restore", "Replace the gallery's contents by a backup (checked first)");
  add_common(restore, *options, SubjectOption::kNone);
  restore->add_option("--from", options->from, "The backup file")->required();
  restore->callback([&handler, options] { handler = [options] { return run_restore(*options); }; });

  auto* upgrade = cmd->add_subcommand(
      "upgrade", "Rewrite templates of an older template format in the current one (exactly)");
  add_common(upgrade, *options, SubjectOption::kNone);
  upgrade->callback([&handler, options] { handler = [options] { return run_upgrade(*options); }; });

  auto* exp =
      cmd->add_subcommand("export", "Write each of a subject's template surfaces as a mesh");
  add_common(exp, *options, SubjectOption::kRequired);
  exp->add_option("--out", options->out, "Mesh file (.ply or .wrl)")->required();
  exp->callback([&handler, options] { handler = [options] { return run_export(*options); }; });

  add_gallery_cohort_command(cmd, "cohort", global, handler);
  add_gallery_shard_commands(cmd, handler);
}

}  // namespace mpuface::cli
