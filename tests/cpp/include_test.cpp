// Compiles vp4d.h and vp4d.hpp together as C++17 and exercises the wrapper.
// Built and run by tests/cpp_wrapper.rs. Usage: include_test SCENARIO.yaml
// (a GreedyPerspectives scenario such as split/seq.yaml).
#include "vp4d.h"
#include "vp4d.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

static_assert(!std::is_copy_constructible_v<vp4d::World>, "World is move-only");
static_assert(std::is_nothrow_move_constructible_v<vp4d::World>, "World moves");
static_assert(!std::is_copy_constructible_v<vp4d::Coverage>, "Coverage is move-only");
static_assert(std::is_nothrow_move_constructible_v<vp4d::Coverage>, "Coverage moves");
static_assert(!std::is_copy_assignable_v<vp4d::Plan>, "Plan is move-only");
static_assert(!std::is_copy_constructible_v<vp4d::Replanner>, "Replanner is move-only");
static_assert(std::is_nothrow_move_assignable_v<vp4d::Replanner>, "Replanner moves");
static_assert(std::is_nothrow_move_assignable_v<vp4d::Plan>, "Plan moves");
static_assert(!std::is_copy_constructible_v<vp4d::Smooth>, "Smooth is move-only");
static_assert(!std::is_copy_assignable_v<vp4d::Smooth>, "Smooth is move-only");
static_assert(std::is_nothrow_move_constructible_v<vp4d::Smooth>, "Smooth moves");
static_assert(std::is_nothrow_move_assignable_v<vp4d::Smooth>, "Smooth moves");
static_assert(!std::is_copy_constructible_v<vp4d::Simulation>, "Simulation is move-only");
static_assert(!std::is_copy_assignable_v<vp4d::Simulation>, "Simulation is move-only");
static_assert(std::is_nothrow_move_constructible_v<vp4d::Simulation>, "Simulation moves");
static_assert(std::is_nothrow_move_assignable_v<vp4d::Simulation>, "Simulation moves");
static_assert(!std::is_copy_constructible_v<vp4d::WorldBuilder>, "WorldBuilder is move-only");
static_assert(std::is_nothrow_move_constructible_v<vp4d::WorldBuilder>, "WorldBuilder moves");

