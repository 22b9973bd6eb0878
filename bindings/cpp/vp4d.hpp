// vp4d.hpp: a header-only C++17 RAII wrapper over the vp4d C ABI (vp4d.h).
//
// Ownership: every handle class (World, WorldBuilder, Coverage, Plan, Replanner, Smooth, Simulation) owns exactly one
// vp4d object from the call that created it until its destructor, which
// calls the matching vp4d_*_free. The classes are move-only; a moved-from
// object holds NULL (and freeing NULL is a no-op in vp4d). get() lends the
// raw pointer without transferring ownership. Engines and plans keep what
// they need, so they stay valid after the World they were made from dies.
//
// Errors: every failing call throws vp4d::Error, carrying the vp4d_status
// and a copy of vp4d_last_error_message() taken on the failing thread right
// after the call (so the message survives later vp4d calls).
//
// Threads: worlds, coverage engines, plans, smoothings and simulations are immutable; their const
// member functions may be called on one object from many threads at once.
// Moving or destroying an object needs exclusive access, as usual in C++.

#ifndef VP4D_HPP
#define VP4D_HPP

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vp4d.h"

namespace vp4d {

/// A failed vp4d call: its status and the library's message for it.
class Error : public std::runtime_error {
public:
    Error(vp4d_status status, const std::string& message)
        : std::runtime_error(std::string(vp4d_status_str(status)) + ": " + message), status_(status),
          message_(message) {}

    /// The VP4D_STATUS_* code of the failure.
    vp4d_status status() const noexcept { return status_; }
    /// vp4d_last_error_message() as it was right after the failure.
    const std::string& message() const noexcept { return message_; }

private:
    vp4d_status status_;
    std::string message_;
};

/// Throws vp4d::Error unless `status` is VP4D_STATUS_OK. Call it right after
/// the vp4d call, on the same thread, so the last error message is its own.
inline void check(vp4d_status status) {
    if (status != VP4D_STATUS_OK) {
        // Copy the message before any other vp4d call can replace it.
        std::string message = vp4d_last_error_message();
        throw Error(status, message);
    }
}

/// Sets the process-wide memory budget in bytes (0: the default, 4 GiB or
/// VP4D_MEMORY_BUDGET); work that would need more throws vp4d::Error with
/// VP4D_STATUS_TOO_LARGE before anything is allocated.
inline void set_memory_budget(std::uint64_t bytes) { check(vp4d_set_memory_budget(bytes)); }

/// The memory budget in force, in bytes.
inline std::uint64_t memory_budget() noexcept { return vp4d_get_memory_budget(); }

/// A vp4d_world_builder_desc with its defaults (vp4d_world_builder_desc_init).
inline vp4d_world_builder_desc world_builder_desc() {
    vp4d_world_builder_desc d;
    d.struct_size = sizeof d;  // the init fills up to the caller's size
    check(vp4d_world_builder_desc_init(&d));
    return d;
}

/// A vp4d_actor_desc with its defaults (vp4d_actor_desc_init).
inline vp4d_actor_desc actor_desc() {
    vp4d_actor_desc d;
    d.struct_size = sizeof d;  // the init fills up to the caller's size
    check(vp4d_actor_desc_init(&d));
    return d;
}

/// A vp4d_drone_desc with its defaults (vp4d_drone_desc_init): set its start and camera.
inline vp4d_drone_desc drone_desc() {
    vp4d_drone_desc d;
    d.struct_size = sizeof d;  // the init fills up to the caller's size
    check(vp4d_drone_desc_init(&d));
    return d;
}

/// A vp4d_simulate_desc with its defaults (vp4d_simulate_desc_init): receding,
/// the script predictor, a 10-step horizon, 100 ms per tick.
inline vp4d_simulate_desc simulate_desc() {
    vp4d_simulate_desc d;
    d.struct_size = sizeof d;  // the init fills up to the caller's size
    check(vp4d_simulate_desc_init(&d));
    return d;
}

namespace detail {

/// The two-call buffer protocol: `call(ptr, cap, &len)` once with cap 0 to
/// learn the length (BUFFER_TOO_SMALL is expected then, OK when it is
/// empty), then again into a buffer of that size.
template <typename T, typename Call>
std::vector<T> fetch(Call&& call) {
    std::size_t len = 0;
    vp4d_status s = call(static_cast<T*>(nullptr), std::size_t{0}, &len);
    if (s == VP4D_STATUS_OK && len == 0) {
        return {};
    }
    if (s != VP4D_STATUS_BUFFER_TOO_SMALL && s != VP4D_STATUS_OK) {
        check(s);
    }
    std::vector<T> out(len);
    std::size_t got = 0;
    check(call(out.data(), out.size(), &got));
    out.resize(got);
    return out;
}

/// `fetch` for a NUL-terminated string, returned without the NUL.
template <typename Call>
std::string fetch_string(Call&& call) {
    std::vector<char> buf = fetch<char>(std::forward<Call>(call));
    return std::string(buf.data(), buf.empty() ? 0 : buf.size() - 1);
}

}  // namespace detail

/// An immutable world (scenario). Owns a vp4d_world*.
class World {
public:
    /// Loads a scenario file (native YAML/JSON/TOML or GreedyPerspectives).
    static World load(const std::string& path) {
        vp4d_world* w = nullptr;
        check(vp4d_world_load(path.c_str(), &w));
        return World(w);
    }

