// tacc._core: the C++ side of the Python package (trainer/python/README.md). Thin bindings: the
// stepped in-process environment (trainer/env/stepped.hpp), the in-process episode the C++ tools
// run (trainer/env/inprocess.hpp), the gate policy (agent/gate/gate_policy.hpp), the scenario
// loader and the record reader with its checks (channel_emulator/record/). Every error of the C++
// side becomes a Python exception with its message: FileNotFoundError (not found), tacc.FormatError
// (a ValueError: corruption), ValueError (invalid argument), OSError (I/O).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>

#include <memory>
#include <string>
#include <vector>

#include "agent/gate/features.hpp"
#include "agent/gate/gate.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/record/record_format.hpp"
#include "channel_emulator/record/run_output.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/env/stepped.hpp"
#include "trainer/eval/statistics.hpp"

namespace py = pybind11;
using namespace tacc;

namespace {

PyObject* format_error = nullptr;  // tacc.FormatError, set when the module loads

[[noreturn]] void raise(const Error& e) {
  PyObject* type = PyExc_ValueError;
  switch (e.code) {
    case Code::kNotFound: type = PyExc_FileNotFoundError; break;
    case Code::kCorruption: type = format_error; break;
    case Code::kIoError:
    case Code::kUnavailable: type = PyExc_OSError; break;
    case Code::kInterrupted: type = PyExc_KeyboardInterrupt; break;
    case Code::kInvalidArgument: break;
  }
  PyErr_SetString(type, e.message.c_str());
  throw py::error_already_set();
}

template <typename T>
T take(Result<T> r) {
  if (!r) raise(r.error());
  return std::move(*r);
}
void check(const Status& s) {
  if (!s) raise(s.error());
}

// A scenario file, parsed and validated once; resolved per episode seed (as tacc_eval does).
struct ScenarioFile {
  std::string path;
  idl::Scenario file;
  agent::Scenario resolve(uint64_t seed) const {
    auto r = agent::resolve_scenario(file, seed);
    if (!r) raise(Error::invalid_argument(path + ": invalid scenario:\n" + r.error().message));
    return std::move(*r);
  }
};

ScenarioFile load_scenario(const std::string& path) {
  ScenarioFile s{path, take(agent::load_scenario_file(path))};
  s.resolve(s.file.seed());  // refuse an invalid file now, not at the first reset
  return s;
}

trainer::RewardKind reward_kind(const std::string& name) {
  auto r = trainer::parse_reward(name);
  if (!r) raise(r.error().with_context("reward"));
  return *r;
}

// An observation feature set by its number (1 to the latest; features.hpp); ValueError otherwise.
agent::FeatureSet feature_set_arg(int set) {
  if (const auto s = agent::feature_set_of(set)) return *s;
  raise(Error::invalid_argument(
      "feature_set: must be 1 to " +
      std::to_string(static_cast<int>(agent::kLatestFeatureSet)) + ", got " + std::to_string(set)));
}

py::dict outcome_dict(const trainer::EpisodeOutcome& o) {
  py::dict d;
  d["frames"] = o.frames;
  d["convergence_frame"] = o.convergence_frame;
  d["converged"] = o.converged;
  d["conflict_ratio"] = o.conflict_ratio;
  d["mean_conflict_ratio"] = o.mean_conflict_ratio;
  d["bytes_per_frame"] = o.bytes_per_frame;
  // eq. 20's bytes split at t*: frames 1 to t* - 1 (every frame when censored), t* to the end
  d["bytes_before_convergence"] = o.bytes_before_convergence;
  d["bytes_after_convergence"] = o.bytes_after_convergence;
  d["episode_reward"] = o.mean_reward;  // the sum of the per-frame reward
  d["total_reward"] = o.total_reward;
  return d;
}

agent::Observation to_observation(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                                  py::ssize_t row) {
  agent::Observation o;
  const double* p = a.data() + row * agent::kObservationSize;
  for (int i = 0; i < agent::kObservationSize; ++i) o(i) = p[i];
  return o;
}

// An observation or a batch of them as (rows, kObservationSize); ValueError for another shape.
py::array_t<double, py::array::c_style | py::array::forcecast> observations_arg(
    const py::array_t<double, py::array::c_style | py::array::forcecast>& a, bool* batch) {
  const bool one = a.ndim() == 1 && a.shape(0) == agent::kObservationSize;
  const bool many = a.ndim() == 2 && a.shape(1) == agent::kObservationSize;
  if (!one && !many)
    raise(Error::invalid_argument("observation: expected shape (" +
                                  std::to_string(agent::kObservationSize) + ",) or (n, " +
                                  std::to_string(agent::kObservationSize) + ")"));
  *batch = many;
  return a;
}

class Episode {
 public:
  Episode(const ScenarioFile& scenario, uint64_t seed, int frames, const std::string& reward,
          bool frames_csv, int feature_set, bool news_fits)
      : episode_(scenario.resolve(seed),
                 trainer::SteppedOptions{seed, frames, reward_kind(reward), frames_csv,
                                         feature_set_arg(feature_set), news_fits}) {}