namespace {

int failures = 0;

void expect(bool cond, const char* what, int line) {
    if (!cond) {
        std::fprintf(stderr, "include_test.cpp:%d: check failed: %s\n", line, what);
        ++failures;
    }
}

#define EXPECT(cond) expect((cond), #cond, __LINE__)

void check_ok(vp4d_status s) { vp4d::check(s); }

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s SCENARIO.yaml\n", argc > 0 ? argv[0] : "include_test");
        return 2;
    }
    try {
        vp4d::World world = vp4d::World::load(argv[1]);
        const vp4d_world_info info = world.info();
        EXPECT(info.actors == 2);
        EXPECT(info.faces == 24);
        EXPECT(info.drones == 4);
        EXPECT(info.steps == 15);

        // Moving keeps one owner; the moved-from handle is empty.
        vp4d::World moved = std::move(world);
        EXPECT(world.get() == nullptr);
        EXPECT(moved.get() != nullptr);

        vp4d::Coverage coverage(moved);
        // Auto never takes a software adapter; a hardware GPU may answer.
        const std::string backend = coverage.backend_name();
        EXPECT(backend == "cpu" || backend.rfind("gpu: ", 0) == 0);
        const vp4d_pose pose{15.5, 1.5, 5.0, 1.5707963267948966};
        const std::vector<vp4d_face_coverage> seen = coverage.query(0, 0, pose);
        EXPECT(!seen.empty());
        for (const vp4d_face_coverage& f : seen) {
            EXPECT(f.actor < info.actors);
            EXPECT(f.pixels > 0.0);
        }

        const vp4d::Plan plan = vp4d::Plan::run(moved);
        const vp4d_plan_summary summary = plan.summary();
        EXPECT(summary.drones == 4);
        EXPECT(summary.steps == 15);
        for (uint32_t d = 0; d < 4; ++d) {
            EXPECT(plan.trajectory(d).size() == 15);
            // A planned trajectory films at the drone's mount throughout.
            const vp4d_drone_desc drone = moved.drone(d);
            EXPECT(drone.struct_size == sizeof(vp4d_drone_desc) && drone.camera.width > 0 && drone.camera.focal_px > 0.0);
            for (double pitch : plan.trajectory_pitch(d)) {
                EXPECT(pitch == 1.5707963267948966 - drone.tilt);
            }
        }
        EXPECT(plan.view_rewards().size() == 15);
        const std::string json = plan.json();
        EXPECT(json.find("vp4d-plan/1") != std::string::npos);

        // Under a 1 MiB memory budget a plan of the same world is refused
        // before it allocates, with the budget in the message.
        EXPECT(vp4d::memory_budget() == (std::uint64_t{4} << 30));
        vp4d::set_memory_budget(std::uint64_t{1} << 20);
        try {
            (void)vp4d::Plan::run(moved);
            expect(false, "a plan under 1 MiB should throw", __LINE__);
        } catch (const vp4d::Error& e) {
            EXPECT(e.status() == VP4D_STATUS_TOO_LARGE);
            EXPECT(e.message().find("over the memory budget of 1.0 MiB") != std::string::npos);
        }
        vp4d::set_memory_budget(0);
        try {
            vp4d::set_memory_budget(12);
            expect(false, "a budget of 12 bytes should throw", __LINE__);
        } catch (const vp4d::Error& e) {
            EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
        }

        // An out-of-range drone throws with its status.
        try {
            (void)plan.trajectory(99);
            expect(false, "trajectory(99) should throw", __LINE__);
        } catch (const vp4d::Error& e) {
            EXPECT(e.status() == VP4D_STATUS_OUT_OF_RANGE);
        }

        // The plan smoothed within explicit limits (flagging, not refusing,
        // what fails the clearance check): one knot per step, samples from
        // the first pose to the last, and a move leaves one owner.
        {
            vp4d_smooth_desc desc;
            desc.struct_size = sizeof desc;
            check_ok(vp4d_smooth_desc_init(&desc));
            desc.max_speed = 5.0;
            desc.max_acceleration = 4.0;
            desc.max_yaw_rate = 3.0;
            desc.allow_violations = 1;
            vp4d::Smooth smooth(moved, plan, &desc);
            const vp4d_smooth_info si = smooth.info();
            EXPECT(si.drones == 4 && si.segments == 14 && si.sample_rate == 20.0);
            EXPECT(si.duration >= si.plan_duration - 1e-9);
            EXPECT(smooth.violations().size() == si.violations && (si.violations == 0) == (si.clear == 1));
            const std::vector<double> knots = smooth.knot_times();
            EXPECT(knots.size() == 15 && knots.front() == 0.0 && knots.back() == si.duration);
            for (uint32_t d = 0; d < 4; ++d) {
                const std::vector<vp4d_sample> s = smooth.samples(d);
                const std::vector<vp4d_pose> p = plan.trajectory(d);
                EXPECT(s.size() > 2 && s.front().t == 0.0 && std::abs(s.back().t - si.duration) <= 1e-9);
                EXPECT(std::abs(s.front().x - p.front().x) <= 1e-9 && std::abs(s.back().y - p.back().y) <= 1e-9);
            }
            vp4d::Smooth other = std::move(smooth);
            EXPECT(smooth.get() == nullptr && other.get() != nullptr);
            EXPECT(other.knot_times() == knots);
            try {
                (void)other.samples(4);
                expect(false, "samples(4) should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_OUT_OF_RANGE);
            }
            desc.max_speed = -1.0;
            try {
                vp4d::Smooth bad(moved, plan, &desc);
                expect(false, "a negative max_speed should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
                EXPECT(e.message().find("max_speed") != std::string::npos);
            }
        }

        // The replanner: 50 ticks with the actors deviating (binary-exact
        // offsets), alternately in one call and sliced one drone per call;
        // every plan starts at the drone and is flown one step.
        {
            const double dev[8] = {0.0, 0.25, 0.5, 0.25, 0.0, -0.25, -0.5, -0.25};
            vp4d_replanner_desc desc;
            desc.struct_size = sizeof desc;
            check_ok(vp4d_replanner_desc_init(&desc));
            desc.horizon = 6;
            desc.budget_ms = 0.0;
            vp4d::Replanner r(moved, &desc);
            std::vector<vp4d_pose> drones;
            for (uint32_t d = 0; d < 4; ++d) {
                drones.push_back(plan.trajectory(d)[0]);
            }
            for (int k = 0; k < 50; ++k) {
                const std::vector<vp4d_pose2> actors = {
                    {5.5 + 0.375 * k + dev[k % 8], 14.4, 0.0}, {5.5 + 0.375 * k, 15.6 + dev[(k + 3) % 8], 0.0}};
                r.observe(0.3 * k, drones, actors);
                if (k % 2 == 0) {
                    r.tick();
                } else {
                    int calls = 1;
                    while (!r.step(1)) {
                        ++calls;
                    }
                    EXPECT(calls == 4);
                }
                const vp4d_replanner_info info = r.info();
                EXPECT(info.has_plan == 1 && info.drones == 4 && info.horizon == 6 && info.time == 0.3 * k);
                for (uint32_t d = 0; d < 4; ++d) {
                    const std::vector<vp4d_pose> p = r.plan(d);
                    EXPECT(p.size() == 6);
                    EXPECT(std::abs(p[0].x - drones[d].x) <= 0.5 && std::abs(p[0].y - drones[d].y) <= 0.5);
                    drones[d] = p[1];
                }
            }
            try {
                r.observe(1.0, drones, {{5.0, 14.4, 0.0}, {5.0, 15.6, 0.0}});
                expect(false, "time going backwards should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
                EXPECT(e.message().find("after the last observation") != std::string::npos);
            }
            r.observe(20.0, drones, {{5.0, 14.4, 0.0}, {5.0, 15.6, 0.0}});
            r.tick();
            EXPECT(r.info().time == 20.0);

            // Commands: at tau = 0 the plan's pose 0, at tau = step its
            // pose 1; fed back with their velocities for a few ticks.
            for (int k = 0; k < 5; ++k) {
                const vp4d_replanner_info ri = r.info();
                const double step = ri.step_seconds;
                EXPECT(step > 0.0);
                std::vector<vp4d_vec2> velocities;
                for (uint32_t d = 0; d < 4; ++d) {
                    const std::vector<vp4d_pose> p = r.plan(d);
                    const vp4d_command c0 = r.command(d, 0.0);
                    const vp4d_command c1 = r.command(d, step);
                    EXPECT(c0.struct_size == sizeof(vp4d_command) && c0.drone == d && c0.time == ri.time);
                    EXPECT(std::abs(c0.x - p[0].x) <= 1e-9 && std::abs(c0.y - p[0].y) <= 1e-9 &&
                           std::abs(c0.z - p[0].z) <= 1e-9);
                    EXPECT(std::abs(c1.x - p[1].x) <= 1e-9 && std::abs(c1.y - p[1].y) <= 1e-9 &&
                           std::abs(c1.z - p[1].z) <= 1e-9);
                    EXPECT(std::abs(c1.time - (ri.time + step)) <= 1e-9);
                    EXPECT(std::isfinite(c1.vx) && std::isfinite(c1.vy) && std::isfinite(c1.vz) &&
                           std::isfinite(c1.yaw_rate));
                    drones[d] = vp4d_pose{c1.x, c1.y, c1.z, c1.yaw};
                    velocities.push_back(vp4d_vec2{c1.vx, c1.vy});
                }
                r.observe(ri.time + step, drones, velocities, {{5.0, 14.4, 0.0}, {5.0, 15.6, 0.0}});
                r.tick();
            }
            try {
                r.command(0, 1e6);
                expect(false, "a tau past the plan should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_OUT_OF_RANGE);
            }
            try {
                r.command(9, 0.0);
                expect(false, "a drone the world lacks should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_OUT_OF_RANGE);
            }
            try {
                r.observe(1e3, drones, std::vector<vp4d_vec2>(3, vp4d_vec2{0.0, 0.0}),
                          {{5.0, 14.4, 0.0}, {5.0, 15.6, 0.0}});
                expect(false, "three velocities for four drones should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
            }
        }

        // Simulations with the actors 0.5 m off their script: offline with
        // the sequential planner on the CPU, and receding (the simulator's
        // own planner, a 4-step horizon, no tick budget, the oracle).
        {
            vp4d_plan_desc pd;
            pd.struct_size = sizeof pd;
            check_ok(vp4d_plan_desc_init(&pd));
            pd.planner = VP4D_PLANNER_SEQUENTIAL;
            pd.backend = VP4D_BACKEND_CPU;
            vp4d_simulate_desc sd = vp4d::simulate_desc();
            EXPECT(sd.mode == VP4D_SIMULATE_RECEDING && sd.horizon == 10 && sd.budget_ms == 100.0 &&
                   sd.safety_filter == 1 && sd.predictor == VP4D_PREDICTOR_SCRIPT);
            sd.deviation = 0.5;
            sd.seed = 7;
            for (uint32_t mode : {VP4D_SIMULATE_OFFLINE, VP4D_SIMULATE_RECEDING}) {
                sd.mode = mode;
                sd.horizon = 4;
                sd.budget_ms = 0.0;
                sd.predictor = VP4D_PREDICTOR_ORACLE;
                const vp4d::Simulation sim =
                    vp4d::Simulation::run(moved, &sd, mode == VP4D_SIMULATE_OFFLINE ? &pd : nullptr);
                const vp4d_simulation_info si = sim.info();
                const std::vector<double> rewards = sim.view_rewards();
                EXPECT(si.struct_size == sizeof(vp4d_simulation_info) && si.mode == mode && si.drones == 4);
                EXPECT(si.steps == 15 && rewards.size() == si.steps);
                EXPECT(si.ticks == (mode == VP4D_SIMULATE_OFFLINE ? 0u : si.steps - 1));
                EXPECT(si.has_planned == (mode == VP4D_SIMULATE_OFFLINE ? 1u : 0u));
                EXPECT(si.seed == 7 && si.deviation == 0.5 && si.budget_exhausted_ticks == 0);
                double sum = 0.0;
                for (double r : rewards) {
                    EXPECT(r >= 0.0);
                    sum += r;
                }
                const double mean = sum / static_cast<double>(rewards.size());
                EXPECT(si.realized_mean_view_reward > 0.0 &&
                       std::abs(mean - si.realized_mean_view_reward) <= 1e-9 * si.realized_mean_view_reward);
                EXPECT(std::abs(si.realized_mean_view_reward_per_drone * 4.0 - si.realized_mean_view_reward) <=
                       1e-9 * si.realized_mean_view_reward);
                const std::string json = sim.to_json();
                EXPECT(json.find("\"schema\": \"vp4d-simulation/1\"") != std::string::npos);
                EXPECT(json.find(mode == VP4D_SIMULATE_OFFLINE ? "\"mode\": \"offline\"" : "\"mode\": \"receding\"") !=
                       std::string::npos);
                EXPECT(json.find(mode == VP4D_SIMULATE_OFFLINE ? "\"planner\": \"sequential\"" : "\"planner\": \"view-search\"") !=
                       std::string::npos);
            }
            // A move leaves one owner.
            vp4d::Simulation a = vp4d::Simulation::run(moved, nullptr, &pd);
            vp4d::Simulation b = std::move(a);
            EXPECT(a.get() == nullptr && b.get() != nullptr && b.info().steps == 15);
            sd.horizon = 1;
            try {
                (void)vp4d::Simulation::run(moved, &sd, &pd);
                expect(false, "a 1-step horizon should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
                EXPECT(e.message().find("desc.horizon = 1") != std::string::npos);
            }
            sd.horizon = 4;
            pd.planner = VP4D_PLANNER_FORMATION;
            try {
                (void)vp4d::Simulation::run(moved, &sd, &pd);
                expect(false, "the formation planner should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
                EXPECT(e.message().find("plan.planner") != std::string::npos);
            }
        }

        // A built world with a set mesh (a 2 x 2 m roof at 4 m) and a mesh
        // actor (one triangle, rigid placements).
        {
            vp4d::WorldBuilder b(std::vector<double>(16, 0.0), 4, 4, 1.0, 0.0, 0.0, 2, 1.0);
            b.add_mesh("roof", {1, 1, 4, 3, 1, 4, 3, 3, 4, 1, 3, 4}, {0, 1, 2, 0, 2, 3});
            try {
                b.add_mesh("bad", {0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3});
                expect(false, "an index out of range should throw", __LINE__);
            } catch (const vp4d::Error& e) {
                EXPECT(e.status() == VP4D_STATUS_INVALID_ARGUMENT);
                EXPECT(e.message().find("indices[2] = 3") != std::string::npos);
            }
            const double tri[9] = {0.3, 0, 0, -0.3, 0.3, 0, -0.3, -0.3, 1.5};
            const uint32_t tri_ix[3] = {0, 1, 2};
            const double placements[14] = {0.5, 0.5, 0, 0, 0, 0, 1, 0.5, 0.7, 0, 0, 0, 0, 1};
            vp4d_mesh_actor_desc actor;
            actor.struct_size = sizeof actor;
            check_ok(vp4d_mesh_actor_desc_init(&actor));
            actor.vertices = tri;
            actor.vertex_count = 3;
            actor.indices = tri_ix;
            actor.triangle_count = 1;
            actor.placements = placements;
            actor.steps = 2;
            b.add_mesh_actor(actor);
            // A box actor and a drone from their _desc_init defaults.
            vp4d_actor_desc box = vp4d::actor_desc();
            EXPECT(box.shape == VP4D_SHAPE_BOX && box.height == 1.8 && box.poses == nullptr);
            b.add_actor(box, {{3.5, 0.5, 0.0}, {3.5, 0.7, 0.0}});
            vp4d_drone_desc drone = vp4d::drone_desc();
            EXPECT(drone.max_acceleration == 3.0 && drone.safety_radius == 0.5);
            drone.camera.width = 64;
            drone.camera.height = 48;
            drone.camera.focal_px = 50.0;
            drone.start = {0.5, 3.5, 2.0, 0.0};
            drone.max_acceleration = 2.5;
            b.add_drone(drone);
            const vp4d::World built = b.build();
            const vp4d_world_info bi = built.info();
            EXPECT(bi.set_triangles == 2);
            EXPECT(bi.actors == 2 && bi.faces == 7 && bi.drones == 1);
            EXPECT(built.drone(0).max_acceleration == 2.5 && built.drone(0).camera.cx == 32.0);
        }

        try {
            (void)vp4d::World::load("/nonexistent.yaml");
            expect(false, "loading /nonexistent.yaml should throw", __LINE__);
        } catch (const vp4d::Error& e) {
            EXPECT(e.status() == VP4D_STATUS_IO);
            EXPECT(e.message().find("nonexistent.yaml") != std::string::npos);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        return 1;
    }
    if (failures != 0) {
        std::fprintf(stderr, "%d C++ wrapper check(s) failed\n", failures);
        return 1;
    }
    std::printf("C++ wrapper checks passed\n");
    return 0;
}