    /// Loads a scenario from text in `format` (VP4D_FORMAT_*). Relative file
    /// references resolve against the current directory.
    static World from_memory(std::string_view text, uint32_t format) {
        vp4d_world* w = nullptr;
        // An empty string_view may have a NULL data(), which vp4d would reject.
        check(vp4d_world_load_from_memory(text.empty() ? "" : text.data(), text.size(), format, &w));
        return World(w);
    }

    /// Takes ownership of a world made elsewhere (e.g. by a builder).
    explicit World(vp4d_world* owned) noexcept : ptr_(owned) {}
    World(World&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    World& operator=(World&& other) noexcept {
        if (this != &other) {
            vp4d_world_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    World(const World&) = delete;
    World& operator=(const World&) = delete;
    ~World() { vp4d_world_free(ptr_); }

    /// Counts and sizes of the world.
    vp4d_world_info info() const {
        vp4d_world_info info{};
        info.struct_size = sizeof(vp4d_world_info);
        check(vp4d_world_get_info(ptr_, &info));
        return info;
    }

    /// Drone `drone` as the world holds it: start, camera, limits, radius.
    vp4d_drone_desc drone(uint32_t drone) const {
        vp4d_drone_desc d{};
        d.struct_size = sizeof(vp4d_drone_desc);
        check(vp4d_world_get_drone(ptr_, drone, &d));
        return d;
    }

    /// The raw handle, still owned by this object.
    const vp4d_world* get() const noexcept { return ptr_; }

private:
    vp4d_world* ptr_;
};

/// A world under construction. Owns a vp4d_world_builder*; move-only, and
/// one call at a time (it may move between threads between calls). Every
/// add_* copies its arguments.
class WorldBuilder {
public:
    /// A height map of `nx * ny` cells (x-major: heights[i * ny + j] is cell
    /// (x = i, y = j)), `horizon` steps of `step` seconds.
    WorldBuilder(const std::vector<double>& heights, uint32_t nx, uint32_t ny, double cell_size,
                 double origin_x, double origin_y, uint32_t horizon, double step) {
        if (heights.size() != std::size_t{nx} * ny) {
            throw Error(VP4D_STATUS_INVALID_ARGUMENT, "heights holds " + std::to_string(heights.size()) +
                                                          " values, nx * ny = " + std::to_string(std::size_t{nx} * ny));
        }
        vp4d_world_builder_desc desc = world_builder_desc();
        desc.heights = heights.data();
        desc.map_nx = nx;
        desc.map_ny = ny;
        desc.cell_size = cell_size;
        desc.origin_x = origin_x;
        desc.origin_y = origin_y;
        desc.steps = horizon;
        desc.step_seconds = step;
        check(vp4d_world_builder_new(&desc, &ptr_));
    }
    /// A builder from a descriptor (from `vp4d::world_builder_desc()`, then set).
    explicit WorldBuilder(const vp4d_world_builder_desc& desc) { check(vp4d_world_builder_new(&desc, &ptr_)); }
    WorldBuilder(WorldBuilder&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    WorldBuilder& operator=(WorldBuilder&& other) noexcept {
        if (this != &other) {
            vp4d_world_builder_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    WorldBuilder(const WorldBuilder&) = delete;
    WorldBuilder& operator=(const WorldBuilder&) = delete;
    ~WorldBuilder() { vp4d_world_builder_free(ptr_); }

    /// A box or cylinder actor (from `vp4d::actor_desc()`, then set), one
    /// ground pose per step; `trajectory` replaces the desc's poses.
    void add_actor(const vp4d_actor_desc& desc, const std::vector<vp4d_pose2>& trajectory) {
        vp4d_actor_desc d = desc;
        d.poses = trajectory.data();
        d.steps = trajectory.size();
        check(vp4d_world_builder_add_actor(ptr_, &d));
    }

    /// A drone.
    void add_drone(const vp4d_drone_desc& desc) { check(vp4d_world_builder_add_drone(ptr_, &desc)); }

    /// A static set mesh (occluder and obstacle): x, y, z per vertex (world
    /// frame), three vertex indices per triangle.
    void add_mesh(const std::string& name, const std::vector<double>& vertices,
                  const std::vector<uint32_t>& indices) {
        if (vertices.size() % 3 != 0 || indices.size() % 3 != 0) {
            throw Error(VP4D_STATUS_INVALID_ARGUMENT, "add_mesh: vertices (" + std::to_string(vertices.size()) +
                                                          ") and indices (" + std::to_string(indices.size()) +
                                                          ") must hold multiples of 3");
        }
        check(vp4d_world_builder_add_mesh(ptr_, name.c_str(), vertices.data(), vertices.size() / 3,
                                          indices.data(), indices.size() / 3));
    }

    /// A mesh actor described by `desc` (see vp4d_mesh_actor_desc; its
    /// arrays are read during the call only).
    void add_mesh_actor(const vp4d_mesh_actor_desc& desc) { check(vp4d_world_builder_add_mesh_actor(ptr_, &desc)); }

    /// Validates and builds the world; the builder is used up either way.
    World build() {
        vp4d_world* w = nullptr;
        check(vp4d_world_builder_build(ptr_, &w));
        return World(w);
    }

    /// The raw handle, still owned by this object.
    vp4d_world_builder* get() noexcept { return ptr_; }

private:
    vp4d_world_builder* ptr_ = nullptr;
};

/// A pixel-density engine on one world. Owns a vp4d_coverage*.
class Coverage {
public:
    /// Prepares `world` for queries; `desc` NULL means the defaults. The
    /// engine copies what it needs: `world` may be destroyed first.
    explicit Coverage(const World& world, const vp4d_coverage_desc* desc = nullptr) {
        check(vp4d_coverage_new(world.get(), desc, &ptr_));
    }
    Coverage(Coverage&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    Coverage& operator=(Coverage&& other) noexcept {
        if (this != &other) {
            vp4d_coverage_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    Coverage(const Coverage&) = delete;
    Coverage& operator=(const Coverage&) = delete;
    ~Coverage() { vp4d_coverage_free(ptr_); }

    /// The faces drone `drone` sees at `pose` at step `t` (pixels > 0, in
    /// (actor, face) order). Thread-safe on a shared engine.
    std::vector<vp4d_face_coverage> query(uint32_t drone, uint32_t t, const vp4d_pose& pose) const {
        return detail::fetch<vp4d_face_coverage>([&](vp4d_face_coverage* out, std::size_t cap, std::size_t* len) {
            return vp4d_coverage_query(ptr_, drone, t, &pose, out, cap, len);
        });
    }

    /// What answers the queries: "cpu" or "gpu: <adapter> (<type>, <api>)".
    std::string backend_name() const {
        return detail::fetch_string([&](char* out, std::size_t cap, std::size_t* len) {
            return vp4d_coverage_get_backend_name(ptr_, out, cap, len);
        });
    }

    /// The raw handle, still owned by this object.
    const vp4d_coverage* get() const noexcept { return ptr_; }

private:
    vp4d_coverage* ptr_ = nullptr;
};

/// A finished plan. Owns a vp4d_plan*; immutable, readable from many threads.
class Plan {
public:
    /// Plans `world` (blocking); `desc` NULL means the defaults. Throws
    /// Error with CANCELLED or INFEASIBLE as vp4d_plan_run reports them.
    static Plan run(const World& world, const vp4d_plan_desc* desc = nullptr) {
        vp4d_plan* p = nullptr;
        check(vp4d_plan_run(world.get(), desc, &p));
        return Plan(p);
    }

    explicit Plan(vp4d_plan* owned) noexcept : ptr_(owned) {}
    Plan(Plan&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    Plan& operator=(Plan&& other) noexcept {
        if (this != &other) {
            vp4d_plan_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    Plan(const Plan&) = delete;
    Plan& operator=(const Plan&) = delete;
    ~Plan() { vp4d_plan_free(ptr_); }

    vp4d_plan_summary summary() const {
        vp4d_plan_summary s{};
        s.struct_size = sizeof(vp4d_plan_summary);
        check(vp4d_plan_get_summary(ptr_, &s));
        return s;
    }

    /// Drone `drone`'s trajectory, one pose per step.
    std::vector<vp4d_pose> trajectory(uint32_t drone) const {
        return detail::fetch<vp4d_pose>([&](vp4d_pose* out, std::size_t cap, std::size_t* len) {
            return vp4d_plan_get_trajectory(ptr_, drone, out, cap, len);
        });
    }

    /// The camera's pitch (radians below the horizon) at every step of
    /// drone `drone`'s trajectory.
    std::vector<double> trajectory_pitch(uint32_t drone) const {
        return detail::fetch<double>([&](double* out, std::size_t cap, std::size_t* len) {
            return vp4d_plan_get_trajectory_pitch(ptr_, drone, out, cap, len);
        });
    }

    /// The view reward at every step.
    std::vector<double> view_rewards() const {
        return detail::fetch<double>([&](double* out, std::size_t cap, std::size_t* len) {
            return vp4d_plan_get_view_rewards(ptr_, out, cap, len);
        });
    }

    /// The plan as JSON (schema vp4d-plan/1), without the trailing NUL.
    std::string json() const {
        return detail::fetch_string([&](char* out, std::size_t cap, std::size_t* len) {
            return vp4d_plan_to_json(ptr_, out, cap, len);
        });
    }

    /// The raw handle, still owned by this object.
    const vp4d_plan* get() const noexcept { return ptr_; }

private:
    vp4d_plan* ptr_;
};

/// A plan smoothed into flyable trajectories (vp4d_plan_smooth). Owns a
/// vp4d_smooth*; immutable, readable from many threads, and independent of
/// the World and Plan it was made from once constructed.
class Smooth {
public:
    /// Smooths `plan` (made on `world`, blocking); `desc` NULL means the
    /// defaults (vp4d_smooth_desc_init). Throws Error with INFEASIBLE when
    /// the clearance check fails and `desc->allow_violations` is 0.
    Smooth(const World& world, const Plan& plan, const vp4d_smooth_desc* desc = nullptr) {
        check(vp4d_plan_smooth(world.get(), plan.get(), desc, &ptr_));
    }

    explicit Smooth(vp4d_smooth* owned) noexcept : ptr_(owned) {}
    Smooth(Smooth&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    Smooth& operator=(Smooth&& other) noexcept {
        if (this != &other) {
            vp4d_smooth_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    Smooth(const Smooth&) = delete;
    Smooth& operator=(const Smooth&) = delete;
    ~Smooth() { vp4d_smooth_free(ptr_); }

    /// What the smoothing did.
    vp4d_smooth_info info() const {
        vp4d_smooth_info i{};
        i.struct_size = sizeof(vp4d_smooth_info);
        check(vp4d_smooth_get_info(ptr_, &i));
        return i;
    }

    /// Drone `drone`'s samples at the sample rate, from 0 to the end.
    std::vector<vp4d_sample> samples(uint32_t drone) const {
        return detail::fetch<vp4d_sample>([&](vp4d_sample* out, std::size_t cap, std::size_t* len) {
            return vp4d_smooth_get_samples(ptr_, drone, out, cap, len);
        });
    }

    /// When the fleet passes each step pose, seconds (one per plan step).
    std::vector<double> knot_times() const {
        return detail::fetch<double>([&](double* out, std::size_t cap, std::size_t* len) {
            return vp4d_smooth_get_knot_times(ptr_, out, cap, len);
        });
    }

    /// Every failed clearance sample (empty unless the smoothing was made
    /// with `allow_violations`), in time order per drone.
    std::vector<vp4d_violation> violations() const {
        const uint64_t n = info().violations;
        std::vector<vp4d_violation> out(static_cast<std::size_t>(n));
        for (std::size_t i = 0; i < out.size(); ++i) {
            out[i].struct_size = sizeof(vp4d_violation);
            check(vp4d_smooth_get_violation(ptr_, i, &out[i]));
        }
        return out;
    }

    /// The raw handle, still owned by this object.
    const vp4d_smooth* get() const noexcept { return ptr_; }

private:
    vp4d_smooth* ptr_ = nullptr;
};

/// Receding-horizon replanning (vp4d_replanner_*). Owns a vp4d_replanner*;
/// needs exclusive access (one call at a time, any thread), so its member
/// functions are not const. Per tick: observe(), then step() until it
/// returns true (bounded work per call, e.g. one per frame) or tick() for
/// all of it; then plan(drone), command(drone, tau) and info().
class Replanner {
public:
    /// A replanner on `world` (which may die first); `desc` NULL means the
    /// defaults (vp4d_replanner_desc_init).
    explicit Replanner(const World& world, const vp4d_replanner_desc* desc = nullptr) {
        check(vp4d_replanner_new(world.get(), desc, &ptr_));
    }
    Replanner(Replanner&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    Replanner& operator=(Replanner&& other) noexcept {
        if (this != &other) {
            vp4d_replanner_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    Replanner(const Replanner&) = delete;
    Replanner& operator=(const Replanner&) = delete;
    ~Replanner() { vp4d_replanner_free(ptr_); }

    /// Starts a tick: every drone's actual pose, and every actor's pose now
    /// (vp4d predicts) or its predictions over the horizon, actor-major.
    void observe(double time, const std::vector<vp4d_pose>& drones, const std::vector<vp4d_pose2>& actors) {
        check(vp4d_replanner_observe(ptr_, time, drones.data(), drones.size(), actors.data(), actors.size()));
    }

    /// observe() with each drone's horizontal velocity now (m/s), one per
    /// drone in order (empty: as observe() without velocities).
    void observe(double time, const std::vector<vp4d_pose>& drones, const std::vector<vp4d_vec2>& velocities,
                 const std::vector<vp4d_pose2>& actors) {
        check(vp4d_replanner_observe_with_velocities(ptr_, time, drones.data(), drones.size(), velocities.data(),
                                                     velocities.size(), actors.data(), actors.size()));
    }

    /// Up to `max_work` units of work; true when the plan is ready.
    bool step(uint32_t max_work = 1) {
        uint32_t done = 0;
        vp4d_status s = vp4d_replanner_step(ptr_, max_work, &done);
        if (s == VP4D_STATUS_IN_PROGRESS) {
            return false;
        }
        check(s);
        return done != 0;
    }

    /// The rest of the tick in one call, within `budget_ms` (0: the
    /// replanner's budget).
    void tick(double budget_ms = 0.0) { check(vp4d_replanner_tick(ptr_, budget_ms)); }

    /// Drone `drone`'s plan of the last finished tick (pose 1: fly next).
    std::vector<vp4d_pose> plan(uint32_t drone) {
        return detail::fetch<vp4d_pose>([&](vp4d_pose* out, std::size_t cap, std::size_t* len) {
            return vp4d_replanner_get_plan(ptr_, drone, out, cap, len);
        });
    }

    /// Drone `drone`'s command `tau` seconds after the last finished tick
    /// (0 <= tau <= (horizon - 1) * step): position, velocity,
    /// acceleration, yaw and yaw rate along the planned flight.
    vp4d_command command(uint32_t drone, double tau) {
        vp4d_command c{};
        c.struct_size = sizeof(vp4d_command);
        check(vp4d_replanner_get_command(ptr_, drone, tau, &c));
        return c;
    }

    /// What the last finished tick did.
    vp4d_replanner_info info() {
        vp4d_replanner_info i{};
        i.struct_size = sizeof(vp4d_replanner_info);
        check(vp4d_replanner_get_info(ptr_, &i));
        return i;
    }

    /// The raw handle, still owned by this object.
    vp4d_replanner* get() noexcept { return ptr_; }

private:
    vp4d_replanner* ptr_ = nullptr;
};

/// A finished simulation (vp4d_simulate, what `vp4d simulate` runs): the
/// world's actors stray from their script as the desc says, and the drones
/// fly the plan made once on the script (offline) or replan every step
/// (receding), scored on the true actors. Owns a vp4d_simulation*;
/// immutable, readable from many threads, and independent of the World it
/// was made from.
class Simulation {
public:
    /// Simulates `world` (blocking). `desc` NULL means the defaults
    /// (vp4d_simulate_desc_init); `plan` NULL means the simulator's planner
    /// (the view search at render scale 0.1), else it is read as
    /// vp4d_plan_run reads it (its render scale 0 meaning 0.1). Throws Error
    /// naming the field (`desc.*`, `plan.*`), or CANCELLED.
    static Simulation run(const World& world, const vp4d_simulate_desc* desc = nullptr,
                          const vp4d_plan_desc* plan = nullptr) {
        vp4d_simulation* s = nullptr;
        check(vp4d_simulate(world.get(), desc, plan, &s));
        return Simulation(s);
    }

    explicit Simulation(vp4d_simulation* owned) noexcept : ptr_(owned) {}
    Simulation(Simulation&& other) noexcept : ptr_(std::exchange(other.ptr_, nullptr)) {}
    Simulation& operator=(Simulation&& other) noexcept {
        if (this != &other) {
            vp4d_simulation_free(ptr_);
            ptr_ = std::exchange(other.ptr_, nullptr);
        }
        return *this;
    }
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;
    ~Simulation() { vp4d_simulation_free(ptr_); }

    /// What the simulation measured.
    vp4d_simulation_info info() const {
        vp4d_simulation_info i{};
        i.struct_size = sizeof(vp4d_simulation_info);
        check(vp4d_simulation_get_info(ptr_, &i));
        return i;
    }

    /// The view reward on the true actors at every step.
    std::vector<double> view_rewards() const {
        return detail::fetch<double>([&](double* out, std::size_t cap, std::size_t* len) {
            return vp4d_simulation_get_view_rewards(ptr_, out, cap, len);
        });
    }

    /// The simulation as JSON (schema vp4d-simulation/1, as `vp4d simulate
    /// --json` writes it), without the trailing NUL.
    std::string to_json() const {
        return detail::fetch_string([&](char* out, std::size_t cap, std::size_t* len) {
            return vp4d_simulation_to_json(ptr_, out, cap, len);
        });
    }

    /// The raw handle, still owned by this object.
    const vp4d_simulation* get() const noexcept { return ptr_; }

private:
    vp4d_simulation* ptr_ = nullptr;
};

}  // namespace vp4d

#endif  // VP4D_HPP
