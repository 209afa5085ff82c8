// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// The Python module limo_calib: the library's calibration, readers, assembly and simulator over
// numpy arrays. Recordings hold the C++ limo::Recording (points are copied once, into it, and
// shown back as read-only numpy views of its storage); rigs and configs are YAML files or dicts
// with the YAML's keys, read by the library's own readers; limo::Error becomes one exception
// class per ErrorCode; the GIL is released while reading, simulating and calibrating.
#include <dlfcn.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "convert.hpp"
#include "limo/bag/bag.hpp"
#include "limo/core/data_files.hpp"
#include "limo/limo.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/sim/simulate.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace limo::python {
namespace {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double),
              "points are shown as N x 3 views of std::vector<Eigen::Vector3d>");

// ---------------------------------------------------------------------------------------------
// Exceptions: limo_calib.Error and one subclass per ErrorCode.
// ---------------------------------------------------------------------------------------------

struct ErrorClass {
  ErrorCode code;
  const char* name;
  const char* doc;
};

constexpr ErrorClass kErrorClasses[] = {
    {ErrorCode::kInvalidConfig,
     "ConfigError",
     "A bad parameter, option or config/rig key (the CLI's exit code 3)."},
    {ErrorCode::kIo, "IoError", "A file that cannot be read or written (exit code 4)."},
    {ErrorCode::kParse, "ParseError", "A malformed file: YAML, PCD, PLY, CSV, bag (exit code 5)."},
    {ErrorCode::kInvalidInput,
     "InputError",
     "Unusable data: wrong shapes, NaN, an encoder that does not cover the points, a missing "
     "topic (exit code 6)."},
    {ErrorCode::kDegenerate,
     "DegenerateError",
     "Too few planes or normal directions to calibrate (exit code 7)."},
    {ErrorCode::kNotConverged, "NotConvergedError", "The solver failed (exit code 8)."},
};

PyObject* g_error = nullptr;                               // limo_calib.Error
PyObject* g_error_classes[std::size(kErrorClasses)] = {};  // its subclasses, as kErrorClasses

PyObject* ErrorClassOf(ErrorCode code) {
  for (std::size_t i = 0; i < std::size(kErrorClasses); ++i)
    if (kErrorClasses[i].code == code) return g_error_classes[i];
  return g_error;
}

void RegisterErrors(py::module_& m) {
  g_error = PyErr_NewExceptionWithDoc(
      "limo_calib.Error",
      "Base of every limo_calib error (a RuntimeError). str(e) is the message the CLI prints; "
      "e.code is the error kind as the CLI names it ('invalid configuration', 'i/o error', ...).",
      PyExc_RuntimeError,
      nullptr);
  if (!g_error) throw py::error_already_set();
  m.attr("Error") = py::handle(g_error);  // the module keeps a reference, g_error one more
  for (std::size_t i = 0; i < std::size(kErrorClasses); ++i) {
    const std::string qualified = std::string("limo_calib.") + kErrorClasses[i].name;
    g_error_classes[i] =
        PyErr_NewExceptionWithDoc(qualified.c_str(), kErrorClasses[i].doc, g_error, nullptr);
    if (!g_error_classes[i]) throw py::error_already_set();
    m.attr(kErrorClasses[i].name) = py::handle(g_error_classes[i]);
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyObject* type = ErrorClassOf(e.code());
      // A message may name a file whose name is not UTF-8: replaced, never a second error.
      const std::string what = e.what();
      const py::object message = py::reinterpret_steal<py::object>(
          PyUnicode_DecodeUTF8(what.data(), static_cast<py::ssize_t>(what.size()), "replace"));
      py::object exc = py::reinterpret_borrow<py::object>(type)(message);
      exc.attr("code") = ToString(e.code());
      PyErr_SetObject(type, exc.ptr());
    }
  });
}

[[noreturn]] void Throw(ErrorCode code, const std::string& message) { throw Error(code, message); }

// ---------------------------------------------------------------------------------------------
// Arrays.
// ---------------------------------------------------------------------------------------------

void MakeReadOnly(py::array& a) { a.attr("setflags")("write"_a = false); }

// A read-only view of `data` (n rows of `cols` values of T, rows `row_bytes` apart) kept alive
// by `base`.
template <class T>
py::array View(
    const T* data, std::size_t n, std::size_t cols, std::size_t row_bytes, py::handle base) {
  static const T kEmpty{};
  if (!data) data = &kEmpty;
  py::array a;
  if (cols == 0) {
    a = py::array_t<T>(
        {static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(row_bytes)}, data, base);
  } else {
    a = py::array_t<T>({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(cols)},
                       {static_cast<py::ssize_t>(row_bytes), static_cast<py::ssize_t>(sizeof(T))},
                       data,
                       base);
  }
  MakeReadOnly(a);
  return a;
}

// A numpy array that owns `v` (moved, not copied).
template <class T>
py::array Owned(std::vector<T>&& v) {
  auto* p = new std::vector<T>(std::move(v));
  py::capsule owner(p, [](void* q) { delete static_cast<std::vector<T>*>(q); });
  return py::array_t<T>({static_cast<py::ssize_t>(p->size())}, {sizeof(T)}, p->data(), owner);
}

py::array OwnedPoints(std::vector<Eigen::Vector3d>&& v) {
  auto* p = new std::vector<Eigen::Vector3d>(std::move(v));
  py::capsule owner(p, [](void* q) { delete static_cast<std::vector<Eigen::Vector3d>*>(q); });
  static const double kEmpty = 0.0;
  return py::array_t<double>({static_cast<py::ssize_t>(p->size()), py::ssize_t{3}},
                             {sizeof(Eigen::Vector3d), sizeof(double)},
                             p->empty() ? &kEmpty : p->front().data(),
                             owner);
}

