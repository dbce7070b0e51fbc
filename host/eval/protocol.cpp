// GavabDB's identification protocol (evaluation-anchors.md Sect. 4): one neutral frontal scan a
// subject enrolled (frontal1), every other scan a probe reported by category.
#include "eval/protocol.hpp"

#include <algorithm>
#include <map>
#include <regex>
#include <set>

#include "mpuface/error.hpp"
#include "mpuface/manifest.hpp"

namespace mpuface::eval {
namespace {

struct Row {
  std::string subject, role, category;
  std::filesystem::path path;
};

// GavabDB names: cara<N>_<category>.<ext>, any scan format the readers know.
std::vector<Row> rows_from_names(const std::filesystem::path& dir) {
  static const std::regex name(R"(^(cara[0-9]+)_([A-Za-z0-9]+)\.(wrl|ply|obj|off|abs|xyz)$)",
                               std::regex::icase);
  std::vector<Row> rows;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, name)) rows.push_back({m[1], "", m[2], entry.path()});
  }
  if (ec) throw Error(ErrorKind::kIo, dir.string() + ": cannot list the folder: " + ec.message());
  // Natural order (cara2 before cara10), then category.
  auto number = [](const std::string& s) { return std::stoul(s.substr(4)); };
  std::sort(rows.begin(), rows.end(), [&](const Row& a, const Row& b) {
    if (a.subject != b.subject) return number(a.subject) < number(b.subject);
    return a.path.filename() < b.path.filename();
  });
  return rows;
}

std::string count_by_category(const std::vector<std::string>& cats) {
  std::map<std::string, std::size_t> n;
  std::vector<std::string> order;
  for (const std::string& c : cats) {
    if (n[c]++ == 0) order.push_back(c);
  }
  std::string out;
  for (const std::string& c : order) {
    out += (out.empty() ? "" : ", ") + c + " " + std::to_string(n[c]);
  }
  return out;
}

}  // namespace

Protocol make_protocol(const std::filesystem::path& dir, const std::string& gallery_category,
                       const std::vector<std::string>& probe_categories, bool use_roles,
                       bool require_probes) {
  Protocol p;
  std::vector<Row> rows;
  const std::filesystem::path manifest_path = dir / "manifest.csv";
  if (std::filesystem::exists(manifest_path)) {
    p.from_manifest = true;
    for (const ManifestEntry& e : read_manifest(manifest_path).entries) {
      rows.push_back({e.subject, e.role, e.category, dir / e.path});
    }
  } else {
    if (!std::filesystem::is_directory(dir)) {
      throw Error(ErrorKind::kIo, dir.string() + ": no such dataset folder");
    }
    rows = rows_from_names(dir);
    if (rows.empty()) {
      throw Error(ErrorKind::kUsage, dir.string() +
                                         " has neither a manifest.csv nor GavabDB-named scans "
                                         "(cara<N>_<category>.wrl)");
    }
  }
  const bool has_gallery_role =
      std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.role == "gallery"; });
  const bool has_probe_role =
      std::any_of(rows.begin(), rows.end(), [](const Row& r) { return r.role == "probe"; });
  p.manifest_roles = use_roles && has_gallery_role && has_probe_role;
  auto wanted = [&](const std::string& category) {
    return probe_categories.empty() || std::find(probe_categories.begin(), probe_categories.end(),
                                                 category) != probe_categories.end();
  };
  // Several gallery categories ("frontal1,frontal2"): a template of each a subject, the
  // first scan of each category (several captures a subject).
  std::set<std::string> gallery_set;
  for (std::size_t at = 0; at <= gallery_category.size();) {
    const std::size_t comma = std::min(gallery_category.find(',', at), gallery_category.size());
    if (comma > at) gallery_set.insert(gallery_category.substr(at, comma - at));
    at = comma + 1;
  }
  std::set<std::pair<std::string, std::string>> enrolled;
  std::vector<std::string> gallery_cats, probe_cats;
  for (const Row& r : rows) {
    bool gallery = false, probe = false;
    if (p.manifest_roles) {
      gallery = r.role == "gallery";
      probe = r.role == "probe" && wanted(r.category);
    } else {
      const bool in_gallery = gallery_set.count(r.category) > 0;
      gallery = in_gallery && enrolled.insert({r.subject, r.category}).second;
      probe = !in_gallery && wanted(r.category);
    }
    if (gallery) {
      p.gallery.push_back({r.subject, r.path});
      gallery_cats.push_back(r.category);
    } else if (probe) {
      p.probes.push_back({r.subject, r.category, r.path});
      probe_cats.push_back(r.category);
    }
  }
  const std::string source = p.from_manifest ? "manifest.csv" : "GavabDB file names";
  if (p.gallery.empty()) {
    throw Error(ErrorKind::kUsage, dir.string() + ": no gallery scans (" +
                                       (p.manifest_roles ? std::string("role 'gallery'")
                                                         : "category '" + gallery_category + "'") +
                                       " in " + source + ")");
  }
  if (p.probes.empty() && require_probes) {
    throw Error(ErrorKind::kUsage,
                dir.string() + ": no probe scans in " + source + " for the categories asked for");
  }
  p.description =
      "gallery = " +
      (p.manifest_roles ? std::string("manifest role 'gallery'")
                        : "the first '" + gallery_category + "' scan of each subject" +
                              (gallery_set.size() > 1 ? " (each category)" : "")) +
      " (" + std::to_string(p.gallery.size()) + ": " + count_by_category(gallery_cats) +
      "); probes = " +
      (p.manifest_roles ? std::string("manifest role 'probe'") : std::string("every other scan")) +
      " (" + std::to_string(p.probes.size()) + ": " + count_by_category(probe_cats) + "), from " +
      source;
  return p;
}

}  // namespace mpuface::eval
