// Helpers shared by the report writers (report.cpp, report_json.cpp, report_markdown.cpp);
// internal to them, not part of the report interface.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/format.hpp"
#include "eval/eval.hpp"

namespace mpuface::eval::detail {

using ::mpuface::format;  // core/format.hpp

// The rows of every per-category table: report.categories in its order (kCategoryNames order
// first, as run_eval sorts it), then any category a matcher has that the list lacks.
std::vector<std::string> report_categories(const EvalReport& report);

// The identification of `category` for `m`, or nullptr when the matcher has none.
const Identification* find_category(const MatcherEval& m, const std::string& category);

// The kd-tree baseline (the speed reference), or nullptr when absent or failed.
const MatcherEval* kdtree_reference(const EvalReport& report);

// kdtree ms per match / this matcher's (> 1 = faster than the kd-tree); 0 when not defined.
double speedup_vs_kdtree(const EvalReport& report, const MatcherEval& m);

// The shortest text that reads back as exactly `value` (std::to_chars); "" for NaN/inf.
std::string number_text(double value);

// The open-set section of report.md ("" without non-mated searches), and one matcher's
// open-set figures in report.json (report_open_set.cpp).
std::string open_set_section(const EvalReport& report);
nlohmann::ordered_json open_set_json(const OpenSet& open_set);
// The calibrated thresholds' section ("" where no matcher has them) and JSON (null: none).
std::string calibrated_section(const EvalReport& report);
nlohmann::ordered_json calibrated_json(const MatcherEval& m);

}  // namespace mpuface::eval::detail
