// JSON conversion, progress callbacks and frame arguments shared by the binding files.
#include "common.h"

#include "relight/scene_relight.h"
#include "util/error.h"

namespace plenillum::python {

py::object json_to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& v : j) out.append(json_to_python(v));
      return std::move(out);
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = json_to_python(v);
      return std::move(out);
    }
    default: return py::none();  // binary and discarded values do not occur in our JSON
  }
}

nlohmann::json python_to_json(py::handle obj) {
  if (obj.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj)) return obj.cast<int64_t>();
  if (py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::isinstance<py::dict>(obj)) {
    nlohmann::json out = nlohmann::json::object();
    for (auto [k, v] : obj.cast<py::dict>()) out[py::str(k).cast<std::string>()] = python_to_json(v);
    return out;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    nlohmann::json out = nlohmann::json::array();
    for (auto v : obj) out.push_back(python_to_json(v));
    return out;
  }
  if (py::hasattr(obj, "tolist")) return python_to_json(obj.attr("tolist")());  // numpy
  if (py::hasattr(obj, "__fspath__")) return py::str(obj.attr("__fspath__")()).cast<std::string>();
  throw Error("cannot store a Python " + py::str(py::type::of(obj).attr("__name__")).cast<std::string>() +
              " as JSON");
}

ProgressFn wrap_progress(const py::object& callable) {
  if (callable.is_none()) return {};
  if (!PyCallable_Check(callable.ptr())) throw Error("progress must be callable or None");
  // The shared_ptr owns one Python reference; only its deleter (run with the GIL) releases it.
  auto* raw = new py::object(callable);
  std::shared_ptr<py::object> fn(raw, [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [fn](long done, long total, const std::string& what) {
    py::gil_scoped_acquire gil;
    py::object result = (*fn)(done, total, what);
    return result.is_none() || result.cast<bool>();
  };
}

Vec3 vec3_arg(const DoubleArray& v, const std::string& what) {
  if (v.size() != 3) throw Error(what + ": expected 3 components, got " + std::to_string(v.size()));
  return {v.data()[0], v.data()[1], v.data()[2]};
}

WorldFrame world_frame_arg(const py::handle& frame, const std::string& field) {
  if (py::isinstance<py::str>(frame)) return world_frame_by_name(frame.cast<std::string>(), field);
  return frame.cast<WorldFrame>();
}

WorldFrame world_frame_of(const nlohmann::json& meta, const std::string& source) {
  if (!meta.is_object() || !meta.contains("world_frame"))
    throw Error(source + ": world_frame is missing; pass frame= to say which renderer's "
                "coordinates the lights use");
  return world_frame_of_meta(meta, source);
}

}  // namespace plenillum::python