std::string ShapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array AsArray(const py::handle& obj, const char* what) {
  py::array a = py::array::ensure(obj);
  if (!a) Throw(ErrorCode::kInvalidInput, std::string(what) + ": expected a numpy array");
  return a;
}

// Whether `a` holds floating-point numbers (anything else is converted to float64 once).
template <class T>
bool HasType(const py::array& a) {
  return py::isinstance<py::array_t<T>>(a);
}

template <class T>
void CopyPoints(const py::array& a, std::vector<Eigen::Vector3d>* out) {
  const auto r = a.unchecked<T, 2>();
  const py::ssize_t n = r.shape(0);
  out->resize(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    (*out)[static_cast<std::size_t>(i)] = {
        static_cast<double>(r(i, 0)), static_cast<double>(r(i, 1)), static_cast<double>(r(i, 2))};
  }
}

// N x 3 points of any dtype and layout into the C++ vector: one pass over the array, whatever
// its strides (float32 and float64 are read in place; other dtypes are converted first).
std::vector<Eigen::Vector3d> ToPoints(const py::handle& obj) {
  py::array a = AsArray(obj, "points");
  if (a.ndim() != 2 || a.shape(1) != 3)
    Throw(ErrorCode::kInvalidInput,
          "points: expected an N x 3 array (x, y, z in metres, LiDAR frame), got shape " +
              ShapeText(a));
  std::vector<Eigen::Vector3d> points;
  if (HasType<double>(a)) {
    CopyPoints<double>(a, &points);
  } else if (HasType<float>(a)) {
    CopyPoints<float>(a, &points);
  } else {
    CopyPoints<double>(py::array_t<double, py::array::forcecast>::ensure(a), &points);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      Throw(ErrorCode::kInvalidInput,
            "points: row " + std::to_string(i) +
                " is not finite; drop such rows first, e.g. keep = "
                "np.isfinite(points).all(axis=1) & np.isfinite(times)");
  }
  return points;
}

