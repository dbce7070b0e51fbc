// The Python module `mpuface` (pybind11) over the library API (mpuface/engine.hpp): scans to and
// from numpy arrays, the Engine (open, enroll, identify, verify, remove, stats), results as
// plain objects with named fields, and every non-ok Status raised as mpuface.Error carrying
// the status code. Matching and preparation release the GIL, so Python threads identify in
// parallel as the Engine allows.
#include <memory>
#include <string>

#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "api/status.hpp"
#include "mpuface/engine.hpp"
#include "mpuface/scan_io.hpp"

namespace py = pybind11;
using namespace mpuface;

namespace {

// mpuface.Error, kept for the life of the process (never released at interpreter exit).
PyObject* g_error = nullptr;

void raise_on(const Status& s) {
  if (s.ok()) return;
  py::gil_scoped_acquire gil;  // raised from code that released the GIL
  const py::object type = py::reinterpret_borrow<py::object>(g_error);
  const py::object e = type(s.message, std::string(api::status_code_key(s.code)));
  PyErr_SetObject(g_error, e.ptr());
  throw py::error_already_set();
}

// A scan from numpy: points (N, 3) in mm, optional normals (N, 3).
Scan scan_from(const py::array_t<float, py::array::c_style | py::array::forcecast>& points,
               const py::object& normals) {
  if (points.ndim() != 2 || points.shape(1) != 3) {
    throw py::value_error("points must be an (N, 3) array");
  }
  Scan s;
  const auto p = points.unchecked<2>();
  for (py::ssize_t i = 0; i < p.shape(0); ++i) s.points.emplace_back(p(i, 0), p(i, 1), p(i, 2));
  if (!normals.is_none()) {
    const auto n = normals.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>();
    if (n.ndim() != 2 || n.shape(0) != points.shape(0) || n.shape(1) != 3) {
      throw py::value_error("normals must be an (N, 3) array like points");
    }
    const auto u = n.unchecked<2>();
    for (py::ssize_t i = 0; i < u.shape(0); ++i) s.normals.emplace_back(u(i, 0), u(i, 1), u(i, 2));
  }
  return s;
}

py::array_t<float> rows(const std::vector<Eigen::Vector3f>& v) {
  py::array_t<float> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int a = 0; a < 3; ++a) o(static_cast<py::ssize_t>(i), a) = v[i][a];
  }
  return out;
}

// read_scan(path) -> {"points": (N, 3), "normals": (N, 3) or None, "triangles": (M, 3)}
py::dict read_scan_py(const std::string& path) {
  Scan s;
  {
    py::gil_scoped_release release;
    raise_on(read_scan_file(path, s));
  }
  py::dict d;
  d["points"] = rows(s.points);
  d["normals"] = s.has_normals() ? py::object(rows(s.normals)) : py::none();
  py::array_t<std::int64_t> tri({static_cast<py::ssize_t>(s.triangles.size()), py::ssize_t{3}});
  auto t = tri.mutable_unchecked<2>();
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    for (int a = 0; a < 3; ++a) t(static_cast<py::ssize_t>(i), a) = s.triangles[i][a];
  }
  d["triangles"] = tri;
  return d;
}

// The probe or scan argument: a path (str), or an (N, 3) array of points.
Scan scan_arg(const py::object& scan) {
  if (py::isinstance<py::str>(scan)) {
    Scan s;
    const std::string path = scan.cast<std::string>();
    py::gil_scoped_release release;
    raise_on(read_scan_file(path, s));
    return s;
  }
  return scan_from(scan.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>(),
                   py::none());
}

class PyEngine {
 public:
  PyEngine(const std::string& gallery, const std::string& matcher, const std::string& device,
           double verify_threshold, bool create) {
    EngineSettings s;
    s.matcher = matcher;
    s.device = device;
    s.verify_threshold = verify_threshold;
    s.create = create;
    py::gil_scoped_release release;
    raise_on(Engine::open(gallery, s, engine_));
  }
  Enrollment enroll(const py::object& scan, const std::string& subject) {
    const Scan s = scan_arg(scan);
    Enrollment out;
    py::gil_scoped_release release;
    raise_on(engine_->enroll(s, subject, out));
    return out;
  }
  IdentifyResult identify(const py::object& probe, std::size_t k) {
    const Scan s = scan_arg(probe);
    IdentifyResult out;
    py::gil_scoped_release release;
    raise_on(engine_->identify(s, k, out));
    return out;
  }
  VerifyResult verify(const py::object& probe, const std::string& subject) {
    const Scan s = scan_arg(probe);
    VerifyResult out;
    py::gil_scoped_release release;
    raise_on(engine_->verify(s, subject, out));
    return out;
  }
  std::size_t remove(const std::string& subject) {
    std::size_t removed = 0;
    py::gil_scoped_release release;
    raise_on(engine_->remove(subject, &removed));
    return removed;
  }
  EngineStats stats() const { return engine_->stats(); }

 private:
  std::unique_ptr<Engine> engine_;
};

}  // namespace