  py::array_t<int> deciding() const {
    const auto& d = episode_.deciding();
    return py::array_t<int>(static_cast<py::ssize_t>(d.size()), d.data());
  }
  py::array_t<double> observations() const {
    const auto& d = episode_.deciding();
    py::array_t<double> out({static_cast<py::ssize_t>(d.size()),
                             static_cast<py::ssize_t>(agent::kObservationSize)});
    auto m = out.mutable_unchecked<2>();
    for (size_t k = 0; k < d.size(); ++k) {
      const agent::Observation& o = episode_.observation(d[k]);
      for (int i = 0; i < agent::kObservationSize; ++i) m(k, i) = o(i);
    }
    return out;
  }
  void act(const py::array_t<bool, py::array::c_style | py::array::forcecast>& actions) {
    if (actions.ndim() != 1) raise(Error::invalid_argument("actions: expected a 1-d array"));
    std::vector<bool> a(actions.data(), actions.data() + actions.shape(0));
    check(episode_.act(a));
  }
  py::dict figures() const {
    const trainer::StepFigures& f = episode_.figures();
    py::dict d;
    d["first_frame"] = f.first_frame;
    d["last_frame"] = f.last_frame;
    d["reward"] = f.reward;
    d["bytes"] = f.bytes;
    d["slots"] = f.slots;
    d["deliveries"] = f.deliveries;
    d["conflicts"] = f.conflicted_tasks;
    d["conflict_ratio"] = f.conflict_ratio;
    d["sent_bytes"] = py::array_t<int>(static_cast<py::ssize_t>(f.sent_bytes.size()),
                                       f.sent_bytes.data());
    std::vector<uint8_t> forced(f.forced.begin(), f.forced.end());
    d["forced"] = py::array_t<bool>(static_cast<py::ssize_t>(forced.size()),
                                    reinterpret_cast<const bool*>(forced.data()));
    return d;
  }
  const trainer::SteppedEpisode& get() const { return episode_; }