// A 1-D array of n (or any, for n < 0) values as T, one pass.
template <class T>
std::vector<T> ToVector(const py::handle& obj,
                        const char* what,
                        py::ssize_t n,
                        const char* n_what) {
  py::array a = AsArray(obj, what);
  if (a.ndim() != 1)
    Throw(ErrorCode::kInvalidInput,
          std::string(what) + ": expected a 1-D array, got shape " + ShapeText(a));
  if (n >= 0 && a.shape(0) != n)
    Throw(ErrorCode::kInvalidInput,
          std::string(what) + ": " + std::to_string(a.shape(0)) + " values for " +
              std::to_string(n) + " " + n_what);
  const auto t = py::array_t<T, py::array::forcecast>::ensure(a);
  if (!t) Throw(ErrorCode::kInvalidInput, std::string(what) + ": expected numbers");
  const auto r = t.template unchecked<1>();
  std::vector<T> out(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    out[static_cast<std::size_t>(i)] = r(i);
    if (!std::isfinite(out[static_cast<std::size_t>(i)]))
      Throw(ErrorCode::kInvalidInput,
            std::string(what) + ": value " + std::to_string(i) + " is not finite");
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Rigs and configs: a YAML path, a dict with the YAML's keys, or a Result (its calibrated rig).
// ---------------------------------------------------------------------------------------------

bool IsPath(const py::handle& obj) {
  return py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) ||
         py::isinstance(obj, py::module_::import("os").attr("PathLike"));
}

std::string PathOf(const py::handle& obj) {
  // os.fsencode: the file system's bytes, also for names that are not valid UTF-8.
  return py::module_::import("os").attr("fsencode")(obj).cast<py::bytes>().cast<std::string>();
}

py::object DictOf(const std::string& yaml_text) { return FromYamlText(yaml_text); }

py::dict RigDict(const Rig& rig) { return DictOf(RigText(rig)); }

/// A calibration's outcome and the config it ran with (to_yaml writes both).
struct PyResult {
  CalibrationResult result;
  CalibrationConfig config;
};

Rig RigOf(const py::handle& obj, const char* what = "rig") {
  if (py::isinstance<PyResult>(obj)) return obj.cast<const PyResult&>().result.rig;
  if (IsPath(obj)) return ReadRig(PathOf(obj));
  if (py::isinstance<py::dict>(obj)) {
    const std::string name = std::string(what) + " (dict)";
    return ParseRig(ToYamlText(obj, name), name);
  }
  Throw(ErrorCode::kInvalidConfig,
        std::string(what) + ": expected a YAML path, a dict with the rig YAML's keys or a Result");
}

// The CLI's BuildConfig (apps/commands.cpp): method, --config over it, the overrides, Validate.
CalibrationConfig BuildConfig(const py::handle& config,
                              const std::string& method,
                              std::optional<int> threads,
                              std::optional<long long> seed,
                              const std::optional<std::string>& time_offset) {
  if (method != "limo" && method != "vanilla")
    Throw(ErrorCode::kInvalidConfig, "method must be limo or vanilla, got " + method);
  CalibrationConfig c = method == "vanilla" ? MakeVanillaConfig() : CalibrationConfig{};
  if (!config.is_none()) {
    if (IsPath(config)) {
      c = LoadConfig(PathOf(config), c);
    } else if (py::isinstance<py::dict>(config)) {
      c = ParseConfig(ToYamlText(config, "config (dict)"), c, "config (dict)");
    } else {
      Throw(ErrorCode::kInvalidConfig,
            "config: expected a YAML path or a dict with the config YAML's keys");
    }
  }
  if (threads) {
    if (*threads < 0) Throw(ErrorCode::kInvalidConfig, "threads must be >= 0 (0: all cores)");
    c.solver.threads = *threads;
  }
  if (seed) {
    if (*seed < 0) Throw(ErrorCode::kInvalidConfig, "seed must be >= 0");
    c.seed = static_cast<std::uint64_t>(*seed);
  }
  if (time_offset) {
    if (*time_offset != "auto" && *time_offset != "on" && *time_offset != "off")
      Throw(ErrorCode::kInvalidConfig, "time_offset must be auto, on or off, got " + *time_offset);
    FromString(*time_offset, &c.solver.time_offset);
  }
  Validate(c);
  return c;
}

// ---------------------------------------------------------------------------------------------
// Recording.
// ---------------------------------------------------------------------------------------------

/// A limo::Recording; `windowed` when the input window was applied while reading (read_bag).
struct PyRecording {
  Recording rec;
  bool windowed = false;
};

void CheckEncoder(const EncoderSamples& e) {
  if (e.times.size() != e.angles.size())
    Throw(ErrorCode::kInvalidInput,
          "encoder_angles: " + std::to_string(e.angles.size()) + " values for " +
              std::to_string(e.times.size()) + " encoder_times");
  if (e.times.size() < 2) Throw(ErrorCode::kInvalidInput, "encoder: fewer than 2 samples");
  for (std::size_t i = 1; i < e.times.size(); ++i) {
    if (!(e.times[i] > e.times[i - 1]))
      Throw(ErrorCode::kInvalidInput,
            "encoder_times: not strictly increasing at sample " + std::to_string(i));
  }
}

PyRecording MakeRecording(const py::handle& points,
                          const py::handle& times,
                          const py::handle& encoder_times,
                          const py::handle& encoder_angles,
                          const py::handle& intensity,
                          const std::string& name) {
  PyRecording r;
  r.rec.name = name;
  r.rec.scan.points = ToPoints(points);
  const auto n = static_cast<py::ssize_t>(r.rec.scan.points.size());
  r.rec.scan.times = ToVector<double>(times, "times", n, "points");
  if (!intensity.is_none())
    r.rec.scan.intensity = ToVector<float>(intensity, "intensity", n, "points");
  r.rec.encoder.times = ToVector<double>(encoder_times, "encoder_times", -1, "");
  r.rec.encoder.angles = ToVector<double>(encoder_angles,
                                          "encoder_angles",
                                          static_cast<py::ssize_t>(r.rec.encoder.times.size()),
                                          "encoder_times");
  CheckEncoder(r.rec.encoder);
  return r;
}

std::string RecordingRepr(const PyRecording& r) {
  std::ostringstream s;
  s << "Recording(" << (r.rec.name.empty() ? "" : "'" + r.rec.name + "', ") << r.rec.scan.size()
    << " points";
  if (!r.rec.scan.times.empty()) {
    s.precision(3);
    s << std::fixed << " over " << r.rec.scan.times.back() - r.rec.scan.times.front() << " s";
  }
  s << ", " << r.rec.encoder.size() << " encoder samples)";
  return s.str();
}

std::vector<const PyRecording*> RecordingsOf(const py::handle& obj) {
  std::vector<const PyRecording*> list;
  if (py::isinstance<PyRecording>(obj)) {
    list.push_back(&obj.cast<const PyRecording&>());
    return list;
  }
  if (IsPath(obj) || !py::hasattr(obj, "__iter__"))
    Throw(ErrorCode::kInvalidInput, "recordings: expected a Recording or a list of them");
  for (const auto& item : obj) {
    if (!py::isinstance<PyRecording>(item))
      Throw(ErrorCode::kInvalidInput,
            "recordings: expected a Recording or a list of them, got a " +
                py::str(py::type::handle_of(item).attr("__name__")).cast<std::string>());
    list.push_back(&item.cast<const PyRecording&>());
  }
  if (list.empty()) Throw(ErrorCode::kInvalidInput, "recordings: the list is empty");
  return list;
}

// Whether SelectWindow(scan, input) would keep the whole scan (then no copy is made).
bool WindowKeepsAll(const Scan& scan, const InputConfig& input) {
  return input.start_s == 0.0 && input.duration_s == 0.0 &&
         (input.max_points == 0 || input.max_points >= scan.size());
}

// ---------------------------------------------------------------------------------------------
// Results.
// ---------------------------------------------------------------------------------------------

py::dict PerParameter(const std::vector<Parameter>& parameters, const std::vector<double>& v) {
  py::dict d;
  for (std::size_t i = 0; i < parameters.size() && i < v.size(); ++i)
    d[ToString(parameters[i])] = v[i];
  return d;
}

py::dict PerParameter(const std::vector<Parameter>& parameters,
                      const std::vector<ParameterVerdict>& v) {
  py::dict d;
  for (std::size_t i = 0; i < parameters.size() && i < v.size(); ++i)
    d[ToString(parameters[i])] = ToString(v[i]);
  return d;
}

py::dict RecordingDict(const RecordingReport& r, const std::vector<Parameter>& p) {
  py::dict d;
  d["name"] = r.name;
  d["input_points"] = r.input_points;
  d["used_points"] = r.used_points;
  d["rotation_deg"] = r.rotation_deg;
  d["speed"] = r.speed;
  d["planes"] = r.planes;
  d["selected"] = r.selected;
  d["residuals"] = r.residuals;
  d["noise_m"] = r.noise_m;
  d["weight"] = r.weight;
  d["translation_held"] = r.translation_held;
  d["information_share"] = PerParameter(p, r.information_share);
  d["sensitivity"] = PerParameter(p, r.sensitivity);
  d["stddev_alone"] = PerParameter(p, r.stddev_alone);
  d["verdict_alone"] = PerParameter(p, r.verdict_alone);
  return d;
}

CalibrationResult Reproducible(CalibrationResult r) {  // as the CLI's StripWallClock
  r.runtime_s = 0.0;
  for (StageTiming& t : r.timings) t.seconds = 0.0;
  for (PassReport& p : r.passes) p.seconds = 0.0;
  return r;
}

std::string ResultRepr(const PyResult& p) {
  const CalibrationResult& r = p.result;
  const Extrinsic& e = r.rig.extrinsic;
  std::ostringstream s;
  s.precision(4);
  s << std::fixed << "Result(verdict='" << ToString(r.verdict)
    << "', roll_deg=" << RadToDeg(e.roll_rad) << ", pitch_deg=" << RadToDeg(e.pitch_rad)
    << ", x_m=" << std::setprecision(5) << e.translation.x() << ", y_m=" << e.translation.y()
    << ", time_offset_s=" << std::setprecision(6) << r.rig.motor.time_offset_s
    << ", converged=" << (r.converged ? "True" : "False") << ", recordings=" << r.recordings.size()
    << ")";
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Calibration with the GIL released; the log lines go to `progress` with the GIL held, and
// Ctrl-C (or an exception in `progress`) stops the run.
// ---------------------------------------------------------------------------------------------

struct StopRun {};  // not a std::exception: no handler in the library takes it for its own

PyResult RunCalibrate(const py::handle& recordings,
                      const py::handle& rig_obj,
                      const py::handle& config_obj,
                      const std::string& method,
                      std::optional<int> threads,
                      std::optional<long long> seed,
                      const std::optional<std::string>& time_offset,
                      const py::object& progress) {
  const std::vector<const PyRecording*> list = RecordingsOf(recordings);
  const Rig rig = RigOf(rig_obj);
  PyResult out;
  out.config = BuildConfig(config_obj, method, threads, seed, time_offset);
  // The input window, as `limo calibrate --points` applies it after reading (read_bag applied
  // it while reading): a copy only when it drops something.
  std::vector<Recording> windowed;
  windowed.reserve(list.size());
  std::vector<const Recording*> pointers;
  for (const PyRecording* r : list) {
    if (r->windowed || WindowKeepsAll(r->rec.scan, out.config.input)) {
      pointers.push_back(&r->rec);
    } else {
      windowed.push_back(
          {SelectWindow(r->rec.scan, out.config.input), r->rec.encoder, r->rec.name});
      pointers.push_back(&windowed.back());
    }
  }
  std::exception_ptr python_error;
  const LogCallback log = [&progress, &python_error](const std::string& line) {
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) progress(line);
    } catch (py::error_already_set&) {
      python_error = std::current_exception();
      throw StopRun{};
    }
  };
  try {
    py::gil_scoped_release release;
    out.result = Calibrate(pointers, rig, out.config, log);
  } catch (const StopRun&) {
    std::rethrow_exception(python_error);
  }
  return out;
}