PYBIND11_MODULE(mpuface, m) {
  m.doc() = "3D face recognition from scans: MPU implicit templates, adaptive ICP on OpenCL";
  m.attr("__version__") = version_string();
  // mpuface.Error(message, code): code is the status name ("refused_input", "not_found", ...).
  py::dict ns;
  py::exec(R"(
class Error(RuntimeError):
    """A call that did not succeed; `code` is the JSON error key ("refused_input", "no_landmarks", "not_found", "io_error", ...)."""
    def __init__(self, message, code):
        super().__init__(message)
        self.code = code
)",
           py::globals(), ns);
  py::object error = ns["Error"];
  error.attr("__module__") = "mpuface";
  m.attr("Error") = error;
  g_error = error.release().ptr();  // one reference kept for good

  py::class_<AcquisitionQuality>(m, "Quality")
      .def_readonly("landmark_method", &AcquisitionQuality::landmark_method)
      .def_readonly("landmark_confidence", &AcquisitionQuality::landmark_confidence)
      .def_readonly("fallback_used", &AcquisitionQuality::fallback_used)
      .def_readonly("spacing_mm", &AcquisitionQuality::spacing_mm)
      .def_readonly("noise_mm", &AcquisitionQuality::noise_mm)
      .def_readonly("weak", &AcquisitionQuality::weak);
  py::class_<RankedCandidate>(m, "Candidate")
      .def_readonly("rank", &RankedCandidate::rank)
      .def_readonly("subject", &RankedCandidate::subject)
      .def_readonly("template_id", &RankedCandidate::template_id)
      .def_readonly("score", &RankedCandidate::score)
      .def_readonly("normalised_score", &RankedCandidate::normalised_score)
      .def_readonly("mse_mm2", &RankedCandidate::mse_mm2)
      .def_readonly("inlier_fraction", &RankedCandidate::inlier_fraction)
      .def("__repr__", [](const RankedCandidate& c) {
        return "Candidate(rank=" + std::to_string(c.rank) + ", subject='" + c.subject +
               "', score=" + std::to_string(c.score) + ")";
      });
  py::class_<IdentifyResult>(m, "IdentifyResult")
      .def_readonly("candidates", &IdentifyResult::candidates)
      .def_readonly("templates", &IdentifyResult::templates)
      .def_readonly("frames", &IdentifyResult::frames)
      .def_readonly("mate_found", &IdentifyResult::mate_found)
      .def_readonly("decision_score", &IdentifyResult::decision_score)
      .def_readonly("decision_threshold", &IdentifyResult::decision_threshold)
      .def_readonly("calibrated", &IdentifyResult::calibrated)
      .def_readonly("total_ms", &IdentifyResult::total_ms)
      .def_readonly("quality", &IdentifyResult::quality);
  py::class_<VerifyResult>(m, "VerifyResult")
      .def_readonly("subject", &VerifyResult::subject)
      .def_readonly("score", &VerifyResult::score)
      .def_readonly("normalised_score", &VerifyResult::normalised_score)
      .def_readonly("threshold", &VerifyResult::threshold)
      .def_readonly("accepted", &VerifyResult::accepted)
      .def_readonly("template_id", &VerifyResult::template_id)
      .def_readonly("frames", &VerifyResult::frames)
      .def_readonly("calibrated", &VerifyResult::calibrated)
      .def_readonly("quality", &VerifyResult::quality);
  py::class_<Enrollment>(m, "Enrollment")
      .def_readonly("template_id", &Enrollment::template_id)
      .def_readonly("landmarks", &Enrollment::landmarks)
      .def_readonly("quality", &Enrollment::quality);
  py::class_<EngineStats>(m, "Stats")
      .def_readonly("gallery", &EngineStats::gallery)
      .def_readonly("matcher", &EngineStats::matcher)
      .def_readonly("device", &EngineStats::device)
      .def_readonly("subjects", &EngineStats::subjects)
      .def_readonly("templates", &EngineStats::templates);

  m.def("read_scan", &read_scan_py, py::arg("path"),
        "Reads a scan file (PLY, OBJ, OFF, VRML, ABS, BNT, XYZ, PCD): a dict of numpy arrays "
        "'points' (N, 3) mm, 'normals' (N, 3) or None, 'triangles' (M, 3)");
  py::class_<PyEngine>(m, "Engine")
      .def(py::init<const std::string&, const std::string&, const std::string&, double, bool>(),
           py::arg("gallery"), py::arg("matcher") = "adaptive", py::arg("device") = "",
           py::arg("verify_threshold") = kDefaultVerifyThreshold, py::arg("create") = true,
           "Opens (creates) a gallery database")
      .def_static(
          "open",
          [](const std::string& gallery, const std::string& matcher, const std::string& device) {
            return std::make_unique<PyEngine>(gallery, matcher, device, kDefaultVerifyThreshold,
                                              true);
          },
          py::arg("gallery"), py::arg("matcher") = "adaptive", py::arg("device") = "")
      .def("enroll", &PyEngine::enroll, py::arg("scan"), py::arg("subject"),
           "Enrolls a scan (a path, or an (N, 3) array of points in mm) for subject")
      .def("identify", &PyEngine::identify, py::arg("probe"), py::arg("k") = 10)
      .def("verify", &PyEngine::verify, py::arg("probe"), py::arg("subject"))
      .def("remove", &PyEngine::remove, py::arg("subject"))
      .def("stats", &PyEngine::stats);
}