  // ParallelEnv.reset's and step's results in one call each (trainer/python/tacc/env.py), built
  // here rather than in Python: one crossing per decision frame. `names`: the possible agents.
  // (agents, observations, infos) of the current decision frame.
  py::tuple env_first(const py::list& names) const {
    check_names(names);
    py::object agents = agents_of(names);
    return py::make_tuple(agents, observations_of(agents), infos_of(names));
  }
  // Completes the frame with actions[name] (any value; its truth is the action) for exactly the
  // deciding agents, then (agents, observations, rewards, terminations, truncations, infos) of
  // the next decision frame; None when `actions` does not name exactly the deciding agents.
  py::object env_step(const py::dict& actions, const py::list& names) {
    check_names(names);
    const auto& who = episode_.deciding();
    if (static_cast<size_t>(PyDict_Size(actions.ptr())) != who.size()) return py::none();
    std::vector<bool>& flags = flags_;
    flags.assign(who.size(), false);
    for (size_t k = 0; k < who.size(); ++k) {
      PyObject* a = PyDict_GetItemWithError(actions.ptr(), PyList_GET_ITEM(names.ptr(), who[k]));
      if (!a) {
        if (PyErr_Occurred()) throw py::error_already_set();
        return py::none();
      }
      const int t = PyObject_IsTrue(a);
      if (t < 0) throw py::error_already_set();
      flags[k] = t != 0;
    }
    check(episode_.act(flags));
    py::object agents = agents_of(names);
    // {name: False} and {name: True} made once per names list; each step copies them (a copy of
    // a dict is one block copy, no insertion).
    if (!names.is(names_)) {
      names_ = names;
      all_false_ = py::dict();
      all_true_ = py::dict();
      for (py::handle name : names) {
        PyDict_SetItem(all_false_.ptr(), name.ptr(), Py_False);
        PyDict_SetItem(all_true_.ptr(), name.ptr(), Py_True);
      }
    }
    py::dict terminations = copy_of(all_false_);
    py::dict truncations = copy_of(episode_.done() ? all_true_ : all_false_);
    py::dict rewards = copy_of(all_false_);
    py::float_ reward(episode_.figures().reward);
    for (py::handle name : names) PyDict_SetItem(rewards.ptr(), name.ptr(), reward.ptr());
    return py::make_tuple(agents, observations_of(agents), rewards, terminations, truncations,
                          infos_of(names));
  }

 private:
  void check_names(const py::list& names) const {
    if (PyList_GET_SIZE(names.ptr()) != episode_.scenario().num_agents())
      raise(Error::invalid_argument("names: expected one per agent (" +
                                    std::to_string(episode_.scenario().num_agents()) + ")"));
  }
  static py::dict copy_of(const py::dict& d) {
    PyObject* c = PyDict_Copy(d.ptr());
    if (!c) throw py::error_already_set();
    return py::reinterpret_steal<py::dict>(c);
  }
  // The deciding agents' names, in deciding() order.
  py::list agents_of(const py::list& names) const {
    const auto& who = episode_.deciding();
    py::list out(who.size());
    for (size_t k = 0; k < who.size(); ++k) {
      PyObject* name = PyList_GET_ITEM(names.ptr(), who[k]);
      Py_INCREF(name);
      PyList_SET_ITEM(out.ptr(), static_cast<py::ssize_t>(k), name);
    }
    return out;
  }
  // {name: observation}: the rows of one (agents, kObservationSize) array.
  py::dict observations_of(const py::object& agents) const {
    const py::array_t<double> rows = observations();
    py::dict out;
    const py::ssize_t n = PyList_GET_SIZE(agents.ptr());
    for (py::ssize_t k = 0; k < n; ++k) {
      py::object row = py::reinterpret_steal<py::object>(PySequence_GetItem(rows.ptr(), k));
      if (!row) throw py::error_already_set();
      PyDict_SetItem(out.ptr(), PyList_GET_ITEM(agents.ptr(), k), row.ptr());
    }
    return out;
  }
  // {name: info} for every possible agent: the step's figures, and the agent's own sent_bytes
  // and forced.
  py::dict infos_of(const py::list& names) const {
    const trainer::StepFigures& f = episode_.figures();
    py::dict shared;
    shared["frames"] = py::make_tuple(f.first_frame, f.last_frame);
    shared["conflicts"] = f.conflicted_tasks;
    shared["conflict_ratio"] = f.conflict_ratio;
    shared["bytes"] = f.bytes;
    shared["slots"] = f.slots;
    shared["deliveries"] = f.deliveries;
    shared["sent_bytes"] = 0;
    shared["forced"] = false;
    // Interned once, never freed (they outlive the module like every interned name).
    static PyObject* const sent_key = PyUnicode_InternFromString("sent_bytes");
    static PyObject* const forced_key = PyUnicode_InternFromString("forced");
    py::dict out;
    const py::ssize_t n = PyList_GET_SIZE(names.ptr());
    for (py::ssize_t a = 0; a < n; ++a) {
      py::dict info = copy_of(shared);
      if (f.sent_bytes[a] != 0)
        PyDict_SetItem(info.ptr(), sent_key, py::int_(f.sent_bytes[a]).ptr());
      if (f.forced[a]) PyDict_SetItem(info.ptr(), forced_key, Py_True);
      PyDict_SetItem(out.ptr(), PyList_GET_ITEM(names.ptr(), a), info.ptr());
    }
    return out;
  }