std::string ModuleDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&ModuleDirectory), &info) == 0 || !info.dli_fname) return "";
  std::error_code ec;
  const std::filesystem::path so = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? "" : so.parent_path().string();
}

}  // namespace
}  // namespace limo::python

namespace limo::python {
namespace {

constexpr const char* kRigDoc =
    "a rig YAML path, a dict with the rig YAML's keys ({'extrinsic': {'roll_deg': ..., ...}, "
    "'motor': {...}, 'lidar': {...}}) or a Result (its calibrated rig)";

/// What read_points read: unpacks as (points, times), so Recording(*read_points(p),
/// *read_encoder(e)) works; .intensity and the read's statistics as attributes.
struct PyPoints {
  Scan scan;
  PointReadInfo info;
};

/// simulate()'s outcome: unpacks as (recording, truth), .initial is the nominal rig to start
/// from.
struct PySimulation {
  py::object recording;
  py::dict truth;
  py::dict initial;
};

void BindRecording(py::module_& m) {
  py::class_<PyRecording>(m,
                          "Recording",
                          "One recording of the rig: LiDAR points with a time each, and the "
                          "encoder samples recorded with them (a C++ limo::Recording).\n\n"
                          "The arrays are copied once into the C++ storage; .points, .times, "
                          ".intensity, .encoder_times and .encoder_angles are read-only numpy "
                          "views of it (copy them to change them).")
      .def(py::init([](const py::object& points,
                       const py::object& times,
                       const py::object& encoder_times,
                       const py::object& encoder_angles,
                       const py::object& intensity,
                       const std::string& name) {
             return MakeRecording(points, times, encoder_times, encoder_angles, intensity, name);
           }),
           "points"_a,
           "times"_a,
           "encoder_times"_a,
           "encoder_angles"_a,
           "intensity"_a = py::none(),
           "name"_a = "",
           "Recording(points, times, encoder_times, encoder_angles, intensity=None, name='')\n\n"
           "points: N x 3 array (float32 or float64, any layout) of x, y, z [m] in the LiDAR "
           "frame; times: N point times [s] on the encoder's clock; encoder_times: M sample "
           "stamps [s], strictly increasing; encoder_angles: M raw angles in the rig's "
           "motor.units (they may wrap or accumulate); intensity: optional N values; name: how "
           "messages and the result name this recording.\n"
           "Raises InputError for a wrong shape, a length mismatch or a non-finite value.")
      .def_property_readonly(
          "points",
          [](const py::object& self) {
            const Scan& s = self.cast<const PyRecording&>().rec.scan;
            return View(s.points.empty() ? nullptr : s.points.front().data(),
                        s.size(),
                        3,
                        sizeof(Eigen::Vector3d),
                        self);
          },
          "N x 3 float64 view of the points [m], LiDAR frame (read-only).")
      .def_property_readonly(
          "times",
          [](const py::object& self) {
            const Scan& s = self.cast<const PyRecording&>().rec.scan;
            return View(s.times.data(), s.times.size(), 0, sizeof(double), self);
          },
          "N float64 view of the point times [s] (read-only).")
      .def_property_readonly(
          "intensity",
          [](const py::object& self) -> py::object {
            const Scan& s = self.cast<const PyRecording&>().rec.scan;
            if (s.intensity.empty()) return py::none();
            return View(s.intensity.data(), s.intensity.size(), 0, sizeof(float), self);
          },
          "N float32 view of the intensities, or None (read-only).")
      .def_property_readonly(
          "encoder_times",
          [](const py::object& self) {
            const EncoderSamples& e = self.cast<const PyRecording&>().rec.encoder;
            return View(e.times.data(), e.times.size(), 0, sizeof(double), self);
          },
          "M float64 view of the encoder stamps [s] (read-only).")
      .def_property_readonly(
          "encoder_angles",
          [](const py::object& self) {
            const EncoderSamples& e = self.cast<const PyRecording&>().rec.encoder;
            return View(e.angles.data(), e.angles.size(), 0, sizeof(double), self);
          },
          "M float64 view of the raw encoder angles, in the rig's motor.units (read-only).")
      .def_property(
          "name",
          [](const PyRecording& r) { return r.rec.name; },
          [](PyRecording& r, const std::string& n) { r.rec.name = n; },
          "How messages and the result name this recording.")
      .def_property_readonly(
          "windowed",
          [](const PyRecording& r) { return r.windowed; },
          "True when the input window was applied while reading (read_bag); otherwise "
          "calibrate() applies config input.start_s / duration_s / max_points, as `limo "
          "calibrate --points` does.")
      .def(
          "__len__",
          [](const PyRecording& r) { return r.rec.scan.size(); },
          "The number of points.")
      .def("__repr__", &RecordingRepr);
}

void BindPoints(py::module_& m) {
  py::class_<PyPoints>(m,
                       "Points",
                       "What read_points read. Unpacks as (points, times); .intensity and the "
                       "read's statistics are attributes. The arrays are read-only views.")
      .def_property_readonly(
          "points",
          [](const py::object& self) {
            const Scan& s = self.cast<const PyPoints&>().scan;
            return View(s.points.empty() ? nullptr : s.points.front().data(),
                        s.size(),
                        3,
                        sizeof(Eigen::Vector3d),
                        self);
          },
          "N x 3 float64 points [m].")
      .def_property_readonly(
          "times",
          [](const py::object& self) {
            const Scan& s = self.cast<const PyPoints&>().scan;
            return View(s.times.data(), s.times.size(), 0, sizeof(double), self);
          },
          "N float64 point times [s].")
      .def_property_readonly(
          "intensity",
          [](const py::object& self) -> py::object {
            const Scan& s = self.cast<const PyPoints&>().scan;
            if (s.intensity.empty()) return py::none();
            return View(s.intensity.data(), s.intensity.size(), 0, sizeof(float), self);
          },
          "N float32 intensities, or None when the file has none.")
      .def_property_readonly(
          "format",
          [](const PyPoints& p) { return p.info.format; },
          "e.g. 'pcd binary_compressed'.")
      .def_property_readonly(
          "time_field", [](const PyPoints& p) { return p.info.time_field; }, "The time field used.")
      .def_property_readonly(
          "time_unit",
          [](const PyPoints& p) { return p.info.time_unit; },
          "The unit applied to it ('s', 'ns', ...).")
      .def_property_readonly(
          "points_in_file",
          [](const PyPoints& p) { return p.info.points_in_file; },
          "Points in the file, before dropping.")
      .def_property_readonly(
          "dropped_zero",
          [](const PyPoints& p) { return p.info.dropped_zero; },
          "No-return (0, 0, 0) points dropped.")
      .def_property_readonly(
          "dropped_nonfinite",
          [](const PyPoints& p) { return p.info.dropped_nonfinite; },
          "Points with a NaN/Inf coordinate or time dropped.")
      .def(
          "__len__", [](const PyPoints& p) { return p.scan.size(); }, "The number of points.")
      .def(
          "__iter__",
          [](const py::object& self) {
            return py::iter(py::make_tuple(self.attr("points"), self.attr("times")));
          },
          "Iterates over (points, times).")
      .def("__repr__", [](const PyPoints& p) {
        return "Points(" + std::to_string(p.scan.size()) + " points, " + p.info.format + ")";
      });
}

void BindResult(py::module_& m) {
  py::class_<PyResult>(m,
                       "Result",
                       "A calibration's outcome (limo::CalibrationResult) with the config it ran "
                       "with. Dict keys are those of the result YAML.")
      .def_property_readonly(
          "extrinsic",
          [](const PyResult& r) -> py::object { return RigDict(r.result.rig)["extrinsic"]; },
          "The calibrated T_motor_lidar: {'roll_deg', 'pitch_deg', 'yaw_deg', 'x_m', 'y_m', "
          "'z_m'} (yaw and z are held at the initial guess).")
      .def_property_readonly(
          "time_offset_s",
          [](const PyResult& r) { return r.result.rig.motor.time_offset_s; },
          "The encoder time offset [s] (estimated, or the rig's when not).")
      .def_property_readonly(
          "verdict",
          [](const PyResult& r) { return std::string(ToString(r.result.verdict)); },
          "'ok', 'weak' or 'degenerate' (some parameter unconstrained: do not use as it is).")
      .def_property_readonly(
          "converged",
          [](const PyResult& r) { return r.result.converged; },
          "Whether the outer loop met its tolerances.")
      .def_property_readonly(
          "stddev",
          [](const PyResult& r) {
            return PerParameter(r.result.uncertainty.parameters, r.result.uncertainty.stddev);
          },
          "1-sigma per estimated parameter: {'roll_deg', 'pitch_deg', 'x_m', 'y_m'[, "
          "'time_offset_s']}, in the unit of the name.")
      .def_property_readonly(
          "parameter_verdicts",
          [](const PyResult& r) {
            return PerParameter(r.result.uncertainty.parameters, r.result.uncertainty.verdict);
          },
          "Per parameter: 'ok', 'weak' or 'unconstrained'.")
      .def_property_readonly(
          "hints",
          [](const PyResult& r) { return r.result.hints; },
          "What to change when the result is weak or degenerate.")
      .def_property_readonly(
          "warnings", [](const PyResult& r) { return r.result.warnings; }, "Warnings of the run.")
      .def_property_readonly(
          "matrix",
          [](const PyResult& r) {
            const Eigen::Matrix4d T = r.result.rig.extrinsic.Transform().matrix();
            py::array_t<double> a({4, 4});
            auto w = a.mutable_unchecked<2>();
            for (int i = 0; i < 4; ++i)
              for (int j = 0; j < 4; ++j) w(i, j) = T(i, j);
            return a;
          },
          "The 4 x 4 homogeneous T_motor_lidar (p_M = T p_L).")
      .def_property_readonly(
          "recordings",
          [](const PyResult& r) {
            py::list l;
            for (const RecordingReport& rr : r.result.recordings)
              l.append(RecordingDict(rr, r.result.uncertainty.parameters));
            return l;
          },
          "Per recording, a dict: name, input_points, used_points, rotation_deg, speed, planes, "
          "selected, residuals and, per parameter, information_share, sensitivity, "
          "stddev_alone, verdict_alone.")
      .def_property_readonly(
          "rig",
          [](const PyResult& r) { return RigDict(r.result.rig); },
          "The calibrated rig as a dict with the rig YAML's sections "
          "(extrinsic, motor, lidar): calibrate() and assemble() take it.")
      .def_property_readonly(
          "initial",
          [](const PyResult& r) { return RigDict(r.result.initial); },
          "The rig the run started from, as a dict.")
      .def_property_readonly(
          "runtime_s",
          [](const PyResult& r) { return r.result.runtime_s; },
          "Wall time of the calibration [s].")
      .def(
          "to_dict",
          [](const PyResult& r) { return DictOf(ResultText(r.result, r.config)); },
          "The whole result YAML (what to_yaml writes) as a dict.")
      .def(
          "to_yaml",
          [](const PyResult& r, const py::object& path, bool reproducible) -> py::object {
            const CalibrationResult shown = reproducible ? Reproducible(r.result) : r.result;
            if (path.is_none()) return py::str(ResultText(shown, r.config));
            WriteResult(PathOf(path), shown, r.config);
            return py::none();
          },
          "path"_a = py::none(),
          "reproducible"_a = false,
          "Writes the result YAML (the writer of `limo calibrate --output`; readable again as a "
          "rig) to `path`, or returns its text when path is None. reproducible=True: no run "
          "times, as `limo --reproducible`.")
      .def("__repr__", &ResultRepr);
}

void BindSimulation(py::module_& m) {
  py::class_<PySimulation>(m,
                           "Simulation",
                           "simulate()'s outcome. Unpacks as (recording, truth); .initial is the "
                           "nominal rig a user would start from.")
      .def_readonly("recording", &PySimulation::recording, "The simulated Recording.")
      .def_readonly("truth", &PySimulation::truth, "The true rig, as a dict (truth.yaml).")
      .def_readonly("initial",
                    &PySimulation::initial,
                    "The nominal rig to calibrate from, as a dict (initial.yaml).")
      .def(
          "__iter__",
          [](const PySimulation& s) { return py::iter(py::make_tuple(s.recording, s.truth)); },
          "Iterates over (recording, truth).")
      .def("__repr__", [](const PySimulation& s) {
        return "Simulation(" + py::repr(s.recording).cast<std::string>() + ")";
      });
}

PyPoints ReadPoints(const py::object& path,
                    const std::optional<std::string>& time_field,
                    const std::optional<std::string>& time_unit) {
  PointReadOptions ro;
  if (time_field) ro.time_field = *time_field;
  if (time_unit && !FromString(*time_unit, &ro.time_unit))
    Throw(ErrorCode::kInvalidConfig, "time_unit must be auto, s, ms, us or ns");
  const std::string p = PathOf(path);
  PyPoints out;
  py::gil_scoped_release release;
  out.scan = ReadPointCloud(p, ro, &out.info);
  return out;
}

PyRecording ReadBagRecording(const py::object& path,
                             const std::optional<std::string>& lidar_topic,
                             const std::optional<std::string>& motor_topic,
                             std::optional<double> start,
                             std::optional<double> duration,
                             const py::object& rig_obj,
                             std::optional<long long> max_points,
                             const std::optional<std::string>& name) {
  // The rig's stream settings with the overrides, as the CLI's WithOverrides (apps/input.cpp).
  Rig rig = rig_obj.is_none() ? Rig{} : RigOf(rig_obj);
  if (lidar_topic) rig.lidar.topic = *lidar_topic;
  if (motor_topic) rig.motor_stream.topic = *motor_topic;
  InputConfig input;
  if (start) input.start_s = *start;
  if (duration) input.duration_s = *duration;
  if (max_points) {
    if (*max_points < 0) Throw(ErrorCode::kInvalidConfig, "max_points must be >= 0 (0: all)");
    input.max_points = static_cast<std::size_t>(*max_points);
  }
  if (input.start_s < 0.0 || input.duration_s < 0.0)
    Throw(ErrorCode::kInvalidConfig, "start and duration must be >= 0");
  const std::string p = PathOf(path);
  PyRecording r;
  r.windowed = true;
  r.rec.name = name ? *name : p;
  {
    py::gil_scoped_release release;
    BagData data = ReadBag(p, rig, input);
    r.rec.scan = std::move(data.scan);
    r.rec.encoder = std::move(data.encoder);
  }
  return r;
}

PySimulation RunSimulate(const std::string& scene,
                         std::size_t points,
                         long long seed,
                         std::optional<double> speed_rpm,
                         double time_offset,
                         double ripple,
                         std::optional<double> range_noise,
                         std::optional<double> angular_noise,
                         std::optional<double> outliers,
                         double dust,
                         double multipath,
                         int people,
                         bool robot_body,
                         std::optional<double> encoder_rate,
                         const std::string& units,
                         std::optional<double> max_angle_offset,
                         std::optional<double> max_translation_offset,
                         const std::optional<std::string>& real_scan,
                         const std::string& name) {
  // `limo simulate`'s options (apps/commands.cpp, WriteSimulation).
  SimulationConfig sc;
  sc.scene = SceneKindFromString(scene);
  if (real_scan) sc.real_scan_path = *real_scan;
  sc.num_points = points;
  if (seed < 0) Throw(ErrorCode::kInvalidConfig, "seed must be >= 0");
  sc.seed = static_cast<std::uint64_t>(seed);
  if (speed_rpm) sc.motor_speed_rad_s = *speed_rpm * 2.0 * kPi / 60.0;
  sc.encoder_time_offset_s = time_offset;
  sc.speed_ripple = ripple;
  if (range_noise) sc.range_noise_m = *range_noise;
  if (angular_noise) sc.angular_noise_deg = *angular_noise;
  if (outliers) sc.outlier_fraction = *outliers;
  sc.dust_fraction = dust;
  sc.multipath_fraction = multipath;
  sc.people = people;
  sc.robot_body = robot_body;
  if (encoder_rate) sc.encoder_rate_hz = *encoder_rate;
  if (max_angle_offset) sc.max_angle_offset_deg = *max_angle_offset;
  if (max_translation_offset) sc.max_translation_offset_m = *max_translation_offset;
  if (units == "deg") {
    sc.motor.units = AngleUnits::kDeg;
  } else if (units == "counts") {
    sc.motor.units = AngleUnits::kCounts;
    sc.motor.counts_per_rev = sc.encoder_counts_per_rev > 0 ? sc.encoder_counts_per_rev : 65536;
  } else if (units != "rad") {
    Throw(ErrorCode::kInvalidConfig, "units must be rad, deg or counts");
  }
  Simulation sim;
  {
    py::gil_scoped_release release;
    sim = Simulate(sc);
  }
  PyRecording r;
  r.rec.scan = std::move(sim.scan);
  r.rec.encoder = std::move(sim.encoder);
  r.rec.name = name;
  return PySimulation{py::cast(std::move(r)), RigDict(sim.truth), RigDict(sim.initial)};
}

py::array Assemble(const PyRecording& r,
                   const py::object& rig_obj,
                   std::optional<double> max_encoder_gap) {
  const Rig rig = RigOf(rig_obj);
  Scan base;
  {
    py::gil_scoped_release release;
    const MotorTrajectory motor(r.rec.encoder, rig.motor);
    base = AssembleScan(r.rec.scan, motor, rig, max_encoder_gap ? *max_encoder_gap : HUGE_VAL);
  }
  return OwnedPoints(std::move(base.points));
}

}  // namespace
}  // namespace limo::python

