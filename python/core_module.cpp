// lidarad._core: the compiled half of the Python module (docs/python.md). It wraps
// cosim::DrivingEnv and the evaluation policies; the Gymnasium-shaped classes around it are the
// pure-Python files in python/lidarad/. Observations go to numpy without a copy (the step's
// std::vector is moved into the array's owner), and the GIL is released while the env steps.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/agent_policy.h"
#include "apps/policy.h"
#include "apps/scenario_loader.h"
#include "cosim/driving_env.h"
#include "core/error.h"

namespace py = pybind11;

namespace lidarad::python {
namespace {

/// What make() passes down (lidarad.make's keyword arguments; defaults are the program's).
struct CoreEnvOptions {
  std::string scenario;            ///< scenario YAML file
  std::optional<double> density;   ///< traffic density in [0, 1] (none = the scenario's)
  std::string backend = "libsumo"; ///< libsumo (in process, one per process) | traci (a sumo server)
  double lidar_noise = 0.0;        ///< std of Gaussian noise on the normalised LiDAR readings
  double lidar_dropout = 0.0;      ///< probability that a LiDAR reading drops to 0
  std::optional<int> horizon;      ///< env steps before truncation (none = the scenario's, 1000)
  bool gui = false;                ///< run sumo-gui (implies traci)
  std::string sumo_binary;         ///< TraCI server binary ("" = sumo / sumo-gui on PATH)
};

// live libsumo envs of this process (libsumo is process-global: at most one)
int g_live_libsumo = 0;

// a float32 numpy vector that owns `v`'s buffer (moved, not copied)
py::array_t<float> to_numpy(std::vector<float>&& v) {
  auto* owned = new std::vector<float>(std::move(v));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  return py::array_t<float>({static_cast<py::ssize_t>(owned->size())}, {static_cast<py::ssize_t>(sizeof(float))},
                            owned->data(), owner);
}

// [acc, steer] from anything numpy turns into a float vector of shape (2,); ValueError otherwise
Action parse_action(const py::handle& action) {
  auto arr = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(action);
  if (!arr) throw py::value_error("action must be an array of 2 numbers [acc, steer] in [-1, 1]");
  if (arr.ndim() != 1 || arr.shape(0) != Action::kDim) {
    std::string shape = "(";
    for (py::ssize_t i = 0; i < arr.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(arr.shape(i));
    shape += arr.ndim() == 1 ? ",)" : ")";
    throw py::value_error("action must have shape (2,) [acc, steer]; got shape " + shape);
  }
  const Action a{arr.at(0), arr.at(1)};
  if (!std::isfinite(a.acc) || !std::isfinite(a.steer))
    throw py::value_error("action must be finite; got [acc=" + std::to_string(a.acc) + ", steer=" +
                          std::to_string(a.steer) + "] (NaN or infinity); nothing was stepped");
  return a;
}

/// The driving env of one Python object; reset/step return what Gymnasium's API returns.
class CoreEnv {
 public:
  explicit CoreEnv(const CoreEnvOptions& o) {
    spec_ = apps::load_spec(o.scenario, o.density);
    if (o.horizon) {
      if (*o.horizon < 1) throw py::value_error("horizon must be >= 1 env steps; got " + std::to_string(*o.horizon));
      spec_.horizon = *o.horizon;
    }
    cosim::EnvOptions eo;
    eo.backend = cosim::parse_backend_kind(o.backend);
    eo.gui = o.gui;
    if (eo.gui) eo.backend = cosim::BackendKind::kTraci;
    eo.sumo_binary = o.sumo_binary;
    eo.lidar.gaussian_noise = o.lidar_noise;
    eo.lidar.dropout_prob = o.lidar_dropout;
    eo.lidar.validate();
    libsumo_ = eo.backend == cosim::BackendKind::kLibsumo;
    if (libsumo_ && g_live_libsumo > 0)
      throw py::value_error(
          "libsumo allows one simulation per process and this process already has a libsumo env "
          "(close() it first). For several envs use backend=\"traci\" (one SUMO server each, slower), "
          "or lidarad.SubprocVectorEnv(n, scenario, ...) (one process per env)");
    env_ = std::make_unique<cosim::DrivingEnv>(apps::make_provider(spec_), eo);
    if (libsumo_) ++g_live_libsumo;
  }
  ~CoreEnv() { close(); }
  CoreEnv(const CoreEnv&) = delete;
  CoreEnv& operator=(const CoreEnv&) = delete;

  /// Starts episode `seed`; returns (obs [259] float32, info).
  py::tuple reset(uint64_t seed) {
    check_open();
    std::vector<float> obs;
    {
      py::gil_scoped_release nogil;
      obs = env_->reset(seed);
    }
    seed_ = seed;
    ++episode_;
    done_ = false;
    steps_ = 0;
    episode_reward_ = 0.0;
    py::dict info;
    info["env_seed"] = seed;
    info["route_completion"] = 0.0;
    info["episode_length"] = 0;
    info["episode_reward"] = 0.0;
    return py::make_tuple(to_numpy(std::move(obs)), std::move(info));
  }

  /// Applies [acc, steer] for 0.1 s; returns (obs, reward, terminated, truncated, info).
  py::tuple step(const py::handle& action) {
    check_open();
    if (episode_ == 0) throw std::runtime_error("step() called before reset(); call reset() first");
    if (done_)
      throw std::runtime_error("step() called after the episode ended (terminated or truncated); call reset() first");
    const Action a = parse_action(action);
    cosim::StepResult r;
    {
      py::gil_scoped_release nogil;
      r = env_->step(a);
    }
    ++steps_;
    episode_reward_ += r.reward;
    done_ = r.terminated || r.truncated;
    return py::make_tuple(to_numpy(std::move(r.obs)), r.reward, r.terminated, r.truncated, info(r));
  }

  void close() {
    if (!env_) return;
    env_.reset();
    if (libsumo_) --g_live_libsumo;
  }

  bool closed() const { return !env_; }
  const cosim::DrivingEnv& env() const {
    check_open();
    return *env_;
  }
  int episode() const { return episode_; }
  bool episode_over() const { return done_; }
  const cosim::ScenarioSpec& spec() const { return spec_; }
  int obs_dim() const { return env_ ? env_->observation_spec().dim() : 0; }

 private:
  void check_open() const {
    if (!env_) throw std::runtime_error("the env is closed; make a new one with lidarad.make(...)");
  }

  // MetaDrive's info keys (spec/metadrive-task.md) where MetaDrive has one, then ours
  py::dict info(const cosim::StepResult& r) const {
    const auto& i = r.info;
    const auto& st = env_->state();
    py::dict d;
    d["route_completion"] = i.route_completion;
    d["arrive_dest"] = i.success;
    d["out_of_road"] = i.out_of_road;
    d["crash_vehicle"] = i.crash_vehicle;
    d["crash_object"] = false;  // the task has no static objects
    d["crash"] = i.crash_vehicle;
    d["max_step"] = i.reason == cosim::TerminationReason::kHorizon;
    d["velocity"] = st.ego_speed;  // m/s, as MetaDrive's code stores it
    d["cost"] = (i.out_of_road || i.crash_vehicle) ? 1.0 : 0.0;
    d["step_reward"] = i.dense_reward;
    d["steering"] = st.last_action.steer;
    d["acceleration"] = st.last_action.acc;
    d["env_seed"] = seed_;
    d["episode_length"] = steps_;
    d["episode_reward"] = episode_reward_;
    d["termination"] = cosim::to_string(i.reason);
    d["speed_kmh"] = i.speed_kmh;
    d["lane"] = i.current_lane;
    d["physics_error"] = i.reason == cosim::TerminationReason::kPhysicsError;
    return d;
  }

  cosim::ScenarioSpec spec_;
  std::unique_ptr<cosim::DrivingEnv> env_;
  bool libsumo_ = false;
  uint64_t seed_ = 0;
  int episode_ = 0;  // resets so far (policies call begin_episode when it changes)
  bool done_ = false;
  int steps_ = 0;
  double episode_reward_ = 0.0;
};

/// An evaluation policy (IDM+MOBIL or a trained checkpoint) bound to one env.
class CorePolicy {
 public:
  CorePolicy(std::unique_ptr<apps::Policy> policy, CoreEnv* env) : policy_(std::move(policy)), env_(env) {}

  /// The action [acc, steer] (float64, shape (2,): the C++ policy's exact values, so stepping with
  /// it reproduces `lidarad eval`) for observation `obs` of the bound env's current step; begins a
  /// new episode of the policy when the env was reset since the last call.
  py::array_t<double> act(const py::array_t<float, py::array::c_style | py::array::forcecast>& obs) {
    const auto& env = env_->env();
    if (env_->episode() == 0) throw std::runtime_error("act() called before the env's first reset()");
    if (obs.ndim() != 1 || obs.shape(0) != env_->obs_dim())
      throw py::value_error("obs must have shape (" + std::to_string(env_->obs_dim()) + ",)");
    std::vector<float> o(obs.data(), obs.data() + obs.shape(0));
    Action a;
    {
      py::gil_scoped_release nogil;
      if (seen_episode_ != env_->episode()) {
        policy_->begin_episode(env);
        seen_episode_ = env_->episode();
      }
      a = policy_->act(env, o);
    }
    py::array_t<double> out(Action::kDim);
    out.mutable_at(0) = a.acc;
    out.mutable_at(1) = a.steer;
    return out;
  }
  std::string name() const { return policy_->name(); }

 private:
  std::unique_ptr<apps::Policy> policy_;
  CoreEnv* env_;
  int seen_episode_ = 0;
};

}  // namespace
}  // namespace lidarad::python

PYBIND11_MODULE(_core, m) {
  using namespace lidarad;
  using namespace lidarad::python;
  m.doc() = "lidarad's compiled core (use the lidarad package: lidarad.make(...))";
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  m.attr("source_dir") = LIDARAD_SOURCE_DIR;  // the repository (scenarios/ by name)

  // bad user input is a ValueError, a SUMO / netconvert failure a RuntimeError
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<BackendError>(m, "BackendError", PyExc_RuntimeError);

  py::class_<CoreEnvOptions>(m, "CoreEnvOptions")
      .def(py::init<>())
      .def_readwrite("scenario", &CoreEnvOptions::scenario)
      .def_readwrite("density", &CoreEnvOptions::density)
      .def_readwrite("backend", &CoreEnvOptions::backend)
      .def_readwrite("lidar_noise", &CoreEnvOptions::lidar_noise)
      .def_readwrite("lidar_dropout", &CoreEnvOptions::lidar_dropout)
      .def_readwrite("horizon", &CoreEnvOptions::horizon)
      .def_readwrite("gui", &CoreEnvOptions::gui)
      .def_readwrite("sumo_binary", &CoreEnvOptions::sumo_binary);

  py::class_<CoreEnv>(m, "CoreEnv")
      .def(py::init<const CoreEnvOptions&>())
      .def("reset", &CoreEnv::reset, py::arg("seed"))
      .def("step", &CoreEnv::step, py::arg("action"))
      .def("close", &CoreEnv::close)
      .def_property_readonly("closed", &CoreEnv::closed)
      .def_property_readonly("episode_over", &CoreEnv::episode_over)
      .def_property_readonly("obs_dim", &CoreEnv::obs_dim)
      .def_property_readonly("scenario_name", [](const CoreEnv& e) { return e.spec().name; })
      .def_property_readonly("scenario_file", [](const CoreEnv& e) { return e.spec().file; })
      .def_property_readonly("density", [](const CoreEnv& e) { return e.spec().density; })
      .def_property_readonly("horizon", [](const CoreEnv& e) { return e.spec().horizon; })
      .def_property_readonly("train_seeds",
                             [](const CoreEnv& e) {
                               return py::make_tuple(e.spec().train_seed_start, e.spec().train_seed_count);
                             })
      .def_property_readonly("eval_seeds", [](const CoreEnv& e) { return e.spec().eval_seeds; })
      .def_property_readonly("observation_groups",
                             [](const CoreEnv& e) {
                               py::list groups;
                               for (const auto& g : e.env().observation_spec().groups)
                                 groups.append(py::make_tuple(g.name, g.offset, g.size));
                               return groups;
                             })
      .def_property_readonly("ego_pose",
                             [](const CoreEnv& e) {
                               const auto& p = e.env().state().ego_pose;
                               return py::make_tuple(p.x, p.y, p.heading);
                             })
      .def_property_readonly("ego_speed", [](const CoreEnv& e) { return e.env().state().ego_speed; })
      .def_property_readonly("profile", [](const CoreEnv& e) {
        // wall-clock seconds inside DrivingEnv::step since the env was made, per part (StepProfile)
        const auto& p = e.env().profile();
        py::dict d;
        d["physics"] = p.physics;
        d["traffic"] = p.traffic;
        d["sensors"] = p.sensors;
        d["task"] = p.task;
        d["steps"] = p.steps;
        return d;
      });

  py::class_<CorePolicy>(m, "CorePolicy")
      .def("act", &CorePolicy::act, py::arg("obs"))
      .def_property_readonly("name", &CorePolicy::name);

  m.def(
      "idm_mobil_policy",
      [](CoreEnv* env) { return std::make_unique<CorePolicy>(std::make_unique<apps::IdmMobilPolicy>(), env); },
      py::arg("env"), py::keep_alive<0, 1>(),
      "IDM + MOBIL + Stanley (the rule-based baseline) driving `env`; it reads the env's privileged state");
  m.def(
      "checkpoint_policy",
      [](const std::string& checkpoint, CoreEnv* env, bool explore) {
        return std::make_unique<CorePolicy>(apps::make_agent_policy(checkpoint, "", explore), env);
      },
      py::arg("checkpoint"), py::arg("env"), py::arg("explore") = false, py::keep_alive<0, 2>(),
      "a trained agent from a `lidarad train` run directory or checkpoint directory");
}