  trainer::SteppedEpisode episode_;
  std::vector<bool> flags_;  // env_step's actions (reused)
  py::object names_;         // the names list all_false_ and all_true_ were made for
  py::dict all_false_, all_true_;
};

class Policy {
 public:
  explicit Policy(agent::GatePolicy p) : p_(std::move(p)) {}
  static Policy load(const std::filesystem::path& path) {
    return Policy(take(agent::GatePolicy::load(path.string())));
  }
  static Policy initial(int hidden, int layers, uint64_t seed, int feature_set) {
    const agent::FeatureSet set = feature_set_arg(feature_set);
    if (hidden < 1 || hidden > static_cast<int>(agent::kMaxPolicyHidden) || layers < 1 ||
        layers > static_cast<int>(agent::kMaxPolicyLayers))
      raise(Error::invalid_argument("Policy.initial: hidden must be in [1, " +
                                    std::to_string(agent::kMaxPolicyHidden) + "], layers in [1, " +
                                    std::to_string(agent::kMaxPolicyLayers) + "]"));
    return Policy(
        agent::GatePolicy::initial({agent::kObservationSize, hidden, layers}, seed, set));
  }

  py::object probability(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) const {
    bool batch = false;
    const auto obs = observations_arg(a, &batch);
    if (!batch) return py::float_(p_.transmit_probability(to_observation(obs, 0)));
    py::array_t<double> out(obs.shape(0));
    auto m = out.mutable_unchecked<1>();
    for (py::ssize_t r = 0; r < obs.shape(0); ++r)
      m(r) = p_.transmit_probability(to_observation(obs, r));
    return out;
  }
  // The greedy action (the deployed gate's, as tacc_eval --greedy and tacc_channel --greedy).
  py::object decide(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) const {
    bool batch = false;
    const auto obs = observations_arg(a, &batch);
    if (!batch) return py::bool_(p_.transmit_probability(to_observation(obs, 0)) >= 0.5);
    py::array_t<bool> out(obs.shape(0));
    auto m = out.mutable_unchecked<1>();
    for (py::ssize_t r = 0; r < obs.shape(0); ++r)
      m(r) = p_.transmit_probability(to_observation(obs, r)) >= 0.5;
    return out;
  }
  int layers() const { return p_.actor().shape().layers; }
  int hidden() const { return p_.actor().shape().hidden; }
  // Layer l of the actor's flat parameters (agent/gate/mlp.cpp's layout): a rows(l) x cols(l)
  // weight matrix, column-major, then rows(l) biases.
  Eigen::MatrixXd weights(int l) const {
    check_layer(l);
    return Eigen::Map<const Eigen::MatrixXd>(p_.actor().parameters().data() + offset(l), rows(l),
                                             cols(l));
  }
  Eigen::VectorXd biases(int l) const {
    check_layer(l);
    return p_.actor().parameters().segment(offset(l) + rows(l) * cols(l), rows(l));
  }
  void set_layer(int l, const Eigen::MatrixXd& w, const Eigen::VectorXd& b) {
    check_layer(l);
    if (w.rows() != rows(l) || w.cols() != cols(l) || b.size() != rows(l))
      raise(Error::invalid_argument("set_layer(" + std::to_string(l) + "): expected weights " +
                                    std::to_string(rows(l)) + "x" + std::to_string(cols(l)) +
                                    " and " + std::to_string(rows(l)) + " biases"));
    if (!w.allFinite() || !b.allFinite() || w.cwiseAbs().maxCoeff() > agent::kMaxPolicyWeight ||
        b.cwiseAbs().maxCoeff() > agent::kMaxPolicyWeight)
      raise(Error::invalid_argument("set_layer: weights must be finite and within +-1e6"));
    Eigen::VectorXd& p = p_.mutable_actor().mutable_parameters();
    Eigen::Map<Eigen::MatrixXd>(p.data() + offset(l), w.rows(), w.cols()) = w;
    p.segment(offset(l) + w.size(), b.size()) = b;
  }
  Eigen::VectorXd mean() const { return p_.mean(); }
  Eigen::VectorXd inv_std() const { return p_.inv_std(); }
  void set_normalization(const Eigen::VectorXd& mean, const Eigen::VectorXd& variance,
                         double count) {
    if (mean.size() != agent::kObservationSize || variance.size() != agent::kObservationSize)
      raise(Error::invalid_argument("set_normalization: mean and variance need " +
                                    std::to_string(agent::kObservationSize) + " entries"));
    check(p_.set_normalization(mean, variance, count));
  }
  // Writes a policy file the C++ agents load (GatePolicy::save), then reads it back through the
  // same checks as tacc_agent --gate policy:FILE.
  void save(const std::filesystem::path& path, uint64_t version,
            const std::string& trained_by) const {
    check(p_.save(path.string(), version, trained_by));
    take(agent::GatePolicy::load(path.string()));
  }
  std::string checksum() const { return p_.checksum(); }
  const agent::GatePolicy& get() const { return p_; }