PYBIND11_MODULE(limo_calib, m) {
  using namespace limo::python;
  namespace lp = limo::python;
  m.doc() =
      "limo_calib: targetless calibration of a LiDAR on a spinning motor (LiMo-Calib), the C++ "
      "library limo-calib over numpy arrays.\n\n"
      "    rec = limo_calib.read_bag('scan')            # or Recording(points, times, ...)\n"
      "    result = limo_calib.calibrate(rec, 'rig.yaml')\n"
      "    print(result.verdict, result.extrinsic)\n"
      "    result.to_yaml('result.yaml')\n\n"
      "The same input, config and seed give the same answer as `limo calibrate`, bit for bit.";
  m.attr("__version__") = LIMO_VERSION;
  // The simulator's data: <module dir>/../share/limo_calib/data in the build tree and in an
  // install (<prefix>/lib/python3/dist-packages -> <prefix>/share/limo_calib/data).
  if (const std::string dir = lp::ModuleDirectory(); !dir.empty()) limo::AddDataSearchRoot(dir);
  lp::RegisterErrors(m);
  lp::BindRecording(m);
  lp::BindPoints(m);
  lp::BindResult(m);
  lp::BindSimulation(m);

  m.def("read_points",
        &lp::ReadPoints,
        "path"_a,
        "time_field"_a = py::none(),
        "time_unit"_a = py::none(),
        "read_points(path, time_field=None, time_unit=None) -> Points\n\n"
        "Reads a PCD (ascii, binary, binary_compressed) or PLY (ascii, binary_little_endian) scan "
        "as `limo calibrate --points` does: x y z [m], optional intensity, a per-point time field "
        "(the first of t, time, timestamp, offset_time unless time_field names one; time_unit "
        "auto|s|ms|us|ns). No-return (0,0,0) and non-finite points are dropped and counted. "
        "Unpacks as (points, times): Recording(*read_points(p), *read_encoder(e)).");
  m.def(
      "read_encoder",
      [](const py::object& path) {
        const std::string p = PathOf(path);
        limo::EncoderSamples e;
        {
          py::gil_scoped_release release;
          e = limo::ReadEncoderCsv(p);
        }
        return py::make_tuple(Owned(std::move(e.times)), Owned(std::move(e.angles)));
      },
      "path"_a,
      "read_encoder(path) -> (times, angles)\n\n"
      "Reads an encoder CSV with the header row `time,angle` (seconds; the angle in the rig's "
      "motor.units) as two float64 arrays.");
  m.def(
      "read_files",
      [](const py::object& points,
         const py::object& encoder,
         const py::object& rig,
         const std::optional<std::string>& name) {
        limo::PointReadOptions ro;
        if (!rig.is_none()) {
          const limo::Rig r = RigOf(rig);
          ro.time_field = r.lidar.time_field;
          ro.time_unit = r.lidar.time_unit;
        }
        const std::string pp = PathOf(points), ep = PathOf(encoder);
        PyRecording out;
        out.rec.name = name ? *name : pp;
        py::gil_scoped_release release;
        out.rec.scan = limo::ReadPointCloud(pp, ro);
        out.rec.encoder = limo::ReadEncoderCsv(ep);
        return out;
      },
      "points"_a,
      "encoder"_a,
      "rig"_a = py::none(),
      "name"_a = py::none(),
      "read_files(points, encoder, rig=None, name=None) -> Recording\n\n"
      "A scan file and its encoder CSV as one Recording, read straight into the C++ storage "
      "(intensity kept), the time field and unit from the rig's lidar section as `limo "
      "calibrate --points P --encoder E --rig R` reads them. name defaults to the scan's path.");
  m.def("read_bag",
        &lp::ReadBagRecording,
        "path"_a,
        "lidar_topic"_a = py::none(),
        "motor_topic"_a = py::none(),
        "start"_a = py::none(),
        "duration"_a = py::none(),
        "rig"_a = py::none(),
        "max_points"_a = py::none(),
        "name"_a = py::none(),
        "read_bag(path, lidar_topic=None, motor_topic=None, start=None, duration=None, rig=None, "
        "max_points=None, name=None) -> Recording\n\n"
        "Reads the input window of a bag (ROS 1 .bag, a rosbag2 directory, .mcap or .db3) as "
        "`limo calibrate --bag` does: LiDAR messages from start seconds after the bag's start "
        "for duration seconds (None/0: to the end), their first max_points points (default "
        "500000, 0: all) and the motor samples around them. The topics default to the rig's "
        "lidar.topic / motor.topic, else the only topic of a readable type; the rig (path, dict "
        "or Result) also gives the time field, unit and stamp settings. The returned Recording "
        "is windowed: calibrate() does not window it again.");
  m.def("calibrate",
        &lp::RunCalibrate,
        "recordings"_a,
        "rig"_a,
        "config"_a = py::none(),
        "method"_a = "limo",
        "threads"_a = py::none(),
        "seed"_a = py::none(),
        "time_offset"_a = py::none(),
        "progress"_a = py::none(),
        (std::string("calibrate(recordings, rig, config=None, method='limo', threads=None, "
                     "seed=None, time_offset=None, progress=None) -> Result\n\n"
                     "Calibrates roll, pitch, x, y (and the encoder time offset) of T_motor_lidar "
                     "from one Recording or a list of them (a joint calibration: one extrinsic "
                     "for all). rig: ") +
         kRigDoc +
         " (the initial guess and the motor model). config: a config YAML path or a dict with "
         "its keys, over the defaults of `method` ('limo' or 'vanilla'); threads, seed and "
         "time_offset ('auto', 'on', 'off') override it, as the CLI's --threads, --seed and "
         "--time-offset. Recordings not read by read_bag get the config's input window, as "
         "`limo calibrate --points`. progress: a callable receiving each log line (stage and "
         "pass). The GIL is released while it runs; Ctrl-C stops it.")
            .c_str());
  m.def("assemble",
        &lp::Assemble,
        "recording"_a,
        "rig"_a,
        "max_encoder_gap"_a = py::none(),
        (std::string("assemble(recording, rig, max_encoder_gap=None) -> numpy.ndarray\n\n"
                     "The motor-compensated cloud in the base frame, p_B = Rz(theta(t)) "
                     "T_motor_lidar p_L, as `limo calibrate --deskewed`: an N x 3 float64 array "
                     "of every point with a motor angle (points outside the encoder's span are "
                     "left out; with max_encoder_gap [s], also those in a longer gap). rig: ") +
         kRigDoc + ".")
            .c_str());
  m.def("simulate",
        &lp::RunSimulate,
        "scene"_a = "room",
        "points"_a = 500000,
        "seed"_a = 1,
        "speed_rpm"_a = py::none(),
        "time_offset"_a = 0.0,
        "ripple"_a = 0.0,
        "range_noise"_a = py::none(),
        "angular_noise"_a = py::none(),
        "outliers"_a = py::none(),
        "dust"_a = 0.0,
        "multipath"_a = 0.0,
        "people"_a = 0,
        "robot_body"_a = false,
        "encoder_rate"_a = py::none(),
        "units"_a = "rad",
        "max_angle_offset"_a = py::none(),
        "max_translation_offset"_a = py::none(),
        "real_scan"_a = py::none(),
        "name"_a = "",
        "simulate(scene='room', points=500000, seed=1, speed_rpm=None, time_offset=0.0, "
        "ripple=0.0, range_noise=None, angular_noise=None, outliers=None, dust=0.0, "
        "multipath=0.0, people=0, robot_body=False, encoder_rate=None, units='rad', "
        "max_angle_offset=None, max_translation_offset=None, real_scan=None, name='') -> "
        "Simulation\n\n"
        "A simulated Mid-360 on a spinning motor with a known mount error, as `limo simulate` "
        "(the same options; None keeps the simulator's default): scene room | trees | pipes | "
        "real (from real_scan) | floor | corridor. Deterministic for a given seed. Unpacks as "
        "(recording, truth); .initial is the nominal rig to calibrate from.");
  m.def(
      "read_rig",
      [](const py::object& rig) { return RigDict(RigOf(rig)); },
      "rig"_a,
      "read_rig(rig) -> dict\n\n"
      "A rig (a rig or result YAML path, a dict, or a Result) read and checked by the library's "
      "rig reader, as a dict with every key of the rig YAML (extrinsic, motor, lidar).");
  m.def(
      "default_config",
      [](const std::string& method) {
        if (method != "limo" && method != "vanilla")
          Throw(limo::ErrorCode::kInvalidConfig, "method must be limo or vanilla, got " + method);
        return DictOf(limo::DumpConfig(method == "vanilla" ? limo::MakeVanillaConfig()
                                                           : limo::CalibrationConfig{}));
      },
      "method"_a = "limo",
      "default_config(method='limo') -> dict\n\n"
      "Every parameter with its default, as `limo config` prints it (a dict calibrate() takes "
      "as config).");
}