 private:
  int rows(int l) const { return l < layers() ? hidden() : 1; }
  int cols(int l) const { return l == 0 ? p_.actor().shape().inputs : hidden(); }
  int offset(int l) const {
    int at = 0;
    for (int k = 0; k < l; ++k) at += rows(k) * cols(k) + rows(k);
    return at;
  }
  void check_layer(int l) const {
    if (l < 0 || l > layers())
      raise(Error::invalid_argument("layer " + std::to_string(l) + " out of range [0, " +
                                    std::to_string(layers()) + "]"));
  }
  agent::GatePolicy p_;
};

// The C++ in-process episode (trainer::run_gated_episode: what tacc_eval and tacc_trainer run)
// under a gate spec ("always", "acbba", "event", "news", "random:P", "policy:FILE").
py::dict run_cpp_episode(const ScenarioFile& scenario, uint64_t seed, const std::string& gate,
                         bool greedy) {
  auto g = take(agent::parse_gate(gate == "acbba" ? "full" : gate));
  g.greedy = greedy;
  trainer::EpisodeOutcome o;
  {
    py::gil_scoped_release release;
    o = trainer::run_gated_episode(scenario.file, seed, g);
  }
  if (o.frames == 0) raise(Error::invalid_argument(scenario.path + ": does not resolve"));
  return outcome_dict(o);
}

template <typename T>
py::array_t<T> array_of(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

// record.pb as columns: the C++ reader (seals, bounds) and the replay's checks on every frame.
py::dict read_record(const std::filesystem::path& path) {
  auto reader = take(channel::RecordReader::open(path));
  auto record = take(channel::CheckedRecord::open(*reader));
  std::vector<uint32_t> f_frame, f_losses, f_drops, f_invalid, f_queued, f_missing, f_down;
  std::vector<double> f_lag;
  std::vector<uint32_t> u_frame, u_node, u_status, u_bytes, u_rejected;
  std::vector<uint8_t> u_transmit;
  py::list u_bundle, u_path;
  std::vector<uint32_t> g_frame, g_sender, g_first, g_num, g_bytes, g_delay;
  std::vector<uint32_t> d_frame, d_source, d_receiver, d_slot;
  idl::FrameRecord f;
  while (take(record.next(&f))) {
    f_frame.push_back(f.frame());
    f_lag.push_back(f.lag_s());
    f_losses.push_back(f.link_losses());
    f_drops.push_back(f.queue_drops());
    f_invalid.push_back(f.invalid_uplinks());
    f_queued.push_back(f.queued_after());
    f_missing.push_back(static_cast<uint32_t>(f.missing_size()));
    f_down.push_back(static_cast<uint32_t>(f.went_down_size()));
    for (const auto& u : f.uplinks()) {
      u_frame.push_back(f.frame());
      u_node.push_back(u.node());
      u_status.push_back(u.status());
      u_transmit.push_back(u.transmit() ? 1 : 0);
      u_bytes.push_back(static_cast<uint32_t>(u.message().size()));
      u_rejected.push_back(u.rejected_messages());
      u_bundle.append(py::array_t<uint32_t>(u.bundle_size(), u.bundle().data()));
      u_path.append(py::array_t<uint32_t>(u.path_size(), u.path().data()));
    }
    for (const auto& g : f.grants()) {
      g_frame.push_back(f.frame());
      g_sender.push_back(g.sender());
      g_first.push_back(g.first_slot());
      g_num.push_back(g.num_slots());
      g_bytes.push_back(g.bytes());
      g_delay.push_back(g.queue_delay_frames());
    }
    for (const auto& d : f.deliveries()) {
      d_frame.push_back(f.frame());
      d_source.push_back(d.source());
      d_receiver.push_back(d.receiver());
      d_slot.push_back(d.slot());
    }
  }
  const idl::RecordHeader& h = reader->header();
  py::dict header;
  header["format"] = h.format();
  header["seed"] = h.seed();
  header["episode"] = h.episode();
  header["clock"] = h.clock();
  header["frames"] = h.frames();
  header["agents"] = record.scenario().num_agents();
  header["tasks"] = record.scenario().num_tasks();
  header["scenario"] = record.scenario().name;
  header["gate"] = h.provenance().gate();
  header["tool"] = h.provenance().tool();
  header["sealed"] = reader->sealed();
  py::dict frames, uplinks, grants, deliveries;
  frames["frame"] = array_of(f_frame);
  frames["lag_s"] = array_of(f_lag);
  frames["link_losses"] = array_of(f_losses);
  frames["queue_drops"] = array_of(f_drops);
  frames["invalid_uplinks"] = array_of(f_invalid);
  frames["queued_after"] = array_of(f_queued);
  frames["missing"] = array_of(f_missing);
  frames["went_down"] = array_of(f_down);
  uplinks["frame"] = array_of(u_frame);
  uplinks["node"] = array_of(u_node);
  uplinks["status"] = array_of(u_status);
  uplinks["transmit"] = py::array_t<bool>(static_cast<py::ssize_t>(u_transmit.size()),
                                          reinterpret_cast<const bool*>(u_transmit.data()));
  uplinks["message_bytes"] = array_of(u_bytes);
  uplinks["rejected_messages"] = array_of(u_rejected);
  uplinks["bundle"] = u_bundle;
  uplinks["path"] = u_path;
  grants["frame"] = array_of(g_frame);
  grants["sender"] = array_of(g_sender);
  grants["first_slot"] = array_of(g_first);
  grants["num_slots"] = array_of(g_num);
  grants["bytes"] = array_of(g_bytes);
  grants["queue_delay_frames"] = array_of(g_delay);
  deliveries["frame"] = array_of(d_frame);
  deliveries["source"] = array_of(d_source);
  deliveries["receiver"] = array_of(d_receiver);
  deliveries["slot"] = array_of(d_slot);
  py::dict out;
  out["header"] = header;
  out["frames"] = frames;
  out["uplinks"] = uplinks;
  out["grants"] = grants;
  out["deliveries"] = deliveries;
  return out;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "The C++ side of the tacc package (trainer/python/README.md).";
  static py::exception<std::runtime_error> fe(m, "FormatError", PyExc_ValueError);
  format_error = fe.ptr();
  m.attr("observation_size") = agent::kObservationSize;
  py::list names;
  for (std::string_view n : agent::feature_names(agent::kLatestFeatureSet))
    names.append(std::string(n));
  m.attr("feature_names") = names;  // the latest set's; feature_names_of(set) for another
  m.attr("latest_feature_set") = static_cast<int>(agent::kLatestFeatureSet);
  m.def(
      "feature_names_of",
      [](int set) {
        py::list l;
        for (std::string_view n : agent::feature_names(feature_set_arg(set)))
          l.append(std::string(n));
        return l;
      },
      py::arg("feature_set"), "The names of feature set 1, 2 or 3, in input order.");
  m.def("ci95_half_width", &trainer::ci95_half_width, py::arg("values"),
        "The half width of the 95% CI of the mean of `values` (Student t), as tacc_eval and the "
        "hold-out matrix give it; 0 for fewer than 2 values.");

  py::class_<ScenarioFile>(m, "ScenarioFile")
      .def_static("load", &load_scenario, py::arg("path"))
      .def_readonly("path", &ScenarioFile::path)
      .def_property_readonly("seed", [](const ScenarioFile& s) { return s.file.seed(); })
      .def("agents", [](const ScenarioFile& s, uint64_t seed) { return s.resolve(seed).num_agents(); })
      .def("tasks", [](const ScenarioFile& s, uint64_t seed) { return s.resolve(seed).num_tasks(); });

  py::class_<Episode>(m, "Episode")
      .def(py::init<const ScenarioFile&, uint64_t, int, const std::string&, bool, int, bool>(),
           py::arg("scenario"), py::arg("seed"), py::arg("frames") = 0,
           py::arg("reward") = "eq3", py::arg("frames_csv") = false,
           py::arg("feature_set") = static_cast<int>(agent::kLatestFeatureSet),
           py::arg("news_fits") = false)
      .def("deciding", &Episode::deciding)
      .def("observations", &Episode::observations)
      .def("act", &Episode::act, py::arg("actions"))
      .def("figures", &Episode::figures)
      .def("env_first", &Episode::env_first, py::arg("names"))
      .def("env_step", &Episode::env_step, py::arg("actions"), py::arg("names"))
      .def("outcome", [](const Episode& e) { return outcome_dict(e.get().outcome()); })
      .def("frames_csv", [](const Episode& e) { return e.get().frames_csv(); })
      .def_property_readonly("done", [](const Episode& e) { return e.get().done(); })
      .def_property_readonly("frame", [](const Episode& e) { return e.get().frame(); })
      .def_property_readonly("frames", [](const Episode& e) { return e.get().frames(); })
      .def_property_readonly("num_agents",
                             [](const Episode& e) { return e.get().scenario().num_agents(); })
      .def_property_readonly("num_tasks",
                             [](const Episode& e) { return e.get().scenario().num_tasks(); });

  py::class_<Policy>(m, "Policy")
      .def_static("load", &Policy::load, py::arg("path"))
      .def_static("initial", &Policy::initial, py::arg("hidden") = 64, py::arg("layers") = 2,
                  py::arg("seed") = 1,
                  py::arg("feature_set") = static_cast<int>(agent::kLatestFeatureSet))
      .def_property_readonly(
          "feature_set", [](const Policy& p) { return static_cast<int>(p.get().feature_set()); })
      // The news-fits rule of the file: deploy it with ParallelEnv(news_fits=True).
      .def_property_readonly("news_fits", [](const Policy& p) { return p.get().news_fits(); })
      // 1 for a single network; an ensemble's probability is the mean of its members'.
      .def_property_readonly("ensemble_size",
                             [](const Policy& p) { return p.get().ensemble_size(); })
      .def("probability", &Policy::probability, py::arg("observation"))
      .def("decide", &Policy::decide, py::arg("observation"))
      .def_property_readonly("layers", &Policy::layers)
      .def_property_readonly("hidden", &Policy::hidden)
      .def_property_readonly("checksum", &Policy::checksum)
      .def("weights", &Policy::weights, py::arg("layer"))
      .def("biases", &Policy::biases, py::arg("layer"))
      .def("set_layer", &Policy::set_layer, py::arg("layer"), py::arg("weights"),
           py::arg("biases"))
      .def("mean", &Policy::mean)
      .def("inv_std", &Policy::inv_std)
      .def("set_normalization", &Policy::set_normalization, py::arg("mean"),
           py::arg("variance"), py::arg("count"))
      .def("save", &Policy::save, py::arg("path"), py::arg("version") = 0,
           py::arg("trained_by") = "tacc python");

  m.def("run_cpp_episode", &run_cpp_episode, py::arg("scenario"), py::arg("seed"),
        py::arg("gate"), py::arg("greedy") = false);
  m.def("read_record", &read_record, py::arg("path"));
}
